import sympy as sp
t=sp.symbols('t')
m1,Lr,a,d0,phi,k,G,al0=sp.symbols('m1 L a delta0 phi k Gamma alpha0',positive=True)
x,y,th,al=[sp.Function(n)(t) for n in ['x','y','th','al']]
q=[x,y,th,al]
rh=sp.Matrix([sp.cos(th),sp.sin(th)])
xc=sp.Matrix([x,y])
xL=xc-Lr*sp.sin(al)*rh; xR=xc+Lr*sp.sin(al)*rh
T=sp.Rational(1,2)*m1*(xL.diff(t).dot(xL.diff(t))+xR.diff(t).dot(xR.diff(t)))
nL=sp.Matrix([-sp.cos(al+th-phi),-sp.sin(al+th-phi)])
nR=sp.Matrix([sp.cos(al-th-phi),-sp.sin(al-th-phi)])
IL=d0+(xL[0]/Lr)**2; IR=d0+(xR[0]/Lr)**2
FL=-a*IL*nL[1]**2*nL; FR=-a*IR*nR[1]**2*nR
nLr=sp.Matrix([-sp.cos(al+th),-sp.sin(al+th)]); nRr=sp.Matrix([sp.cos(al-th),-sp.sin(al-th)])
fs=k*(al0-al)-G*al.diff(t)
FL=FL+fs*nLr; FR=FR+fs*nRr
Q=[FL.dot(xL.diff(qj))+FR.dot(xR.diff(qj)) for qj in q]
qd=[qi.diff(t) for qi in q]; qdd=[qi.diff(t,2) for qi in q]
eqs=[sp.diff(T.diff(qd[j]),t)-T.diff(q[j])-Q[j] for j in range(4)]
A=sp.Matrix([[e.diff(qdd[i]) for i in range(4)] for e in eqs])
b=sp.Matrix([-(e.subs({qq:0 for qq in qdd})) for e in eqs])
sol=sp.simplify(A.LUsolve(b))
X,Y,TH,AL,VX,VY,VTH,VAL=sp.symbols('X Y TH AL VX VY VTH VAL')
rep={}
for f_,v_ in [(x.diff(t),VX),(y.diff(t),VY),(th.diff(t),VTH),(al.diff(t),VAL)]: rep[f_]=v_
sol=sol.subs(rep).subs({x:X,y:Y,th:TH,al:AL})
# nondimensional: m1... set L=1, a=1 and m1=1/2 (M=1) -> time unit sqrt(M L/a)=sqrt(M L c/(2 I0 A))
for name,s in zip(['xdd','ydd','thdd','aldd'],sol):
    print(name,'=',sp.simplify(s.subs({Lr:1})))
import pickle
pickle.dump((sol,),open('ma_sol.pkl','wb'))
