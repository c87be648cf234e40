import sympy as sp, pickle, random
J,P=pickle.load(open('ma_J.pkl','rb'))
d0,phi,k,G,al0=sp.symbols('delta0 phi k Gamma alpha0',positive=True)
A,lam=sp.symbols('A lambda')
s=sp.sin(A-phi); c=sp.cos(A-phi)
D1=(2*d0*sp.sin(A)*s**2*c-2*d0*s**3*sp.cos(A)+4*d0*s*sp.cos(A)*c**2+2*sp.sin(A)**3*s**2*c-2*sp.sin(A)**2*s**3*sp.cos(A)+4*sp.sin(A)**2*s*sp.cos(A)*c**2+4*sp.sin(A)*s**2*sp.cos(A)**2*c)/sp.cos(A)**2
Dp=(sp.Rational(3,2)+2*d0)*sp.sin(2*A-3*phi)-sp.sin(4*A-3*phi)+sp.Rational(1,2)*sp.sin(2*A-phi)+2*(1+d0)*sp.cos(phi)**2/sp.cos(A)**2*sp.sin(phi)
random.seed(2)
for i in range(4):
    pt={A:random.uniform(0.3,1.3),phi:random.uniform(0.05,0.3),d0:random.uniform(0,.3)}
    print(float(D1.subs(pt)),float(Dp.subs(pt)))
print(sp.simplify(sp.expand_trig(D1-Dp)))
print('D1 simplified:', sp.simplify(sp.fu(D1)))
print('D1 d0 coeff', sp.simplify(sp.fu(D1.diff(d0))), ' rest', sp.simplify(sp.fu(D1.subs(d0,0))))
