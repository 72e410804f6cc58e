"""Simulation: connects the case, the particle state, the neighbour list, the PPE and the clock.

``integrator.step`` decides the order of the algorithm; this class owns the buffers, chooses the
time step, checks the run's health every step and hands frames to the output writer.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass

import numpy as np
import warp as wp

from . import metrics as metrics_mod
from .cases import build_particles, jitter_offsets
from .config import Case, Solver, body_acceleration, density_relaxation, hydrostatic_part, velocity_expressions
from .integrator import PhaseTimer, StepReport, step
from .neighbors import NeighborList
from .ppe.assemble import PPEAssembler, PPESystem
from .ppe.solve import PPEError, PressureSolver
from .projection import displace, relax_displacement
from .state import ParticleState, SphParams, make_state
from .shifting import Shifting
from .surface_tension import Interface, fringe_share
from .timestep import BAD_NONFINITE, TimeStepper

log = logging.getLogger("warpsph")
ORDER_WARN = 0.25  # closest fluid pair / dx below which a run warns of particle clustering
VOID_WARN = 0.65  # smallest fluid number density / the lattice's below which a run warns that a void is opening
# The Ohnesorge number below which a scene with surface tension gets a warning at the start (Simulation.__init__; ohnesorge).
# Measured (docs/stability.md section 2.1): failing at 6.4e-4 (Hysing TC1's bubble at rest with both viscosities / 100: voids)
# and 1.8e-4 (a periodic shear layer, sigma 0.3, mu 1e-4: the kinetic energy doubled in 2 s); passing at 0.02 (the oscillating
# drop), 0.064 (TC1), 0.23 (TC2). No run between 6.4e-4 and 0.02.
OHNESORGE_WARN = 3e-3
FRINGE_WARN_EPS = 0.025  # surface_tension.eps_normal above which "drop" costs the CSF force more than 1 % (fringe_share)
COMPRESSIVE_SHARE_WARN = 0.5  # rms div u / rms |grad u| (metrics.compressive) above which, with the next, a run warns
COMPRESSIVE_STRAIN_WARN = 1e-3  # rms div u times the step: the volume change per step that the compression must exceed
# a phase's volume sum m / rho (rho = m Theta at the particles, seed Eq. 26) this far from its rest volume sum m / rho0: the
# particles of that phase have spread apart or crowded together and the projection does not restore their spacing. Measured
# (docs/stability.md section 12): a two-fluid dam break at dx = 0.04 +9.2 % at t = 1 s without the density-invariance term,
# +2.2 % with alpha = 0.03; the shipped cases at most 1.3 % (Hysing TC1's bubble at dx = 0.04); a TC1-like bubble pressed
# against a wall +4.6 % at t = 3 s (section 11).
VOLUME_WARN = 0.03


def land_step(dt: float, remaining: float) -> float:
    """The step that lands on the end of ``remaining`` in equal steps no longer than dt [s]."""
    if dt >= remaining:
        return remaining
    return remaining / math.ceil(remaining / dt - 1e-9)


class SimulationError(RuntimeError):
    """The run cannot go on (blow-up, solver failure, time-step collapse); one-line diagnostic."""


@dataclass
class RunSummary:
    steps: int
    t: float
    wall_s: float
    particle_count: int
    fluid_count: int
    device: str
    wall_total_s: float = float("nan")  # wall_s plus the pieces before a resume (their checkpoint's wall time)


def resolve_device(name: str | None) -> str:
    wp.init()
    if name in (None, "", "cpu"):
        return "cpu"
    if name == "cuda":
        name = "cuda:0"
    if name.startswith("cuda"):
        if wp.get_cuda_device_count() == 0:
            raise ValueError(f"--device {name}: no CUDA device is available (Warp sees only the CPU)")
        try:
            wp.get_device(name)
        except Exception:
            raise ValueError(f"--device {name}: no such device (Warp sees {wp.get_cuda_device_count()} CUDA device(s))") from None
        return name
    raise ValueError(f"--device {name}: expected cpu, cuda or cuda:N")


class Simulation:
    """A case set up on a device, ready to ``run()``; fields readable with ``fields()``."""

    def __init__(self, case: Case, device: str | None = "cpu", profile: bool = False):
        self.case = case
        self.device = resolve_device(device)
        arrays, nf = build_particles(case)
        self.host_mass = arrays["m"].copy()
        self.host_phase = arrays["phase"][:nf].copy()  # particles never change phase
        # each phase's volume at its rest density, sum m / rho0 [m^2] (phase_volume_change)
        self.rest_volume = np.bincount(self.host_phase, self.host_mass[:nf], len(case.phases)) / [ph.rho0 for ph in case.phases]
        self.state: ParticleState = make_state(arrays, nf, self.device)
        self.params = self._params(arrays)
        dev = self.device
        n = self.state.particle_count
        self.phase_mu = wp.array(np.array([case.phase_mu(ph) for ph in case.phases], np.float32), dtype=float, device=dev)
        self.hydrostatic = hydrostatic_part(case)
        self.theta = wp.zeros(n, dtype=float, device=dev)
        self.r2_closest = wp.zeros(n, dtype=float, device=dev)  # squared distance to the closest fluid neighbour [m^2]
        # solver.compensated: the low float32 parts of u and r (u = v + v_lo, r = x + x_lo) and the two velocity updates'
        # rounding errors (integrator.advance_positions); length 1 when off (the kernels do not touch them)
        self.compensated = case.solver.compensated
        self.laplacian_correction = case.solver.laplacian_correction
        # solver.laplacian_correction: each fluid particle's factor on Eq. 13's sum (viscosity.laplacian_normaliser); length 1 when off
        self.lap_c = wp.zeros(nf if self.laplacian_correction else 1, dtype=float, device=dev)
        nc = nf if self.compensated else 1
        self.v_lo, self.x_lo, self.v_star_err, self.v_new_err = (wp.zeros(nc, dtype=wp.vec2, device=dev) for _ in range(4))
        # r^n, written by each step's position prediction (step 1); the start's positions until the first step
        self.x_old = wp.array(self.state.x.numpy()[:nf], dtype=wp.vec2, device=dev)
        self.v_star = wp.zeros(n, dtype=wp.vec2, device=dev)
        self.v_new = wp.zeros(nf, dtype=wp.vec2, device=dev)
        self.accel_extra = wp.zeros(nf, dtype=wp.vec2, device=dev)
        mus = {case.phase_mu(ph) for ph in case.phases}
        self.viscosity_jump = len(mus) > 1 and case.solver.viscous_transpose  # the transpose stress term
        # 0: no transpose stress; 1: divided by rho_a; 2: by the pair density (viscosity.predict_velocity)
        self.transpose_mode = 0 if not self.viscosity_jump else (2 if case.solver.viscous_transpose_density == "pair" else 1)
        self.grad_v = wp.zeros(nf if self.viscosity_jump else 1, dtype=wp.mat22, device=dev)
        self.dt_array = wp.zeros(1, dtype=float, device=dev)
        self.neighbors = NeighborList(n, nf, self.params, dev)
        s = case.solver
        backend = s.ppe_backend if s.ppe_backend != "auto" else ("device" if self.device.startswith("cuda") else "host")
        graph = s.ppe_graph and self.device.startswith("cuda")
        self.assembler = PPEAssembler(nf, dev, renormalised=s.divergence == "renormalised", compatible=s.divergence == "compatible",
                                      psi_backend=backend, graph=graph)
        self.pressure_solver = PressureSolver(s.ppe_tol, s.ppe_maxiter, s.ppe_amg, s.ppe_rebuild_factor, s.ppe_rebuild_every,
                                              s.ppe_precond, s.ppe_auto_threshold)
        self.p_host = np.zeros(nf)  # the host backend's warm start (float64); the device backend keeps its own, device_ppe.p
        self.wall_before = 0.0  # the time loop's wall time before a resume (restore_checkpoint)
        self._run_t0 = None
        self.last_system = None  # the PPE system the last integrator.assemble_ppe built (solve_ppe solves it on the device backend)
        self.device_ppe = None
        if backend == "device":
            from .ppe.device_amg import DevicePressureSolver

            unused = [k for k in ("ppe_precond", "ppe_amg", "ppe_auto_threshold") if getattr(s, k) != getattr(Solver(), k)]
            if unused:
                log.warning("solver.%s: chooses the host PPE solver; the device backend (solver.ppe_backend, \"auto\" on CUDA) "
                            "always uses its Ruge-Stuben AMG-PCG (docs/method.md, PPE)", ", solver.".join(unused))

            self.device_ppe = DevicePressureSolver(nf, dev, s.ppe_tol, s.ppe_maxiter, s.ppe_rebuild_factor, s.ppe_rebuild_every,
                                                  graph=graph)
            self.pressure_solver = self.device_ppe
        # solver.density_relaxation_form = "position": the term's own solve (on the PPE's backend, created at the first
        # step that needs it) and the displacement it gives (integrator.step, 9b)
        self.relax_positions = s.density_relaxation_form == "position"
        self.relax_solver = None
        self.p_relax = wp.zeros(nf if self.relax_positions else 1, dtype=float, device=dev)
        self.dr_relax = wp.zeros(nf if self.relax_positions else 1, dtype=wp.vec2, device=dev)
        self.stepper = TimeStepper(case, nf, dev)
        # alpha of the PPE's density-invariance term (Asai et al. 2012), 0: off; resolved by config.validate, and a
        # Case built around it gets the same default
        self.density_relax = density_relaxation(case)
        self.timer = PhaseTimer(profile)
        self.interface = None  # colour and normals: scenes with two or more phases only
        if len(case.phases) >= 2:
            st = case.surface_tension
            self.interface = Interface(self, sigma=st.sigma if st else 0.0, eps=st.eps_normal if st else 0.01,
                                       force=st.force if st else "mean", curvature=st.curvature if st else "particle",
                                       fringe=st.fringe if st else "drop")
            if st is not None and st.sigma > 0:
                oh, length = ohnesorge(case)
                if oh < OHNESORGE_WARN:
                    log.warning("surface_tension: the Ohnesorge number mu / sqrt(rho sigma L) is %.2g at most over the phases "
                                "(L = %g m, the box's smaller side), below %g: at such viscosities the CSF's spurious currents "
                                "grew until voids opened or the flow gained energy it has no source for (docs/stability.md "
                                "section 2.1); watch kinetic_energy", oh, length, OHNESORGE_WARN)
                if st.fringe == "drop" and st.eps_normal > FRINGE_WARN_EPS:  # fringe_share(0.025) = 1 %; the default's is 0.34 %
                    share = fringe_share(st.eps_normal)
                    log.warning('surface_tension.eps_normal = %g with fringe = "drop": the particles whose normal it rejects '
                                "carry %.1f %% of the interface's colour gradient and get no force, so the CSF force and the "
                                'Laplace jump fall short by about that at every dx; fringe = "extend" keeps it '
                                "(docs/method.md, Surface tension)", st.eps_normal, 100 * share)
        self.shifting = None
        sh = case.shifting
        form_keys = {"xu": ("coefficient",), "fickian": ("diffusion", "speed_floor")}  # the keys only one form reads
        for form, keys in form_keys.items() if sh.enabled else ():
            for key in keys:
                if sh.form != form and getattr(sh, key) != getattr(type(sh)(), key):
                    log.warning('shifting.%s: not used by shifting.form = "%s" (it belongs to "%s"; this form\'s strength '
                                'is shifting.%s)', key, sh.form, form, form_keys[sh.form][0])
        if sh.enabled:
            self.shifting = Shifting(self, sh.coefficient, sh.interface_factor, sh.conserve_centroid, sh.form, sh.diffusion,
                                     sh.speed_floor)
        self.t = 0.0
        self.steps = 0
        self.last_report: StepReport | None = None
        self._order_warned = float("inf")
        self._compressive_warned = 0.0
        self._volume_warned = [0.0] * len(case.phases)
        self.last_compressive: tuple | None = None  # ((steps, t), metrics.compressive's result) of its last call
        self._void_warned = 1.0
        self.u_max = float(np.sqrt((arrays["v"][:nf] ** 2).sum(axis=1).max()))  # the first step's CFL sees the initial field
        self.exact_velocity = (velocity_expressions("exact_velocity", case.exact_velocity, ("x", "y", "t"))
                               if case.exact_velocity is not None else None)

    def _params(self, arrays) -> SphParams:
        c = self.case
        prm = SphParams()
        prm.h = c.h
        prm.dx = c.dx
        prm.radius = 3.0 * c.h
        prm.eta2 = c.solver.eta2_factor * c.h * c.h
        prm.gravity = wp.vec2(*body_acceleration(c))  # g, less g_w under solver.hydrostatic = "split"
        prm.lower = wp.vec2(*c.domain.lower)
        prm.upper = wp.vec2(*c.domain.upper)
        prm.periodic_x = int(c.domain.periodic[0])
        prm.periodic_y = int(c.domain.periodic[1])
        nx = max(1, round((c.domain.upper[0] - c.domain.lower[0]) / c.dx))
        ny = max(1, round((c.domain.upper[1] - c.domain.lower[1]) / c.dx))
        prm.wall_volume = (c.domain.upper[0] - c.domain.lower[0]) / nx * (c.domain.upper[1] - c.domain.lower[1]) / ny
        prm.beta_max = c.solver.beta_max
        prm.fluid_count = self.state.fluid_count
        return prm

    # ---------------------------------------------------------------------------------------------
    def fields(self) -> dict[str, np.ndarray]:
        """x (N,2), v (N,2), p, rho, phase, tag as numpy arrays (fluid first, then walls). p is the whole pressure: under
        solver.hydrostatic = "split" the solved p plus rho0 g_w . (x - the fluid's mean position), which keeps the
        gauge (the fluid's volume-mean pressure zero; equal particle volumes)."""
        f = self.state.numpy()
        rho0, gw = self.hydrostatic
        if rho0 > 0.0 and any(gw):
            nf = self.state.fluid_count
            x = f["x"][:nf]
            f["p"][:nf] += rho0 * ((x - x.mean(axis=0)) @ np.array(gw))
        return f

    def frame_fields(self) -> dict[str, np.ndarray]:
        """Fields written to a VTK frame and read by the metrics, at the current positions: the neighbours, the number
        density (and the colour) are recomputed first, since after a step they hold the values at the predicted positions
        r*, where the step's PPE needed them (the phase colour is added by the two-phase module)."""
        self.refresh_diagnostics()
        f = self.fields()
        if self.interface is not None:
            f["color"] = self.interface.color_host(self)
        return f

    def refresh_diagnostics(self) -> None:
        """Neighbours, density and colour at the current positions (for outputs and metrics)."""
        from .integrator import update_density

        self.neighbors.build(self.state.x, self.params)
        update_density(self)
        if self.interface is not None:
            self.interface.compute_color_only(self)

    def relax_displacement(self, matrix) -> None:
        """solver.density_relaxation_form = "position": solve A p_alpha = b_relax (the term's right-hand side) on the matrix
        this step assembled at r* (its PPESystem on the device backend, its scipy CSR on the host) and store the
        displacement -dt^2 grad p_alpha / rho in dr_relax (integrator.step, 9b)."""
        asm, s, nf, sv = self.assembler, self.state, self.state.fluid_count, self.case.solver
        if self.device_ppe is not None:
            if self.relax_solver is None:
                from .ppe.device_amg import DevicePressureSolver

                self.relax_solver = DevicePressureSolver(nf, self.device, sv.ppe_tol, sv.ppe_maxiter, sv.ppe_rebuild_factor,
                                                         sv.ppe_rebuild_every, graph=sv.ppe_graph and self.device.startswith("cuda"))
            m = matrix
            rep = self.relax_solver.solve(PPESystem(m.indptr, m.indices, m.data, asm.b_relax, m.n, m.nnz, m.max_row), self.theta,
                                          self.p_relax)
        else:
            if self.relax_solver is None:
                self.relax_solver = PressureSolver(sv.ppe_tol, sv.ppe_maxiter, sv.ppe_amg, sv.ppe_rebuild_factor,
                                                   sv.ppe_rebuild_every, sv.ppe_precond, sv.ppe_auto_threshold)
                self.p_relax_host = np.zeros(nf)
            vol = 1.0 / self.theta.numpy()[:nf].astype(np.float64)
            self.p_relax_host, rep = self.relax_solver.solve(matrix, asm.b_relax.numpy()[:nf], self.p_relax_host, vol)
            self.p_relax.assign(self.p_relax_host.astype(np.float32))
        if not rep.converged:
            raise PPEError(f"the density-invariance term's own solve (solver.density_relaxation_form = \"position\") did not "
                           f"converge (relative residual {rep.residual:.1e} after {rep.iterations} iterations)")
        nl = self.neighbors
        wp.launch(relax_displacement, dim=nf, inputs=[s.x, self.p_relax, self.theta, s.rho, s.tag, nl.start, nl.nbr, self.params,
                                                      self.dt_array], outputs=[self.dr_relax], device=self.device)

    def apply_relax_displacement(self) -> None:
        wp.launch(displace, dim=self.state.fluid_count, inputs=[self.dr_relax, self.params], outputs=[self.state.x], device=self.device)

    def jitter(self, eps: float, seed: int) -> None:
        """Move every fluid particle by eps * dx * U(-1, 1) in x and y (numpy's default_rng(seed)): the start of a
        round-off ensemble member (benchmarks/tc1_ensemble.py, oscillating_drop.py). Call before the first step."""
        nf = self.state.fluid_count
        x = self.state.x.numpy()
        x[:nf] += jitter_offsets(nf, eps, self.case.dx, seed).astype(x.dtype)
        self.state.x.assign(x)
        self.x_old.assign(x[:nf])

    def checkpoint_arrays(self) -> dict[str, np.ndarray]:
        s = self.state
        return {
            "x": s.x.numpy(), "v": s.v.numpy(), "p": s.p.numpy(), "rho": s.rho.numpy(),
            "p_host": self.device_ppe.p.numpy() if self.device_ppe is not None else self.p_host, "t": np.float64(self.t), "steps": np.int64(self.steps),
            "u_max": np.float64(self.u_max), "fluid_count": np.int64(s.fluid_count), "wall_s": np.float64(self.wall_elapsed()),
            **({"x_lo": self.x_lo.numpy(), "v_lo": self.v_lo.numpy()} if self.compensated else {}),
        }

    def restore_checkpoint(self, data) -> None:
        s = self.state
        if int(data["fluid_count"]) != s.fluid_count or len(data["x"]) != s.particle_count:
            raise ValueError("the checkpoint does not match this case (different particle count)")
        s.x.assign(data["x"])
        s.v.assign(data["v"])
        self.x_old.assign(np.asarray(data["x"])[: s.fluid_count])
        s.p.assign(data["p"])
        s.rho.assign(data["rho"])
        self.p_host = np.array(data["p_host"], dtype=np.float64)
        if self.device_ppe is not None:
            self.device_ppe.p.assign(self.p_host)
        self.t = float(data["t"])
        self.steps = int(data["steps"])
        self.u_max = float(data["u_max"])
        if self.compensated and "v_lo" in data:
            self.x_lo.assign(data["x_lo"])
            self.v_lo.assign(data["v_lo"])
        else:
            self.x_lo.zero_()
            self.v_lo.zero_()
        self.wall_before = float(data["wall_s"]) if "wall_s" in data else 0.0
        self.reset_solvers()

    def reset_solvers(self) -> None:
        """Start every linear solve afresh (hierarchy and warm start): called at each checkpoint and at a resume from one,
        so that a resumed run takes the same steps as the uninterrupted one (the PPE's warm start is in the checkpoint)."""
        self.pressure_solver.reset()
        self.relax_solver = None  # rebuilt at its next use, from a zero warm start (relax_displacement)
        self.assembler.reset_solvers()

    def wall_elapsed(self) -> float:
        """Wall time of the time loop so far, the pieces before a resume included (from their checkpoint)."""
        return self.wall_before + (time.perf_counter() - self._run_t0 if self._run_t0 is not None else 0.0)

    def choose_dt(self, t_target: float) -> tuple[float, str]:
        limits = self.stepper.limits(self.u_max)
        if limits:
            name = min(limits, key=limits.get)
            dt = limits[name]
        else:
            name, dt = "output interval", t_target - self.t
        return land_step(dt, t_target - self.t), name

    def step_fraction(self, dt: float, landed: bool = False) -> float:
        """gamma: this step as a share of the step the default time-step coefficients would take.

        dt_ref is TimeStepper.reference_dt (cfl, visc, force, capillary at their defaults; no dt_max). ``landed``: dt is
        choose_dt's step, the case's bound landed on the next output time; then gamma = 1 when that bound is dt_ref (the
        default coefficients give gamma = 1 exactly, landing included). Otherwise gamma = min(1, dt / dt_ref) with the step
        as taken. A scene with no time-step bound at all has no reference: gamma = 1.
        (Until 2026-12-18 dt_ref was landed on the time left instead, which shrinks to what is left near every output
        time: at a quarter of the default step the last steps before each output got gamma = 1/3, 1/2 and 1 instead of
        1/4, and the outputs sampled the velocity right after a full projection; docs/validation.md section 2.15.)
        gamma scales the two per-step relaxations of the PPE into rates that do not depend on solver.cfl / visc /
        capillary / dt_max (ppe_shares): the density-invariance term and, with solver.reprojection = "rate",
        the share of u^n's divergence and wall-normal velocity the step removes (docs/method.md, "Projection at a rate").
        """
        dt_ref = self.stepper.reference_dt(self.u_max)
        if not math.isfinite(dt_ref):
            return 1.0
        if landed and min(self.stepper.limits(self.u_max).values(), default=math.inf) >= dt_ref:
            return 1.0
        return min(1.0, dt / dt_ref)

    def ppe_shares(self, gamma: float) -> tuple[float, float]:
        """(alpha_dt, keep) of a step of share gamma (step_fraction) of the default coefficients' step.

        keep = 1 - gamma with solver.reprojection = "rate" (else 0): the share of u^n the PPE's source leaves out.
        alpha_dt: solver.density_relaxation = alpha is the fraction of the number-density error removed in a step of the
        reference size, and a shorter step removes proportionally less, so the relaxation per second does not change when
        solver.cfl, visc, capillary or dt_max shorten the steps (with alpha per step, as Asai et al. 2012 write it, halving
        the steps moved Hysing TC1's y_c(3) at dx = 1/80 by +0.34 %, docs/validation.md section 2.5). With "step" that is
        alpha_dt = alpha gamma. With "rate" it is alpha gamma^2 (changed 2026-12-17): the velocity the term sets off stays
        in u^n, whose divergence a step then removes only a share gamma of, so it builds up over about 1 / gamma steps
        (u = keep u + alpha_dt e / dt settles at alpha_dt e / (gamma dt)); with alpha gamma the term removed alpha per step
        again at any gamma < 1 (a disordered periodic box relaxed 2.4x further in 0.5 s at gamma = 1/4, and TC1 at
        1/40 moved with the step as it did not with alpha = 0: docs/validation.md section 2.11; tests/test_ppe.py). With
        solver.density_relaxation_form = "position" the term moves the particles and sets off no velocity: alpha gamma.
        """
        keep = 1.0 - gamma if self.case.solver.reprojection != "step" else 0.0
        if keep > 0.0 and not self.relax_positions:  # the "position" form sets off no velocity: alpha gamma
            return self.density_relax * gamma * gamma, keep
        return self.density_relax * gamma, keep

    def advance_to(self, t_target: float, on_step=None) -> None:
        """Step until t_target (landing on it exactly)."""
        while self.t < t_target - 1e-12 * max(1.0, abs(t_target)):
            dt, limit = self.choose_dt(t_target)
            gamma = self.step_fraction(dt, landed=True)
            if dt < self.case.solver.dt_min:
                raise SimulationError(f"step {self.steps}, t = {self.t:.6g} s: time step {dt:.3g} s ({limit}) fell below solver.dt_min = {self.case.solver.dt_min:g} s")
            try:
                rep = step(self, dt, limit, gamma)
            except PPEError as e:
                raise SimulationError(f"step {self.steps + 1}, t = {self.t:.6g} s: {e}") from None
            self.steps += 1
            self.t = t_target if abs(t_target - (self.t + dt)) < 1e-12 * max(1.0, t_target) else self.t + dt
            self.last_report = rep
            health = self.stepper.check(self.state, self.params, self.theta, self.r2_closest)
            self.u_max = health.u_max
            if health.flag:
                xw = self.state.x.numpy()[health.where]
                what = ("a non-finite velocity, pressure or position" if health.flag == BAD_NONFINITE
                        else "a particle outside the fluid box (through a wall)")
                raise SimulationError(f"step {self.steps}, t = {self.t:.6g} s: {what} at particle {health.where}, "
                                      f"x = ({xw[0]:.4g}, {xw[1]:.4g}) m")
            if not rep.ppe_converged:
                raise SimulationError(
                    f"step {self.steps}, t = {self.t:.6g} s: the PPE did not reach solver.ppe_tol = {self.case.solver.ppe_tol:g} "
                    f"in {rep.ppe_iterations} iterations (residual {rep.ppe_residual:.3g})")
            self.check_order(health.closest_pair)  # every step: a collision that heals before the next output is still seen
            self.check_voids(health.density_min)
            if on_step is not None:
                on_step(self, rep)

    def check_order(self, q: float | None = None) -> float:
        """Closest fluid pair / dx; warns (once, then each time it halves) below ORDER_WARN.

        Without shifting the projection method clusters particles along streamlines until voids open
        and the time step collapses (Rayleigh-Taylor at dx = 0.01: closest pair 0.17 dx at t* = 2, the run
        stopped at t* = 4.87; docs/stability.md section 1). The warning comes long before the stop.
        The run checks every step with q, the closest pair its density pass saw (at r*, pairs within the kernel's
        support); without q it is computed here at the current positions.
        """
        if q is None:
            q = metrics_mod.closest_pair(self.state.x.numpy()[: self.state.fluid_count]) / self.case.dx
        if q < ORDER_WARN and q < 0.5 * self._order_warned:
            self._order_warned = q
            hint = "particle shifting is off (shifting.enabled)" if self.shifting is None else "consider a smaller time step"
            log.warning("t = %.4g s (step %d): particles are clustering (closest pair %.3g dx); results degrade and the time "
                        "step may collapse: %s; docs/stability.md section 1", self.t, self.steps, q, hint)
        return q

    def check_compressive(self, f: dict | None = None) -> dict[str, float]:
        """At each output: warns (once, then each time it grows tenfold) when the velocity is mostly compression
        (metrics.compressive: div_share above COMPRESSIVE_SHARE_WARN) and that compression changes particle volumes by more
        than COMPRESSIVE_STRAIN_WARN per step. An incompressible flow keeps div_share at a few hundredths; a fluid at rest
        carries a compressive residue too small to count (div_strain 4e-5 per step in a 0.9 m deep tank of water at
        dx = 0.025). Stably stratified layers at low viscosity grow such a mode until voids open (docs/stability.md section 10):
        with outputs every 0.05 s the warning comes at t = 0.4 s there, the void stop at t = 1.4 s."""
        memo = self.last_compressive  # the "compressive" metric of this output, when the case lists it
        c = memo[1] if memo is not None and memo[0] == (self.steps, self.t) else metrics_mod.compressive(self, f)
        if c["div_share"] > COMPRESSIVE_SHARE_WARN and c["div_strain"] > max(COMPRESSIVE_STRAIN_WARN, 10.0 * self._compressive_warned):
            self._compressive_warned = c["div_strain"]
            log.warning("t = %.4g s (step %d): the velocity is mostly compression (rms div u = %.2f of rms |grad u|, changing "
                        "particle volumes by %.2g per step): the projection is not holding the flow incompressible and the "
                        "results are not to be trusted; docs/stability.md section 10", self.t, self.steps, c["div_share"],
                        c["div_strain"])
        return c

    def phase_volume_change(self) -> list[float]:
        """Per phase, sum m / rho over its particles (rho = m Theta where they are now) over sum m / rho0, minus 1. Reads
        rho as the last density update left it: call after an output (frame_fields) or a refresh_diagnostics."""
        nf = self.state.fluid_count
        vol = np.bincount(self.host_phase, self.host_mass[:nf] / self.state.rho.numpy()[:nf], len(self.case.phases))
        return [float(v / r - 1.0) if r > 0 else 0.0 for v, r in zip(vol, self.rest_volume)]

    def check_volume(self) -> list[float]:
        """At each output (after check_compressive, whose refresh the density is from): warns when a phase's volume has
        changed by more than VOLUME_WARN, and again each time the change doubles."""
        change = self.phase_volume_change()
        for k, c in enumerate(change):
            if abs(c) > max(VOLUME_WARN, 2.0 * self._volume_warned[k]):
                self._volume_warned[k] = abs(c)
                hint = ("raise solver.density_relaxation (the density-invariance term, now "
                        f"{self.case.solver.density_relaxation:g})")
                log.warning("t = %.4g s (step %d): the volume of phase %s (sum m / rho at its particles' number density) is "
                            "%.1f %% %s its rest volume: its particles have %s and the projection is not restoring their "
                            "spacing; %s; docs/stability.md section 12", self.t, self.steps, self.case.phases[k].name,
                            100.0 * abs(c), "above" if c > 0 else "below", "spread apart" if c > 0 else "crowded together", hint)
        return change

    def check_voids(self, q: float | None = None) -> float:
        """Smallest fluid number density over the lattice's, Theta_a * cell (1 on the start lattice); warns below
        VOID_WARN (then each time it falls another 0.1) and stops the run below solver.void_stop.

        In a confined incompressible flow it stays near 1 (over whole runs: 0.73 for Hysing TC1 at dx = 1/40, 0.83 and
        more at 1/80, 0.90 for Rayleigh-Taylor at dx = 0.02, 1.0 for Couette); a void makes the particles on its rim
        see an emptied kernel support. Particle shifting too weak for the flow opens voids:
        Hysing TC1 with shifting.coefficient = 0.02 rose 1.8 % too fast at dx = 1/80 (minimum 0.58) and at 1/160 a
        cavity opened at the bubble's rear (0.31 at t = 1.85 s); without shifting, 0.48 at 1/40 (docs/stability.md section 6).
        The run checks every step with q, the minimum its check kernel reduced; the place is looked up only to report it.
        """
        stop = self.case.solver.void_stop

        def quiet(q: float) -> bool:  # nothing new to report
            return q >= stop and (q >= VOID_WARN or q > self._void_warned - 0.1)

        if q is not None and quiet(q):  # (no read-back)
            return q
        nf = self.state.fluid_count
        q_all = self.theta.numpy()[:nf] * self.params.wall_volume
        i = int(np.argmin(q_all))
        q = float(q_all[i])
        if quiet(q):
            return q
        x = self.state.x.numpy()[i]
        hint = ("particle shifting is off (shifting.enabled)" if self.shifting is None
                else f"particle shifting may be too weak for this flow ({self.shifting.strength_key()})")
        digits = 4 if q < stop else 2  # a stop never reads "0.40 ... below 0.4"
        where = f"near x = ({x[0]:.4g}, {x[1]:.4g}) m: number density {q:.{digits}f} of the lattice's"
        if q < stop:
            raise SimulationError(f"step {self.steps}, t = {self.t:.6g} s: a void has opened {where} (below solver.void_stop = "
                                  f"{stop:g}); {hint}; docs/stability.md section 6")
        self._void_warned = q
        log.warning("t = %.4g s (step %d): a void is opening %s; results degrade: %s; docs/stability.md section 6", self.t,
                    self.steps, where, hint)
        return q

    def metrics(self, f: dict | None = None) -> dict[str, float]:
        """The case's metrics; f: this output's frame_fields, when the caller has them (else they are made here)."""
        return metrics_mod.evaluate(self, self.case.metrics, f)

    def run(self, writer=None, progress=None) -> RunSummary:
        """Advance to t_end, writing an output at every output time."""
        t0 = self._run_t0 = time.perf_counter()
        every = self.case.output_every
        if writer is not None and self.steps == 0 and not writer.rows:  # a resume from the step-0 checkpoint has its t = 0 row
            writer.output(self)
        k = math.floor(self.t / every + 1e-9)  # the last output time at or before t (a resume may change the interval)
        while self.t < self.case.t_end - 1e-12 * self.case.t_end:
            k += 1
            target = min(k * every, self.case.t_end)
            if target <= self.t:
                continue
            self.advance_to(target, on_step=progress)  # checks clustering and voids every step
            f = writer.output(self) if writer is not None else None
            self.check_compressive(f)
            self.check_volume()
        wall = time.perf_counter() - t0
        self._run_t0 = None
        return RunSummary(self.steps, self.t, wall, self.state.particle_count, self.state.fluid_count, self.device,
                          self.wall_before + wall)


def ohnesorge(case: Case) -> tuple[float, float]:
    """(Oh, L): the largest over the phases of mu / sqrt(rho0 sigma L), L the box's smaller side (the most viscous phase is
    the one that damps the CSF's spurious currents)."""
    length = min(u - lo for u, lo in zip(case.domain.upper, case.domain.lower))
    sigma = case.surface_tension.sigma
    return max(case.phase_mu(ph) / math.sqrt(ph.rho0 * sigma * length) for ph in case.phases), length


def load_case(path, overrides=None, device: str | None = "cpu") -> Simulation:
    """Read a case file (with dotted-key overrides) and set it up on ``device``."""
    from .config import load_case as _load

    return Simulation(_load(path, overrides), device=device)
