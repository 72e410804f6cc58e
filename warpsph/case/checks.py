"""Range and consistency checks of a typed case, one small function per table; CaseError names the first bad key.

``validate`` also resolves the defaults that depend on the scene (solver.density_relaxation), so that resolved.toml
names the value that ran.
"""

from __future__ import annotations

import dataclasses
import math
import typing

from ..errors import CaseError
from .expression import Expression
from .schema import FILL_SHAPES, METRICS, PPE_BACKENDS, WALL_SIDES, WALL_TYPES, Case, Fill, free_surface

# Forward-Euler stability of the viscous update u* = u + dt nu L u (Eqs. 12-13) needs dt nu lambda_max <= 2, lambda_max the
# largest eigenvalue of Morris' Laplacian: on a square lattice lambda_max h^2 = 3.84-3.87 for h = 0.9 ... 2 dx
# (tests/test_kernels.py recomputes it), i.e. nu dt / h^2 <= 0.517.
VISC_STABLE = 0.5
MAX_SITES = 5e7  # lattice sites a case may ask for: a mistyped dx is refused before any array is allocated
# solver.density_relaxation by default: this alpha where the scene has a surface tension or a free surface, 0 (the seed's
# divergence-only PPE) elsewhere. With the CSF a closed box's fluid acquires a net volume flux that the term slows
# (docs/limits.md); in a dam break at L/dx = 25 the water's volume away from the surface grew 6.3 % by the impact without
# it, under 3 % with it, and the front moved by 0.5 % at most.
DENSITY_RELAX_DEFAULT = 0.01


def _fail(path: str, reason: str) -> typing.NoReturn:
    raise CaseError(f"{path}: {reason}")


def _positive(path: str, v: float | None) -> None:
    if v is not None and not (v > 0 and math.isfinite(v)):
        _fail(path, f"must be a positive finite number, got {v!r}")


def _non_negative(path: str, v: float | None) -> None:
    if v is not None and not (v >= 0 and math.isfinite(v)):
        _fail(path, f"must be a non-negative finite number, got {v!r}")


def _finite_vec(path: str, v: tuple[float, ...]) -> None:
    if not all(math.isfinite(c) for c in v):
        _fail(path, f"must be finite, got {list(v)}")


def velocity_expressions(path: str, texts: tuple[str, str], variables: tuple[str, ...]) -> tuple[Expression, Expression]:
    """The two components of a velocity field given in a case (numbers or expressions), parsed; CaseError names the bad one."""
    out = []
    for j, text in enumerate(texts):
        try:
            out.append(Expression(text, variables))
        except ValueError as err:
            _fail(f"{path}[{j}]", str(err))
    return out[0], out[1]


def _check_expressions(path: str, texts: tuple[str, str], variables: tuple[str, ...]) -> None:
    for j, ex in enumerate(velocity_expressions(path, texts, variables)):
        try:
            ex(**{v: 0.0 for v in variables})  # anything numpy refuses shows here, not in the run
        except (TypeError, ValueError, ArithmeticError) as err:
            _fail(f"{path}[{j}]", f"cannot be evaluated ({err})")


def check_domain(case: Case) -> None:
    d = case.domain
    _finite_vec("domain.lower", d.lower)
    _finite_vec("domain.upper", d.upper)
    size = (d.upper[0] - d.lower[0], d.upper[1] - d.lower[1])
    if size[0] <= 0 or size[1] <= 0:
        _fail("domain.upper", "must be above and to the right of domain.lower")
    _positive("dx", case.dx)
    if case.dx >= min(size):
        _fail("dx", f"must be smaller than the domain ({min(size):g} m), got {case.dx:g}")
    sites = (size[0] / case.dx) * (size[1] / case.dx)
    if not sites <= MAX_SITES:
        _fail("dx", f"{case.dx:g} m gives {sites:.3g} lattice sites in the {size[0]:g} x {size[1]:g} m box, above {MAX_SITES:.0e}: "
                    "more than one device holds (benchmarks/RESULTS.md)")


def check_support(case: Case) -> None:
    """The box against the kernel's support 3h (after check_solver, which checks h_factor)."""
    d = case.domain
    size = (d.upper[0] - d.lower[0], d.upper[1] - d.lower[1])
    radius = 3.0 * case.h
    for axis, name in ((0, "x"), (1, "y")):
        if d.periodic[axis] and size[axis] <= 2.0 * radius:
            _fail("domain.periodic", f"periodic length in {name} ({size[axis]:g} m) must exceed twice the kernel support 3h "
                                     f"({2 * radius:g} m)")
        if not d.periodic[axis] and size[axis] < 2.0 * radius:
            # every particle would feel both walls: no interior, and the kernel sums are the walls'
            _fail("dx", f"{size[axis] / case.dx:.3g} particles across the box in {name}; with walls there the box needs at "
                        f"least twice the kernel support 3h ({2 * radius:g} m), i.e. dx <= {size[axis] / (6.0 * case.h / case.dx):g} m")


def check_start(case: Case) -> None:
    _positive("t_end", case.t_end)
    if not 0.0 <= case.jitter <= 0.25:
        _fail("jitter", f"must lie in [0, 0.25] (a fraction of dx), got {case.jitter:g}")
    if case.seed < 0:
        _fail("seed", f"must be >= 0, got {case.seed}")
    _finite_vec("gravity", case.gravity)
    _non_negative("nu", case.nu)
    if case.exact_velocity is not None:
        _check_expressions("exact_velocity", case.exact_velocity, ("x", "y", "t"))


def check_solver(case: Case) -> None:
    s = case.solver
    for key in ("h_factor", "cfl", "visc", "force", "capillary", "dt_min", "ppe_tol"):
        _positive(f"solver.{key}", getattr(s, key))
    if s.dt_max != math.inf:
        _positive("solver.dt_max", s.dt_max)
    if s.dt_min >= s.dt_max:
        _fail("solver.dt_min", f"{s.dt_min:g} s is not below solver.dt_max = {s.dt_max:g} s (a step below dt_min stops the run)")
    if s.visc > VISC_STABLE:
        _fail("solver.visc", f"{s.visc:g} is above {VISC_STABLE:g}, the explicit viscous update's stability limit "
              "(nu dt / h^2 <= 0.517 for the quintic kernel; docs/limits.md)")
    if not 0.5 <= s.h_factor <= 2.0:
        _fail("solver.h_factor", f"must lie in [0.5, 2] (h relative to dx), got {s.h_factor:g}")
    if s.density_relaxation is not None and not 0.0 <= s.density_relaxation <= 1.0:
        _fail("solver.density_relaxation", "must lie in [0, 1] (the fraction of the number-density error the PPE removes "
                                           f"per step of the default coefficients' size), got {s.density_relaxation:g}")
    if s.ppe_tol >= 1.0:
        _fail("solver.ppe_tol", f"must be below 1, got {s.ppe_tol:g}")
    if s.ppe_maxiter < 1:
        _fail("solver.ppe_maxiter", f"must be >= 1, got {s.ppe_maxiter}")
    if s.ppe_backend not in PPE_BACKENDS:
        _fail("solver.ppe_backend", f'must be "auto", "host" or "device", got {s.ppe_backend!r}')


def check_walls(case: Case) -> None:
    for side, wall in case.walls.items():
        if side not in WALL_SIDES:
            _fail(f"walls.{side}", f"unknown side; use one of {', '.join(WALL_SIDES)}")
        axis = 0 if side in ("left", "right") else 1
        if case.domain.periodic[axis]:
            _fail(f"walls.{side}", "the domain is periodic in this direction, so it has no wall")
        if wall.type not in WALL_TYPES:
            _fail(f"walls.{side}.type", f"must be one of {', '.join(WALL_TYPES)}, got {wall.type!r}")
        _finite_vec(f"walls.{side}.velocity", wall.velocity)
        if wall.velocity[axis] != 0.0:
            _fail(f"walls.{side}.velocity", "walls move only tangentially; the normal component must be 0")
        if wall.type == "free-slip" and any(c != 0.0 for c in wall.velocity):
            _fail(f"walls.{side}.velocity", "a free-slip wall exerts no tangential stress, so its tangential velocity would "
                                            "do nothing; make it no-slip to drive the flow")


def check_fill(path: str, fill: Fill, case: Case, in_union: bool = False) -> None:
    shapes = [n for n in FILL_SHAPES if getattr(fill, n) is not None] + ["remaining"] * fill.remaining + ["union"] * bool(fill.union)
    if in_union and (fill.remaining or fill.union):
        _fail(path, 'a list of fills holds shapes only (circle, ellipse, box, sine), not "remaining" or another list')
    if len(shapes) != 1:
        _fail(path, f'give exactly one of "remaining", circle, ellipse, box, sine or a list of them (got {len(shapes)})')
    for k, part in enumerate(fill.union):
        check_fill(f"{path}[{k}]", part, case, in_union=True)
    lo, hi = case.domain.lower, case.domain.upper

    def inside(path_c: str, c: tuple[float, float]) -> None:
        _finite_vec(path_c, c)
        if not (lo[0] <= c[0] <= hi[0] and lo[1] <= c[1] <= hi[1]):
            _fail(path_c, "must lie inside the domain")

    if fill.circle is not None:
        inside(f"{path}.circle.center", fill.circle.center)
        _positive(f"{path}.circle.radius", fill.circle.radius)
    if fill.ellipse is not None:
        _finite_vec(f"{path}.ellipse.semi_axes", fill.ellipse.semi_axes)
        if min(fill.ellipse.semi_axes) <= 0.0:
            _fail(f"{path}.ellipse.semi_axes", f"must be positive, got {list(fill.ellipse.semi_axes)}")
        inside(f"{path}.ellipse.center", fill.ellipse.center)
    if fill.box is not None:
        b = fill.box
        if not (b.upper[0] > b.lower[0] and b.upper[1] > b.lower[1]):
            _fail(f"{path}.box.upper", "must be above and to the right of box.lower")
        if b.upper[0] < lo[0] or b.lower[0] > hi[0] or b.upper[1] < lo[1] or b.lower[1] > hi[1]:
            _fail(f"{path}.box", "lies outside the domain")
    if fill.sine is not None:
        sn = fill.sine
        _positive(f"{path}.sine.wavelength", sn.wavelength)
        if sn.side not in ("below", "above"):
            _fail(f"{path}.sine.side", f'must be "below" or "above", got {sn.side!r}')
        if not (lo[1] < sn.y0 < hi[1]):
            _fail(f"{path}.sine.y0", "must lie inside the domain")


def check_phases(case: Case) -> None:
    if not case.phases:
        _fail("phase", "at least one [[phase]] is needed")
    names = set()
    for k, ph in enumerate(case.phases):
        p = f"phase[{k}]"
        if ph.name in names:
            _fail(f"{p}.name", f"phase names must be unique; {ph.name!r} repeats")
        names.add(ph.name)
        _positive(f"{p}.rho0", ph.rho0)
        _non_negative(f"{p}.mu", ph.mu)
        if ph.mu is not None and case.nu is not None:
            _fail(f"{p}.mu", "give either the top-level nu or a per-phase mu, not both")
        if ph.mu is None and case.nu is None:
            _fail(f"{p}.mu", "required: give the phase a mu, or the case a top-level nu")
        check_fill(f"{p}.fill", ph.fill, case)
        _check_expressions(f"{p}.velocity", ph.velocity, ("x", "y"))
    if sum(ph.fill.remaining for ph in case.phases) > 1:
        _fail("phase", 'only one phase may fill "remaining"')


def check_surface_tension(case: Case) -> None:
    if case.surface_tension is None:
        return
    _non_negative("surface_tension.sigma", case.surface_tension.sigma)
    if case.sigma > 0 and free_surface(case):
        # the curvature of a free surface's one row of particles, by the divergence of its normals or fits along the row,
        # scattered by more than 1/R on a lattice-built drop, more under refinement
        _fail("surface_tension", "is not supported on a free surface; model the outer fluid as a phase that fills "
                                 "\"remaining\"")
    if case.sigma > 0 and len(case.phases) < 2:
        _fail("surface_tension", "needs an interface: two phases")
    if case.sigma > 0 and len(case.phases) > 2:
        # the colour function is 1 in the heaviest phase and 0 elsewhere: an interface between two other phases would
        # carry no tension
        _fail("surface_tension", f"supports two phases, got {len(case.phases)}: one sigma and one colour function "
                                 "(the heaviest phase against the rest) cannot give every interface its tension")


def check_shifting(case: Case) -> None:
    _non_negative("shifting.coefficient", case.shifting.coefficient)


def check_output(case: Case) -> None:
    o = case.output
    if o.png and not o.vtk:
        _fail("output.png", "the images are rendered from the VTK frames: set output.vtk = true too")
    _positive("output.every", o.every)
    _positive("output.checkpoint_every", o.checkpoint_every)
    _positive("output.progress_every", o.progress_every)


def check_metrics(case: Case) -> None:
    for k, m in enumerate(case.metrics):
        if m not in METRICS:
            _fail(f"metrics[{k}]", f"unknown metric {m!r}; use one of {', '.join(METRICS)}")
    d = case.domain
    if "couette_linf" in case.metrics:
        bottom, top = case.wall("bottom"), case.wall("top")
        if not d.periodic[0] or bottom is None or top is None:
            _fail("metrics", "couette_linf needs a domain periodic in x with bottom and top walls")
        if top.velocity[0] == 0.0 or bottom.velocity[0] != -top.velocity[0]:
            _fail("metrics", "couette_linf scores the start-up flow between walls moving at -V (bottom) and +V (top) along x, "
                             f"V != 0; the walls move at {bottom.velocity[0]:g} and {top.velocity[0]:g} m/s")
    if "velocity_error" in case.metrics and case.exact_velocity is None:
        _fail("metrics", "velocity_error needs the case's exact_velocity (expressions of x, y and t)")
    two = ("bubble", "pressure_jump") if free_surface(case) else ("bubble", "y_tip", "deformation", "pressure_jump")
    if any(m in case.metrics for m in two) and len(case.phases) < 2:
        _fail("metrics", f"{', '.join(two)} need two phases: they measure the lightest phase against the others"
                         + ("" if free_surface(case) else " (under a free surface y_tip and deformation measure the one phase)"))
    if case.metrics_phase is not None and case.metrics_phase not in [ph.name for ph in case.phases]:
        _fail("metrics_phase", f"no phase named {case.metrics_phase!r} (phases: {', '.join(ph.name for ph in case.phases)})")


CHECKS = (check_domain, check_start, check_solver, check_support, check_walls, check_phases, check_surface_tension, check_shifting,
          check_output, check_metrics)


def validate(case: Case) -> Case:
    """Check every table of a case and resolve its scene-dependent defaults; CaseError names the first bad key."""
    for check in CHECKS:
        check(case)
    if case.solver.density_relaxation is None:
        alpha = DENSITY_RELAX_DEFAULT if case.sigma > 0 or free_surface(case) else 0.0
        case = dataclasses.replace(case, solver=dataclasses.replace(case.solver, density_relaxation=alpha))
    return case
