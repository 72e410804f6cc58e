"""Time each phase of a step (neighbours, predictor, surface tension, PPE assembly, PPE solve, correction, shifting)
in a Hysing-like two-phase box over particle counts, on the devices given.

Usage: python benchmarks/bench_step.py [--devices cpu,cuda:0] [--sizes 20000,80000] [--steps 20] [--csv F] [--png F]
       python benchmarks/bench_step.py --from-csv A.csv,B.csv --png F   (re-plot saved runs)
The first two steps (kernel compilation, first AMG setup) are left out. Writes a table to stdout.
"""

from __future__ import annotations

import argparse
import csv
import math
import time
from pathlib import Path

import numpy as np

import warp as wp

from warpsph.case.load import load_case
from warpsph.simulation import Simulation

ROOT = Path(__file__).resolve().parents[1]
PHASES = ["predict_position", "neighbors", "density", "surface_tension", "predict_velocity", "ppe_assemble", "ppe_solve", "correct", "advance", "shift"]


def bench(device: str, n_target: int, steps: int, extra: list[str]):
    dx = math.sqrt(2.0 / n_target)  # box 1 x 2
    case = load_case(ROOT / "cases" / "bubble_hysing_tc1.toml", [f"dx={dx!r}", "t_end=100.0"] + extra)
    sim = Simulation(case, device, profile=True)
    tot: dict[str, float] = {}
    iters = []
    for k in range(steps + 2):
        dt, lim = sim.choose_dt(sim.t + 1.0)
        t0 = time.perf_counter()
        sim.advance_to(sim.t + dt)
        wp.synchronize()
        wall = time.perf_counter() - t0
        if k >= 2:
            for key, v in sim.last_report.timings.items():
                tot[key] = tot.get(key, 0.0) + v
            tot["step"] = tot.get("step", 0.0) + wall
            iters.append(sim.last_report.ppe_iterations)
    row = {"device": device, "device_name": wp.get_device(device).name, "particles": sim.state.particle_count,
           "fluid": sim.state.fluid_count, "steps": steps, "ppe_iterations": float(np.mean(iters)),
           "ppe_kind": sim.scheme.pressure.kind}
    for key in PHASES + ["step"]:
        row[f"{key}_ms"] = 1e3 * tot.get(key, 0.0) / steps
    return row


def plot(rows: list[dict], png: str) -> None:
    """ms per step (total and PPE solve) against particles, one line per device and PPE solver kind."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    for key in sorted({(r["device"], r["ppe_kind"]) for r in rows}):
        rr = sorted([r for r in rows if (r["device"], r["ppe_kind"]) == key], key=lambda r: float(r["particles"]))
        n = [float(r["particles"]) for r in rr]
        ax.loglog(n, [float(r["step_ms"]) for r in rr], "o-", label=f"{key[0]} ({key[1]}) step")
        ax.loglog(n, [float(r["ppe_solve_ms"]) for r in rr], "x--", label=f"{key[0]} ({key[1]}) PPE solve")
    ax.set_xlabel("particles")
    ax.set_ylabel("ms per step")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    fig.savefig(png, dpi=120, bbox_inches="tight")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--devices", default="cpu")
    ap.add_argument("--sizes", default="20000,80000")
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--set", action="append", default=[])
    ap.add_argument("--csv", default=None)
    ap.add_argument("--png", default=None)
    ap.add_argument("--from-csv", default=None, help="comma-separated CSV files of earlier runs: only plot them (--png)")
    args = ap.parse_args()
    if args.from_csv:
        rows = []
        for name in args.from_csv.split(","):
            with open(name, newline="") as f:
                rows += list(csv.DictReader(f))
        plot(rows, args.png or "bench_step.png")
        return
    wp.init()
    rows = []
    for dev in args.devices.split(","):
        for n in [int(s) for s in args.sizes.split(",")]:
            r = bench(dev, n, args.steps, args.set)
            rows.append(r)
            print(f"{dev:7s} N={r['particles']:8d}  step {r['step_ms']:9.2f} ms  " +
                  "  ".join(f"{k}={r[k + '_ms']:.2f}" for k in PHASES if r[k + "_ms"] > 0) +
                  f"  PPE it {r['ppe_iterations']:.1f} ({r['ppe_kind']})", flush=True)
    if args.csv:
        with open(args.csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
    if args.png:
        plot(rows, args.png)


if __name__ == "__main__":
    main()
