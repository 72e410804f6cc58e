"""The cost of a wider kernel: time per step and the number of steps of one case at several solver.h_factor.

    python benchmarks/h_factor_cost.py [--case cases/bubble_hysing_tc1.toml] [--dx 1/40] [--h 1.0 1.3] [--t0 0.1] [--t1 0.6]
        [--repeats 2] [--device cpu]

Each run warms up (kernel compilation) to t0, then times t0 -> t1; the factors alternate within a repeat so that a change of
the machine's load falls on both. Prints steps, seconds and ms/step per run (docs/validation.md section 2.21).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from warpsph.config import CaseError, load_case  # noqa: E402
from warpsph.simulation import Simulation  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default=str(ROOT / "cases/bubble_hysing_tc1.toml"))
    ap.add_argument("--dx", default="1/40")
    ap.add_argument("--h", type=float, nargs="+", default=[1.0, 1.3])
    ap.add_argument("--t0", type=float, default=0.1)
    ap.add_argument("--t1", type=float, default=0.6)
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--device", default="cpu")
    a = ap.parse_args()
    for rep in range(a.repeats):
        for hf in a.h:
            try:
                case = load_case(a.case, [f"dx={a.dx}", f"t_end={a.t1}", f"solver.h_factor={hf}"])
            except CaseError as e:
                sys.exit(f"h_factor_cost: {e}")
            sim = Simulation(case, a.device)
            sim.advance_to(a.t0)
            s0, w0 = sim.steps, time.perf_counter()
            sim.advance_to(a.t1)
            w = time.perf_counter() - w0
            n = sim.steps - s0
            print(f"repeat {rep}  h_factor {hf:g}: {n} steps in {w:.2f} s, {1000 * w / n:.1f} ms/step ({a.device})", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
