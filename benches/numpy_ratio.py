#!/usr/bin/env python3
"""Throughput of `sailstab roots` against numpy.roots on the same polynomials,
side by side in one run. Writes the polynomials to a file (17 significant
digits, so both read identical values), times numpy.roots over them in this
process, and runs `sailstab roots --file F --timing`, which times root finding
without parsing or printing: roots, guaranteed radii and the stability
verdict, and roots with radii alone (what numpy.roots gives, without radii).
The two ratios are printed in that order. Each side reports its fastest
pass: numpy.roots over RUNS passes, sailstab over OUR_RUNS (see below). Usage:
python3 benches/numpy_ratio.py [--quick], or python3 benches/numpy_ratio.py
--write-sets DIR to write the three sets to DIR/NAME.txt (one polynomial per
line, for benches/side_by_side.sh) without timing anything.

Needs numpy (pip install numpy) and a release build (cargo build --release).
OPENBLAS_CORETYPE / OPENBLAS_L2_SIZE are unset for the numpy run, as the
machine notes advise for benchmarking numpy.
"""
import os, random, re, subprocess, sys, tempfile, time

quick = "--quick" in sys.argv
count = 2000 if quick else 20000
# Each side takes the fastest of its passes over the same polynomials:
# RUNS for numpy.roots (each pass takes about a second), OUR_RUNS for
# sailstab, whose passes take 10-20 ms: after an idle moment this VM's
# processor needs longer than a few such passes to come up to speed (five
# passes, a second apart, gave 0.83-1.36 us per polynomial on the MM sweep,
# against 0.73 us back to back), so our side gets about as much time.
RUNS = 1 if quick else 5
OUR_RUNS = 1 if quick else 50

def mm_lambda(d0, e, phi, k, g):
    """First-principles MM coefficients [1, L5..L0] (crates/sailstab-model/src/mm.rs)."""
    from math import cos, sin
    s, c = sin(phi), cos(phi)
    c2 = c * c; c4 = c2 * c2; c6 = c4 * c2
    den = e * (1 - e) ** 2
    L0 = 16 * (1 + d0) * c6 * (k - (1 + d0) * e * e * c2 * s) / den
    L1 = 16 * g * (1 + d0) * c6 / den
    L2 = 8 * (1 + d0) * c4 * ((1 + d0 * e) * c2 - (1 + d0) * e) / (1 - e) ** 2 + 8 * k * (2 + d0 - e) * c2 * s / den
    L3 = 8 * g * (2 + d0 - e) * c2 * s / den
    L4 = (2 * k + 4 * (2 + d0) * e * c2 * s) / (e * (1 - e))
    L5 = 2 * g / (e * (1 - e))
    return [1.0, L5, L4, L3, L2, L1, L0]

def sets():
    from math import acos, sqrt, cos, sin
    rng = random.Random(1)
    d0, e = 0.1, 0.1
    phi = 1.15 * acos(sqrt(1 - (9 + 6 * d0 + d0 * d0) / (19 - 4 * e + 14 * d0 + 3 * d0 * d0)))
    kmin = (1 + d0) * e * e * cos(phi) ** 2 * sin(phi)
    mm = [mm_lambda(d0, e, phi, 1.1 * kmin, 10 ** (-4 + 4 * i / (count - 1))) for i in range(count)]
    rand6 = [[1.0] + [rng.uniform(-1, 1) for _ in range(6)] for _ in range(count)]
    rand20 = [[1.0] + [rng.uniform(-1, 1) for _ in range(20)] for _ in range(count // 10)]
    return {"mm_gamma_sweep_deg6": mm, "random_deg6": rand6, "random_deg20": rand20}

def main():
    import numpy as np
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    exe = os.path.join(root, "target", "release", "sailstab")
    if not os.path.exists(exe):
        subprocess.run(["cargo", "build", "--release", "-q"], cwd=root, check=True)
    for name, polys in sets().items():
        with tempfile.NamedTemporaryFile("w", suffix=".txt", delete=False) as f:
            for p in polys:
                f.write(" ".join(repr(c) for c in p) + "\n")
            path = f.name
        arrays = [np.array(p) for p in polys]
        env = dict(os.environ)
        numpy_us = float("inf")
        for _ in range(RUNS):
            t = time.perf_counter()
            for a in arrays:
                np.roots(a)
            numpy_us = min(numpy_us, (time.perf_counter() - t) / len(arrays) * 1e6)
        r = subprocess.run([exe, "roots", "--file", path, "--timing", "--timing-runs", str(OUR_RUNS), "--json"],
                           capture_output=True, text=True, env=env)
        os.unlink(path)
        if r.returncode != 0:
            print(f"{name}: sailstab failed: {r.stderr.strip()}")
            continue
        ours_us = float(re.search(r"\(([0-9.]+) us each", r.stderr).group(1))
        roots_us = float(re.search(r"roots and radii ([0-9.]+) us each", r.stderr).group(1))
        print(f"{name:<22} n={len(polys):>6}  numpy.roots {numpy_us:8.2f} us  "
              f"sailstab {ours_us:7.3f} us (roots+radii {roots_us:7.3f} us)  "
              f"ratio {numpy_us / ours_us:6.1f}x ({numpy_us / roots_us:6.1f}x)")

def write_sets(d):
    os.makedirs(d, exist_ok=True)
    for name, polys in sets().items():
        with open(os.path.join(d, name + ".txt"), "w") as f:
            for p in polys:
                f.write(" ".join(repr(c) for c in p) + "\n")
        print(os.path.join(d, name + ".txt"))

if __name__ == "__main__":
    if "--write-sets" in sys.argv:
        write_sets(sys.argv[sys.argv.index("--write-sets") + 1])
        sys.exit(0)
    for v in ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE"):
        os.environ.pop(v, None)
    main()
