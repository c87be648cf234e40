"""High-precision reference for the 3-D moveable-mass (MM) light sail.

Written from the description of the system alone, not from the code it is
meant to check.

System (non-dimensional, total mass 1)
--------------------------------------
The beam travels along +y of a right-handed lab frame (x, y, z), with
intensity Ī(X, Z) = δ₀ + X² + Z² at lateral position (X, Z).  A massless
rigid cross of two rods of half-length 1 along the body axes e₁, e₃ (body
triad e₁, e₂, e₃ right-handed, equal to x̂, ŷ, ẑ at rest) has its centre at p.
Four point mirrors of mass (1 − ε)/4 sit at p ± e₁ and p ± e₃, with body
normals (±sin φ, −cos φ, 0) at ±e₁ and (0, −cos φ, ±sin φ) at ±e₃.  Each
receives F = −½ Ī(X, Z) (n̂·ŷ)² n̂ (n̂ the lab normal, (X, Z) the mirror's
lab lateral position).  A point mass ε slides in the body e₁–e₃ plane at
p + ξ e₁ + ζ e₃; the force on it is −2(kξ + Γξ̇) e₁ − 2(kζ + Γζ̇) e₃ and the
opposite force acts on the frame at p.  No gravity.

Coordinates and rotation convention
-----------------------------------
q = (x, y, z, θ, χ, ψ, ξ, ζ): p = (x, y, z) in the lab frame, ξ, ζ body
coordinates of the mass, and the attitude

    R = R_y(ψ) · R_z(θ) · R_x(−χ),        e_i = R ê_i (columns of R),

with R_a(α) the active right-handed rotation by α about lab axis a.  θ is
the planar paper's θ (it tilts the e₁ arm: e₁ = (cos θ, sin θ, 0) when χ =
ψ = 0); χ tilts the e₃ arm the same way (e₃ = (0, sin χ, cos χ) when θ = ψ =
0), so that the reflection x ↔ z maps (x, θ, ξ) onto (z, χ, ζ); ψ, the
outermost factor, is the rotation of the whole sail about the beam axis.

Equations of motion (d'Alembert)
--------------------------------
With r_i(q) the five mass points and J_i = ∂r_i/∂q,
Σ_i m_i r̈_i · ∂r_i/∂q_j = Q_j gives

    M(q) q̈ = Q(q, q̇) − Σ_i m_i J_iᵀ (∂(J_i q̇)/∂q) q̇,
    M = Σ_i m_i J_iᵀ J_i,   Q = Σ_mirrors J_iᵀ F_i + J_massᵀ F_s − J_pᵀ F_s,

all built symbolically in SymPy (the constraint keeping the mass in the
body plane does no virtual work with these coordinates).

Equilibrium
-----------
At the state q = (0, y, 0, 0, 0, 0, 0, 0), q̇ = (0, ẏ, 0, …, 0), with y and
ẏ left as symbols, the script solves M q̈ = rhs exactly and checks that
every component of q̈ except ÿ is identically zero and that

    ÿ = 2 (1 + δ₀) cos³φ

(each mirror sees Ī = δ₀ + 1 and pushes ½(1 + δ₀)cos³φ along +y).  Since the
state then only changes in the cyclic y, ẏ, this is an exact uniformly
accelerating solution of the nonlinear equations.

Linearisation
-------------
The first-order system (16 states) is differentiated at that state:
∂q̈/∂w = M₀⁻¹ (∂rhs/∂w − (∂M/∂w) q̈₀) for each of the 16 states w; the result
is checked to be free of y and ẏ (the ẏ-dependence of the velocity terms
cancels because ∂M_{jy}/∂q_m = ∂²Y_cm/∂q_j∂q_m is symmetric).  With
J = [[0, I], [A, B]], det(λI − J) = det(λ²I − λB − A), computed
symbolically (Berkowitz); its coefficients of λ⁰…λ³ are checked to vanish
identically, leaving λ⁴ (λ² from y, λ² from ψ) times a monic P₁₂(λ).

Checks of the machinery
-----------------------
* The velocity terms Σ m_i J_iᵀ(∂(J_i q̇)/∂q)q̇ equal Lagrange's
  d/dt(∂T/∂q̇) − ∂T/∂q − M q̈ built from M alone, at random rational states.
* The same code run on the planar MM sail (only the e₁ arm, mirrors of mass
  (1 − ε)/2, force −Ī(n̂·ŷ)²n̂, coordinates x, y, θ, ξ) reproduces the
  paper's characteristic polynomial (Eq. app:characteristic_mm) exactly,
  with Λ5 = 2Γ/(ε(1 − ε)) as in docs/errata.md (printed: 2Γ/(1 − ε)).
* At every point the 12 roots are also the nonzero eigenvalues of the
  numeric 16 × 16 Jacobian (mpmath.eig), and the other 4 are zero.

Findings (checked by the script, not assumed)
---------------------------------------------
* The linearisation splits exactly into four sectors, those of the two
  mirror symmetries x → −x and z → −z: (x, θ, ξ), (z, χ, ζ), (y) and (ψ).
  The (x, θ, ξ) and (z, χ, ζ) blocks have the same characteristic
  polynomial (the x ↔ z reflection maps one onto the other), so
  P₁₂ = P₆², an exact square: every one of the 12 roots is double.  SymPy
  finds no further factorisation of P₆ over Q(δ₀, ε, k, Γ, sin φ, cos φ).
* P₆ is NOT the planar MM polynomial P_planar (with the corrected Λ5); they
  differ by exactly one term,

      P₆ = P_planar − [2 sin φ cos²φ/(1 − ε)] λ² (λ² + 2Γλ/ε + 2k/ε),

  so Λ5, Λ1, Λ0 are the planar ones and Λ4, Λ3, Λ2 are reduced.  The e₃-arm
  mirrors add mass (1 − ε)/2 to the lateral translation but nothing to the
  moment of inertia about ẑ, and when the e₁ arm tilts by θ their normals
  tilt too, giving a lateral force −(1 + δ₀)cos³φ θ.  In the simple-sail
  limit (k/ε, Γ/ε, ε → 0) P₆ → λ²(λ⁴ + Λ4 λ² + Λ2) with
  Λ4 = (6 + 4δ₀)cos²φ sin φ (planar: (8 + 4δ₀)cos²φ sin φ) and the same
  Λ2 = 8(1 + δ₀)cos⁶φ; real frequencies then need
  tan²φ ≥ 8(1 + δ₀)/(3 + 2δ₀)², φ ≥ 0.75597 at δ₀ = 0 (0.61548 from the planar Λ4, Λ2).
* Stability (max Re λ over the 12 roots; planar MM sail at the same
  parameters in brackets):
      A  +0.00502625  unstable  (planar −0.00182714, stable)
      B  +0.00141348  unstable  (planar −0.00729588, stable)
      C  −0.00504485  stable    (planar −0.01283207, stable)
      D  +0.44276540  unstable  (planar +0.30742054, unstable)
  At A, the planar paper's default design (φ = 1.05 φ_min, k = 1.1 k_min of
  the planar sail), 8 of the 12 roots lie in the left half-plane and 4, the
  double complex pair λ = 0.005026 ± 0.7513 i, in the right: the planar
  stability limits do not carry over to this cross-shaped 3-D sail.  At B
  likewise 4 roots (0.001413 ± 0.6037 i, double) are unstable; at D, 4
  (0.4428 ± 1.2291 i, double); at C all 12 have Re λ < 0.
* The frame's reaction acts at p rather than at the mass, so the damping
  pair −2Γ R ṡ, applied at p and at p + R s, exerts a net torque ∝ s × ṡ;
  it is second order and does not enter the linearisation.

Numerics: parameters are the exact rationals of the decimal strings given
below; the coefficients are evaluated by SymPy to 80 digits and kept at
mp.dps = 50; the 12 roots of P₁₂ come from mpmath.polyroots at 200 digits
(extraprec 800: the roots are double, so polyroots gets only about half the
working digits), real roots' imaginary parts below 1e-60 set to 0, checked against
the 6 roots of P₆ (each must appear twice), against the eigenvalues of the
numeric 16 × 16 Jacobian, and by the residual |P₁₂(λ)|.  Writes
data/mm3d_reference.json (30 significant digits).

    python3 tools/derivations/mm3d_reference.py
"""

import json
import os
import time

import mpmath as mp
import sympy as sp

mp.mp.dps = 50

POINTS = [
    ("A", dict(delta0="0", epsilon="0.1", phi="0.807729649191491", k="0.003797484996623373", gamma="0.01")),
    ("B", dict(delta0="0.1", epsilon="0.1", phi="0.8799", k="0.0038", gamma="0.04")),
    ("C", dict(delta0="0.3", epsilon="0.25", phi="1.0", k="0.05", gamma="0.2")),
    ("D", dict(delta0="0.05", epsilon="0.4", phi="0.6", k="0.5", gamma="0.001")),
]

d0, eps, k, G = sp.symbols("delta0 epsilon k Gamma", positive=True)
phi = sp.symbols("phi", positive=True)
lam = sp.symbols("lambda")
q = sp.symbols("x y z theta chi psi xi zeta")
v = sp.symbols("vx vy vz vtheta vchi vpsi vxi vzeta")
x, y, z, th, chi, psi, xi, ze = q
vx, vy, vz, vth, vchi, vpsi, vxi, vze = v
NAMES = ["x", "y", "z", "theta", "chi", "psi", "xi", "zeta"]


def rot(axis, a):
    c, s = sp.cos(a), sp.sin(a)
    if axis == "x":
        return sp.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]])
    if axis == "y":
        return sp.Matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    return sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def equations_of_motion(planar=False):
    """M(q), rhs(q, q̇) of M q̈ = rhs, by d'Alembert's principle.

    planar=True is the check case: no e₃-arm mirrors, e₁-arm mirrors of mass
    (1 − ε)/2 with force −Ī(n̂·ŷ)²n̂, i.e. the planar paper's MM sail.
    Also returns the mass points and masses, for the Lagrange cross-check.
    """
    R = rot("y", psi) * rot("z", th) * rot("x", -chi)
    p = sp.Matrix([x, y, z])
    sphi, cphi = sp.sin(phi), sp.cos(phi)
    mirrors = [  # (body position, body normal)
        ((1, 0, 0), (sphi, -cphi, 0)),
        ((-1, 0, 0), (-sphi, -cphi, 0)),
        ((0, 0, 1), (0, -cphi, sphi)),
        ((0, 0, -1), (0, -cphi, -sphi)),
    ]
    m_mirror, f_scale = (1 - eps) / 4, sp.Rational(1, 2)
    if planar:
        mirrors, m_mirror, f_scale = mirrors[:2], (1 - eps) / 2, 1
    qv = sp.Matrix(q)
    qd = sp.Matrix(v)
    points, masses, forces = [], [], []
    for b, nb in mirrors:
        r = p + R * sp.Matrix(b)
        n = R * sp.Matrix(nb)
        intensity = d0 + r[0] ** 2 + r[2] ** 2
        points.append(r)
        masses.append(m_mirror)
        forces.append(-f_scale * intensity * n[1] ** 2 * n)
    s_body = sp.Matrix([xi, 0, ze])
    sd_body = sp.Matrix([vxi, 0, vze])
    Fs = -2 * R * (k * s_body + G * sd_body)  # on the mass
    points.append(p + R * s_body)
    masses.append(eps)
    forces.append(Fs)
    M = sp.zeros(8, 8)
    rhs = sp.zeros(8, 1)
    for r, m, F in zip(points, masses, forces):
        Jr = r.jacobian(qv)
        h = (Jr * qd).jacobian(qv) * qd  # r̈ = J q̈ + h
        M += m * Jr.T * Jr
        rhs += Jr.T * F - m * Jr.T * h
    rhs += -p.jacobian(qv).T * Fs  # reaction on the frame, at p
    Q = rhs + sum((m * r.jacobian(qv).T * ((r.jacobian(qv) * qd).jacobian(qv) * qd)
                   for r, m in zip(points, masses)), sp.zeros(8, 1))
    return M, rhs, Q


def lagrange_check(M, rhs, Q):
    """rhs must equal Q − [d/dt(∂T/∂q̇) − ∂T/∂q − M q̈] with T = ½ q̇ᵀM q̇
    (Lagrange's form of the velocity terms, built from M alone), at random
    rational states."""
    import random

    rng = random.Random(1)
    qd = sp.Matrix(v)
    T = (qd.T * M * qd)[0] / 2
    pT = sp.Matrix([T.diff(w) for w in v])  # = M q̇
    for _ in range(2):
        pt = {w: sp.Rational(rng.randint(-40, 40), 97) for w in list(q) + list(v)}
        pt.update({d0: sp.Rational(1, 7), eps: sp.Rational(2, 9), phi: sp.Rational(5, 6),
                   k: sp.Rational(1, 11), G: sp.Rational(1, 13)})
        # d/dt(M q̇) − M q̈ = Σ_l ∂(M q̇)/∂q_l q̇_l
        vel = pT.jacobian(sp.Matrix(q)) * qd - sp.Matrix([T.diff(w) for w in q])
        diff = (Q - vel - rhs).subs(pt)
        assert all(abs(sp.N(e, 40)) < 1e-30 for e in diff), diff


def linearise(M, rhs, keep=range(8)):
    """Equilibrium accelerations q̈₀ and the blocks A = ∂q̈/∂q, B = ∂q̈/∂q̇
    at q = (0, y, 0, …), q̇ = (0, ẏ, 0, …) with y, ẏ symbolic, in the
    coordinates `keep` (the others held at zero: the planar check)."""
    keep = list(keep)
    n = len(keep)
    drop = {w: 0 for i in range(8) if i not in keep for w in (q[i], v[i])}
    M = M.extract(keep, keep).subs(drop)
    rhs = rhs.extract(keep, [0]).subs(drop)
    state = [q[i] for i in keep] + [v[i] for i in keep]
    at = {w: 0 for w in state}
    at[y] = y  # y and ẏ stay symbolic
    at[vy] = vy
    M0 = M.subs(at).applyfunc(sp.simplify)
    rhs0 = rhs.subs(at).applyfunc(sp.simplify)
    assert not (M0.free_symbols | rhs0.free_symbols) & {y, vy}
    qdd0 = M0.LUsolve(rhs0).applyfunc(sp.simplify)
    M0inv = M0.inv().applyfunc(sp.simplify)
    A = sp.zeros(n, n)
    B = sp.zeros(n, n)
    for j, w in enumerate(state):
        dM = M.diff(w).subs(at) if j < n else sp.zeros(n, n)
        col = (M0inv * (rhs.diff(w).subs(at) - dM * qdd0)).applyfunc(sp.simplify)
        for i in range(n):
            (A if j < n else B)[i, j % n] = col[i]
    assert not (A.free_symbols | B.free_symbols) & {y, vy}, "Jacobian depends on y or ẏ"
    return qdd0, A, B


def block_poly(A, B, s):
    return sp.Poly(sp.expand((lam**2 * sp.eye(len(s)) - lam * B.extract(s, s) - A.extract(s, s)).det()), lam)


def main():
    t0 = time.time()
    M, rhs, Q = equations_of_motion()
    lagrange_check(M, rhs, Q)
    print("d'Alembert velocity terms equal Lagrange's at random states  [%.1fs]" % (time.time() - t0))
    qdd0, A, B = linearise(M, rhs)
    acc = 2 * (1 + d0) * sp.cos(phi) ** 3
    for i in range(8):
        want = acc if i == 1 else 0
        assert sp.simplify(qdd0[i] - want) == 0, (NAMES[i], qdd0[i])
    print("equilibrium: q̈ =", list(qdd0), " (ÿ = 2(1+δ₀)cos³φ)")
    assert all(A[i, 1] == 0 and B[i, 1] == 0 for i in range(8))  # y, ẏ cyclic
    print("Jacobian free of y, ẏ  [%.1fs]" % (time.time() - t0))

    # Sector structure: odd under x → −x: (x, θ, ψ, ξ); odd under z → −z: (z, χ, ψ, ζ).
    sectors = [[0, 3, 6], [2, 4, 7], [1], [5]]
    where = {i: si for si, sec in enumerate(sectors) for i in sec}
    decoupled = all(
        A[i, j] == 0 and B[i, j] == 0 for i in range(8) for j in range(8) if where[i] != where[j]
    )
    print("decouples into (x,θ,ξ) (z,χ,ζ) (y) (ψ):", decoupled)
    assert decoupled
    for i in [1, 5]:
        assert A[i, i] == 0 and B[i, i] == 0  # y and ψ: λ² each

    L = lam**2 * sp.eye(8) - lam * B - A
    P = sp.Poly(sp.expand(L.det(method="berkowitz")), lam)
    c = P.all_coeffs()
    assert len(c) == 17 and c[0] == 1
    low = [sp.simplify(sp.expand_trig(ci)) for ci in c[13:]]
    assert low == [0, 0, 0, 0], low  # λ⁰…λ³ vanish
    P12 = sp.Poly(c[:13], lam)
    blocks = [block_poly(A, B, s) for s in sectors[:2]]
    same = all(sp.simplify(a - b) == 0 for a, b in zip(blocks[0].all_coeffs(), blocks[1].all_coeffs()))
    square = all(sp.simplify(a) == 0 for a in (P12 - blocks[0] * blocks[1]).all_coeffs())
    print("P12 = P6(x,θ,ξ) · P6(z,χ,ζ):", square, "; the two factors equal:", same)
    assert square and same
    P6c = [sp.factor(sp.simplify(ci)) for ci in blocks[0].all_coeffs()]
    print("P6 coefficients (λ⁶ … λ⁰):")
    for i, ci in enumerate(P6c):
        print("  λ^%d:" % (6 - i), ci)
    sy, cy = sp.symbols("s c", positive=True)
    P6poly = sp.Poly(
        sum(sp.expand(ci.subs({sp.sin(phi): sy, sp.cos(phi): cy})) * lam ** (6 - i) for i, ci in enumerate(P6c)),
        lam,
    )
    fac = sp.factor_list(P6poly.as_expr(), lam)
    nontrivial = [f for f, _ in fac[1] if sp.degree(f, lam) > 0]
    print("factor_list of P6 over Q(δ₀,ε,k,Γ,sinφ,cosφ): degrees", [sp.degree(f, lam) for f in nontrivial])
    # Planar check: the same machinery on the planar MM sail (two mirrors of
    # mass (1 − ε)/2, force −Ī(n̂·ŷ)²n̂) must give the paper's polynomial
    # with Λ5 = 2Γ/(ε(1 − ε)) (docs/errata.md: printed 2Γ/(1 − ε)).
    sn, cs = sp.sin(phi), sp.cos(phi)
    paper = [
        1,
        2 * G / (eps * (1 - eps)),  # corrected Λ5
        (2 * k + 4 * (2 + d0) * eps * cs**2 * sn) / (eps * (1 - eps)),
        8 * G * (2 + d0 - eps) * cs**2 * sn / (eps * (1 - eps) ** 2),
        8 * (1 + d0) * cs**4 * ((1 + d0 * eps) * cs**2 - (1 + d0) * eps) / (1 - eps) ** 2
        + 8 * k * (2 + d0 - eps) * cs**2 * sn / (eps * (1 - eps) ** 2),
        16 * G * (1 + d0) * cs**6 / (eps * (1 - eps) ** 2),
        16 * (1 + d0) * cs**6 * (k - (1 + d0) * eps**2 * cs**2 * sn) / (eps * (1 - eps) ** 2),
    ]
    Mp, rhsp, _ = equations_of_motion(planar=True)
    qddp, Ap, Bp = linearise(Mp, rhsp, keep=[0, 1, 3, 6])  # (x, y, θ, ξ)
    assert sp.simplify(qddp[1] - acc) == 0 and all(qddp[i] == 0 for i in [0, 2, 3])
    planar = block_poly(Ap, Bp, [0, 2, 3]).all_coeffs()
    assert all(sp.simplify(a - b) == 0 for a, b in zip(planar, paper)), "planar limit"
    print("planar limit reproduces the paper's MM polynomial (with Λ5 = 2Γ/(ε(1−ε)))")
    # The 3-D factor differs from it by exactly one term:
    extra = -2 * sn * cs**2 / (1 - eps) * lam**2 * (lam**2 + 2 * G / eps * lam + 2 * k / eps)
    planar_expr = sum(b * lam ** (6 - i) for i, b in enumerate(paper))
    assert sp.simplify(blocks[0].as_expr() - planar_expr - extra) == 0
    print("P6 = P_planar − 2 sinφ cos²φ/(1−ε) · λ²(λ² + 2Γλ/ε + 2k/ε)")
    # Simple-sail limit (paper App. A: k/ε, Γ/ε, ε → 0): P6 → λ²(λ⁴ + Λ4 λ² + Λ2).
    kap, gam = sp.symbols("kappa g")
    lim = [sp.limit(sp.simplify(ci.subs({k: eps**2 * kap, G: eps**2 * gam})), eps, 0) for ci in P6c]
    L4s, L2s = (6 + 4 * d0) * cs**2 * sn, 8 * (1 + d0) * cs**6
    assert all(sp.simplify(a - b) == 0 for a, b in zip(lim, [1, 0, L4s, 0, L2s, 0, 0])), lim
    print("simple-sail limit: Λ4 = (6+4δ₀)cos²φ sinφ (planar 4(2+δ₀)…), Λ2 = 8(1+δ₀)cos⁶φ;"
          " real-frequency condition tan²φ ≥ 8(1+δ₀)/(3+2δ₀)², φ ≥ %s at δ₀ = 0"
          % sp.N(sp.atan(sp.sqrt(sp.Rational(8, 9))), 6))
    print("[%.1fs]" % (time.time() - t0))

    def s30(val):
        return mp.nstr(val, 30, strip_zeros=False) if val != 0 else "0"

    out = []
    summary = []
    for name, pstr in POINTS:
        subs = {
            d0: sp.Rational(pstr["delta0"]),
            eps: sp.Rational(pstr["epsilon"]),
            phi: sp.Rational(pstr["phi"]),
            k: sp.Rational(pstr["k"]),
            G: sp.Rational(pstr["gamma"]),
        }

        def num(e):
            return mp.mpf(str(sp.N(sp.sympify(e).subs(subs), 80)))

        coeffs = [num(ci) for ci in P12.all_coeffs()]
        c6 = [num(ci) for ci in blocks[0].all_coeffs()]
        with mp.workdps(200):
            r12 = mp.polyroots([mp.mpf(str(sp.N(ci.subs(subs), 220))) for ci in P12.all_coeffs()],
                               maxsteps=2000, extraprec=800)
            r6 = mp.polyroots([mp.mpf(str(sp.N(ci.subs(subs), 220))) for ci in blocks[0].all_coeffs()],
                              maxsteps=500, extraprec=400)
            r12 = [mp.mpc(r) for r in r12]
            # clean imaginary parts of real roots (P has real coefficients)
            r12 = [mp.mpc(r.real, 0) if abs(r.imag) < mp.mpf(10) ** -60 else r for r in r12]
            r6 = [mp.mpc(r) for r in r6]
        # each root of P6 must appear twice in the roots of P12, to ≥ 40 digits
        for r in r6:
            close = [s for s in r12 if abs(s - r) < mp.mpf(10) ** -40 * max(1, abs(r))]
            assert len(close) == 2, (name, r, close)
        resid = max(abs(mp.polyval(coeffs, r)) for r in r12)
        resid6 = max(abs(mp.polyval(c6, r)) for r in r6)
        assert resid < mp.mpf(10) ** -40 and resid6 < mp.mpf(10) ** -40, (resid, resid6)
        # cross-check: eigenvalues of the numeric 16 × 16 Jacobian
        Jn = mp.zeros(16, 16)
        for i in range(8):
            Jn[i, 8 + i] = 1
            for j in range(8):
                Jn[8 + i, j] = num(A[i, j])
                Jn[8 + i, 8 + j] = num(B[i, j])
        ev = mp.eig(Jn, left=False, right=False)
        nonzero = sorted([e for e in ev if abs(e) > mp.mpf(10) ** -10], key=lambda e: (mp.re(e), mp.im(e)))
        assert len(nonzero) == 12, (name, len(nonzero))
        for e in nonzero:
            assert min(abs(e - r) for r in r12) < mp.mpf(10) ** -15, (name, e)
        r12.sort(key=lambda r: (float(mp.re(r)), float(mp.im(r))))
        maxre = max(mp.re(r) for r in r12)
        planar_maxre = max(mp.re(r) for r in mp.polyroots([num(b) for b in paper], maxsteps=500, extraprec=200))
        print("   planar MM sail at the same parameters: max Re λ = %s" % mp.nstr(planar_maxre, 12))
        stable = maxre < 0
        summary.append((name, stable, maxre))
        print(
            "%s: ÿ = %s, max Re λ = %s (%s), residual %s"
            % (name, mp.nstr(num(acc), 20), mp.nstr(maxre, 12), "stable" if stable else "UNSTABLE", mp.nstr(resid, 3))
        )
        params = {}
        for key in ["delta0", "epsilon", "phi", "k", "gamma"]:
            val = float(pstr[key])
            assert sp.Rational(repr(val)) == sp.Rational(pstr[key])
            params[key] = val
        out.append(
            {
                "name": name,
                "params": params,
                "acceleration_y": s30(num(acc)),
                "char_poly": [s30(ci) for ci in coeffs],
                "char_poly_deg6_factor": [s30(ci) for ci in c6],
                "max_real_part": s30(maxre),
                "roots": [{"re": s30(mp.re(r)), "im": s30(mp.im(r))} for r in r12],
            }
        )
    description = (
        "3-D moveable-mass light sail, non-dimensional, total mass 1: beam along +y with intensity "
        "delta0 + X^2 + Z^2; a massless rigid cross of half-length 1 along body axes e1, e3 centred at "
        "p = (x, y, z); four point mirrors of mass (1 - epsilon)/4 at p +/- e1, p +/- e3 with body normals "
        "(+/-sin phi, -cos phi, 0), (0, -cos phi, +/-sin phi), each receiving F = -(1/2) I (n.y)^2 n; a point "
        "mass epsilon at p + xi e1 + zeta e3 in the body plane, with force -2(k xi + Gamma xi') e1 "
        "- 2(k zeta + Gamma zeta') e3 on it and the reaction on the frame at p. Coordinates "
        "q = (x, y, z, theta, chi, psi, xi, zeta), attitude R = R_y(psi) R_z(theta) R_x(-chi) (active, "
        "right-handed; e_i = R e_i^lab). Equations of motion by d'Alembert's principle (SymPy); equilibrium "
        "q = 0 (y cyclic), qdot = (0, ydot, 0, ...), accelerating along +y at 2(1 + delta0) cos^3 phi with all "
        "other accelerations identically zero. det(lambda I - J) of the 16-state linearisation = "
        "lambda^4 P12(lambda) (lambda^2 from y, lambda^2 from psi, the free rotation about the beam); char_poly "
        "is P12, monic, descending powers. P12 = P6^2 exactly: the linearisation decouples into the "
        "(x, theta, xi) and (z, chi, zeta) blocks, which have the same polynomial P6 "
        "(char_poly_deg6_factor), so every root is double; max_real_part is the largest Re of the roots "
        "(> 0: unstable). Parameters are the exact rationals of the decimal "
        "values given; 30 significant digits."
    )
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "data", "mm3d_reference.json")
    with open(path, "w") as f:
        json.dump(
            {"description": description, "script": "tools/derivations/mm3d_reference.py", "points": out},
            f,
            indent=1,
            ensure_ascii=False,
        )
        f.write("\n")
    print("stability:", [(n, "stable" if s else "unstable") for n, s, _ in summary])
    print("wrote", os.path.normpath(path), "[%.1fs]" % (time.time() - t0))


if __name__ == "__main__":
    main()
