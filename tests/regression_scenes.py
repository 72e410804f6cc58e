"""Short fixed runs of every shipped case (coarse dx, tens of steps, CPU), whose final.npz the regression test compares
with the arrays in tests/data/regression/. Run this file to regenerate those arrays, after a change that is meant to
move the numbers (and say so in the commit message):

    .venv/bin/python tests/regression_scenes.py
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DATA = Path(__file__).resolve().parent / "data" / "regression"

# scene -> (case file, overrides); each runs 15-30 steps from its start through the command line, as a user's run does
SCENES: dict[str, tuple[str, list[str]]] = {
    "couette": ("cases/couette.toml", ["dx=0.05", "t_end=0.2", "output.every=0.1"]),
    "couette_device_ppe": ("cases/couette.toml", ["dx=0.05", "t_end=0.2", "output.every=0.1", "solver.ppe_backend=\"device\""]),
    "poiseuille": ("cases/poiseuille.toml", ["dx=5e-5", "t_end=0.006", "output.every=0.003"]),
    "bubble_hysing_tc1": ("cases/bubble_hysing_tc1.toml", ["dx=0.05", "t_end=0.15", "output.every=0.05"]),
    "bubble_hysing_tc1_dimensionless": ("cases/bubble_hysing_tc1_dimensionless.toml", ["dx=0.05", "t_end=0.15", "output.every=0.05"]),
    "bubble_hysing_tc2": ("cases/bubble_hysing_tc2.toml", ["dx=0.05", "t_end=0.03", "output.every=0.015"]),
    "rayleigh_taylor": ("cases/rayleigh_taylor.toml", ["dx=0.05", "t_end=1.0", "output.every=0.5"]),
    "taylor_green": ("cases/taylor_green.toml", ["dx=0.05", "t_end=0.25", "output.every=0.125"]),
    "oscillating_drop": ("cases/oscillating_drop.toml", ["dx=0.04", "t_end=0.016", "output.every=0.008"]),
    # two scenes beyond the shipped cases, for the paths they take: one fluid under gravity across walls (the hydrostatic
    # split), two fluids with the density-invariance term in a violent flow
    "tank": ("tests/data/cases/tank.toml", []),
    "two_fluid_dam": ("tests/data/cases/two_fluid_dam.toml", []),
}
FIELDS = ("x", "v", "p", "rho", "phase", "tag", "t", "steps")


def run_scene(name: str, out: Path) -> dict[str, np.ndarray]:
    """Run one scene into the folder out (no VTK frames) through ``warpsph run``; its final.npz's arrays."""
    from warpsph.cli import main

    case, overrides = SCENES[name]
    args = ["run", str(ROOT / case), "--out", str(out), "--overwrite", "--no-vtk", "--quiet"]
    for o in overrides:
        args += ["--set", o]
    rc = main(args)
    if rc != 0:
        raise RuntimeError(f"{name}: warpsph run exited with {rc}")
    with np.load(out / "final.npz") as z:
        return {k: z[k] for k in FIELDS}


if __name__ == "__main__":
    import tempfile

    DATA.mkdir(parents=True, exist_ok=True)
    names = sys.argv[1:] or list(SCENES)
    with tempfile.TemporaryDirectory() as tmp:
        for name in names:
            arrays = run_scene(name, Path(tmp) / name)
            np.savez_compressed(DATA / f"{name}.npz", **arrays)
            print(f"{name}: {int(arrays['steps'])} steps to t = {float(arrays['t']):g} s, {int((arrays['tag'] == 0).sum())} fluid particles")
