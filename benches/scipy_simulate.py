#!/usr/bin/env python3
"""sailstab simulate side by side with SciPy's solve_ivp(method="DOP853").

The MM sail's equations of motion are written out here independently, from
the paper's Eq. (eq:equations_of_motion_mm) with the mirror positions of
Eq. (eq:positions_mm), the normals of Eq. (eq:normals_mirrors) and the beam
of Eq. (eq:beam_profile); the damper's heat W_Γ = 2Γ∫ξ̇²dt
(eq:heat_generated) and the laser energy E_L (eq:energy_absorbed) are two
more components, as sailstab integrates them. Both integrate the Sec. IV
case (the fig4 preset; x0 = 0.5, θ0 = 0.35, ẋ0 = θ̇0 = 0.15) at the same
tolerances over the same horizon, or another MM case (--preset, --init).

Checks (exit status 1 if one fails):
  - the states agree at t = 100 to 1e-8 (absolute), and at every sample
    to 1e-6;
  - W_Γ and E_L agree at the horizon to 1e-8 relative.
With --write-reference FILE, also the peaks and last-crossing damping times
of SciPy's solution, from its own dense output (the peak of |q − q_eq| by a
scan at Δt = 1e-3 refined with scipy.optimize.minimize_scalar, the last
time |q − q_eq| = peak/e by scipy.optimize.brentq), and W_Γ, E_L at the
horizon: the reference tests/dynamics.rs holds sailstab to.
Measures, best of --repeat runs each: SciPy's solve_ivp in this process,
and sailstab's run in its process (`simulate --timing`: integration,
dense-output summary and samples; start-up and output excluded), their
ratio (the benchmark's figure), and the whole `sailstab simulate` process
for comparison.

Usage: python3 benches/scipy_simulate.py [--binary target/release/sailstab]
       [--t-end 1000] [--repeat 3] [--preset NAME] [--init NAME=V ...]
       [--write-reference FILE]
Needs numpy and scipy.
"""

import argparse
import csv
import io
import json
import math
import subprocess
import sys
import time

import numpy as np
import scipy
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, minimize_scalar

INIT = {"x": 0.5, "theta": 0.35, "vx": 0.15, "vtheta": 0.15}
NAMES = ["x", "y", "theta", "xi", "vx", "vy", "vtheta", "vxi"]


def mm_rhs(p):
    d0, e, phi, k, g = p["delta0"], p["epsilon"], p["phi"], p["k"], p["gamma"]

    def f(_t, z):
        x, _y, th, xi, vx, vy, vth, vxi = z[:8]
        # Mirror positions' x components: x_c ∓ (1 ± εξ) cos θ.
        xl = x - (1 + e * xi) * math.cos(th)
        xr = x + (1 - e * xi) * math.cos(th)
        il, ir = d0 + xl * xl, d0 + xr * xr
        cl, sl = math.cos(th - phi), math.sin(th - phi)
        cr, sr = math.cos(th + phi), math.sin(th + phi)
        ax = -il * cl**2 * sl - ir * cr**2 * sr
        ay = il * cl**3 + ir * cr**3
        inertia = 1 + e * xi * xi
        ath = -2 * e * xi * vxi * vth / inertia - math.cos(phi) * (
            (1 + e * xi) * il * cl**2 - (1 - e * xi) * ir * cr**2
        ) / ((1 - e) * inertia)
        axi = (
            xi * vth * vth
            - (2 * k * xi + 2 * g * vxi) / (e * (1 - e))
            - math.sin(phi) * (il * cl**2 - ir * cr**2) / (1 - e)
        )
        heat = 2 * g * vxi * vxi
        # −n̂·ŷ = cos(θ ∓ φ).
        laser = p["laser_energy"] * (il * cl + ir * cr)
        return [vx, vy, vth, vxi, ax, ay, ath, axi, heat, laser]

    return f


def case_args(a):
    """The preset (none: the Sec. VI defaults) and the offsets."""
    args = ["--preset", a.preset] if a.preset else []
    for n, v in a.init.items():
        args += ["--init", f"{n}={v}"]
    return args


def run_sailstab(a, samples):
    args = [a.binary, "simulate", *case_args(a), "--t-end", str(a.t_end),
            "--samples", str(samples), "--json", "--output", "/dev/stdout"]
    # The time series goes to /dev/stdout first, then the summary line.
    t0 = time.perf_counter()
    out = subprocess.run(args, check=True, capture_output=True, text=True).stdout
    wall = time.perf_counter() - t0
    series, summary = out.rsplit("\n", 2)[0], out.rsplit("\n", 2)[1]
    rows = list(csv.DictReader(io.StringIO(series)))
    return json.loads(summary), rows, wall


def write_reference(a, p, z0, eq):
    sol = solve_ivp(mm_rhs(p), (0.0, a.t_end), z0, method="DOP853",
                    rtol=1e-10, atol=1e-12, dense_output=True)
    ts = np.arange(0.0, a.t_end + 1e-9, 1e-3)
    ys = sol.sol(ts)
    ref = {}
    for i, n in enumerate(NAMES):
        if n in ("y", "vy"):
            continue
        g = np.abs(ys[i] - eq[n])
        j = int(np.argmax(g))
        lo, hi = ts[max(j - 1, 0)], ts[min(j + 1, len(ts) - 1)]
        r = minimize_scalar(lambda t: -abs(sol.sol(t)[i] - eq[n]), bounds=(lo, hi),
                            method="bounded", options={"xatol": 1e-10})
        t_p, peak = float(r.x), float(-r.fun)
        thr = peak / math.e
        above = np.nonzero(g >= thr)[0]
        k = int(above[-1])
        f = lambda t: abs(sol.sol(t)[i] - eq[n]) - thr
        t_c = brentq(f, ts[k], ts[k + 1], xtol=1e-12)
        ref[n] = {"peak_t": t_p, "peak": peak, "last_crossing": t_c - t_p}
    doc = {
        "about": "The case `sailstab simulate %s` to t = %g by SciPy's "
                 "solve_ivp(method='DOP853', rtol=1e-10, atol=1e-12) on the MM equations "
                 "transcribed independently from the paper; written by "
                 "`python3 benches/scipy_simulate.py %s--write-reference %s` with SciPy %s, "
                 "NumPy %s." % (" ".join(case_args(a)), a.t_end, a.flags, a.write_reference,
                                scipy.__version__, np.__version__),
        "t_end": a.t_end,
        "W_gamma": float(sol.y[8, -1]),
        "E_L": float(sol.y[9, -1]),
        "quantities": ref,
    }
    with open(a.write_reference, "w") as fh:
        json.dump(doc, fh, indent=1, sort_keys=True)
        fh.write("\n")
    print(f"wrote {a.write_reference}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--binary", default="target/release/sailstab")
    ap.add_argument("--t-end", type=float, default=1000.0)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--write-reference", metavar="FILE")
    ap.add_argument("--preset", default="fig4",
                    help="the sail (default fig4, the Sec. IV case; '' for the Sec. VI defaults)")
    ap.add_argument("--init", action="append", metavar="NAME=V",
                    help="an offset from the equilibrium (default the Sec. IV case's)")
    a = ap.parse_args()
    a.flags = ""
    if a.preset != "fig4":
        a.flags += f"--preset '{a.preset}' "
    if a.init:
        a.flags += "".join(f"--init {i} " for i in a.init)
        a.init = {n: float(v) for n, v in (i.split("=") for i in a.init)}
    else:
        a.init = INIT
    samples = int(a.t_end) + 1  # one per unit of time: t = 100 is a sample
    best_ours = math.inf
    for _ in range(a.repeat):
        summary, rows, wall = run_sailstab(a, samples)
        best_ours = min(best_ours, wall)
    timing = [a.binary, "simulate", *case_args(a), "--t-end", str(a.t_end),
              "--samples", str(samples), "--timing", "--timing-runs", str(20 * a.repeat)]
    err = subprocess.run(timing, check=True, capture_output=True, text=True).stderr
    in_process = float(err.split("took ")[1].split(" ms")[0]) * 1e-3
    p = dict(summary["params"])
    p["laser_energy"] = summary["settings"]["scales"]["laser_energy"]
    eq = summary["equilibrium"]
    z0 = [eq[n] + a.init.get(n, 0.0) for n in NAMES] + [0.0, 0.0]
    t_eval = np.array([float(r["t"]) for r in rows])
    best_scipy = math.inf
    for _ in range(a.repeat):
        t0 = time.perf_counter()
        sol = solve_ivp(mm_rhs(p), (0.0, a.t_end), z0, method="DOP853",
                        rtol=1e-10, atol=1e-12, t_eval=t_eval)
        best_scipy = min(best_scipy, time.perf_counter() - t0)
    if sol.status != 0:
        print(f"solve_ivp failed: {sol.message}")
        return 1
    ours = np.array([[float(r[n]) for n in NAMES] for r in rows])
    theirs = sol.y[:8].T
    diff = np.abs(ours - theirs)
    i100 = int(np.argmin(np.abs(t_eval - 100.0)))
    at100 = diff[i100].max()
    worst = diff.max(axis=0)
    w_ours, e_ours = float(rows[-1]["W_gamma"]), float(rows[-1]["E_L"])
    w_rel = abs(w_ours - sol.y[8, -1]) / abs(sol.y[8, -1])
    e_rel = abs(e_ours - sol.y[9, -1]) / abs(sol.y[9, -1])
    print(f"horizon t = {a.t_end}, rtol 1e-10, atol 1e-12")
    print(f"sailstab: {summary['steps']} steps, {summary['rhs_evaluations']} rhs; "
          f"SciPy: {sol.nfev} rhs")
    print(f"max |state difference| at t = 100: {at100:.3e}")
    print("max |difference| over the samples: "
          + ", ".join(f"{n} {w:.2e}" for n, w in zip(NAMES, worst)))
    print(f"W_gamma relative difference at the horizon {w_rel:.2e}, E_L {e_rel:.2e}")
    print(f"SciPy solve_ivp {best_scipy:.3f} s (best of {a.repeat}); sailstab in process "
          f"{in_process * 1e3:.2f} ms (best of {20 * a.repeat}): ratio "
          f"{best_scipy / in_process:.0f}x; the whole sailstab process {best_ours * 1e3:.1f} ms "
          f"(ratio {best_scipy / best_ours:.0f}x)")
    if a.write_reference:
        write_reference(a, p, z0, eq)
    ok = at100 < 1e-8 and diff.max() < 1e-6 and w_rel < 1e-8 and e_rel < 1e-8
    print("agree" if ok else "DISAGREE")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
