"""Case files: TOML -> frozen dataclasses, every key typed and checked.

A case file states only what its scene has; every default lives in the dataclasses below, with a
one-line comment each. Unknown keys are errors that name their dotted path (``output.evry``).
Command-line overrides (``--set solver.ppe_tol=1e-8``) go through the same typed loader.

Units are SI throughout: lengths [m], times [s], densities [kg/m^3], dynamic viscosities [Pa s],
kinematic viscosities [m^2/s], surface tension [N/m].
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
import types
import typing
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

from .expression import Expression

__all__ = [
    "CaseError",
    "Case",
    "Domain",
    "Wall",
    "Phase",
    "Fill",
    "Solver",
    "Output",
    "SurfaceTension",
    "Shifting",
    "load_case",
    "case_from_dict",
    "case_to_dict",
    "parse_override",
    "WALL_SIDES",
    "METRICS",
]


class CaseError(ValueError):
    """A case file or override is invalid; the message is one line naming the key and the reason."""


WALL_SIDES = ("bottom", "top", "left", "right")
WALL_TYPES = ("no-slip", "free-slip")
METRICS = ("kinetic_energy", "v_max", "couette_linf", "bubble", "y_tip", "deformation", "disorder", "net_flux",
           "velocity_error", "compressive")
PRESSURE_GAUGES = ("mean",)
PPE_SOLVERS = ("rs", "sa")
REPROJECTIONS = ("rate", "rate_at_predicted", "step")


# ------------------------------------------------------------------------------------------------
# dataclasses (defaults live here)
# ------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Domain:
    """Axis-aligned box of fluid; walls sit outside it."""

    lower: tuple[float, float] = (0.0, 0.0)  # lower-left corner [m]
    upper: tuple[float, float] = (1.0, 1.0)  # upper-right corner [m]
    periodic: tuple[bool, bool] = (False, False)  # periodic in x, in y


@dataclass(frozen=True)
class Wall:
    """One side of the box."""

    type: str = "no-slip"  # "no-slip" (Morris 1997 extrapolated velocity) or "free-slip"
    velocity: tuple[float, float] = (0.0, 0.0)  # tangential wall velocity [m/s]; normal part must be 0


@dataclass(frozen=True)
class Circle:
    center: tuple[float, float]  # [m]
    radius: float  # [m]


@dataclass(frozen=True)
class Ellipse:
    """Axis-aligned ellipse ((x - cx) / a)^2 + ((y - cy) / b)^2 < 1."""

    center: tuple[float, float]  # [m]
    semi_axes: tuple[float, float]  # a along x, b along y [m]


@dataclass(frozen=True)
class Box:
    lower: tuple[float, float]  # [m]
    upper: tuple[float, float]  # [m]


@dataclass(frozen=True)
class SineLayer:
    """Fluid below (or above) y = y0 + amplitude * sin(2 pi x / wavelength)."""

    y0: float  # mean interface height [m]
    amplitude: float = 0.0  # [m]
    wavelength: float = 1.0  # [m]
    side: str = "below"  # "below" or "above" the interface


@dataclass(frozen=True)
class Fill:
    """Where a phase sits at t = 0. Exactly one of the shapes, or ``remaining``, or a union of shapes.

    In a case file a list of shape tables is their union: ``fill = [{ circle = {...} }, { ellipse = {...} }]``.
    """

    remaining: bool = False  # every lattice site no other phase claims
    circle: Circle | None = None
    ellipse: Ellipse | None = None
    box: Box | None = None
    sine: SineLayer | None = None
    union: tuple["Fill", ...] = ()  # the sites of any of these shapes (each a one-shape Fill)


@dataclass(frozen=True)
class Phase:
    name: str = "fluid"  # unique label
    rho0: float = 1.0  # rest density [kg/m^3]
    mu: float | None = None  # dynamic viscosity [Pa s]; None: rho0 * Case.nu
    fill: Fill = Fill(remaining=True)  # initial region
    velocity: tuple[str, str] = ("0", "0")  # initial velocity [m/s]: numbers or expressions of x, y [m] (warpsph.expression)


@dataclass(frozen=True)
class SurfaceTension:
    """Morris (2000) CSF, seed Eqs. 18-31. Leave the table out and no CSF kernel runs."""

    sigma: float = 0.0  # surface tension coefficient [N/m]
    eps_normal: float = 0.01  # reliable-normal filter |n| > eps / h (seed Eq. 30)
    force: str = "auto"  # "balanced" (pair density as in grad p / rho), "mean" (1/rho_mean), "seed" (Eq. 31, 1/rho_a), or "auto" (CSF_AUTO)
    curvature: str = "particle"  # "particle" (Eq. 29 at the particle) or "interface" (carried to C~ = 1/2 along the normal)
    # particles whose normal fails Eq. 30 (the interface's fringe): "drop" (no force there, Morris 2000; it costs the
    # force the fringe's share of the colour gradient, 0.34 % at eps 0.01 and 4.2 % at 0.08, at every dx) or "extend"
    # (the force there too, with the reliable neighbours' mean curvature; Eq. 30 then filters the curvature's inputs only)
    fringe: str = "drop"


@dataclass(frozen=True)
class Shifting:
    """Particle shifting: Xu, Stansby & Laurence (2009), or Lind et al. (2012)'s Fickian form (shifting.form)."""

    enabled: bool = True  # turn off to see the projection method cluster particles
    form: str = "xu"  # "xu" (Xu 2009 Eq. 35) or "fickian" (Lind et al. 2012, dr = -D grad C, D = A h |u_i| dt)
    coefficient: float = 0.04  # "xu": C in dr = C * alpha * R (Xu 2009 Eq. 35; PySPH default 0.04)
    diffusion: float = 2.0  # "fickian": A in D = A h |u_i| dt (Skillen et al. 2013); 1.5 matches C = 0.04 on smooth gradients
    speed_floor: float = 0.0  # "fickian": D uses max(|u_i|, speed_floor * U_max); 0: the local |u_i|, 1: the global U_max
    interface_factor: float = 1.0  # fraction of the shift kept normal to a fluid-fluid interface (0: tangential only)
    conserve_centroid: bool = False  # subtract each phase's mean shift, so that shifting moves no phase's centroid


@dataclass(frozen=True)
class Solver:
    """Time stepping and the pressure Poisson equation."""

    h_factor: float = 1.0  # smoothing length h = h_factor * dx (support 3h)
    eta2_factor: float = 1e-4  # eta^2 = eta2_factor * h^2 in Eqs. 13, 15 (0.01 biases nu by ~1%: docs/validation.md)
    cfl: float = 0.25  # dt <= cfl * h / u_max
    visc: float = 0.125  # dt <= visc * h^2 / nu_max
    force: float = 0.25  # dt <= force * sqrt(h / |g|)
    capillary: float = 0.25  # dt <= capillary * sqrt(rho_mean h^3 / (2 pi sigma))
    dt_max: float = math.inf  # upper bound on dt [s]
    dt_min: float = 1e-12  # a step below this is a collapse and stops the run [s]
    void_stop: float = 0.4  # a fluid number density below this x the lattice's means a void: stops the run (0: never)
    viscous: str = "morris"  # Eq. 13 as Morris: u_ab (r.gradW), or "cleary": (u_ab.r) gradW with xi = 8 (central)
    # mean of mu over a pair in Eq. 13: "harmonic" (the seed's, 2 mu_a mu_b / (mu_a + mu_b)) or "arithmetic" ((mu_a + mu_b) / 2)
    viscosity_mean: str = "harmonic"
    viscous_transpose: bool = True  # add div(mu grad u^T) where phases' viscosities differ
    viscous_transpose_density: str = "pair"  # 1/rho of that term: "pair" (2/(rho_a+rho_b), as grad p) or "particle" (1/rho_a)
    # alpha of the PPE's density-invariance term (Asai et al. 2012; docs/method.md), 0: off; None (the default): DENSITY_RELAX_CSF
    # when the scene has a surface tension, else 0 (resolved when the case loads)
    density_relaxation: float | None = None
    # how that term acts (docs/method.md, "Density invariance"): "velocity" (in the PPE's source, so its correction stays in
    # u^{n+1}, Asai et al. 2012) or "position" (its own solve on the PPE's matrix; the particles are moved by
    # -dt^2 grad p_alpha / rho and the velocity is left alone; one more solve per step)
    density_relaxation_form: str = "velocity"
    # how the PPE treats u^n's divergence and its normal velocity at walls (docs/method.md, "Projection at a rate"):
    # "rate": the fraction dt / dt_ref of a step of the default coefficients' size dt_ref (all of it at the default
    # steps), so shorter steps do not re-project u^n more often per second, with u^n's divergence taken at r^n (its
    # change from r^n to r* is the flow's pressure source and is projected whole; since 2026-12-18, session 22);
    # "rate_at_predicted": the same share with u^n's divergence at r* (sessions 8-21: at dt < dt_ref it leaves a
    # divergence of (dt_ref - dt) times that source in the flow); "step": all of it every step (the seed)
    reprojection: str = "rate"
    # the PPE source's divergence (docs/method.md, "Renormalised divergence"): "difference" (Cummins & Rudman's
    # difference form, the seed) or "renormalised" (its kernel gradient multiplied by the particle's correction matrix
    # (sum_b V_b grad W_ab (x) r_ba)^-1 (Bonet & Lok 1999), exact for linear velocity fields on any arrangement) or
    # "compatible" (docs/method.md, "Compatible divergence": pair vectors corrected by a graph-Laplacian solve so that the
    # divergence's volume sum is a wall term; one more solve per step, on solver.ppe_backend)
    divergence: str = "difference"
    # carry the rounding errors of the velocity and position updates in a second float32 per component (TwoSum; docs/method.md,
    # "Compensated updates"): float32 loses up to half an ulp of u per step, and where the increments hardly change from step to
    # step (a flow near steady) the losses add up, ~3e-8 u per step (Poiseuille start-up at 11,520 steps: 0.04 % of u)
    compensated: bool = False
    # divide Eq. 13's sum at each particle by what it gives for |x - x_a|^2 (whose Laplacian is 4 in 2D), so the operator is
    # exact for quadratic fields on any arrangement (docs/method.md, "Viscous term"); on the start lattice at h = dx the plain
    # sum makes nu 6.0e-4 too high, the floor of the Poiseuille start-up (docs/validation.md section 9). An option.
    laplacian_correction: bool = False
    # how gravity along wall-bounded directions enters (docs/method.md, "Hydrostatic split"): "full" (the seed: the body force
    # g on every particle, the PPE carrying the whole hydrostatic pressure) or "split", one fluid only (the PPE solves for
    # p - rho0 g_w.x and the particles feel only g along the periodic directions, g_p: the same equations in the continuum,
    # where a closed direction's gravity is balanced by pressure alone). Unset: "split" for one fluid (a tank of water at rest
    # grew a compressive mode under "full" until voids opened: docs/stability.md section 10), "full" for several
    hydrostatic: str | None = None
    beta_max: float = 10.0  # cap on Morris' ghost-velocity factor 1 + d_B/d_A (1.5 costs ~30x accuracy)
    ppe_tol: float = 1e-8  # relative residual ||b - A p|| / ||b|| of the PPE
    ppe_maxiter: int = 200  # CG iterations before the solve counts as failed
    ppe_precond: str = "auto"  # CG preconditioner: "amg", "lu" (reused sparse LU), "jacobi", or "auto" (LU below the threshold)
    ppe_auto_threshold: int = 8000  # unknowns below which "auto" uses the reused LU (pyamg's per-level overhead dominates there)
    ppe_amg: str = "rs"  # "rs" (Ruge-Stuben) or "sa" (smoothed aggregation) hierarchy
    ppe_backend: str = "auto"  # "host" (pyamg/scipy), "device" (AMG-PCG on the particles' device), "auto": device on CUDA
    ppe_rebuild_factor: float = 1.5  # rebuild the AMG hierarchy when iterations exceed this x the fresh count
    ppe_rebuild_every: int = 100  # ... and at least this often [steps]
    ppe_graph: bool = True  # device backend: capture the whole PPE solve in one (CUDA) graph, replayed every step
    pressure_gauge: str = "mean"  # closed/periodic boxes: the volume-weighted mean fluid pressure is 0
    seed: int = 0  # unused (reserved once; older resolved.toml files carry 0): the start's seed is the case's top-level seed


@dataclass(frozen=True)
class Output:
    every: float | None = None  # output interval [s]; None: t_end / 10
    vtk: bool = True  # write .vtp frames and a .pvd collection
    png: bool = False  # render a PNG per frame (pyvista, off-screen)
    checkpoint_every: float | None = None  # checkpoint interval [s]; None: every output
    progress_every: float = 5.0  # wall-clock seconds between progress lines when not on a terminal


@dataclass(frozen=True)
class Case:
    name: str = "case"  # label written into outputs
    dx: float = 0.02  # initial particle spacing [m]
    t_end: float = 1.0  # end time [s]
    gravity: tuple[float, float] = (0.0, 0.0)  # body acceleration [m/s^2]
    nu: float | None = None  # kinematic viscosity of every phase [m^2/s] (instead of Phase.mu)
    domain: Domain = Domain()
    walls: dict[str, Wall] = field(default_factory=dict)  # side -> wall; unlisted non-periodic sides: no-slip at rest
    phases: tuple[Phase, ...] = (Phase(),)  # the [[phase]] tables
    surface_tension: SurfaceTension | None = None  # None: no CSF kernels
    shifting: Shifting = Shifting()
    solver: Solver = Solver()
    output: Output = Output()
    metrics: tuple[str, ...] = ("kinetic_energy", "v_max")  # columns of metrics.csv after t
    # the phase the bubble, y_tip and deformation metrics measure (its name); unset: the lightest (metrics._light_phase)
    metrics_phase: str | None = None
    jitter: float = 0.0  # fluid particles start moved by jitter * dx * U(-1, 1) in x and y from the lattice (fills use the lattice)
    seed: int = 0  # of the jitter's random numbers (numpy default_rng), so a jittered start is reproducible
    exact_velocity: tuple[str, str] | None = None  # exact solution [m/s], expressions of x, y [m], t [s]; metric velocity_error
    source: str = ""  # the file the case came from (not a case key)

    # ---- derived values -------------------------------------------------------------------------
    @property
    def h(self) -> float:
        return self.solver.h_factor * self.dx

    def phase_mu(self, phase: Phase) -> float:
        return phase.mu if phase.mu is not None else phase.rho0 * (self.nu or 0.0)

    def wall(self, side: str) -> Wall | None:
        """The wall on ``side``, or None where the domain is periodic."""
        axis = 0 if side in ("left", "right") else 1
        if self.domain.periodic[axis]:
            return None
        return self.walls.get(side, Wall())

    @property
    def output_every(self) -> float:
        return self.output.every if self.output.every is not None else self.t_end / 10.0


# ------------------------------------------------------------------------------------------------
# generic typed conversion
# ------------------------------------------------------------------------------------------------
_KEY_ALIASES = {"phase": "phases"}  # TOML's [[phase]] fills Case.phases


def _fail(path: str, reason: str) -> typing.NoReturn:
    raise CaseError(f"{path}: {reason}")


def _convert(tp: Any, value: Any, path: str) -> Any:
    origin = typing.get_origin(tp)
    args = typing.get_args(tp)
    if origin in (typing.Union, types.UnionType):
        non_none = [a for a in args if a is not type(None)]
        if value is None:
            return None
        return _convert(non_none[0], value, path)
    if tp is bool:
        if not isinstance(value, bool):
            _fail(path, f"expected true or false, got {value!r}")
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            _fail(path, f"expected an integer, got {value!r}")
        return value
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            _fail(path, f"expected a number, got {value!r}")
        v = float(value)
        if math.isnan(v):
            _fail(path, "expected a number, got nan")
        return v
    if tp is str:
        if not isinstance(value, str):
            _fail(path, f"expected a string, got {value!r}")
        return value
    if origin is tuple:
        if not isinstance(value, (list, tuple)):
            _fail(path, f"expected a list, got {value!r}")
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_convert(args[0], v, f"{path}[{k}]") for k, v in enumerate(value))
        if len(value) != len(args):
            _fail(path, f"expected a list of {len(args)} values, got {len(value)}")
        return tuple(_convert(a, v, f"{path}[{k}]") for k, (a, v) in enumerate(zip(args, value)))
    if origin is dict:
        if not isinstance(value, dict):
            _fail(path, f"expected a table, got {value!r}")
        return {str(k): _convert(args[1], v, f"{path}.{k}") for k, v in value.items()}
    if dataclasses.is_dataclass(tp):
        return _build(tp, value, path)
    raise TypeError(f"unsupported annotation {tp} at {path}")  # programming error, not user input


def _build(cls: type, data: Any, path: str) -> Any:
    if isinstance(data, cls):
        return data
    if not isinstance(data, dict):
        _fail(path or "case", f"expected a table, got {data!r}")
    hints = typing.get_type_hints(cls)
    names = {f.name for f in fields(cls)}
    kwargs = {}
    for key, value in data.items():
        name = _KEY_ALIASES.get(key, key) if cls is Case else key
        dotted = f"{path}.{key}" if path else key
        if cls is Fill and key == "union":
            dotted = path  # a list of fills: its parts are fill[k], as the case file writes them
        if cls is Case and key == "provenance" and isinstance(value, dict):
            continue  # written by warpsph into resolved.toml; informational, ignored on load
        if name not in names or name == "source":
            top = {f.name for f in fields(Case)} | set(_KEY_ALIASES)
            if cls is Phase and key in top:  # TOML puts every key after [[phase]] into that phase's table
                _fail(dotted, f"unknown key (a {key} for the case belongs above the first [[phase]]: TOML puts "
                              "every key below a [[phase]] header into that phase)")
            _fail(dotted, "unknown key")
        kwargs[name] = _convert(hints[name], value, dotted)
    missing = [f.name for f in fields(cls) if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING and f.name not in kwargs]
    if missing:
        _fail(f"{path}.{missing[0]}" if path else missing[0], "required key is missing")
    return cls(**kwargs)


# ------------------------------------------------------------------------------------------------
# validation: ranges and cross-key rules
# ------------------------------------------------------------------------------------------------
def _positive(path: str, v: float | None) -> None:
    if v is not None and not (v > 0 and math.isfinite(v)):
        _fail(path, f"must be a positive finite number, got {v!r}")


def _non_negative(path: str, v: float | None) -> None:
    if v is not None and not (v >= 0 and math.isfinite(v)):
        _fail(path, f"must be a non-negative finite number, got {v!r}")


def _finite_vec(path: str, v: tuple[float, ...]) -> None:
    if not all(math.isfinite(c) for c in v):
        _fail(path, f"must be finite, got {list(v)}")


# Forward-Euler stability of the viscous update u* = u + dt nu L u (Eq. 12-13) needs dt nu lambda_max <= 2,
# lambda_max the largest eigenvalue of Morris' Laplacian. On a square lattice its symbol is
# sum_b 2 V_b (-W'(r_b) / r_b) (1 - cos k.r_b); its maximum over k gives lambda_max h^2 = 3.84-3.87 for
# h = 0.9 ... 2 dx (tests/test_kernels.py recomputes it), i.e. nu dt / h^2 <= 0.517. Measured on Couette at
# 20 across (docs/stability.md): stable at 0.49, garbage from the first output at 0.73.
VISC_STABLE = 0.5


MAX_SITES = 5e7  # lattice sites a case may ask for: a mistyped dx is refused before any array is allocated


def validate(case: Case) -> Case:
    """Range- and consistency-check a case; raise CaseError naming the first bad key."""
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
                    "more than one device holds (the largest run measured had 4e6 particles, benchmarks/RESULTS.md)")
    _positive("t_end", case.t_end)
    if not 0.0 <= case.jitter <= 0.25:
        _fail("jitter", f"must lie in [0, 0.25] (a fraction of dx), got {case.jitter:g}")
    if case.seed < 0:
        _fail("seed", f"must be >= 0, got {case.seed}")
    _finite_vec("gravity", case.gravity)
    _non_negative("nu", case.nu)
    s = case.solver
    for key in ("h_factor", "eta2_factor", "cfl", "visc", "force", "capillary", "dt_max", "dt_min", "ppe_tol"):
        val = getattr(s, key)
        if key == "dt_max" and val == math.inf:
            continue
        _positive(f"solver.{key}", val)
    if s.dt_min >= s.dt_max:
        _fail("solver.dt_min", f"{s.dt_min:g} s is not below solver.dt_max = {s.dt_max:g} s (a step below dt_min stops the run)")
    if s.visc > VISC_STABLE:
        _fail("solver.visc", f"{s.visc:g} is above {VISC_STABLE:g}, the explicit viscous update's stability limit "
              "(nu dt / h^2 <= 0.517 for the quintic kernel; docs/stability.md section 2)")
    if s.h_factor < 0.5 or s.h_factor > 2.0:
        _fail("solver.h_factor", f"must lie in [0.5, 2] (h relative to dx), got {s.h_factor:g}")
    if not 0.0 <= s.void_stop < 1.0:
        _fail("solver.void_stop", f"must lie in [0, 1) (a fraction of the lattice's number density), got {s.void_stop:g}")
    if s.density_relaxation is not None and not 0.0 <= s.density_relaxation <= 1.0:
        _fail("solver.density_relaxation", f"must lie in [0, 1] (the fraction of the number-density error the PPE removes per step of the default coefficients' size), got {s.density_relaxation:g}")
    if s.beta_max < 1.0:
        _fail("solver.beta_max", f"must be >= 1, got {s.beta_max:g}")
    if s.ppe_tol >= 1.0:
        _fail("solver.ppe_tol", f"must be below 1, got {s.ppe_tol:g}")
    if s.ppe_maxiter < 1:
        _fail("solver.ppe_maxiter", f"must be >= 1, got {s.ppe_maxiter}")
    if s.viscous_transpose_density not in ("particle", "pair"):
        _fail("solver.viscous_transpose_density", f'must be "particle" or "pair", got {s.viscous_transpose_density!r}')
    if s.density_relaxation_form not in ("velocity", "position"):
        _fail("solver.density_relaxation_form", f'must be "velocity" or "position", got {s.density_relaxation_form!r}')
    if s.reprojection not in REPROJECTIONS:
        _fail("solver.reprojection", f'must be "rate", "rate_at_predicted" or "step", got {s.reprojection!r}')
    if s.hydrostatic is not None and s.hydrostatic not in ("full", "split"):
        _fail("solver.hydrostatic", f'must be "full" or "split", got {s.hydrostatic!r}')
    if s.hydrostatic == "split" and len(case.phases) > 1:
        # with the lighter phase's buoyancy as a body force the force jumps at the interface where the pair-mean pressure
        # gradient cannot: two stable layers (rho 1000 under 800) blew up at t = 0.57 s, against 1.4 s with "full"
        _fail("solver.hydrostatic", '"split" is for one fluid; with several phases it made a stable two-layer stratification '
                                    'blow up sooner than "full" (docs/stability.md section 10)')
    if s.divergence not in ("difference", "renormalised", "compatible"):
        _fail("solver.divergence", f'must be "difference", "renormalised" or "compatible", got {s.divergence!r}')
    if s.viscosity_mean not in ("harmonic", "arithmetic"):
        _fail("solver.viscosity_mean", f'must be "harmonic" or "arithmetic", got {s.viscosity_mean!r}')
    if s.viscous not in ("morris", "cleary"):
        _fail("solver.viscous", f'must be "morris" or "cleary", got {s.viscous!r}')
    if s.laplacian_correction and s.viscous != "morris":
        _fail("solver.laplacian_correction", 'normalises the Morris form only (solver.viscous = "morris")')
    if s.ppe_precond not in ("auto", "amg", "lu", "jacobi"):
        _fail("solver.ppe_precond", f'must be "auto", "amg", "lu" or "jacobi", got {s.ppe_precond!r}')
    if s.ppe_auto_threshold < 0:
        _fail("solver.ppe_auto_threshold", f"must be >= 0, got {s.ppe_auto_threshold}")
    if s.ppe_backend not in ("auto", "host", "device"):
        _fail("solver.ppe_backend", f'must be "auto", "host" or "device", got {s.ppe_backend!r}')
    if s.ppe_amg not in PPE_SOLVERS:
        _fail("solver.ppe_amg", f"must be one of {', '.join(PPE_SOLVERS)}, got {s.ppe_amg!r}")
    if s.ppe_rebuild_factor < 1.0:
        _fail("solver.ppe_rebuild_factor", f"must be >= 1, got {s.ppe_rebuild_factor:g}")
    if s.ppe_rebuild_every < 1:
        _fail("solver.ppe_rebuild_every", f"must be >= 1, got {s.ppe_rebuild_every}")
    if s.pressure_gauge not in PRESSURE_GAUGES:
        _fail("solver.pressure_gauge", f"must be one of {', '.join(PRESSURE_GAUGES)}, got {s.pressure_gauge!r}")
    radius = 3.0 * case.h
    for axis, name in ((0, "x"), (1, "y")):
        if d.periodic[axis] and size[axis] <= 2.0 * radius:
            _fail("domain.periodic", f"periodic length in {name} ({size[axis]:g} m) must exceed twice the kernel support 3h ({2 * radius:g} m)")
        if not d.periodic[axis] and size[axis] < 2.0 * radius:
            # every particle would feel both walls: no interior, and the kernel sums are the walls' (a 1 x 1 box at dx = 0.5
            # ran 4 fluid particles without a word)
            _fail("dx", f"{size[axis] / case.dx:.3g} particles across the box in {name}; with walls there the box needs at "
                        f"least twice the kernel support 3h ({2 * radius:g} m), i.e. dx <= {size[axis] / (6.0 * case.h / case.dx):g} m")
    # walls
    for side, wall in case.walls.items():
        if side not in WALL_SIDES:
            _fail(f"walls.{side}", f"unknown side; use one of {', '.join(WALL_SIDES)}")
        axis = 0 if side in ("left", "right") else 1
        if d.periodic[axis]:
            _fail(f"walls.{side}", "the domain is periodic in this direction, so it has no wall")
        if wall.type not in WALL_TYPES:
            _fail(f"walls.{side}.type", f"must be one of {', '.join(WALL_TYPES)}, got {wall.type!r}")
        _finite_vec(f"walls.{side}.velocity", wall.velocity)
        if wall.velocity[axis] != 0.0:
            _fail(f"walls.{side}.velocity", "walls move only tangentially; the normal component must be 0")
        if wall.type == "free-slip" and any(c != 0.0 for c in wall.velocity):
            _fail(f"walls.{side}.velocity", "a free-slip wall exerts no tangential stress, so its tangential velocity would "
                                            "do nothing; make it no-slip to drive the flow")
    # phases
    if not case.phases:
        _fail("phase", "at least one [[phase]] is needed")
    names = set()
    remaining = 0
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
        _check_fill(f"{p}.fill", ph.fill, case)
        remaining += int(ph.fill.remaining)
        _check_expressions(f"{p}.velocity", ph.velocity, ("x", "y"))
    if remaining > 1:
        _fail("phase", 'only one phase may fill "remaining"')
    if case.surface_tension is not None:
        _non_negative("surface_tension.sigma", case.surface_tension.sigma)
        _positive("surface_tension.eps_normal", case.surface_tension.eps_normal)
        if case.surface_tension.force not in ("balanced", "mean", "seed", "auto"):
            _fail("surface_tension.force", f'must be "balanced", "mean", "seed" or "auto", got {case.surface_tension.force!r}')
        if case.surface_tension.curvature not in ("particle", "interface"):
            _fail("surface_tension.curvature", f'must be "particle" or "interface", got {case.surface_tension.curvature!r}')
        if case.surface_tension.fringe not in ("drop", "extend"):
            _fail("surface_tension.fringe", f'must be "drop" or "extend", got {case.surface_tension.fringe!r}')
        if len(case.phases) < 2 and case.surface_tension.sigma > 0:
            _fail("surface_tension", "needs at least two phases (an interface)")
        if len(case.phases) > 2 and case.surface_tension.sigma > 0:
            # the colour function is 1 in the heaviest phase and 0 elsewhere (surface_tension.Interface): an interface
            # between two other phases would carry no tension
            _fail("surface_tension", f"supports two phases, got {len(case.phases)}: one sigma and one colour function "
                                     "(the heaviest phase against the rest) cannot give every interface its tension")
    if case.solver.seed != 0:
        _fail("solver.seed", f"not used (got {case.solver.seed}); the random numbers of a jittered start are the top-level `seed`")
    if case.shifting.form not in ("xu", "fickian"):
        _fail("shifting.form", f'must be "xu" or "fickian", got {case.shifting.form!r}')
    _non_negative("shifting.coefficient", case.shifting.coefficient)
    _non_negative("shifting.diffusion", case.shifting.diffusion)
    if not 0.0 <= case.shifting.speed_floor <= 1.0:
        _fail("shifting.speed_floor", f"must lie in [0, 1] (a fraction of U_max), got {case.shifting.speed_floor:g}")
    if not 0.0 <= case.shifting.interface_factor <= 1.0:
        _fail("shifting.interface_factor", f"must lie in [0, 1], got {case.shifting.interface_factor:g}")
    o = case.output
    if o.png and not o.vtk:
        _fail("output.png", "the images are rendered from the VTK frames: set output.vtk = true too")
    _positive("output.every", o.every)
    _positive("output.checkpoint_every", o.checkpoint_every)
    _positive("output.progress_every", o.progress_every)
    for k, m in enumerate(case.metrics):
        if m not in METRICS:
            _fail(f"metrics[{k}]", f"unknown metric {m!r}; use one of {', '.join(METRICS)}")
    if "couette_linf" in case.metrics:
        bottom, top = case.wall("bottom"), case.wall("top")
        if not d.periodic[0] or bottom is None or top is None:
            _fail("metrics", "couette_linf needs a domain periodic in x with bottom and top walls")
        if top.velocity[0] == 0.0 or bottom.velocity[0] != -top.velocity[0] or top.velocity[1] != 0.0 or bottom.velocity[1] != 0.0:
            _fail("metrics", "couette_linf scores the start-up flow between walls moving at -V (bottom) and +V (top) along x, "
                             f"V != 0; the walls move at {bottom.velocity[0]:g} and {top.velocity[0]:g} m/s")
    if case.exact_velocity is not None:
        _check_expressions("exact_velocity", case.exact_velocity, ("x", "y", "t"))
    if "velocity_error" in case.metrics and case.exact_velocity is None:
        _fail("metrics", "velocity_error needs the case's exact_velocity (expressions of x, y and t)")
    if any(m in case.metrics for m in ("bubble", "y_tip", "deformation")) and len(case.phases) < 2:
        _fail("metrics", "bubble, y_tip and deformation metrics need two phases; they measure the lightest phase")
    if case.metrics_phase is not None and case.metrics_phase not in [ph.name for ph in case.phases]:
        _fail("metrics_phase", f"no phase named {case.metrics_phase!r} (phases: {', '.join(ph.name for ph in case.phases)})")
    st = case.surface_tension
    if st is not None and st.force == "auto":  # resolved here, so resolved.toml names the form that ran
        case = dataclasses.replace(case, surface_tension=dataclasses.replace(st, force=csf_auto_force(case)))
    if case.solver.hydrostatic is None:  # resolved here, so resolved.toml names the form that ran
        case = dataclasses.replace(case, solver=dataclasses.replace(
            case.solver, hydrostatic="split" if len(case.phases) == 1 else "full"))
    if case.solver.density_relaxation is None:  # resolved here, so resolved.toml names the value that ran
        case = dataclasses.replace(case, solver=dataclasses.replace(case.solver, density_relaxation=density_relaxation(case)))
    if case.solver.density_relaxation_form == "position" and case.solver.density_relaxation == 0.0:
        _fail("solver.density_relaxation_form", '"position" is the form of the density-invariance term, which is off here '
                                                "(solver.density_relaxation = 0; by default it is on only with a surface tension)")
    return case


# solver.density_relaxation by default: this alpha where the scene has a surface tension, 0 (the seed's divergence-only
# PPE) elsewhere. With the CSF a closed box's fluid acquires a net volume flux that the term slows (a resting bubble near
# a wall drifted 7.4 mm in 1 s at TC1's parameters at dx = 1/40 with 0, 1.4 mm with 0.01; TC1 at 1/320 then within 0.1 % of TP2D); without
# surface tension it was not needed, and with shifting on it cost Couette accuracy at 80 across (0.061 % -> 0.52 %):
# docs/stability.md section 7.
DENSITY_RELAX_CSF = 0.01


def gravity_across_walls(case: "Case") -> tuple[float, float]:
    """g_w: the case's gravity along the directions closed by walls (the rest, along periodic ones, no pressure can
    balance: Poiseuille's drive) [m/s^2]."""
    return tuple(0.0 if case.domain.periodic[k] else float(case.gravity[k]) for k in range(2))


def body_acceleration(case: "Case") -> tuple[float, float]:
    """The body acceleration every particle feels [m/s^2] (docs/method.md, "Hydrostatic split"): the case's gravity g under
    solver.hydrostatic = "full"; under "split" (one fluid only) g - g_w, the PPE then solving for p - rho0 g_w . x."""
    g, gw = case.gravity, gravity_across_walls(case)
    split = case.solver.hydrostatic == "split"
    return tuple(float(g[k]) - (gw[k] if split else 0.0) for k in range(2))


def hydrostatic_part(case: "Case") -> tuple[float, tuple[float, float]]:
    """(rho0, g_w): the pressure solve leaves out rho0 g_w . x (solver.hydrostatic = "split", one fluid); (0, (0, 0))
    otherwise."""
    if case.solver.hydrostatic != "split":
        return 0.0, (0.0, 0.0)
    return case.phases[0].rho0, gravity_across_walls(case)


def density_relaxation(case: "Case") -> float:
    """solver.density_relaxation as given, or its default for this scene when unset (None)."""
    if case.solver.density_relaxation is not None:
        return case.solver.density_relaxation
    st = case.surface_tension
    return DENSITY_RELAX_CSF if st is not None and st.sigma > 0 else 0.0


# surface_tension.force = "auto": the balanced form up to this density ratio, the density-scaled ("mean") form
# above it. Measured (docs/validation.md section 2-3, 2026-12-13): Hysing TC1 (ratio 10) converges with
# "balanced" (errors at dx = 1/160 within 0.25 %) but not with "mean" (y_c(3) -0.5 % at 1/80 and 1/160);
# Hysing TC2 (ratio 1000) with "balanced" overshoots the first v_c maximum by 6 % at dx = 1/80 (gas
# particles carry the force), with "mean" it is within 1.8 %. Ratios between 10 and 1000 are not measured;
# 100 is the geometric middle.
CSF_AUTO_MAX_RATIO = 100.0


def csf_auto_force(case: "Case") -> str:
    rho = [ph.rho0 for ph in case.phases]
    return "balanced" if max(rho) / min(rho) <= CSF_AUTO_MAX_RATIO else "mean"


FILL_SHAPES = ("circle", "ellipse", "box", "sine")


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


def _velocity_from_raw(raw: Any) -> Any:
    """A velocity's components may be numbers or expression strings; both are kept as strings."""
    if isinstance(raw, (list, tuple)):
        return [str(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else v for v in raw]
    return raw


def _check_fill(path: str, fill: Fill, case: Case, in_union: bool = False) -> None:
    shapes = [n for n in FILL_SHAPES if getattr(fill, n) is not None]
    if fill.remaining:
        shapes.append("remaining")
    if fill.union:
        shapes.append("union")
    if in_union and (fill.remaining or fill.union):
        _fail(path, 'a list of fills holds shapes only (circle, ellipse, box, sine), not "remaining" or another list')
    if len(shapes) != 1:
        _fail(path, f'give exactly one of "remaining", circle, ellipse, box, sine or a list of them (got {len(shapes)})')
    for k, part in enumerate(fill.union):
        _check_fill(f"{path}[{k}]", part, case, in_union=True)
    lo, hi = case.domain.lower, case.domain.upper
    if fill.circle is not None:
        c = fill.circle
        _finite_vec(f"{path}.circle.center", c.center)
        _positive(f"{path}.circle.radius", c.radius)
        if not (lo[0] <= c.center[0] <= hi[0] and lo[1] <= c.center[1] <= hi[1]):
            _fail(f"{path}.circle.center", "must lie inside the domain")
    if fill.ellipse is not None:
        e = fill.ellipse
        _finite_vec(f"{path}.ellipse.center", e.center)
        _finite_vec(f"{path}.ellipse.semi_axes", e.semi_axes)
        if min(e.semi_axes) <= 0.0:
            _fail(f"{path}.ellipse.semi_axes", f"must be positive, got {list(e.semi_axes)}")
        if not (lo[0] <= e.center[0] <= hi[0] and lo[1] <= e.center[1] <= hi[1]):
            _fail(f"{path}.ellipse.center", "must lie inside the domain")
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


def _fill_from_raw(raw: Any, path: str) -> Any:
    """Accept the string "remaining" as a shorthand for { remaining = true }, a list of shapes as { union = [...] }."""
    if raw == "remaining":
        return {"remaining": True}
    if isinstance(raw, str):
        _fail(path, f'unknown fill {raw!r}; use "remaining", a table (circle, ellipse, box, sine) or a list of tables')
    if isinstance(raw, dict) and "union" in raw:
        _fail(f"{path}.union", "unknown key; give a union of shapes as a list: fill = [{ circle = ... }, ...]")
    if isinstance(raw, list):
        if not raw:
            _fail(path, "an empty list of fills covers nothing")
        for k, part in enumerate(raw):
            if not isinstance(part, dict):
                _fail(f"{path}[{k}]", f"expected a shape table (circle, ellipse, box, sine), got {part!r}")
        return {"union": raw}
    return raw


# ------------------------------------------------------------------------------------------------
# public entry points
# ------------------------------------------------------------------------------------------------
DIMENSIONLESS_KEYS = {"Re", "Eo", "Bo", "rho_ratio", "mu_ratio", "length", "g", "rho_heavy", "heavy", "light"}


def resolve_dimensionless(data: dict) -> dict:
    """Turn a ``[dimensionless]`` table (seed Eqs. 8-9) into dimensional phase values, sigma and gravity.

    Re = rho_H sqrt(g) L^(3/2) / mu_H and Eo (= Bo) = rho_H g L^2 / sigma, with L = ``length`` (the
    bubble diameter in the seed), rho_L = rho_H / rho_ratio and mu_L = mu_H / mu_ratio. ``heavy`` and
    ``light`` name the two [[phase]] tables, which then give only name and fill.
    """
    dim = data.pop("dimensionless")
    if not isinstance(dim, dict):
        _fail("dimensionless", "expected a table")
    for k in dim:
        if k not in DIMENSIONLESS_KEYS:
            _fail(f"dimensionless.{k}", "unknown key")
    for k in ("Re", "rho_ratio", "mu_ratio", "length", "g", "heavy", "light"):
        if k not in dim:
            _fail(f"dimensionless.{k}", "required key is missing")
    if "Eo" in dim and "Bo" in dim:
        _fail("dimensionless.Bo", "give Eo or Bo, not both (they are the same group)")
    num = {k: _convert(float, dim[k], f"dimensionless.{k}") for k in ("Re", "rho_ratio", "mu_ratio", "length", "g") }
    for k, v in num.items():
        _positive(f"dimensionless.{k}", v)
    if num["rho_ratio"] < 1.0:
        _fail("dimensionless.rho_ratio", f"is rho_heavy / rho_light, so at least 1, got {num['rho_ratio']:g}: swap heavy and light")
    rho_h = _convert(float, dim.get("rho_heavy", 1.0), "dimensionless.rho_heavy")
    _positive("dimensionless.rho_heavy", rho_h)
    L, g = num["length"], num["g"]
    mu_h = rho_h * math.sqrt(g) * L**1.5 / num["Re"]
    phases = data.get("phase")
    if not isinstance(phases, list):
        _fail("phase", "the dimensionless form needs the two [[phase]] tables named by heavy and light")
    names = {ph.get("name") for ph in phases if isinstance(ph, dict)}
    for role in ("heavy", "light"):
        if dim[role] not in names:
            _fail(f"dimensionless.{role}", f"no [[phase]] named {dim[role]!r}")
    if dim["heavy"] == dim["light"]:
        _fail("dimensionless.light", f"names the same phase as dimensionless.heavy ({dim['heavy']!r}); the form is for two phases")
    if len(phases) != 2:
        _fail("phase", f"the dimensionless form describes two phases (heavy and light), got {len(phases)}; give a third phase "
                       "in the dimensional form")
    for ph in phases:
        for key in ("rho0", "mu"):
            if key in ph:
                _fail(f"phase.{ph.get('name')}.{key}", "comes from [dimensionless]; leave it out")
        if ph.get("name") == dim["heavy"]:
            ph["rho0"], ph["mu"] = rho_h, mu_h
        elif ph.get("name") == dim["light"]:
            ph["rho0"], ph["mu"] = rho_h / num["rho_ratio"], mu_h / num["mu_ratio"]
    if "gravity" in data:
        _fail("gravity", "comes from dimensionless.g; leave it out")
    data["gravity"] = [0.0, -g]
    eo_key = "Eo" if "Eo" in dim else "Bo"
    eo = dim.get(eo_key)
    if eo is not None:
        eo = _convert(float, eo, f"dimensionless.{eo_key}")
        _positive(f"dimensionless.{eo_key}", eo)
        st = dict(data.get("surface_tension") or {})
        if "sigma" in st:
            _fail("surface_tension.sigma", "comes from dimensionless.Eo; leave it out")
        st["sigma"] = rho_h * g * L**2 / eo
        data["surface_tension"] = st
    return data


def case_from_dict(data: dict, source: str = "") -> Case:
    """Build and validate a Case from a plain dict (the parsed TOML)."""
    data = _deepcopy(data)
    if "dimensionless" in data:
        data = resolve_dimensionless(data)
    if "phase" in data and "phases" in data:
        _fail("phase", "give the phases as [[phase]] tables only")
    raw_phases = data.pop("phase", data.pop("phases", None))
    if raw_phases is not None:
        if not isinstance(raw_phases, list):
            _fail("phase", "expected [[phase]] tables")
        fixed = []
        for k, ph in enumerate(raw_phases):
            if not isinstance(ph, dict):
                _fail(f"phase[{k}]", "expected a table")
            ph = dict(ph)
            if "fill" in ph:
                ph["fill"] = _fill_from_raw(ph["fill"], f"phase[{k}].fill")
            if "velocity" in ph:
                ph["velocity"] = _velocity_from_raw(ph["velocity"])
            fixed.append(_build_phase(ph, f"phase[{k}]"))
        data["phases"] = tuple(fixed)
    if "exact_velocity" in data:
        data["exact_velocity"] = _velocity_from_raw(data["exact_velocity"])
    case = _build(Case, data, "")
    case = dataclasses.replace(case, source=source)
    return validate(case)


def _build_phase(ph: dict, path: str) -> Phase:
    return _build(Phase, ph, path)


def parse_override(text: str) -> tuple[list[str], Any]:
    """Parse ``key.sub=value`` (value in TOML syntax, bare words taken as strings)."""
    if "=" not in text:
        raise CaseError(f"--set {text}: expected key=value")
    key, _, value = text.partition("=")
    key = key.strip()
    if not key:
        raise CaseError(f"--set {text}: empty key")
    try:
        parsed = tomllib.loads(f"v = {value.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        parsed = value.strip()
    if isinstance(parsed, str) and "/" in parsed:  # fractions such as dx=1/80
        num, _, den = parsed.partition("/")
        try:
            parsed = float(num) / float(den)
        except (ValueError, ZeroDivisionError):
            pass
    return key.split("."), parsed


def apply_overrides(data: dict, overrides: dict[str, Any] | list[str] | None) -> dict:
    """Return a copy of ``data`` with dotted-key overrides applied (strings ``k=v`` or a mapping)."""
    data = _deepcopy(data)
    if not overrides:
        return data
    items: list[tuple[list[str], Any]]
    if isinstance(overrides, dict):
        items = [(k.split("."), v) for k, v in overrides.items()]
    else:
        items = [parse_override(o) for o in overrides]
    for parts, value in items:
        node = data
        for k, part in enumerate(parts[:-1]):
            if part in ("phase", "phases") and k + 1 < len(parts) and parts[k + 1].isdigit():
                raise CaseError(f"{'.'.join(parts)}: override phases with phase.NAME.key")
            if part == "phase":
                # phase.<name>.<key>
                name = parts[k + 1] if k + 1 < len(parts) else ""
                if name == "fluid" and "phase" not in node and "phases" not in node:
                    node["phase"] = [{"name": "fluid"}]  # a case without [[phase]] tables: its one phase, Phase()'s defaults
                for ph in node.get("phase", []):
                    if ph.get("name", "fluid") == name:
                        node = ph
                        break
                else:
                    raise CaseError(f"{'.'.join(parts)}: no phase named {name!r}")
                rest = parts[k + 2 :]
                for depth, sub in enumerate(rest[:-1]):
                    node = node.setdefault(sub, {})
                    if not isinstance(node, dict):
                        where = ".".join(parts[: k + 3 + depth])
                        raise CaseError(f"{'.'.join(parts)}: {where} is {node!r}, not a table; override it whole "
                                        f"(--set {where}=...)")
                node[rest[-1]] = value
                break
            nxt = node.setdefault(part, {})
            if not isinstance(nxt, dict):
                raise CaseError(f"{'.'.join(parts)}: {part} is not a table")
            node = nxt
        else:
            node[parts[-1]] = value
    return data


def _deepcopy(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {k: _deepcopy(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_deepcopy(v) for v in obj]
    return obj


def read_case_dict(path: str | Path) -> dict:
    """Parse a TOML case file into a dict; any read or syntax problem is a one-line CaseError."""
    p = Path(path)
    try:
        raw = p.read_bytes()
    except FileNotFoundError:
        raise CaseError(f"{p}: no such file") from None
    except IsADirectoryError:
        raise CaseError(f"{p}: is a directory, expected a TOML case file") from None
    except OSError as e:
        raise CaseError(f"{p}: cannot read ({e.strerror})") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise CaseError(f"{p}: not a text file (invalid UTF-8)") from None
    if not text.strip():
        raise CaseError(f"{p}: the file is empty")
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise CaseError(f"{p}: TOML syntax error: {str(e).splitlines()[0]}") from None


def load_case(path: str | Path, overrides: dict[str, Any] | list[str] | None = None) -> Case:
    """Read, override, type and validate a case file; errors name the file and dotted key."""
    data = read_case_dict(path)
    data = apply_overrides(data, overrides)
    try:
        return case_from_dict(data, source=str(path))
    except CaseError as e:
        raise CaseError(f"{path}: {e}") from None


def case_to_dict(case: Case) -> dict:
    """Every value of the case (defaults included) as a TOML-ready dict; inverse of case_from_dict."""

    def conv(v: Any) -> Any:
        if dataclasses.is_dataclass(v):
            out = {}
            for f in fields(v):
                if f.name == "source":
                    continue
                val = getattr(v, f.name)
                if val is None:
                    continue  # TOML has no null: an absent key means the default None
                if isinstance(v, Fill) and (val is False or val == ()):
                    continue
                out[f.name] = conv(val)
            return out
        if isinstance(v, tuple):
            return [conv(x) for x in v]
        if isinstance(v, dict):
            return {k: conv(x) for k, x in v.items()}
        return v

    d = conv(case)
    d["phase"] = d.pop("phases")
    for ph in d["phase"]:  # a union is written as the case file gives it: a list of shape tables
        if "union" in ph.get("fill", {}):
            ph["fill"] = ph["fill"]["union"]
    return d
