"""How much of the colour gradient the CSF force covers: the area integral of kappa |grad C~| on Hysing TC1's t = 0 bubble.

``surface_tension.circle_force_integral``: (1 / 2 pi) sum_a V_a (-kappa_a) n_a . r^_a over the fluid particles, 1 in the
continuous limit when every point of the smoothed interface carries the curvature of the level set through it
(1 / (R + d)); it sets the Laplace jump the balanced force delivers. surface_tension.fringe = "drop" (Morris) leaves out the particles whose normal fails
Eq. 30, a share of the gradient that depends on eps and not on dx (surface_tension.fringe_share); "extend" gives them
their reliable neighbours' curvature (docs/validation.md section 2.20).

    python benchmarks/csf_force_integral.py [--dx 1/40,1/80,1/160] [--eps 0.01,0.08,0.001]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from warpsph.config import load_case  # noqa: E402
from warpsph.integrator import update_density  # noqa: E402
from warpsph.simulation import Simulation  # noqa: E402
from warpsph.surface_tension import circle_force_integral, fringe_share  # noqa: E402


def force_integral(dx: str, eps: float, fringe: str) -> float:
    case = load_case(ROOT / "cases" / "bubble_hysing_tc1.toml",
                     [f"dx={dx}", f"surface_tension.eps_normal={eps}", f'surface_tension.fringe="{fringe}"'])
    sim = Simulation(case, "cpu")
    sim.neighbors.build(sim.state.x, sim.params)
    update_density(sim)
    sim.interface.compute(sim)
    return circle_force_integral(sim, case.phases[1].fill.circle.center)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dx", default="1/40,1/80,1/160")
    ap.add_argument("--eps", default="0.01,0.08,0.001")
    args = ap.parse_args()
    for eps in map(float, args.eps.split(",")):
        print(f"eps = {eps:g} (fringe share of a straight interface {100 * fringe_share(eps):.2f} %): " + "; ".join(
            f"dx = {dx}: drop {force_integral(dx, eps, 'drop'):.4f}, extend {force_integral(dx, eps, 'extend'):.4f}"
            for dx in args.dx.split(",")), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
