"""Small cases built in code for the unit tests, a numpy copy of the kernel's derivative, and a resume check."""

import numpy as np

from warpsph.case.load import case_from_dict
from warpsph.simulation import Simulation


def dw_quintic_np(r, h):
    """dW/dr of the quintic spline (support 3h, 2D), numpy copy of warpsph.sph.kernel.dw_quintic [1/m^3]."""
    q = r / h
    d = np.where(q < 3, -5 * (3 - q) ** 4, 0.0) + np.where(q < 2, 30 * (2 - q) ** 4, 0.0) + np.where(q < 1, -75 * (1 - q) ** 4, 0.0)
    return 7.0 / (478.0 * np.pi * h**3) * d


def box_case(**over):
    d = {
        "name": "box",
        "dx": 0.05,
        "t_end": 0.01,
        "nu": 0.01,
        "domain": {"lower": [0.0, 0.0], "upper": [1.0, 1.0]},
    }
    d.update(over)
    return case_from_dict(d)


def couette_case(dx=0.05, **over):
    d = {
        "name": "couette",
        "dx": dx,
        "t_end": 1.14,
        "nu": 0.0321,
        "domain": {"lower": [0.0, 0.0], "upper": [0.5, 1.0], "periodic": [True, False]},
        "walls": {"bottom": {"velocity": [-1.0, 0.0]}, "top": {"velocity": [1.0, 0.0]}},
        "metrics": ["couette_linf"],
    }
    d.update(over)
    return case_from_dict(d)


def resumed_and_uninterrupted(case, t_checkpoint: float, t_end: float, device: str = "cpu"):
    """(a, b, ck), for checking that a resume repeats a run: a runs to t_end and does at t_checkpoint what a checkpoint
    does; b restores a's checkpoint ck of t_checkpoint, as --resume does, and runs to t_end."""
    a = Simulation(case, device=device)
    a.advance_to(t_checkpoint)
    ck = {k: np.array(v, copy=True) for k, v in a.checkpoint_arrays().items()}  # on the CPU .numpy() is a view
    a.after_checkpoint()
    a.advance_to(t_end)
    b = Simulation(case, device=device)
    b.restore_checkpoint(ck)
    b.advance_to(t_end)
    return a, b, ck


def metric_series(case, device: str = "cpu") -> tuple[dict, Simulation]:
    """Run a case to its t_end, reading its metrics at t = 0 and every output time, as a run folder's metrics.csv would:
    ({column: array}, the simulation)."""
    sim = Simulation(case, device)
    rows = [sim.metrics() | {"t": 0.0}]
    k = 0
    while sim.t < case.t_end - 1e-9:
        k += 1
        sim.advance_to(min(k * case.output_every, case.t_end))
        rows.append(sim.metrics() | {"t": sim.t})
    return {key: np.array([r[key] for r in rows]) for key in rows[0]}, sim
