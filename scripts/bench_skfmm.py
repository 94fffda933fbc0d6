#!/usr/bin/env python3
"""scikit-fmm on the analytic minimum-exposure case of silentrun's optimal::fmm.

Same case as `silentrun::optimal::fmm::analytic_benchmark_case(n)`: one sensor
at the origin with cost c(q) = K/|q|^2, K = 10, on n x n nodes over
[-2, 2] x [0.2, 4.2] (h = 4/(n-1), the sensor outside the grid), source
P = (-1, 1), target Q = (1, 1); the exact minimal exposure is
K |P - Q| / (|P| |Q|) = 10.

scikit-fmm marches from a zero level set, so the source is the standard
small circle: phi = |x - P| - r0 (r0 = --r0 node spacings). The travel time it
computes at Q is then the exposure from that circle, whose exact value is
min over y on the circle of K |y - Q| / (|y| |Q|) (the same closed form), so

    corrected T(Q) = T_skfmm(Q) + (10 - exact exposure from the circle)

is compared with 10 ("rel_error"; this uses the closed form inside the circle,
information a real point-source problem does not have). "rel_error_practical"
instead adds the first-order estimate c(P) r0 of the exposure inside the circle,
which is what one can do without the closed form; the raw value is reported too. T(Q) is read by bilinear
interpolation (Q is generally not a node), as in the Rust code.

Timing: wall time of skfmm.travel_time(phi, speed=1/c, dx=h, order=2) only
(building phi and the speed array is excluded), best of --repeat runs; scikit-fmm
is single threaded.

Usage:
    pip install scikit-fmm
    python3 scripts/bench_skfmm.py                  # n = 2048, r0 = 2h
    python3 scripts/bench_skfmm.py --n 125 250 500 1000 2000 2048 --r0 1 2 4
Prints one JSON object per (n, r0) line.
"""

import argparse
import json
import math
import time

import numpy as np
import skfmm

K = 10.0
P = (-1.0, 1.0)
Q = (1.0, 1.0)
X0, Y0, L = -2.0, 0.2, 4.0


def exposure(a, b):
    """Exact minimal exposure between points a and b (closed form)."""
    return K * math.dist(a, b) / (math.hypot(*a) * math.hypot(*b))


def exposure_from_circle(r0, m=200_000):
    """Exact minimal exposure from the circle |y - P| = r0 to Q."""
    th = np.linspace(0.0, 2.0 * math.pi, m, endpoint=False)
    yx = P[0] + r0 * np.cos(th)
    yy = P[1] + r0 * np.sin(th)
    e = K * np.hypot(yx - Q[0], yy - Q[1]) / (np.hypot(yx, yy) * math.hypot(*Q))
    k = int(np.argmin(e))
    # refine around the discrete minimum
    lo, hi = th[k] - 2 * math.pi / m, th[k] + 2 * math.pi / m
    for _ in range(100):
        a, b = lo + (hi - lo) / 3, hi - (hi - lo) / 3
        fa = exposure((P[0] + r0 * math.cos(a), P[1] + r0 * math.sin(a)), Q)
        fb = exposure((P[0] + r0 * math.cos(b), P[1] + r0 * math.sin(b)), Q)
        if fa < fb:
            hi = b
        else:
            lo = a
    t = 0.5 * (lo + hi)
    return exposure((P[0] + r0 * math.cos(t), P[1] + r0 * math.sin(t)), Q)


def bilinear(T, h, p):
    x = (p[0] - X0) / h
    y = (p[1] - Y0) / h
    i = min(int(math.floor(x)), T.shape[1] - 2)
    j = min(int(math.floor(y)), T.shape[0] - 2)
    fx, fy = x - i, y - j
    return ((1 - fx) * (1 - fy) * T[j, i] + fx * (1 - fy) * T[j, i + 1]
            + (1 - fx) * fy * T[j + 1, i] + fx * fy * T[j + 1, i + 1])


def run(n, r0_cells, repeat):
    h = L / (n - 1)
    x = X0 + h * np.arange(n)
    y = Y0 + h * np.arange(n)
    X, Y = np.meshgrid(x, y)  # array[j, i] = node (i, j), same layout as CostGrid
    c = K / (X * X + Y * Y)
    speed = 1.0 / c
    r0 = r0_cells * h
    phi = np.hypot(X - P[0], Y - P[1]) - r0
    best = math.inf
    T = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        T = skfmm.travel_time(phi, speed, dx=h, order=2)
        best = min(best, time.perf_counter() - t0)
    T = np.asarray(T)
    exact = exposure(P, Q)
    raw = float(bilinear(T, h, Q))
    corrected = raw + (exact - exposure_from_circle(r0))
    practical = raw + K / (P[0] ** 2 + P[1] ** 2) * r0
    return {
        "solver": "scikit-fmm",
        "version": skfmm.__version__,
        "order": 2,
        "n": n,
        "h": h,
        "r0_over_h": r0_cells,
        "best_s": round(best, 4),
        "repeat": repeat,
        "T_Q_raw": raw,
        "T_Q_corrected": corrected,
        "exact": exact,
        "rel_error": abs(corrected - exact) / exact,
        "rel_error_practical": abs(practical - exact) / exact,
        "rel_error_raw": abs(raw - exact) / exact,
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, nargs="+", default=[2048], help="nodes per side")
    ap.add_argument("--r0", type=float, nargs="+", default=[2.0], help="source circle radius in node spacings")
    ap.add_argument("--repeat", type=int, default=3, help="timed runs (best is reported)")
    args = ap.parse_args()
    for n in args.n:
        for r0 in args.r0:
            print(json.dumps(run(n, r0, args.repeat)), flush=True)


if __name__ == "__main__":
    main()
