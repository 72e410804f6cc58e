"""Per-output-time metrics written to metrics.csv (first column t).

Each metric is a function (sim, fields) -> dict of columns; the case lists the ones it wants.
"""

from __future__ import annotations

import numpy as np
import warp as wp

from .errors import SimulationError
from .reference.analytic import couette_antisymmetric
from .sph.interpolate import Grid, GridSampler
from .sph.viscosity import compute_velocity_gradient


def kinetic_energy(sim, f) -> dict[str, float]:
    fl = f["tag"] == 0
    m = sim.scheme.host_mass[fl]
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


def _light_phase_volumes(sim, f) -> tuple[int, np.ndarray, np.ndarray]:
    """(k, mask, volumes): the bubble phase (``_light_phase``), its fluid particles in the frame f, their volumes m / rho0."""
    k = _light_phase(sim.case)
    sel = (f["tag"] == 0) & (f["phase"] == k)
    return k, sel, sim.scheme.host_mass[sel] / sim.case.phases[k].rho0


def _light_phase(case) -> int:
    """The phase the bubble metrics measure: the case's metrics_phase, else the lightest; of equally light phases the last
    listed that a shape fills (not "remaining"), so a drop of the ambient's density is the drop."""
    if case.metrics_phase is not None:
        return [ph.name for ph in case.phases].index(case.metrics_phase)
    rho = [ph.rho0 for ph in case.phases]
    light = [k for k, r in enumerate(rho) if r == min(rho)]
    shaped = [k for k in light if not case.phases[k].fill.remaining]
    return (shaped or light)[-1]


# The bubble's interface for the circularity: the 0.5 contour of the colour smoothed with the quintic kernel at
# CONTOUR_H_FACTOR times the case's smoothing length, evaluated on a grid of spacing dx / CONTOUR_SUBDIV.
# Measured on lattice discs of radius 0.25 (the Hysing bubble at t = 0; tests/test_two_phase.py): the
# earlier estimate (smoothed colour at the particles, interpolated linearly between them with griddata)
# gave circularity 0.989 / 0.984 / 0.987 at dx = 1/40, 1/80, 1/160: the staircase of the lattice shows up
# as wiggles of ~0.13 dx whose slope adds 1.1-1.6 % to the perimeter at every dx. With the kernel at h the
# lattice disc still measures 0.987-0.984; at 2h it measures 0.9984-0.9988, and the area-equivalent circle
# is taken from the contour's own area so the uniform inward shift of a smoothed contour does not count.
CONTOUR_H_FACTOR = 2.0
CONTOUR_SUBDIV = 4


def colour_contour(x: np.ndarray, color: np.ndarray, dx: float, h: float, select: np.ndarray | None = None,
                   device="cpu") -> list[np.ndarray]:
    """Lines (each (n, 2)) of the 0.5 contour of the colour of the points x, smoothed with the quintic kernel at h.

    x: fluid positions [m]; color: 1 in the heavy phase, 0 in the light; select: points whose
    surroundings the grid must cover (default all); grid spacing dx / CONTOUR_SUBDIV (contourpy,
    marching squares). Nodes with no particle within 3h count as heavy phase.
    """
    import contourpy

    x = np.asarray(x, dtype=np.float64)
    sel = x if select is None else x[select]
    if len(sel) == 0:
        return []
    grid = Grid.covering(sel.min(axis=0) - 4.0 * h, sel.max(axis=0) + 4.0 * h, dx / CONTOUR_SUBDIV)
    z = GridSampler(x, h, device).average(color, grid)
    z[z < 0.0] = 1.0  # no particle within 3h: counted as heavy phase
    X, Y = np.meshgrid(*grid.axes())
    return list(contourpy.contour_generator(X, Y, z).lines(0.5))


def circularity_of(lines: list[np.ndarray]) -> float:
    """Perimeter of the circle with the enclosed area / total length of the lines (closed contours)."""
    per = 0.0
    area = 0.0
    for ln in lines:
        seg = np.diff(ln, axis=0)
        per += float(np.hypot(seg[:, 0], seg[:, 1]).sum())
        area += 0.5 * float(np.sum(ln[:-1, 0] * ln[1:, 1] - ln[1:, 0] * ln[:-1, 1]))
    return 2.0 * np.sqrt(np.pi * abs(area)) / per if per > 0 else float("nan")


def bubble(sim, f) -> dict[str, float]:
    """Hysing et al. (2009) quantities of the lightest phase (the bubble).

    y_c, v_c: bubble-volume averages of y and v_y (particle volumes m / rho0, equal within a phase);
    bubble_area: the sum of those volumes (fixed by construction: particles keep their mass and phase);
    bubble_volume: the sum of 1 / Theta (= m / rho, seed Eq. 26) at the frame's positions, which shows the phase
    expanding or being compressed (docs/limits.md);
    circularity: perimeter of the area-equivalent circle / perimeter of the bubble, both from the 0.5
    contour of the colour smoothed at CONTOUR_H_FACTOR * h (``colour_contour``, ``circularity_of``).
    """
    k, sel, vol = _light_phase_volumes(sim, f)
    area = float(vol.sum())
    yc = float(np.sum(vol * f["x"][sel, 1]) / area)
    vc = float(np.sum(vol * f["v"][sel, 1]) / area)
    theta = sim.scheme.theta.numpy()[sel].astype(np.float64)  # at the frame's positions (frame_fields refreshed it)
    return {"y_c": yc, "v_c": vc, "circularity": bubble_circularity(sim, f, k), "bubble_area": area,
            "bubble_volume": float(np.sum(1.0 / theta))}


def bubble_circularity(sim, f, k: int | None = None, h_factor: float = CONTOUR_H_FACTOR) -> float:
    """Circularity of phase k's region (default the bubble's, ``_light_phase``) in frame f, from the 0.5 contour of the
    colour smoothed at h_factor * h (the bubble metric's; benchmarks/circularity_smoothing.py reads it at other factors)."""
    k = _light_phase(sim.case) if k is None else k
    fl = f["tag"] == 0
    lines = colour_contour(f["x"][fl], (f["phase"][fl] != k).astype(np.float32), sim.case.dx, h_factor * sim.case.h,
                           select=f["phase"][fl] == k, device=sim.device)
    return float(circularity_of(lines))


def deformation(sim, f) -> dict[str, float]:
    """Shape of the bubble phase (``_light_phase``) from its second moments about its centroid:
    D = (I_xx - I_yy) / (I_xx + I_yy), I_xx = sum V (x - x_c)^2 (particle volumes); an ellipse of semi-axes a (x), b (y)
    has D = (a^2 - b^2) / (a^2 + b^2), a circle 0. For one compact region (an oscillating drop); positions are not
    unwrapped, so a drop straddling a periodic edge gives a wrong value."""
    _, sel, vol = _light_phase_volumes(sim, f)
    r = f["x"][sel] - np.sum(vol[:, None] * f["x"][sel], axis=0) / vol.sum()
    ixx, iyy = float(np.sum(vol * r[:, 0] ** 2)), float(np.sum(vol * r[:, 1] ** 2))
    return {"deformation": (ixx - iyy) / (ixx + iyy)}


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
    """Particle disorder: min pair distance / dx and the spread (std / mean) of the number density (at the current
    positions: evaluate's frame_fields recomputed it)."""
    theta = sim.scheme.theta.numpy()[: sim.state.fluid_count].astype(np.float64)
    return {"min_pair_dx": closest_pair(f["x"][f["tag"] == 0]) / sim.case.dx, "theta_spread": float(theta.std() / theta.mean())}


def compressive(sim, f=None) -> dict[str, float]:
    """How much of the velocity gradient is compression: rms(div u) / rms(|grad u|) over the fluid particles at least the
    kernel's support from every wall and free surface (``div_share``; 0 for a divergence-free field, 1 for a compression along one direction
    such as u = u(y) e_y, up to sqrt 2 for a uniform one), and rms(div u) times the step the time-step bounds allow now, the
    volume change per step it makes (``div_strain``). Both are NaN when no fluid particle lies that far from the walls.

    An incompressible flow keeps div_share small (measured at the end of runs: 0.02 for the Taylor-Green vortex at 50
    across, 0.07 for Hysing TC1 at 1/40, 0.02 for a lid-driven cavity). Near 1 the projection is not holding the flow
    incompressible: layers of fluid moving up and down as wholes, as in the stably stratified layers of
    docs/limits.md. health.RunHealth.check_compressive warns on it. (The neighbours and the number density are at
    the current positions: the frame_fields f were made after a refresh, and a call without f refreshes here.)"""
    sch = sim.scheme
    if f is None:
        sch.refresh()
    s, nf, nl = sch.state, sch.state.fluid_count, sch.neighbors
    grad = wp.zeros(nf, dtype=wp.mat22, device=sim.device)  # the difference-form grad u over fluid neighbours (the PPE source's)
    wp.launch(compute_velocity_gradient, dim=nf, inputs=[s.x, s.v, sch.theta, s.tag, nl.start, nl.nbr, sch.params],
              outputs=[grad], device=sim.device)
    x = s.x.numpy()[:nf]
    d = sim.case.domain
    keep = np.ones(nf, bool)
    reach = 3.0 * sim.case.h
    for k in range(2):
        if not d.periodic[k]:
            keep &= (x[:, k] > d.lower[k] + reach) & (x[:, k] < d.upper[k] - reach)
    keep &= sch.near.numpy() == 0  # and from a free surface, which truncates the support as a wall would
    g = grad.numpy()[keep].astype(np.float64)
    dv, g2 = g[:, 0, 0] + g[:, 1, 1], (g ** 2).sum(axis=(1, 2))
    if not len(dv):
        out = {"div_share": float("nan"), "div_strain": float("nan")}
    else:
        rms_div, rms_grad = np.sqrt(np.mean(dv ** 2)), np.sqrt(np.mean(g2))
        limits = sim.limits.limits(sim.u_max)  # the step's bound, not the last step landed on the output time
        dt = min(limits.values()) if limits else (sim.last_report.dt if sim.last_report is not None else 0.0)
        out = {"div_share": float(rms_div / rms_grad) if rms_grad > 0 else 0.0, "div_strain": float(rms_div * dt)}
    sim.last_compressive = ((sim.steps, sim.t), out)  # health.RunHealth.check_compressive reuses it at the same output
    return out


def net_flux(sim, f) -> dict[str, float]:
    """The fluid's volume-averaged velocity sum_a V_a u_a / sum_a V_a [m/s] (V_a = m_a / rho0 of its phase).

    In a box closed by walls in a direction an incompressible flow has none (the volume flux through any horizontal
    line is zero), so its value there is an error of the discretisation (docs/limits.md): the PPE's
    difference-form divergence does not sum to a boundary flux. The bubble-volume average v_c carries it.
    """
    fl = f["tag"] == 0
    ph = f["phase"][fl]
    rho0 = np.array([p.rho0 for p in sim.case.phases])[ph]
    vol = sim.scheme.host_mass[fl] / rho0
    mean = (vol[:, None] * f["v"][fl]).sum(axis=0) / vol.sum()
    return {"flux_x": float(mean[0]), "flux_y": float(mean[1])}


def velocity_error(sim, f) -> dict[str, float]:
    """The fluid velocity against the case's exact_velocity at the particles' positions and time [m/s].

    velocity_l1: mean over the fluid particles of |u - u_exact| (the vector difference); velocity_linf: its largest
    value; exact_speed_max: the largest |u_exact| there, to scale them (an error relative to the flow's speed).
    """
    fl = f["tag"] == 0
    x = f["x"][fl]
    ex = sim.exact_velocity
    u = np.stack([e(x=x[:, 0], y=x[:, 1], t=sim.t) for e in ex], axis=1)
    bad = ~np.isfinite(u)
    if np.any(bad):  # a bad reference stops the run (exit 3, logged) rather than writing inf into metrics.csv
        k, j = np.argwhere(bad)[0]
        raise SimulationError(f"exact_velocity[{j}]: not finite at x = {x[k, 0]:g}, y = {x[k, 1]:g} m, t = {sim.t:g} s")
    err = np.linalg.norm(f["v"][fl] - u, axis=1)
    return {"velocity_l1": float(err.mean()), "velocity_linf": float(err.max()),
            "exact_speed_max": float(np.linalg.norm(u, axis=1).max())}


def pressure_jump(sim, f) -> dict[str, float]:
    """The pressure jump across the bubble phase's interface (``_light_phase``) and Laplace's value for it [Pa].

    pressure_jump: the mean pressure of the phase's particles with no particle of another phase within the kernel's
    support (their smoothed colour is their phase's own), minus the mean pressure of the other phases' particles with no
    particle of the measured phase within it; laplace_jump: sigma / R, R = sqrt(A / pi) the radius of the phase's area A
    (a 2D drop or bubble at rest). A scene with gravity adds its hydrostatic differences to the first."""
    k, sel, vol = _light_phase_volumes(sim, f)
    heavy = int(np.argmax([ph.rho0 for ph in sim.case.phases]))
    fl = f["tag"] == 0
    own = np.where(f["phase"] == heavy, 1.0, 0.0)  # each particle's phase's own smoothed colour
    pure = fl & (np.abs(f["color"] - own) < 1e-6)
    inside, outside = pure & (f["phase"] == k), pure & fl & (f["phase"] != k)
    jump = float(f["p"][inside].mean() - f["p"][outside].mean()) if inside.any() and outside.any() else float("nan")
    return {"pressure_jump": jump, "laplace_jump": sim.case.sigma / float(np.sqrt(vol.sum() / np.pi))}


def free_surface(sim, f) -> dict[str, float]:
    """The free surface: the height of the highest fluid particle within 2 dx of the box's left and right sides
    (surface_left, surface_right [m]: a standing wave's elevation at the walls), the spread of the surface particles'
    heights (surface_spread: max - min over those more than 3h from the side walls [m], 0 for a flat surface at rest) and
    the number of surface particles."""
    fl = f["tag"] == 0
    x = f["x"][fl]
    lo, hi, dx = sim.case.domain.lower, sim.case.domain.upper, sim.case.dx
    surf = f["surface"][fl] != 0 if "surface" in f else np.zeros(len(x), bool)
    left, right = x[:, 0] < lo[0] + 2.0 * dx, x[:, 0] > hi[0] - 2.0 * dx
    away = surf & (x[:, 0] > lo[0] + 3.0 * sim.case.h) & (x[:, 0] < hi[0] - 3.0 * sim.case.h)
    return {"surface_left": float(x[left, 1].max()) if left.any() else float("nan"),
            "surface_right": float(x[right, 1].max()) if right.any() else float("nan"),
            "surface_spread": float(np.ptp(x[away, 1])) if away.any() else float("nan"), "surface_particles": float(surf.sum())}


def front(sim, f) -> dict[str, float]:
    """A dam break's surge front: how far the densest phase reaches along the floor, the largest x + dx / 2 of its
    particles within 2 dx of the floor (front_x [m]: the column's width at the start)."""
    heavy = int(np.argmax([ph.rho0 for ph in sim.case.phases]))
    sel = (f["tag"] == 0) & (f["phase"] == heavy)
    x = f["x"][sel]
    low = x[:, 1] < sim.case.domain.lower[1] + 2.0 * sim.case.dx
    return {"front_x": float(x[low, 0].max() + 0.5 * sim.case.dx) if low.any() else float("nan")}


def hydrostatic(sim, f) -> dict[str, float]:
    """A tank at rest: the mean pressure of the fluid particles within 2 dx of the floor against rho0 |g| (H - y), H the
    water level (the highest fluid particle + dx / 2), as p_bottom_err (relative, signed); the densest phase."""
    heavy = int(np.argmax([ph.rho0 for ph in sim.case.phases]))
    sel = (f["tag"] == 0) & (f["phase"] == heavy)
    x, p = f["x"][sel], f["p"][sel]
    level = float(x[:, 1].max()) + 0.5 * sim.case.dx
    low = x[:, 1] < sim.case.domain.lower[1] + 2.0 * sim.case.dx
    exact = sim.case.phases[heavy].rho0 * abs(sim.case.gravity[1]) * (level - x[low, 1])
    return {"p_bottom_err": float(p[low].mean() / exact.mean() - 1.0) if low.any() else float("nan")}


REGISTRY = {
    "hydrostatic": hydrostatic,
    "free_surface": free_surface,
    "front": front,
    "pressure_jump": pressure_jump,
    "bubble": bubble,
    "y_tip": y_tip,
    "deformation": deformation,
    "disorder": disorder,
    "compressive": compressive,
    "net_flux": net_flux,
    "kinetic_energy": kinetic_energy,
    "v_max": v_max,
    "couette_linf": couette_linf,
    "velocity_error": velocity_error,
}


def evaluate(sim, names, f: dict | None = None) -> dict[str, float]:
    """The metrics named, from the frame fields f of this output (Simulation.frame_fields; made here when None)."""
    f = sim.frame_fields() if f is None else f
    out: dict[str, float] = {}
    for name in names:
        fn = REGISTRY.get(name)
        if fn is not None:
            out.update(fn(sim, f))
    return out
