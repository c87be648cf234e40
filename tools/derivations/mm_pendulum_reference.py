"""High-precision reference for data/designs/mm-pendulum.toml.

An independent route to the sail's linearisation: d'Alembert's principle
in SymPy from the positions and forces (written out here, not read from the
design file), M(q) q̈ = Q(q, q̇) − Σ m_i J_iᵀ h_i, linearised about the
symmetric relative equilibrium q = 0 at rest, where the Coriolis terms
vanish with their first derivatives:

    ∂q̈/∂q_k = M⁻¹ (∂Q/∂q_k − (∂M/∂q_k) q̈₀),   ∂q̈/∂q̇_k = M⁻¹ ∂Q/∂q̇_k.

Parameters are the exact binary values of the doubles the tests use; the
masses are those doubles' products as the design file evaluates them, in
double precision ((1 − ε − μ)/2). Everything after that in mpmath at 60
digits: the Jacobian without y and ẏ, its characteristic polynomial by
Berkowitz's recursion, its roots by mpmath.polyroots. Writes
data/mm_pendulum_reference.json (30 significant digits).

    python3 tools/derivations/mm_pendulum_reference.py
"""

import json
import os

import mpmath as mp
import sympy as sp

mp.mp.dps = 60

DEFAULTS = dict(
    delta0=0.0,
    epsilon=0.1,
    phi=0.807729649191491,
    k=0.003797484996623373,
    gamma=0.01,
    mu=0.05,
    ell=0.5,
    kb=0.01,
    gb=0.01,
)
POINTS = [
    {},
    {"ell": -0.3},
    {"ell": 0.2, "mu": 0.1, "kb": 0.03},
    {"delta0": 0.2, "gamma": 0.05, "gb": 0.002},
]

q = sp.symbols("x y theta xi beta")
v = sp.symbols("vx vy vtheta vxi vbeta")
x, y, th, xi, be = q
vx, vy, vth, vxi, vbe = v


def linearisation(p):
    r = {n: sp.Rational(val) for n, val in p.items()}  # exact binary values
    d0, eps, phi, k, g = r["delta0"], r["epsilon"], r["phi"], r["k"], r["gamma"]
    mu, ell, kb, gb = r["mu"], r["ell"], r["kb"], r["gb"]
    m_mirror = sp.Rational((1 - p["epsilon"] - p["mu"]) / 2)  # as the file's double
    pos = [
        (x - (1 + eps * xi) * sp.cos(th), y - (1 + eps * xi) * sp.sin(th)),
        (x + (1 - eps * xi) * sp.cos(th), y + (1 - eps * xi) * sp.sin(th)),
        (x + (1 - eps) * xi * sp.cos(th), y + (1 - eps) * xi * sp.sin(th)),
        (x + ell * sp.sin(th + be), y - ell * sp.cos(th + be)),
    ]
    mass = [m_mirror, m_mirror, eps, mu]
    spring = k * xi + g * vxi
    c, s = sp.cos(th), sp.sin(th)
    forces = [[spring * c, spring * s], [spring * c, spring * s], [-2 * spring * c, -2 * spring * s], [0, 0]]
    # Laser: F = −Ī(x)(n̂·ŷ)² n̂ on each mirror, Ī = δ₀ + x², n̂ = (sin(θ∓φ), −cos(θ∓φ)).
    for i, angle in [(0, th - phi), (1, th + phi)]:
        n = (sp.sin(angle), -sp.cos(angle))
        intensity = d0 + pos[i][0] ** 2
        forces[i][0] += -intensity * n[1] ** 2 * n[0]
        forces[i][1] += -intensity * n[1] ** 2 * n[1]
    jac = [sp.Matrix(pi).jacobian(q) for pi in pos]
    M = sum((m * J.T * J for m, J in zip(mass, jac)), sp.zeros(5, 5))
    Q = sum((J.T * sp.Matrix(F) for J, F in zip(jac, forces)), sp.zeros(5, 1))
    Q[4] += -kb * be - gb * vbe
    at = {**{qi: 0 for qi in q}, **{vi: 0 for vi in v}}

    def num(e):
        return mp.mpf(sp.N(e.subs(at), 70))

    M0 = mp.matrix([[num(M[i, j]) for j in range(5)] for i in range(5)])
    Minv = M0**-1
    Q0 = mp.matrix([num(Q[i]) for i in range(5)])
    a0 = Minv * Q0
    A = mp.zeros(10, 10)
    for i in range(5):
        A[i, 5 + i] = 1
    for kk in range(5):
        dM = mp.matrix([[num(sp.diff(M[i, j], q[kk])) for j in range(5)] for i in range(5)])
        dQ = mp.matrix([num(sp.diff(Q[i], q[kk])) for i in range(5)])
        col = Minv * (dQ - dM * a0)
        dQv = mp.matrix([num(sp.diff(Q[i], v[kk])) for i in range(5)])
        colv = Minv * dQv
        for i in range(5):
            A[5 + i, kk] = col[i]
            A[5 + i, 5 + kk] = colv[i]
    return A, a0


def berkowitz(a):
    n = len(a)
    p = [mp.mpf(1)]
    for k in range(n):
        t = [mp.mpf(1), -a[k][k]]
        vec = [a[i][k] for i in range(k)]
        for _ in range(k):
            t.append(-sum(a[k][i] * vec[i] for i in range(k)))
            vec = [sum(a[i][j] * vec[j] for j in range(k)) for i in range(k)]
        p = [sum(t[i - j] * p[j] for j in range(min(i, k) + 1) if i - j < len(t)) for i in range(k + 2)]
    return p


def main():
    out = []
    for change in POINTS:
        p = {**DEFAULTS, **change}
        A, a0 = linearisation(p)
        keep = [0, 2, 3, 4, 5, 7, 8, 9]  # without y and ẏ
        reduced = [[A[r, c] for c in keep] for r in keep]
        coeffs = berkowitz(reduced)
        roots = mp.polyroots(coeffs, maxsteps=500, extraprec=300)
        out.append(
            {
                "params": p,
                "acceleration_y": mp.nstr(a0[1], 30),
                "equilibrium_accelerations": [mp.nstr(a0[i], 30) for i in range(5)],
                "char_poly": [mp.nstr(c, 30) for c in coeffs],
                "roots": [[mp.nstr(mp.re(z), 30), mp.nstr(mp.im(z), 30)] for z in roots],
            }
        )
        print(p, [mp.nstr(c, 12) for c in coeffs])
    path = os.path.join(os.path.dirname(__file__), "..", "..", "data", "mm_pendulum_reference.json")
    with open(path, "w") as f:
        json.dump(
            {
                "generator": "tools/derivations/mm_pendulum_reference.py (SymPy d'Alembert, mpmath 60 digits)",
                "design": "data/designs/mm-pendulum.toml",
                "points": out,
            },
            f,
            indent=1,
        )
        f.write("\n")


if __name__ == "__main__":
    main()
