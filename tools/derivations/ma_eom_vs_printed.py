import sympy as sp, pickle, random, math
(sol,)=pickle.load(open('ma_sol.pkl','rb'))
m1,Lr,a,d0,phi,k,G,al0=sp.symbols('m1 L a delta0 phi k Gamma alpha0',positive=True)
X,Y,TH,AL,VX,VY,VTH,VAL=sp.symbols('X Y TH AL VX VY VTH VAL')
sol=[sp.simplify(s.subs({m1:1,Lr:1,a:2})) for s in sol]
IL=d0+(X-sp.sin(AL)*sp.cos(TH))**2; IR=d0+(X+sp.sin(AL)*sp.cos(TH))**2
fs=k*(al0-AL)-G*VAL
sLm=sp.sin(AL+TH-phi); sRm=sp.sin(AL-TH-phi)
paper=[IL*sLm**2*sp.cos(AL+TH-phi)-IR*sRm**2*sp.cos(AL-TH-phi)+sp.sin(AL)*sp.sin(TH)*fs,
IL*sLm**3+IR*sRm**3-sp.sin(AL)*sp.cos(TH)*fs,
-2*sp.cot(AL)*VAL*VTH - sp.sin(AL-phi)/sp.sin(AL)*(IL*sLm**2-IR*sRm**2),
sp.tan(AL)*(VAL**2+VTH**2)+fs-sp.cos(AL-phi)/sp.cos(AL)*(IL*sLm**2+IR*sRm**2)]
random.seed(1)
for trial in range(3):
    pt={X:random.uniform(-.3,.3),TH:random.uniform(-.2,.2),AL:random.uniform(.5,1.2),VX:random.uniform(-.3,.3),VTH:random.uniform(-.3,.3),VAL:random.uniform(-.3,.3),d0:random.uniform(0,.3),phi:random.uniform(.1,.5),k:random.uniform(.1,2),G:random.uniform(0,1),al0:random.uniform(.5,1.2)}
    print([ (float(s.subs(pt)), float(p.subs(pt))) for s,p in zip(sol,paper)])
# theta with TH=0, X=0 etc: simplified forms
for i in [2,3]:
    e=sp.simplify(sp.expand_trig(sol[i]-paper[i]))
    print('diff',i, e)
pickle.dump(sol,open('ma_nd.pkl','wb'))
