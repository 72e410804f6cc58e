"""GPU memory per particle of a two-phase run (the Hysing-TC1 box, as bench_step.py), and a run of the largest size asked
for, for 100 steps.

Usage: python benchmarks/memory.py [--device cuda:0] [--sizes 250000,1000000,4000000] [--run N] [--steps 100] [--csv F]
Each size builds the simulation and takes 3 steps; the memory is the high-water mark of Warp's memory pool on the device
(every array warpsph allocates there: particles, neighbour list, PPE matrix and its ELL copy, AMG hierarchy, CG vectors)
and the host's peak resident set (pyamg builds the hierarchy on the host). Sizes run in increasing order, so each size's
high-water mark is its own. With --run N: N particles for --steps steps, timed (ms per step, with the hierarchy's first
set-up apart).
"""

from __future__ import annotations

import argparse
import csv
import gc
import math
import resource
import time
from pathlib import Path

import warp as wp

from warpsph.case.load import load_case
from warpsph.simulation import Simulation

ROOT = Path(__file__).resolve().parents[1]


def simulation(device: str, n_target: int) -> Simulation:
    m = max(4, round(math.sqrt(n_target / 2.0)))  # box 1 x 2: 2 m^2 fluid particles
    return Simulation(load_case(ROOT / "cases" / "bubble_hysing_tc1.toml", [f"dx=1/{m}", "t_end=100.0",
                                                                          "solver.ppe_tol=1e-6"]), device)


def steps(sim: Simulation, k: int) -> float:
    """Seconds for k steps (synchronised)."""
    wp.synchronize()
    t0 = time.perf_counter()
    for _ in range(k):
        sim.advance_to(sim.t + sim.choose_dt(sim.t + 1.0)[0])
    wp.synchronize()
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--device", default="cuda:0")
    ap.add_argument("--sizes", default="250000,1000000,4000000")
    ap.add_argument("--run", type=int, default=0, help="particles of the long run (0: none)")
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--csv", default=None)
    a = ap.parse_args()
    wp.init()
    dev = wp.get_device(a.device)
    rows = []
    for n in sorted(int(s) for s in a.sizes.split(",") if s):
        t0 = time.perf_counter()
        sim = simulation(a.device, n)
        build = time.perf_counter() - t0
        took = steps(sim, 3)
        N = sim.state.particle_count
        high = wp.get_mempool_used_mem_high(dev) if dev.is_cuda else 0
        rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
        rows.append({"particles": N, "fluid": sim.state.fluid_count, "device_bytes": high, "bytes_per_particle": high / N,
                     "host_peak_bytes": rss, "build_s": round(build, 2), "three_steps_s": round(took, 2)})
        print(f"N = {N:>10,}: device {high / 2**30:7.2f} GiB = {high / N:7.0f} B/particle; host peak {rss / 2**30:6.1f} GiB; "
              f"set-up {build:.1f} s, 3 steps {took:.1f} s", flush=True)
        del sim
        gc.collect()  # the simulation's arrays freed before the next size (bound methods make reference cycles)
    if rows and dev.is_cuda:
        per = rows[-1]["bytes_per_particle"]
        print(f"card: {dev.total_memory / 2**30:.1f} GiB: at {per:.0f} B/particle about {0.9 * dev.total_memory / per / 1e6:.0f}M "
              "particles fit (90 % of it)")
    if a.run:
        t0 = time.perf_counter()
        sim = simulation(a.device, a.run)
        build = time.perf_counter() - t0
        first = steps(sim, 1)  # the hierarchy's first set-up
        took = steps(sim, a.steps)
        high = wp.get_mempool_used_mem_high(dev) if dev.is_cuda else 0
        N = sim.state.particle_count
        print(f"run: N = {N:,} ({sim.state.fluid_count:,} fluid), device {high / 2**30:.1f} GiB; set-up {build:.1f} s, first "
              f"step {first:.1f} s, {a.steps} steps {took:.1f} s = {1e3 * took / a.steps:.0f} ms per step, t = {sim.t:.4g} s",
              flush=True)
    if a.csv and rows:
        with open(a.csv, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)


if __name__ == "__main__":
    main()
