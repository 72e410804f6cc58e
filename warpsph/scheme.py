"""The scheme: what a case needs, built once (buffers and the stages of its step), and one step of the SPH projection
method (seed Section 2.4), top to bottom:

    1  r*   = r^n + dt u^n                                 (Eq. 11)
    2  neighbours at r* (hash grid -> CSR list)
    3  Theta, rho = m Theta                                 (Eq. 26)
    3b the free surface's particles and their pressures     (scenes with empty space; sph/free_surface.py)
    4  a    = CSF acceleration                              (Eqs. 18-31; scenes with two phases and a surface tension)
    5  u*   = u^n + dt (g + (mu/rho) lap u + a)             (Eqs. 12-13)
    6  A p  = b  assembled on the device                    (Eqs. 14-15; b from u* - (1 - gamma) u^n; Dirichlet rows on a
                                                           free surface; ppe/assemble.py)
    7  p    = AMG- or LU-preconditioned CG (host) or AMG-PCG on the device
    8  u^{n+1} = u* - dt grad p / rho                       (Eq. 16)
    9  r^{n+1} = r^n + dt (u^{n+1} + u^n) / 2               (Eq. 17)
    10 particle shifting (Xu et al. 2009)                   (scenes with shifting on)

The case decides once, when the scheme is built, which stages run and with which kernels: a stage a scene does not have
is a no-op, and the predictor's kernel is specialised for a viscosity jump between phases. ``Scheme.step`` is the only
place that sets the order of the algorithm; the kernels (warpsph/sph) hold the physics.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import warp as wp

from .case.particles import build_particles
from .case.schema import Case, body_acceleration, csf_balanced, free_surface, gravity_across_walls, hydrostatic_split
from .ppe.assemble import PPEAssembler
from .ppe.device import DevicePressureSolver
from .ppe.host import HostPressureSolver
from .replay import Replay
from .sph.density import compute_density
from .sph.free_surface import FreeSurface
from .sph.neighbors import NeighborList
from .sph.projection import advance_position, correct_velocity_kernel, predict_position, wrap_positions
from .sph.shifting import Shifting
from .sph.state import ParticleState, SphParams, make_state
from .sph.surface_tension import Colour, SurfaceTension
from .sph.viscosity import compute_velocity_gradient, predict_velocity_kernel
from .sph.walls import BETA_MAX

ETA2_FACTOR = 1e-4  # eta^2 = ETA2_FACTOR h^2 in Eqs. 13 and 15 (the customary 0.01 biased nu by ~1 %)


@dataclass
class StepReport:
    dt: float
    dt_limit: str  # which limit set dt
    ppe_iterations: int
    ppe_residual: float
    ppe_converged: bool
    ppe_rebuilt: bool
    timings: dict[str, float] = field(default_factory=dict)  # phase -> seconds (when profiling)


def sph_params(case: Case, fluid_count: int) -> SphParams:
    """The scalars the kernels share, for this case."""
    prm = SphParams()
    prm.h = case.h
    prm.dx = case.dx
    prm.radius = 3.0 * case.h
    prm.eta2 = ETA2_FACTOR * case.h * case.h
    prm.gravity = wp.vec2(*body_acceleration(case))
    lo, hi = case.domain.lower, case.domain.upper
    prm.lower = wp.vec2(*lo)
    prm.upper = wp.vec2(*hi)
    prm.periodic_x = int(case.domain.periodic[0])
    prm.periodic_y = int(case.domain.periodic[1])
    nx = max(1, round((hi[0] - lo[0]) / case.dx))
    ny = max(1, round((hi[1] - lo[1]) / case.dx))
    prm.wall_volume = (hi[0] - lo[0]) / nx * (hi[1] - lo[1]) / ny
    prm.beta_max = BETA_MAX
    prm.fluid_count = fluid_count
    prm.gravity_split = wp.vec2(*(gravity_across_walls(case) if hydrostatic_split(case) else (0.0, 0.0)))
    return prm


def _no_stage(*args) -> None:
    """A stage this scene does not have."""


class Scheme:
    """The particles, the buffers and the stages of one case on one device; ``step`` advances them by dt."""

    def __init__(self, case: Case, device: str, profile: bool = False):
        self.case = case
        self.device = device
        arrays, nf = build_particles(case)
        self.host_mass = arrays["m"].copy()
        self.host_phase = arrays["phase"][:nf].copy()  # particles never change phase
        self.state: ParticleState = make_state(arrays, nf, device)
        self.params = sph_params(case, nf)
        n = self.state.particle_count
        rho0 = [ph.rho0 for ph in case.phases]
        mus = [case.phase_mu(ph) for ph in case.phases]
        self.phase_mu = wp.array(np.array(mus, np.float32), dtype=float, device=device)
        self.theta = wp.zeros(n, dtype=float, device=device)
        self.r2_closest = wp.zeros(n, dtype=float, device=device)  # squared distance to the closest fluid neighbour [m^2]
        self.x_old = wp.array(self.state.x.numpy()[:nf], dtype=wp.vec2, device=device)  # r^n, written by step 1
        self.v_star = wp.zeros(n, dtype=wp.vec2, device=device)
        self.v_new = wp.zeros(nf, dtype=wp.vec2, device=device)
        self.accel = wp.zeros(nf, dtype=wp.vec2, device=device)  # the CSF acceleration (0 without surface tension)
        self.dt = wp.zeros(1, dtype=float, device=device)
        self.keep = wp.zeros(1, dtype=float, device=device)  # the projection's keep = 1 - gamma (ppe_shares)
        self.neighbors = NeighborList(n, nf, self.params, device)
        self.alpha = case.solver.density_relaxation  # resolved when the case loaded
        # (rho0, g_w): the part rho0 g_w . x the PPE leaves out under the hydrostatic split; (0, (0, 0)) otherwise
        self.hydrostatic = (rho0[0], gravity_across_walls(case)) if hydrostatic_split(case) else (0.0, (0.0, 0.0))
        self.timer = PhaseTimer(profile)
        # the stages this scene has, chosen once
        jump = len(set(mus)) > 1  # the viscous stress's transpose part (viscosity.py)
        self.grad_v = wp.zeros(nf if jump else 1, dtype=wp.mat22, device=device)
        self.predict_kernel = predict_velocity_kernel(jump)
        self.velocity_gradient = self._velocity_gradient if jump else _no_stage
        # a free surface: its particles' flags (0 everywhere in a closed box, where the checks read them too)
        self.surface = wp.zeros(nf, dtype=wp.int32, device=device)
        self.near = wp.zeros(nf, dtype=wp.int32, device=device)  # 1 where the support reaches the free surface
        self.free = FreeSurface(nf, gravity_across_walls(case), hydrostatic_split(case), self.surface,
                                 self.near, device) if free_surface(case) else None
        self.detect_surface = self._detect_surface if self.free is not None else _no_stage
        self.p_dirichlet = self.free.p_dirichlet if self.free is not None else wp.zeros(1, dtype=wp.float64, device=device)
        self.inward = self.free.inward if self.free is not None else wp.zeros(1, dtype=wp.vec2, device=device)
        self.colour = Colour(self.state.phase.numpy(), nf, rho0, device) if len(case.phases) >= 2 else None
        self.csf = SurfaceTension(case.sigma, rho0, csf_balanced(case), self.colour) if case.sigma > 0 else None
        self.surface_tension = self._surface_tension if self.csf is not None else _no_stage
        self.shifting = (Shifting(case.shifting.coefficient, nf, device, self.free is not None) if case.shifting.enabled
                         else None)
        self.shift = self._shift if self.shifting is not None else _no_stage
        self.set_shift = self.shifting.set_step if self.shifting is not None else _no_stage
        self.correct_kernel = correct_velocity_kernel(self.free is not None)
        self.pressure = self._pressure_solver()
        graphs = not profile  # profiling times each stage, eagerly
        self.before_ppe = Replay(self._before_ppe, device, "steps 3-5", graphs)
        self.after_ppe = Replay(self._after_ppe, device, "steps 8-10", graphs)

    def _pressure_solver(self):
        s, nf, cuda = self.case.solver, self.state.fluid_count, self.device.startswith("cuda")
        closed = self.free is None  # no Dirichlet rows: A's null space is the constants
        self.assembler = PPEAssembler(nf, self.device, free_surface=not closed)
        backend = s.ppe_backend if s.ppe_backend != "auto" else ("device" if cuda else "host")
        if backend == "device":
            return DevicePressureSolver(nf, self.device, s.ppe_tol, s.ppe_maxiter, graph=cuda, singular=closed)
        return HostPressureSolver(nf, s.ppe_tol, s.ppe_maxiter, singular=closed)

    # ---------------------------------------------------------------------------------------------
    def step(self, dt: float, gamma: float, u_max: float, dt_limit: str = "") -> StepReport:
        """One step of size dt; gamma: its share of the default coefficients' step (Simulation.step_fraction); u_max: the
        fastest fluid speed before it (the shift's alpha, Xu 2009). The stages between the neighbour list and the PPE, and
        those after the PPE, run as two graphs on CUDA (replay.py): their per-step scalars are set in device arrays first."""
        tm = self.timer
        alpha, keep = self.ppe_shares(gamma)
        self.dt.fill_(dt)
        self.keep.fill_(keep)
        self.set_shift(u_max, dt)
        with tm("predict_position"):
            self.predict_positions()  # 1
        with tm("neighbors"):
            self.neighbors.build(self.state.x, self.params)  # 2
        key = (self.neighbors.nbr.ptr,)  # the one array of the graphs that a step may reallocate
        self.before_ppe.run(key)  # 3-5
        with tm("ppe_assemble"):
            system = self.assembler.assemble(self.state, self.theta, self.v_star, self.x_old, self.surface, self.near,
                                             self.p_dirichlet, self.neighbors, self.params, self.dt, alpha, keep)  # 6
        with tm("ppe_solve"):
            rep = self.pressure.solve(system, self.theta, self.state.p)  # 7
        self.after_ppe.run(key)  # 8-10
        return StepReport(dt, dt_limit, rep.iterations, rep.residual, rep.converged, rep.rebuilt, tm.last())

    def _before_ppe(self) -> None:
        """Steps 3-5: number density, the free surface, the CSF and the predictor, at r*."""
        tm = self.timer
        with tm("density"):
            self.update_density()  # 3
            self.detect_surface()  # 3b
        with tm("surface_tension"):
            self.surface_tension()  # 4
        with tm("predict_velocity"):
            self.velocity_gradient()
            self.predict_velocities()  # 5

    def _after_ppe(self) -> None:
        """Steps 8-10: the correction, the positions and the shift."""
        tm = self.timer
        with tm("correct"):
            self.correct_velocities()  # 8
        with tm("advance"):
            self.advance_positions()  # 9
        with tm("shift"):
            self.shift()  # 10

    def ppe_shares(self, gamma: float) -> tuple[float, float]:
        """(alpha_dt, keep) of a step of share gamma of the default coefficients' step (ppe/assemble.py).

        keep = 1 - gamma: the share of u^n the PPE's source leaves out. alpha_dt: solver.density_relaxation = alpha is the
        fraction of the number-density error removed in a step of the reference size, and a shorter step removes
        proportionally less, so the relaxation per second does not change with solver.cfl, visc, capillary or dt_max:
        alpha gamma^2, since the velocity the term sets off stays in u^n, whose divergence a step removes only a share
        gamma of (u = keep u + alpha_dt e / dt settles at alpha_dt e / (gamma dt)); at gamma = 1, alpha.
        """
        keep = 1.0 - gamma
        return (self.alpha * gamma * gamma if keep > 0.0 else self.alpha * gamma), keep

    # ---- the stages ------------------------------------------------------------------------------
    def predict_positions(self) -> None:
        s, prm = self.state, self.params
        wp.launch(predict_position, dim=s.fluid_count, inputs=[s.x, s.v, self.dt], outputs=[self.x_old], device=self.device)
        if prm.periodic_x or prm.periodic_y:
            wp.launch(wrap_positions, dim=s.fluid_count, inputs=[prm], outputs=[s.x], device=self.device)

    def update_density(self) -> None:
        s, nl = self.state, self.neighbors
        wp.launch(compute_density, dim=s.fluid_count, inputs=[s.x, s.m, nl.start, nl.nbr, self.params],
                  outputs=[self.theta, s.rho, self.r2_closest], device=self.device)

    def _detect_surface(self) -> None:
        self.free.detect(self.state, self.theta, self.neighbors, self.params)

    def _surface_tension(self) -> None:
        self.csf.compute(self.state, self.theta, self.neighbors, self.params, self.accel)

    def _velocity_gradient(self) -> None:
        s, nl = self.state, self.neighbors
        wp.launch(compute_velocity_gradient, dim=s.fluid_count, inputs=[s.x, s.v, self.theta, s.tag, nl.start, nl.nbr,
                                                                       self.params], outputs=[self.grad_v], device=self.device)

    def predict_velocities(self) -> None:
        s, nl = self.state, self.neighbors
        wp.launch(self.predict_kernel, dim=s.fluid_count,
                  inputs=[s.x, s.v, s.m, s.rho, s.phase, s.tag, s.n_wall, s.d_wall, s.v_wall, self.phase_mu, self.accel,
                          self.grad_v, nl.start, nl.nbr, self.params, self.dt],
                  outputs=[self.v_star], device=self.device)

    def correct_velocities(self) -> None:
        s, nl = self.state, self.neighbors
        wp.launch(self.correct_kernel, dim=s.fluid_count,
                  inputs=[s.x, self.v_star, s.v, self.keep, s.p, self.theta, s.rho, s.tag, s.n_wall, s.corner, s.v_wall,
                          self.surface, nl.start, nl.nbr, self.params, self.dt],
                  outputs=[self.v_new], device=self.device)

    def advance_positions(self) -> None:
        s = self.state
        wp.launch(advance_position, dim=s.fluid_count, inputs=[self.x_old, s.v, self.v_new, self.params, self.dt],
                  outputs=[s.x, s.v], device=self.device)

    def _shift(self) -> None:
        self.shifting.apply(self.state, self.theta, self.surface, self.inward, self.neighbors, self.params)

    # ---- outside the step ----------------------------------------------------------------------
    def refresh(self) -> None:
        """Neighbours, density and colour at the current positions (after a step they hold the values at r*, where the
        step's PPE needed them): for outputs and metrics."""
        self.neighbors.build(self.state.x, self.params)
        self.update_density()
        self.detect_surface()
        if self.colour is not None:
            self.colour.smooth(self.state, self.neighbors, self.params)

    def fields(self) -> dict[str, np.ndarray]:
        """x (N,2), v (N,2), p, rho, phase, tag as numpy arrays (fluid first, then walls). p is the whole pressure: under the
        hydrostatic split the solved p plus rho0 g_w . x, less, in a closed box, its fluid mean (which keeps the gauge: the
        fluid's volume-mean pressure zero; equal particle volumes); a free surface's pressure is absolute."""
        f = self.state.numpy()
        rho0, gw = self.hydrostatic
        if rho0 > 0.0 and any(gw):
            nf = self.state.fluid_count
            x = f["x"][:nf]
            f["p"][:nf] += rho0 * ((x - (0.0 if self.free is not None else x.mean(axis=0))) @ np.array(gw))
        return f

    def after_checkpoint(self) -> None:
        """What the PPE solver does at a checkpoint so that a run resumed from it takes the same steps as this one: the
        host's starts a fresh hierarchy; the device's hands its hierarchy to the checkpoint (checkpoint_state) and keeps it."""
        self.pressure.at_checkpoint()


class PhaseTimer:
    """Per-phase wall time with device synchronisation; a no-op unless enabled."""

    def __init__(self, enabled: bool = False):
        self.enabled = enabled
        self._last: dict[str, float] = {}

    def __call__(self, name: str):
        return _Timed(self, name)

    def last(self) -> dict[str, float]:
        out, self._last = self._last, {}
        return out


class _Timed:
    def __init__(self, timer: PhaseTimer, name: str):
        self.timer, self.name = timer, name

    def __enter__(self):
        if self.timer.enabled:
            wp.synchronize()
            self.t0 = time.perf_counter()

    def __exit__(self, *exc):
        if self.timer.enabled:
            wp.synchronize()
            self.timer._last[self.name] = self.timer._last.get(self.name, 0.0) + time.perf_counter() - self.t0
        return False
