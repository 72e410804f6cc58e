"""Run the same case on the CPU and on CUDA; report both wall times and how far the results differ.

Usage: python benchmarks/cuda_vs_cpu.py [CASE] [--set key=value ...] [--out FILE.json]
Differences are reported relative to the field's scale: float32 round-off growth over the steps
is the expected size (~1e-6 .. 1e-4 after hundreds of steps). Run it on the GPU machine.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import warp as wp  # noqa: E402

from warpsph.config import load_case  # noqa: E402
from warpsph.simulation import Simulation  # noqa: E402


def run(case, device):
    sim = Simulation(case, device)
    t0 = time.perf_counter()
    sim.run()
    wp.synchronize()
    wall = time.perf_counter() - t0
    return sim, wall


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("case", nargs="?", default="cases/couette.toml")
    ap.add_argument("--set", action="append", default=[])
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    wp.init()
    case = load_case(args.case, args.set)
    res = {"case": args.case, "overrides": args.set, "warp": wp.__version__}
    sims = {}
    for dev in ["cpu"] + (["cuda:0"] if wp.get_cuda_device_count() else []):
        # warm-up: compile kernels for this device outside the timing
        warm = load_case(args.case, args.set + [f"t_end={case.t_end / 100!r}"])
        Simulation(warm, dev).run()
        sim, wall = run(case, dev)
        sims[dev] = sim
        m = sim.metrics()
        res[dev] = {"wall_s": wall, "steps": sim.steps, "metrics": m, "device_name": str(wp.get_device(dev).name)}
        print(f"{dev:7s} {wp.get_device(dev).name:30s} {sim.steps} steps  {wall:.2f} s  " + ", ".join(f"{k}={v:.6g}" for k, v in m.items()))
    # round-off reference: the CPU run again with positions perturbed by one float32 ulp
    import warpsph.simulation as simmod

    pert = Simulation(case, "cpu")
    x = pert.state.x.numpy()
    x[: pert.state.fluid_count] = np.nextafter(x[: pert.state.fluid_count], np.float32(np.inf))
    pert.state.x.assign(x)
    pert.run()
    a0, c0 = sims["cpu"].fields(), pert.fields()
    res["cpu_vs_cpu_1ulp"] = {k: float(np.abs(a0[k] - c0[k]).max() / (float(np.abs(a0[k]).max()) or 1.0)) for k in ("x", "v", "p")}
    print("max |cpu - cpu(x + 1 ulp)| / max|cpu|: " + ", ".join(f"{k} {v:.2e}" for k, v in res["cpu_vs_cpu_1ulp"].items()))
    if "cuda:0" in sims:
        a, b = sims["cpu"].fields(), sims["cuda:0"].fields()
        diff = {}
        for k in ("x", "v", "p"):
            scale = float(np.abs(a[k]).max()) or 1.0
            diff[k] = float(np.abs(a[k] - b[k]).max() / scale)
        res["max_rel_diff"] = diff
        print("max |cpu - cuda| / max|cpu|: " + ", ".join(f"{k} {v:.2e}" for k, v in diff.items()))
    if args.out:
        Path(args.out).write_text(json.dumps(res, indent=2))


if __name__ == "__main__":
    main()
