"""Static bubble (Hysing TC1 without gravity): the pressure jump the CSF force produces against Laplace's sigma/R.

jump = mean pressure of the fluid particles with r < 0.15 m minus that of the ring 0.35 < r < 0.45 m
(r from the bubble centre), at time T; Laplace: sigma / R = 24.5 / 0.25 = 98 Pa. Also the largest speed
(spurious currents; the exact solution is at rest).

Usage: python benchmarks/static_bubble.py [--dx 1/40,1/80,1/160] [--forces mean,balanced] [--curvatures particle,interface] [--t 0.02]
                                         [--average T0] [--set KEY=VALUE ...]
--average T0: the jump sampled every 0.1 s from T0 to T and averaged (the lattice bubble oscillates about its round
shape, so one early sample is no measure of the force); prints the mean and the samples' sd. --set: more case overrides
(surface_tension.eps_normal=0.08, 'surface_tension.fringe="extend"', ...).
"""

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from warpsph.case.load import load_case  # noqa: E402
from warpsph.simulation import Simulation  # noqa: E402


def jump(dx: str, force: str, t: float, curvature: str = "particle", average_from: float | None = None,
         sets: tuple[str, ...] = ()) -> tuple[float, float, float, int]:
    """(jump or its mean over the samples [Pa], the samples' sd [Pa] (0 for one), max |v| at t [m/s], steps)."""
    case = load_case(ROOT / "cases" / "bubble_hysing_tc1.toml",
                     [f"dx={dx}", "gravity=[0.0, 0.0]", f'surface_tension.force="{force}"', f"t_end={t}",
                      f'surface_tension.curvature="{curvature}"', *sets])
    sim = Simulation(case, "cpu")
    times = [t] if average_from is None else np.arange(average_from, t + 1e-9, 0.1)
    samples = []
    for ts in times:
        sim.advance_to(float(ts))
        f = sim.fields()
        nf = sim.state.fluid_count
        x, p, v = f["x"][:nf], f["p"][:nf], f["v"][:nf]
        r = np.hypot(x[:, 0] - 0.5, x[:, 1] - 0.5)
        samples.append(float(p[r < 0.15].mean() - p[(r > 0.35) & (r < 0.45)].mean()))
    return float(np.mean(samples)), float(np.std(samples)), float(np.linalg.norm(v, axis=1).max()), sim.steps


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dx", default="1/40,1/80,1/160")
    ap.add_argument("--forces", default="mean,balanced")
    ap.add_argument("--curvatures", default="particle", help="surface_tension.curvature values (particle,interface)")
    ap.add_argument("--t", type=float, default=0.02)
    ap.add_argument("--average", type=float, default=None, metavar="T0", help="average the jump over T0 ... t (every 0.1 s)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    args = ap.parse_args()
    if args.set:
        print("overrides: " + " ".join(args.set))
    print(f"{'dx':>7s} {'force':>9s} {'curvature':>10s} {'jump [Pa]':>10s} {'vs 98 Pa':>9s} {'sd [Pa]':>8s} {'max |v| [m/s]':>14s} "
          f"{'steps':>6s}", flush=True)
    for dx in args.dx.split(","):
        for force in args.forces.split(","):
            for curv in args.curvatures.split(","):
                j, sd, vmax, steps = jump(dx, force, args.t, curv, args.average, tuple(args.set))
                print(f"{dx:>7s} {force:>9s} {curv:>10s} {j:10.2f} {100 * (j / 98.0 - 1):+8.2f}% {sd:8.2f} {vmax:14.4f} {steps:6d}",
                      flush=True)


if __name__ == "__main__":
    main()
