"""Static bubble (Hysing TC1 without gravity): the pressure jump the CSF force produces against Laplace's sigma/R.

jump = mean pressure of the fluid particles with r < 0.15 m minus that of the ring 0.35 < r < 0.45 m
(r from the bubble centre), at time T; Laplace: sigma / R = 24.5 / 0.25 = 98 Pa. Also the largest speed
(spurious currents; the exact solution is at rest).

Usage: python benchmarks/static_bubble.py [--dx 1/40,1/80,1/160] [--forces mean,balanced] [--curvatures particle,interface] [--t 0.02]
"""

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from warpsph.config import load_case  # noqa: E402
from warpsph.simulation import Simulation  # noqa: E402


def jump(dx: str, force: str, t: float, curvature: str = "particle") -> tuple[float, float, int]:
    case = load_case(ROOT / "cases" / "bubble_hysing_tc1.toml",
                     [f"dx={dx}", "gravity=[0.0, 0.0]", f'surface_tension.force="{force}"', f"t_end={t}",
                      f'surface_tension.curvature="{curvature}"'])
    sim = Simulation(case, "cpu")
    sim.advance_to(t)
    f = sim.fields()
    nf = sim.state.fluid_count
    x, p, v = f["x"][:nf], f["p"][:nf], f["v"][:nf]
    r = np.hypot(x[:, 0] - 0.5, x[:, 1] - 0.5)
    return float(p[r < 0.15].mean() - p[(r > 0.35) & (r < 0.45)].mean()), float(np.linalg.norm(v, axis=1).max()), sim.steps


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dx", default="1/40,1/80,1/160")
    ap.add_argument("--forces", default="mean,balanced")
    ap.add_argument("--curvatures", default="particle", help="surface_tension.curvature values (particle,interface)")
    ap.add_argument("--t", type=float, default=0.02)
    args = ap.parse_args()
    print(f"{'dx':>7s} {'force':>9s} {'curvature':>10s} {'jump [Pa]':>10s} {'vs 98 Pa':>9s} {'max |v| [m/s]':>14s} {'steps':>6s}", flush=True)
    for dx in args.dx.split(","):
        for force in args.forces.split(","):
            for curv in args.curvatures.split(","):
                j, vmax, steps = jump(dx, force, args.t, curv)
                print(f"{dx:>7s} {force:>9s} {curv:>10s} {j:10.2f} {100 * (j / 98.0 - 1):+8.1f}% {vmax:14.4f} {steps:6d}", flush=True)


if __name__ == "__main__":
    main()
