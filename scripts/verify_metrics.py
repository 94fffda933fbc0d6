#!/usr/bin/env python3
"""Recompute a run's metrics from its CSV outputs, independently of silentrun.

Usage: python3 scripts/verify_metrics.py OUT_DIR [--tolerance 0.01]

Reads OUT_DIR/trajectories.csv, sensors.csv and metrics.json (written by
`silentrun run`), recomputes for every vehicle
  - E_tot(q_k, t_k) from the sensor waypoints (E = k / d_km^alpha, summed),
  - exposure  = sum_k min(E_tot_k, cap) * |q_{k+1} - q_k|          (E*m),
  - power     = sum_k |v_k - current_k|^2 * (t_{k+1} - t_k)         (m^2/s),
  - detection = any row with detection = 1, checked against e_noisy >= threshold,
and compares them with metrics.json. Exits 1 if any differs by more than the
tolerance (relative; absolute 1e-6 near zero). Standard library only.
"""
import csv
import json
import math
import sys
from bisect import bisect_right
from collections import defaultdict


def load_sensors(path):
    sensors = defaultdict(lambda: {"points": []})
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            s = sensors[int(row["sensor"])]
            s["k"], s["alpha"] = float(row["k"]), float(row["alpha"])
            s["points"].append((float(row["t_s"]), float(row["x_m"]), float(row["y_m"])))
    return [sensors[i] for i in sorted(sensors)]


def sensor_position(points, t):
    times = [p[0] for p in points]
    i = bisect_right(times, t)
    if i == 0:
        return points[0][1:]
    if i == len(points):
        return points[-1][1:]
    (t0, x0, y0), (t1, x1, y1) = points[i - 1], points[i]
    f = (t - t0) / (t1 - t0)
    return x0 + f * (x1 - x0), y0 + f * (y1 - y0)


def total_energy(sensors, x, y, t):
    e = 0.0
    for s in sensors:
        sx, sy = sensor_position(s["points"], t)
        d_km = max(math.hypot(x - sx, y - sy) / 1000.0, 1e-6)
        e += s["k"] / d_km ** s["alpha"]
    return e


def close(a, b, tol):
    return abs(a - b) <= max(tol * max(abs(a), abs(b)), 1e-6)


def main():
    args = sys.argv[1:]
    if not args:
        print(__doc__)
        return 2
    out = args[0]
    tol = float(args[args.index("--tolerance") + 1]) if "--tolerance" in args else 0.01
    metrics = json.load(open(f"{out}/metrics.json"))
    sensors = load_sensors(f"{out}/sensors.csv")
    cap = metrics["exposure_cap"] if metrics["exposure_cap"] is not None else math.inf
    theta = metrics["detection_threshold"]
    rows = defaultdict(list)
    with open(f"{out}/trajectories.csv", newline="") as f:
        for r in csv.DictReader(f):
            rows[int(r["vehicle"])].append(r)
    failures = 0
    worst_e = 0.0
    for v in metrics["vehicles"]:
        j = v["vehicle"]
        track = rows[j]
        exposure = power = 0.0
        detected = False
        for a, b in zip(track, track[1:]):
            if a["moving"] != "1":
                continue
            t, x, y = float(a["t_s"]), float(a["x_m"]), float(a["y_m"])
            e = total_energy(sensors, x, y, t)
            worst_e = max(worst_e, abs(e - float(a["e_tot"])) / max(e, 1e-12))
            ds = math.hypot(float(b["x_m"]) - x, float(b["y_m"]) - y)
            dt = float(b["t_s"]) - t
            exposure += min(e, cap) * ds
            du = float(a["vx_mps"]) - float(a["current_u_mps"])
            dv = float(a["vy_mps"]) - float(a["current_v_mps"])
            power += (du * du + dv * dv) * dt
            if a["detection"] == "1":
                if detected or float(a["e_noisy"]) < theta:
                    print(f"vehicle {j}: detection row at t = {t} is not a first crossing of theta")
                    failures += 1
                detected = True
            elif not detected and float(a["e_noisy"]) >= theta:
                print(f"vehicle {j}: e_noisy >= theta at t = {t} without a detection")
                failures += 1
        for name, mine, theirs in [
            ("exposure_e_m", exposure, v["exposure_e_m"]),
            ("power_m2_per_s", power, v["power_m2_per_s"]),
        ]:
            ok = close(mine, theirs, tol)
            failures += not ok
            print(f"vehicle {j}: {name:15s} recomputed {mine:14.3f}  metrics.json {theirs:14.3f}  {'ok' if ok else 'MISMATCH'}")
        if detected != v["detected"]:
            print(f"vehicle {j}: detected recomputed {detected}, metrics.json {v['detected']}  MISMATCH")
            failures += 1
    fleet = metrics["fleet"]
    n_det = sum(1 for v in metrics["vehicles"] if v["detected"])
    if n_det != fleet["detections"]:
        print(f"fleet detections {fleet['detections']} != {n_det}")
        failures += 1
    print(f"largest relative difference of e_tot column vs recomputed E_tot: {worst_e:.2e}")
    print("verify_metrics: " + ("all metrics agree" if failures == 0 else f"{failures} mismatches"))
    return 0 if failures == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
