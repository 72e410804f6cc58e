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


def _light_phase(case) -> int:
    return int(np.argmin([ph.rho0 for ph in case.phases]))


def bubble(sim, f) -> dict[str, float]:
    """Hysing et al. (2009) quantities of the lightest phase (the bubble).

    y_c, v_c: bubble-volume averages of y and v_y (particle volumes m / rho0, equal within a phase);
    circularity: perimeter of the area-equivalent circle / perimeter of the bubble, the bubble's
    perimeter being the length of the 0.5 contour of the smoothed colour (contourpy, on a grid of
    spacing dx/2 interpolated linearly from the particles with scipy's griddata).
    """
    k = _light_phase(sim.case)
    sel = (f["tag"] == 0) & (f["phase"] == k)
    vol = sim.host_mass[sel] / sim.case.phases[k].rho0
    area = float(vol.sum())
    yc = float(np.sum(vol * f["x"][sel, 1]) / area)
    vc = float(np.sum(vol * f["v"][sel, 1]) / area)
    perim = interface_length(sim, f)
    circ = 2.0 * np.sqrt(np.pi * area) / perim if perim > 0 else float("nan")
    return {"y_c": yc, "v_c": vc, "circularity": float(circ), "bubble_area": area}


def interface_length(sim, f) -> float:
    """Total length of the C~ = 0.5 contour [m]."""
    import contourpy
    from scipy.interpolate import griddata

    color = f.get("color")
    if color is None:
        color = sim.interface.color_host(sim)
    fl = f["tag"] == 0
    c = sim.case
    lo, hi = c.domain.lower, c.domain.upper
    step = 0.5 * c.dx
    gx = np.arange(lo[0], hi[0] + 0.5 * step, step)
    gy = np.arange(lo[1], hi[1] + 0.5 * step, step)
    X, Y = np.meshgrid(gx, gy)
    Z = griddata(f["x"][fl], color[fl], (X, Y), method="linear")
    Z = np.where(np.isnan(Z), 1.0, Z)  # outside the particle hull: the heavy phase (colour 1)
    lines = contourpy.contour_generator(X, Y, Z).lines(0.5)
    total = 0.0
    for ln in lines:
        seg = np.diff(ln, axis=0)
        total += float(np.hypot(seg[:, 0], seg[:, 1]).sum())
    return total


def y_tip(sim, f) -> dict[str, float]:
    """Highest point of the light fluid (Rayleigh-Taylor): max y over its particles [m]."""
    k = _light_phase(sim.case)
    sel = (f["tag"] == 0) & (f["phase"] == k)
    return {"y_tip": float(f["x"][sel, 1].max())}


def closest_pair(x: np.ndarray) -> float:
    """Smallest distance between two of the points x (N, 2) [m]; inf for fewer than two."""
    from scipy.spatial import cKDTree

    if len(x) < 2:
        return float("inf")
    d, _ = cKDTree(x).query(x, k=2)
    return float(d[:, 1].min())


def disorder(sim, f) -> dict[str, float]:
    """Particle disorder: min pair distance / dx and the spread (std / mean) of the number density."""
    theta = sim.theta.numpy()[: sim.state.fluid_count].astype(np.float64)
    return {"min_pair_dx": closest_pair(f["x"][f["tag"] == 0]) / sim.case.dx, "theta_spread": float(theta.std() / theta.mean())}


REGISTRY = {
    "bubble": bubble,
    "y_tip": y_tip,
    "disorder": disorder,
    "kinetic_energy": kinetic_energy,
    "v_max": v_max,
    "couette_linf": couette_linf,
}


def evaluate(sim, names) -> dict[str, float]:
    f = sim.frame_fields()
    out: dict[str, float] = {}
    for name in names:
        fn = REGISTRY.get(name)
        if fn is not None:
            out.update(fn(sim, f))
    return out
