"""The case schema: frozen dataclasses, every default here with a one-line comment.

A case file states only what its scene has. Units are SI throughout: lengths [m], times [s], densities [kg/m^3],
dynamic viscosities [Pa s], kinematic viscosities [m^2/s], surface tension [N/m].
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

WALL_SIDES = ("bottom", "top", "left", "right")
WALL_TYPES = ("no-slip", "free-slip")
PPE_BACKENDS = ("auto", "host", "device")
METRICS = ("kinetic_energy", "v_max", "couette_linf", "bubble", "y_tip", "deformation", "disorder", "net_flux",
           "velocity_error", "compressive", "pressure_jump", "free_surface", "front", "hydrostatic")
FILL_SHAPES = ("circle", "ellipse", "box", "sine")


@dataclass(frozen=True)
class Domain:
    """Axis-aligned box of fluid; walls sit outside it."""

    lower: tuple[float, float] = (0.0, 0.0)  # lower-left corner [m]
    upper: tuple[float, float] = (1.0, 1.0)  # upper-right corner [m]
    periodic: tuple[bool, bool] = (False, False)  # periodic in x, in y


@dataclass(frozen=True)
class Wall:
    """One side of the box."""

    type: str = "no-slip"  # "no-slip" (Morris et al. 1997 extrapolated velocity) or "free-slip"
    velocity: tuple[float, float] = (0.0, 0.0)  # tangential wall velocity [m/s]; the normal part must be 0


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
    """Where a phase sits at t = 0: exactly one of the shapes, or ``remaining``, or a union of shapes.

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
    velocity: tuple[str, str] = ("0", "0")  # initial velocity [m/s]: numbers or expressions of x, y [m] (case/expression.py)


@dataclass(frozen=True)
class SurfaceTension:
    """Morris (2000) CSF, seed Eqs. 18-31. Leave the table out and no CSF kernel runs."""

    sigma: float = 0.0  # surface tension coefficient [N/m]


@dataclass(frozen=True)
class Shifting:
    """Particle shifting, Xu, Stansby & Laurence (2009) Eq. 35."""

    enabled: bool = True  # off: the projection method clusters particles (docs/limits.md)
    coefficient: float = 0.04  # C in dr = C U_max dt R_i (PySPH's default); too small lets voids open (docs/limits.md)


@dataclass(frozen=True)
class Solver:
    """Discretisation, time step and the pressure Poisson equation."""

    h_factor: float = 1.0  # smoothing length h = h_factor * dx (kernel support 3h)
    cfl: float = 0.25  # dt <= cfl * h / u_max
    visc: float = 0.125  # dt <= visc * h^2 / nu_max (explicit viscous update; above 0.5 refused)
    force: float = 0.25  # dt <= force * sqrt(h / |g|)
    capillary: float = 0.25  # dt <= capillary * sqrt(rho_mean h^3 / (2 pi sigma))
    dt_max: float = math.inf  # upper bound on dt [s]
    dt_min: float = 1e-12  # a step below this is a collapse and stops the run [s]
    # alpha of the PPE's density-invariance term (Asai et al. 2012; docs/method.md); None: 0.01 with surface tension,
    # else 0 (resolved when the case loads, so resolved.toml names the value that ran)
    density_relaxation: float | None = None
    ppe_tol: float = 1e-8  # relative residual ||b - A p|| / ||b|| of the PPE
    ppe_maxiter: int = 200  # CG iterations before the solve counts as failed
    ppe_backend: str = "auto"  # "host" (pyamg/scipy), "device" (AMG-PCG where the particles are), "auto": device on CUDA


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
    metrics: tuple[str, ...] = ("kinetic_energy", "v_max")  # columns of metrics.csv after t and step
    metrics_phase: str | None = None  # the phase the bubble, y_tip and deformation metrics measure; None: the lightest
    jitter: float = 0.0  # fluid particles start moved by jitter * dx * U(-1, 1) in x and y (fills use the lattice)
    seed: int = 0  # of the jitter's random numbers (numpy default_rng), so a jittered start is reproducible
    exact_velocity: tuple[str, str] | None = None  # exact solution [m/s], expressions of x, y [m], t [s]
    source: str = ""  # the file the case came from (not a case key)

    @property
    def h(self) -> float:
        """Smoothing length [m]."""
        return self.solver.h_factor * self.dx

    def phase_mu(self, phase: Phase) -> float:
        """The phase's dynamic viscosity [Pa s]: its mu, or rho0 times the case's nu."""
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

    @property
    def sigma(self) -> float:
        """The surface tension coefficient [N/m]; 0 without a [surface_tension] table."""
        return self.surface_tension.sigma if self.surface_tension is not None else 0.0


def gravity_across_walls(case: Case) -> tuple[float, float]:
    """g_w: the case's gravity along the directions closed by walls (the rest, along periodic ones, no pressure can
    balance: Poiseuille's drive) [m/s^2]."""
    return tuple(0.0 if case.domain.periodic[k] else float(case.gravity[k]) for k in range(2))


def free_surface(case: Case) -> bool:
    """Whether the scene has a free surface: no phase fills "remaining", so the rest of the box is empty."""
    return not any(ph.fill.remaining for ph in case.phases)


def hydrostatic_split(case: Case) -> bool:
    """Whether the PPE solves for p - rho0 g_w . x (one fluid: docs/method.md, "Hydrostatic split"): a closed direction's
    gravity is then balanced by pressure alone, and a tank of water at rest stays at rest, in a closed box and under a
    free surface (whose pressure, ambient in p, is -rho0 g_w . x in p - rho0 g_w . x). With several fluids the whole
    gravity acts on the particles (the seed's form)."""
    return len(case.phases) == 1


def body_acceleration(case: Case) -> tuple[float, float]:
    """The body acceleration every particle feels [m/s^2]: g, less g_w under the hydrostatic split."""
    g, gw = case.gravity, gravity_across_walls(case)
    split = hydrostatic_split(case)
    return tuple(float(g[k]) - (gw[k] if split else 0.0) for k in range(2))


# The CSF force's density: the balanced form (the pair density of the pressure gradient) up to this density ratio, the
# density-scaled form (1 / rho_mean, Brackbill et al. 1992) above it (docs/method.md, "Surface tension"). Hysing TC1
# (ratio 10) converges with the balanced form, Hysing TC2 (ratio 1000) only with the scaled one; 100 is the geometric
# middle of the two measured ratios.
CSF_BALANCED_MAX_RATIO = 100.0


def csf_balanced(case: Case) -> bool:
    """Whether the CSF force takes the pair density of the pressure gradient (else 1 / rho_mean)."""
    rho = [ph.rho0 for ph in case.phases]
    return max(rho) / min(rho) <= CSF_BALANCED_MAX_RATIO
