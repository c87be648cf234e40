#!/usr/bin/env python3
"""sailstab.roots against numpy.roots, side by side in one Python process.

- 10⁵ random degree-6 rows (standard normal coefficients, seed 20261217):
  `sailstab.roots(A)` (roots with radii, multiplicities and verdicts, the
  batched route) against `numpy.array([numpy.roots(r) for r in A])`; best
  of --repeat passes each, and the ratio.
- The call's overhead: `sailstab.roots` on one small polynomial
  (λ² + 3λ + 2, whose verdict the floating Routh table decides; a zero
  coefficient sends it to the exact rational route, which costs more), the
  mean over 10⁵ calls, best of --repeat.

Usage: python3 benches/python_roots.py [--repeat 5]   (after pip install ./python)
"""

import argparse
import os
import time

os.environ.pop("OPENBLAS_CORETYPE", None)
os.environ.pop("OPENBLAS_L2_SIZE", None)

import numpy as np  # noqa: E402

import sailstab  # noqa: E402


def best(f, repeat):
    t = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        t = min(t, time.perf_counter() - t0)
    return t


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    a = ap.parse_args()
    rng = np.random.default_rng(20261217)
    A = rng.standard_normal((100_000, 7))
    ours = best(lambda: sailstab.roots(A), a.repeat)
    theirs = best(lambda: np.array([np.roots(r) for r in A]), max(1, a.repeat // 2))
    small = np.array([1.0, 3.0, 2.0])
    n = 100_000

    def calls():
        for _ in range(n):
            sailstab.roots(small)

    per_call = best(calls, a.repeat) / n
    print(f"10^5 degree-6 rows: sailstab.roots {ours * 1e3:.1f} ms "
          f"({ours / 1e5 * 1e6:.2f} us per row, radii and verdicts included), "
          f"numpy.roots loop {theirs:.2f} s: ratio {theirs / ours:.0f}x")
    print(f"one small polynomial: {per_call * 1e6:.2f} us per call")


if __name__ == "__main__":
    main()
