import sympy as sp, pickle
sol=pickle.load(open('ma_nd.pkl','rb'))
d0,phi,k,G,al0=sp.symbols('delta0 phi k Gamma alpha0',positive=True)
X,Y,TH,AL,VX,VY,VTH,VAL=sp.symbols('X Y TH AL VX VY VTH VAL')
A,lam=sp.symbols('A lambda')
z=[X,Y,TH,AL,VX,VY,VTH,VAL]
f=[VX,VY,VTH,VAL]+list(sol)
J=sp.Matrix(f).jacobian(z).subs({X:0,Y:0,TH:0,VX:0,VY:0,VTH:0,VAL:0,AL:A})
J=J.applyfunc(lambda e: sp.simplify(e))
sp.pprint(J[4:,:])
P=sp.factor(sp.simplify((lam*sp.eye(8)-J).det()))
print(P)
pickle.dump((J,P),open('ma_J.pkl','wb'))
