#!/usr/bin/env python3
"""Independent optima of the MM sail's spectral abscissa, for tests/optimize.rs.

The route shares nothing with sailstab's: the characteristic polynomial's
non-trivial factor from the paper's closed forms Λ0…Λ4 (Eq. eq:char_poly,
confirmed by tools/derivations/mm_char_poly.py) and Λ5 = 2Γ/(ε(1−ε))
(docs/errata.md), its roots by numpy.roots, and SciPy's optimisers:

* 1-D minima of α(Γ) at fixed k: a scan of 4001 log-spaced Γ, then
  golden-section search (scipy.optimize.minimize_scalar) in log Γ between
  the best point's neighbours, which converges at a kink to the last bit;
* the 2-D minimum over (k, Γ), where two modes tie in real part: the tie
  curve Γ*(k) by brentq on Re λ_A − Re λ_B (the modes told apart by their
  imaginary parts), then golden-section search on α along it; the script checks
  that the two are tied at the grid's best point before it trusts this;
* worst cases (maxima) over a box: a scan, then on a line golden-section
  search between the best point's neighbours, in a plane L-BFGS-B on −α from the
  scan's best point within the box (a corner stays a corner).

    python3 tools/optimize_reference.py > tests/data/optimize_reference.json

Needs numpy and scipy; runs in a few seconds.
"""

import json
import sys

import numpy as np
from scipy.optimize import brentq, minimize, minimize_scalar

BASE = {"delta0": 0.0, "epsilon": 0.1, "phi": 0.8}


def coefficients(p):
    d0, e, phi, k, g = p["delta0"], p["epsilon"], p["phi"], p["k"], p["gamma"]
    c, s = np.cos(phi), np.sin(phi)
    c2 = c * c
    l0 = 16 * (1 + d0) * c**6 * (k - (1 + d0) * e**2 * c2 * s) / (e * (1 - e) ** 2)
    l1 = 16 * g * (1 + d0) * c**6 / (e * (1 - e) ** 2)
    l2 = 8 * (1 + d0) * c**4 * ((1 + d0 * e) * c2 - (1 + d0) * e) / (1 - e) ** 2 + 8 * k * (
        2 + d0 - e
    ) * c2 * s / (e * (1 - e) ** 2)
    l3 = 8 * g * (2 + d0 - e) * c2 * s / (e * (1 - e) ** 2)
    l4 = (2 * k + 4 * (2 + d0) * e * c2 * s) / (e * (1 - e))
    l5 = 2 * g / (e * (1 - e))
    return [1.0, l5, l4, l3, l2, l1, l0]


def roots(p):
    return np.roots(coefficients(p))


def alpha(p):
    return float(np.max(roots(p).real))


def at(**kw):
    p = dict(BASE)
    p.update(kw)
    return p


def min_gamma(k, lo=1e-4, hi=1.0):
    """The least α over Γ ∈ [lo, hi] at spring constant k."""
    t = np.linspace(np.log(lo), np.log(hi), 4001)
    a = np.array([alpha(at(k=k, gamma=np.exp(x))) for x in t])
    x = golden(lambda x: alpha(at(k=k, gamma=np.exp(x))), t, a)
    return {"k": k, "gamma": float(np.exp(x)), "alpha": alpha(at(k=k, gamma=np.exp(x)))}


def golden(f, t, a):
    """The local minimum of f bracketed by the scan's best interior point
    t[i] and its neighbours, by golden-section search (which needs no
    derivative, so converges at a kink to the last bit)."""
    i = int(np.argmin(a))
    assert 0 < i < len(t) - 1, "the least value lies at an end of the scan"
    r = minimize_scalar(f, bracket=(t[i - 1], t[i], t[i + 1]), method="golden",
                        options={"xtol": 1e-15, "maxiter": 10000})
    return float(r.x)


def mode(p, im_lo, im_hi):
    z = roots(p)
    sel = z[(z.imag > im_lo) & (z.imag < im_hi)]
    return float(np.max(sel.real))


def min_tie(box, split):
    """The least α over the (k, Γ) box, on the curve where the mode with
    0.3 < Im λ < split ties with the one above split."""
    (k_lo, k_hi), (g_lo, g_hi) = box
    ks = np.exp(np.linspace(np.log(k_lo), np.log(k_hi), 241))
    gs = np.exp(np.linspace(np.log(g_lo), np.log(g_hi), 241))
    grid = np.array([[alpha(at(k=k, gamma=g)) for k in ks] for g in gs])
    j, i = np.unravel_index(np.argmin(grid), grid.shape)
    p = at(k=ks[i], gamma=gs[j])
    a, b = mode(p, 0.3, split), mode(p, split, np.inf)
    assert abs(a - b) < 0.05 * abs(a), ("not a tie at the grid's best point", a, b)

    def tie(k, g):
        q = at(k=k, gamma=g)
        return mode(q, 0.3, split) - mode(q, split, np.inf)

    def gamma_star(k):
        return brentq(lambda lg: tie(k, np.exp(lg)), np.log(gs[max(j - 3, 0)]),
                      np.log(gs[min(j + 3, len(gs) - 1)]), xtol=1e-15, rtol=1e-15)

    along = lambda lk: alpha(at(k=np.exp(lk), gamma=np.exp(gamma_star(np.exp(lk)))))
    t = np.log(ks[max(i - 3, 0):i + 4])
    k = float(np.exp(golden(along, t, np.array([along(x) for x in t]))))
    g = float(np.exp(gamma_star(k)))
    q = at(k=k, gamma=g)
    return {
        "k": k,
        "gamma": g,
        "alpha": alpha(q),
        "tied": [mode(q, 0.3, split), mode(q, split, np.inf)],
    }


def max_box(names, box, fixed):
    """The greatest α over a box in `names` (linear), the others `fixed`."""
    axes = [np.linspace(lo, hi, 201 if len(names) == 1 else 81) for lo, hi in box]
    mesh = np.meshgrid(*axes, indexing="ij")
    pts = np.stack([m.ravel() for m in mesh], axis=1)

    def f(x):
        return alpha(at(**fixed, **dict(zip(names, x))))

    vals = np.array([f(x) for x in pts])
    best = int(np.argmax(vals))
    x0 = pts[best]
    if len(names) == 1 and 0 < best < len(pts) - 1:
        x = np.array([golden(lambda t: -f([t]), pts[:, 0], -vals)])
    else:
        r = minimize(lambda x: -f(x), x0, method="L-BFGS-B", bounds=box,
                     options={"ftol": 1e-15, "gtol": 1e-12})
        x = r.x if -r.fun >= vals.max() else x0
    corner = all(min(abs(v - lo), abs(v - hi)) == 0.0 for v, (lo, hi) in zip(x, box))
    return {"params": dict(zip(names, map(float, x))), "alpha": f(x), "corner": corner,
            "fixed": fixed, "box": {n: list(b) for n, b in zip(names, box)}}


def main():
    out = {
        "base": BASE,
        "source": "tools/optimize_reference.py (numpy.roots of the closed-form polynomial, scipy)",
        "min_gamma": [min_gamma(k) for k in (0.005, 0.01, 0.02, 0.05)],
        "min_tie": min_tie(((0.004, 0.1), (1e-3, 1.0)), 1.2),
        "max_corner": max_box(["k", "gamma"], [(0.0038, 0.0042), (0.009, 0.011)], {}),
        "max_interior": max_box(["phi"], [(0.95, 1.04)], {"k": 0.01, "gamma": 0.01}),
    }
    json.dump(out, sys.stdout, indent=1, sort_keys=True)
    print()


if __name__ == "__main__":
    main()
