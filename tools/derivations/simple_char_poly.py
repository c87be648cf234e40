import sympy as sp
x,th,vx,vth,lam=sp.symbols('x theta vx vtheta lambda')
d0,phi=sp.symbols('delta0 phi',positive=True)
IL=d0+(x-sp.cos(th))**2; IR=d0+(x+sp.cos(th))**2
cL=sp.cos(th-phi); cR=sp.cos(th+phi)
ax=-IL*cL**2*sp.sin(th-phi)-IR*cR**2*sp.sin(th+phi)
ath=-sp.cos(phi)*(IL*cL**2-IR*cR**2)
J=sp.Matrix([vx,vth,ax,ath]).jacobian([x,th,vx,vth]).subs({x:0,th:0,vx:0,vth:0})
J=sp.simplify(J); print(J)
P=sp.Poly(sp.expand((lam*sp.eye(4)-J).det()),lam)
c=[sp.simplify(e) for e in P.all_coeffs()]
print(c)
L4p=4*(2+d0)*sp.cos(phi)**2*sp.sin(phi); L2p=8*(1+d0)*sp.cos(phi)**6
print('L4 diff',sp.simplify(c[2]-L4p)); print('L2 diff',sp.simplify(c[4]-L2p))
print('L2', sp.factor(sp.simplify(c[4])))
Delta=sp.simplify(c[2]**2-4*c[4]); print('disc',sp.factor(Delta))
