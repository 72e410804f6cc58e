"""Initial particles for a case: lattice fills per phase and wall layers.

Fluid sites sit on a square lattice at lower + (i + 1/2) * spacing; along each axis the spacing is
L / round(L / dx), so the lattice fits the box exactly (and periodic seams have no gap). Each site
belongs to the last listed phase whose shape contains it, else to the phase that fills
"remaining"; without one, the sites no shape claims stay empty (the scene has a free surface). Wall particles fill ceil(3h / dx) layers outside every non-periodic side (corner
squares included when two walls meet); a corner particle takes the bottom/top wall's type and
velocity and the diagonal normal of its corner.
"""

from __future__ import annotations

import logging
import math

import numpy as np

from ..errors import CaseError
from ..sph.state import Tag
from .checks import velocity_expressions
from .schema import Case, Fill

log = logging.getLogger("warpsph")


def lattice(case: Case) -> tuple[np.ndarray, np.ndarray, tuple[float, float]]:
    lo = np.array(case.domain.lower, float)
    hi = np.array(case.domain.upper, float)
    counts = np.maximum(1, np.rint((hi - lo) / case.dx).astype(int))
    spacing = (hi - lo) / counts
    for k, axis in enumerate("xy"):
        if abs(spacing[k] - case.dx) > 1e-6 * case.dx:
            log.warning("dx = %g m does not divide the box along %s (%g m): the lattice there is %d sites %.6g m apart, while h "
                        "is taken from dx; a dx of (box side) / n avoids the mismatch", case.dx,
                        axis, hi[k] - lo[k], counts[k], spacing[k])
    gx = lo[0] + (np.arange(counts[0]) + 0.5) * spacing[0]
    gy = lo[1] + (np.arange(counts[1]) + 0.5) * spacing[1]
    X, Y = np.meshgrid(gx, gy, indexing="xy")
    return X.ravel(), Y.ravel(), (float(spacing[0]), float(spacing[1]))


def fill_mask(fill: Fill, x: np.ndarray, y: np.ndarray, cell: float, domain) -> np.ndarray:
    """Lattice sites (x, y) of a fill shape (or union of shapes); cell is the lattice cell area [m^2], domain the case's box."""
    if fill.union:
        mask = np.zeros_like(x, dtype=bool)
        for part in fill.union:
            mask |= fill_mask(part, x, y, cell, domain)
        return mask
    if fill.circle is not None:
        c = fill.circle
        return disc_sites(c.center, c.radius, x, y, cell, domain.lower, domain.upper)
    if fill.ellipse is not None:
        e = fill.ellipse
        return ((x - e.center[0]) / e.semi_axes[0]) ** 2 + ((y - e.center[1]) / e.semi_axes[1]) ** 2 < 1.0
    if fill.box is not None:
        b = fill.box
        return (x >= b.lower[0]) & (x < b.upper[0]) & (y >= b.lower[1]) & (y < b.upper[1])
    if fill.sine is not None:
        s = fill.sine
        yi = s.y0 + s.amplitude * np.sin(2.0 * math.pi * x / s.wavelength)
        return y < yi if s.side == "below" else y >= yi
    return np.zeros_like(x, dtype=bool)


def disc_sites(center, radius: float, x: np.ndarray, y: np.ndarray, cell: float, lower, upper) -> np.ndarray:
    """Lattice sites of a disc: the whole shells of sites around the centre (sites at equal distance) whose
    total area (count x cell) is closest to pi r^2.

    Taking every site whose centre lies inside can miss the disc's area by a shell: Hysing's bubble (r = 0.25)
    gets 1,264 sites at dx = 1/80, +0.59 % in area, where the shells up to 19.91 dx hold 1,256 (-0.05 %);
    at 1/40 and 1/160 the inside test is already the closest (316, +0.59 %; 5,024, -0.05 %). Whole shells keep
    the disc's symmetry and centroid. A disc cut by the domain (lower/upper) keeps the inside test.
    """
    dist = np.hypot(x - center[0], y - center[1])
    inside = dist < radius
    if not (center[0] - radius >= lower[0] and center[0] + radius <= upper[0]
            and center[1] - radius >= lower[1] and center[1] + radius <= upper[1]):
        return inside
    level = np.round(dist / math.sqrt(cell), 9)  # shells: equal distance to a billionth of the spacing
    shells, counts = np.unique(level, return_counts=True)
    miss = np.abs(np.cumsum(counts) * cell - math.pi * radius**2)
    k = int(np.argmin(miss))
    if miss[k] >= abs(inside.sum() * cell - math.pi * radius**2):
        return inside
    return level <= shells[k]


def wall_layers(case: Case) -> int:
    return int(math.ceil(3.0 * case.h / case.dx - 1e-9))


def build_particles(case: Case) -> tuple[dict[str, np.ndarray], int]:
    """Host arrays of every field (fluid first, then walls) and the fluid count."""
    x, y, (sx, sy) = lattice(case)
    phase = np.full(x.shape, -1, dtype=np.int32)
    for k, ph in enumerate(case.phases):
        if not ph.fill.remaining:
            phase[fill_mask(ph.fill, x, y, sx * sy, case.domain)] = k
    rem = [k for k, ph in enumerate(case.phases) if ph.fill.remaining]
    if rem:
        phase[phase < 0] = rem[0]
    claimed = phase >= 0  # without a phase filling "remaining" the rest of the box is empty: a free surface
    x, y, phase = x[claimed], y[claimed], phase[claimed]
    for k, ph in enumerate(case.phases):
        if not np.any(phase == k):
            raise CaseError(f"phase[{k}].fill: covers no lattice site at dx = {case.dx:g}")
    cell = sx * sy
    rho0 = np.array([ph.rho0 for ph in case.phases])
    pos = np.stack([x, y], axis=1)
    if case.jitter > 0.0:  # after the fills, so the phases hold the same sites (and masses) as without it
        # sites sit half a spacing (>= 0.375 dx) inside the box and jitter <= 0.25 dx: no particle leaves it
        pos += jitter_offsets(len(pos), case.jitter, case.dx, case.seed)
    fluid = {
        "x": pos,
        "phase": phase,
        "m": rho0[phase] * cell,
        "rho": rho0[phase],
        "tag": np.full(x.shape, int(Tag.FLUID), np.int32),
        "n_wall": np.zeros((len(x), 2)),
        "d_wall": np.zeros(len(x)),
        "corner": np.zeros(len(x), np.int32),
        "v_wall": np.zeros((len(x), 2)),
    }
    walls = _walls(case, (sx, sy))
    nf = len(x)
    out = {}
    for key in fluid:
        out[key] = np.concatenate([fluid[key], walls[key]]) if len(walls["x"]) else fluid[key]
    n = len(out["x"])
    out["v"] = np.zeros((n, 2))
    out["v"][:nf] = initial_velocity(case, fluid["x"], phase)
    out["p"] = np.zeros(n)
    return out, nf


def jitter_offsets(n: int, fraction: float, dx: float, seed: int) -> np.ndarray:
    """(n, 2) displacements fraction * dx * U(-1, 1) in x and y from numpy's default_rng(seed): the case's ``jitter`` and
    the start of a round-off ensemble member (Simulation.jitter)."""
    return fraction * dx * np.random.default_rng(seed).uniform(-1.0, 1.0, (n, 2))


def initial_velocity(case: Case, pos: np.ndarray, phase: np.ndarray) -> np.ndarray:
    """Each phase's ``velocity`` (numbers or expressions of x, y) at its particles; CaseError where it is not finite."""
    v = np.zeros((len(pos), 2))
    for k, ph in enumerate(case.phases):
        sel = phase == k
        for j, ex in enumerate(velocity_expressions(f"phase[{k}].velocity", ph.velocity, ("x", "y"))):
            val = ex(x=pos[sel, 0], y=pos[sel, 1])
            bad = ~np.isfinite(val)
            if np.any(bad):
                at = pos[sel][np.argmax(bad)]
                raise CaseError(f"phase[{k}].velocity[{j}]: not finite at x = {at[0]:g}, y = {at[1]:g} m")
            v[sel, j] = val
    return v


def _walls(case: Case, spacing: tuple[float, float]) -> dict[str, np.ndarray]:
    lo, hi = case.domain.lower, case.domain.upper
    sx, sy = spacing
    nl = wall_layers(case)
    nx = int(round((hi[0] - lo[0]) / sx))
    ny = int(round((hi[1] - lo[1]) / sy))
    rows: dict[str, list] = {"x": [], "n_wall": [], "d_wall": [], "v_wall": [], "tag": [], "corner": []}

    def tag_of(side):
        w = case.wall(side)
        return int(Tag.NOSLIP_WALL if w.type == "no-slip" else Tag.FREESLIP_WALL)

    def add(px, py, normal, dist, side):
        w = case.wall(side)
        k = len(px)
        rows["x"].append(np.stack([px, py], 1))
        rows["n_wall"].append(np.tile(normal, (k, 1)))
        rows["d_wall"].append(dist)
        rows["v_wall"].append(np.tile(w.velocity, (k, 1)))
        rows["tag"].append(np.full(k, tag_of(side), np.int32))
        rows["corner"].append(np.zeros(k, np.int32))

    ix = np.arange(nx)
    iy = np.arange(ny)
    layers = np.arange(nl)
    for side in ("bottom", "top"):
        if case.wall(side) is None:
            continue
        L, I = np.meshgrid(layers, ix, indexing="ij")
        d = (L.ravel() + 0.5) * sy
        px = lo[0] + (I.ravel() + 0.5) * sx
        py = lo[1] - d if side == "bottom" else hi[1] + d
        add(px, py, np.array([0.0, 1.0 if side == "bottom" else -1.0]), d, side)
    for side in ("left", "right"):
        if case.wall(side) is None:
            continue
        L, J = np.meshgrid(layers, iy, indexing="ij")
        d = (L.ravel() + 0.5) * sx
        py = lo[1] + (J.ravel() + 0.5) * sy
        px = lo[0] - d if side == "left" else hi[0] + d
        add(px, py, np.array([1.0 if side == "left" else -1.0, 0.0]), d, side)
    # corners where two walls meet
    for vside in ("bottom", "top"):
        for hside in ("left", "right"):
            if case.wall(vside) is None or case.wall(hside) is None:
                continue
            cx = lo[0] if hside == "left" else hi[0]
            cy = lo[1] if vside == "bottom" else hi[1]
            ex = -1.0 if hside == "left" else 1.0
            ey = -1.0 if vside == "bottom" else 1.0
            A, B = np.meshgrid(layers, layers, indexing="ij")
            px = cx + ex * (A.ravel() + 0.5) * sx
            py = cy + ey * (B.ravel() + 0.5) * sy
            off = np.stack([px - cx, py - cy], 1)
            d = np.linalg.norm(off, axis=1)
            normal = -off / d[:, None]
            k = len(px)
            w = case.wall(vside)
            rows["x"].append(np.stack([px, py], 1))
            rows["n_wall"].append(normal)
            rows["d_wall"].append(d)
            rows["v_wall"].append(np.tile(w.velocity, (k, 1)))
            rows["tag"].append(np.full(k, tag_of(vside), np.int32))
            rows["corner"].append(np.ones(k, np.int32))
    if not rows["x"]:
        return {"x": np.zeros((0, 2)), "n_wall": np.zeros((0, 2)), "d_wall": np.zeros(0), "v_wall": np.zeros((0, 2)), "corner": np.zeros(0, np.int32),
                "tag": np.zeros(0, np.int32), "phase": np.zeros(0, np.int32), "m": np.zeros(0), "rho": np.zeros(0)}
    out = {k: np.concatenate(v) for k, v in rows.items()}
    n = len(out["x"])
    out["phase"] = np.full(n, -1, np.int32)
    out["m"] = np.zeros(n)
    out["rho"] = np.zeros(n)
    return out
