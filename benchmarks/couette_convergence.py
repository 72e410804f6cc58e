"""Couette convergence study: L-inf / V at t = 1.14 s over 20, 40, 80 particles across, with wall times.

Usage: python benchmarks/couette_convergence.py [--device cpu] [--set key=value ...] [--csv out.csv]
"""

from __future__ import annotations

import argparse
import csv
import math
import platform
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import warp as wp  # noqa: E402

from warpsph.config import load_case  # noqa: E402
from warpsph.simulation import Simulation  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--set", action="append", default=[])
    ap.add_argument("--across", default="20,40,80")
    ap.add_argument("--csv", default=None)
    args = ap.parse_args()
    wp.init()
    rows = []
    for n in [int(k) for k in args.across.split(",")]:
        case = load_case(ROOT / "cases" / "couette.toml", [f"dx={1.0 / n!r}"] + args.set)
        Simulation(load_case(ROOT / "cases" / "couette.toml", [f"dx={1.0 / n!r}", "t_end=0.01"] + args.set), args.device).run()  # compile
        sim = Simulation(case, args.device)
        t0 = time.perf_counter()
        sim.run()
        wp.synchronize()
        wall = time.perf_counter() - t0
        m = sim.metrics()
        rows.append({"across": n, "dx": case.dx, "particles": sim.state.fluid_count, "steps": sim.steps,
                     "linf_over_V": m["couette_linf"], "l2_over_V": m["couette_l2"], "wall_s": wall,
                     "device": args.device, "device_name": wp.get_device(args.device).name, "host": platform.node()})
        print(f"{n:4d} across  {sim.state.fluid_count:6d} particles  {sim.steps:5d} steps  L-inf/V = {100 * m['couette_linf']:.4f} %  "
              f"L2/V = {100 * m['couette_l2']:.4f} %  {wall:.1f} s on {args.device}", flush=True)
    for a, b in zip(rows, rows[1:]):
        order = math.log(a["linf_over_V"] / b["linf_over_V"]) / math.log(b["across"] / a["across"])
        print(f"observed order {a['across']}->{b['across']}: {order:.2f}")
    if args.csv:
        with open(args.csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)


if __name__ == "__main__":
    main()
