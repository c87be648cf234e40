import sympy as sp
x,y,th,xi,vx,vy,vth,vxi = sp.symbols('x y theta xi vx vy vtheta vxi')
d0,eps,phi,k,G,lam = sp.symbols('delta0 epsilon phi k Gamma lambda', positive=True)
IL = d0 + (x-(1+eps*xi)*sp.cos(th))**2
IR = d0 + (x+(1-eps*xi)*sp.cos(th))**2
cL=sp.cos(th-phi); cR=sp.cos(th+phi)
ax = -IL*cL**2*sp.sin(th-phi) - IR*cR**2*sp.sin(th+phi)
ay = IL*cL**3 + IR*cR**3
ath = -2*eps*xi*vxi*vth/(1+eps*xi**2) - sp.cos(phi)*((1+eps*xi)*IL*cL**2-(1-eps*xi)*IR*cR**2)/((1-eps)*(1+eps*xi**2))
axi = xi*vth**2 - (2*k*xi+2*G*vxi)/(eps*(1-eps)) - sp.sin(phi)*(IL*cL**2-IR*cR**2)/(1-eps)
z=[x,y,th,xi,vx,vy,vth,vxi]
f=[vx,vy,vth,vxi,ax,ay,ath,axi]
J=sp.Matrix(f).jacobian(z).subs({x:0,y:0,th:0,xi:0,vx:0,vy:0,vth:0,vxi:0})
J=sp.simplify(J)
sp.pprint(J)
P=sp.expand(sp.simplify((lam*sp.eye(8)-J).det()))
P=sp.Poly(P,lam)
c=P.all_coeffs()
print(c[-1],c[-2])
c=[sp.simplify(ci) for ci in c[:-2]]
# paper
c2=sp.cos(phi)**2; s=sp.sin(phi)
paper={0:16*(1+d0)*sp.cos(phi)**6*(k-(1+d0)*eps**2*c2*s)/(eps*(1-eps)**2),
1:16*G*(1+d0)*sp.cos(phi)**6/(eps*(1-eps)**2),
2:8*(1+d0)*sp.cos(phi)**4*((1+d0*eps)*c2-(1+d0)*eps)/(1-eps)**2 + 8*k*(2+d0-eps)*c2*s/(eps*(1-eps)**2),
3:8*G*(2+d0-eps)*c2*s/(eps*(1-eps)**2),
4:(2*k+4*(2+d0)*eps*c2*s)/(eps*(1-eps)),
5:2*G/(1-eps)}
for i in range(6):
    mine=c[6-i]
    print('Lambda%d'%i, sp.factor(sp.simplify(mine)))
    print('  diff vs paper:', sp.simplify(sp.expand_trig(mine-paper[i])))
