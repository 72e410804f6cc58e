"""Compile every kernel warpsph launches, once per device, ahead of the first run: ``warpsph info --build``.

Warp compiles a module the first time one of its kernels is launched on a device and caches the result on disk (its
kernel cache), so a first run on a fresh machine waits for the compiler before its first step. The kernels a scene
launches depend on its stages (scheme.py: a viscosity jump, a free surface, periodic sides, surface tension), so this
runs three tiny scenes that together have every stage for a few steps each, with their outputs' fields and metrics.
"""

from __future__ import annotations

import logging
import time

import warp as wp

from .case.load import case_from_dict
from .simulation import Simulation

log = logging.getLogger("warpsph")

_BOX = {"lower": [0.0, 0.0], "upper": [0.5, 0.5]}
# three scenes that together have every stage of scheme.py and the device PPE (singular and with Dirichlet rows)
SCENES = {
    "two phases, surface tension, walls": {
        "name": "build_two_phases", "dx": 0.05, "t_end": 1e-3, "domain": _BOX, "gravity": [0.0, -1.0],
        "surface_tension": {"sigma": 1.0}, "metrics": ["bubble", "v_max", "pressure_jump"],
        "phase": [{"name": "liquid", "rho0": 1000.0, "mu": 1.0, "fill": "remaining"},
                  {"name": "gas", "rho0": 100.0, "mu": 0.1, "fill": {"circle": {"center": [0.25, 0.25], "radius": 0.12}}}]},
    "one phase, periodic": {
        "name": "build_periodic", "dx": 0.05, "t_end": 1e-3, "nu": 0.01, "metrics": ["v_max", "kinetic_energy"],
        "domain": {**_BOX, "periodic": [True, True]},
        "phase": [{"name": "fluid", "rho0": 1.0, "velocity": ["-sin(4*pi*y)", "sin(4*pi*x)"]}]},
    "free surface": {
        "name": "build_free_surface", "dx": 0.05, "t_end": 1e-3, "domain": _BOX, "gravity": [0.0, -9.81],
        "metrics": ["v_max", "free_surface", "front"],
        "phase": [{"name": "water", "rho0": 1000.0, "mu": 1e-3,
                   "fill": {"box": {"lower": [0.0, 0.0], "upper": [0.25, 0.3]}}}]},
}


def build_kernels(devices: list[str], steps: int = 3) -> float:
    """Run each scene of SCENES for a few steps on each device (its kernels compiled into Warp's cache); the seconds it
    took."""
    t0 = time.perf_counter()
    total = len(devices) * len(SCENES)
    k = 0
    for device in devices:
        for label, data in SCENES.items():
            k += 1
            t1 = time.perf_counter()
            sim = Simulation(case_from_dict(data, "warpsph info --build"), device)
            for _ in range(steps):
                sim.advance_to(sim.t + sim.choose_dt(sim.t + 1.0)[0])
            sim.metrics(sim.frame_fields())
            wp.synchronize()
            log.info("build %d/%d: %s on %s, %.1f s", k, total, label, device, time.perf_counter() - t1)
    return time.perf_counter() - t0
