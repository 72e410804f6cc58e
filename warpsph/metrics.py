"""Per-output-time metrics written to metrics.csv (first column t).

Each metric is a function (sim, fields) -> dict of columns; the case lists the ones it wants.
"""

from __future__ import annotations

import numpy as np

from .analytic import couette_antisymmetric


def kinetic_energy(sim, f) -> dict[str, float]:
    fl = f["tag"] == 0
    m = sim.host_mass[fl]
    v2 = np.sum(f["v"][fl] ** 2, axis=1)
    return {"kinetic_energy": float(0.5 * np.sum(m * v2))}


def v_max(sim, f) -> dict[str, float]:
    fl = f["tag"] == 0
    return {"v_max": float(np.sqrt(np.max(np.sum(f["v"][fl] ** 2, axis=1))))}


def couette_linf(sim, f) -> dict[str, float]:
    """L-infinity of |u_x - U| over fluid particles divided by the wall speed V (top wall)."""
    case = sim.case
    v = case.wall("top").velocity[0]
    lo, hi = case.domain.lower[1], case.domain.upper[1]
    nu = case.phase_mu(case.phases[0]) / case.phases[0].rho0
    fl = f["tag"] == 0
    y = f["x"][fl, 1]
    u = couette_antisymmetric(y, sim.t, v, nu, height=hi - lo, y0=lo)
    err = np.abs(f["v"][fl, 0] - u)
    return {"couette_linf": float(err.max() / abs(v)), "couette_l2": float(np.sqrt(np.mean(err**2)) / abs(v))}


REGISTRY = {
    "kinetic_energy": kinetic_energy,
    "v_max": v_max,
    "couette_linf": couette_linf,
}


def evaluate(sim, names) -> dict[str, float]:
    f = sim.fields()
    out: dict[str, float] = {}
    for name in names:
        fn = REGISTRY.get(name)
        if fn is not None:
            out.update(fn(sim, f))
    return out
