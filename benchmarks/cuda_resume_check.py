"""Does a resume repeat the uninterrupted run on a device? For the default scheme and the options with solves of their own
(the compatible divergence's psi, the position form's), on each device given: max |difference| of x, v, p at t = 0.1 s of the
Taylor-Green vortex at 25 across between a run restored from its t = 0.05 s checkpoint and the run that went on, beside the
difference between two uninterrupted runs (the device's own repeatability).

Usage: python benchmarks/cuda_resume_check.py [--devices cpu,cuda:0]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from warpsph.config import load_case  # noqa: E402
from warpsph.io.run import resumed_and_uninterrupted  # noqa: E402

OPTIONS = {"default": [], "compatible": ['solver.divergence="compatible"'],
           "position": ['solver.density_relaxation_form="position"', "solver.density_relaxation=0.05"]}


def diff(a, b) -> str:
    fa, fb = a.fields(), b.fields()
    return " ".join(f"{k} {float(np.abs(fa[k] - fb[k]).max()):.1e}" for k in ("x", "v", "p"))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--devices", default="cpu")
    args = ap.parse_args()
    for device in args.devices.split(","):
        for name, sets in OPTIONS.items():
            case = load_case(ROOT / "cases/taylor_green.toml", ["dx=0.04", "solver.ppe_tol=1e-6", *sets])
            a, b, _ = resumed_and_uninterrupted(case, 0.05, 0.1, device)
            c = resumed_and_uninterrupted(case, 0.05, 0.1, device)[0]  # the uninterrupted run again
            print(f"{device:7s} {name:10s} resumed vs uninterrupted: {diff(a, b)}   two uninterrupted runs: {diff(a, c)}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
