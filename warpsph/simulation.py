"""Simulation: the clock of a case set up on a device.

What is built once is the scheme (scheme.py: the particles, buffers and stages); this class chooses each step's size
(``choose_dt``), advances to a time (``advance_to``) and runs to the end (``run``). What watches the run is attached as
callbacks: ``on_step`` after every step (the health checks of health.py, then a progress line), ``on_output`` after every
output (the checks that need the output's fields), and the writer of the run folder (output/folder.py).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import warp as wp

from .metrics import evaluate
from .post.frames import Frame, Scene
from .post.render import frame_figure
from .case.checks import velocity_expressions
from .case.load import case_to_dict, load_case as read_case
from .case.particles import jitter_offsets
from .case.schema import Case, Solver, body_acceleration, free_surface
from .errors import PPEError, SimulationError
from .health import RunHealth, warn_at_start
from .scheme import Scheme, StepReport
from .sph.timestep import StepCheck, StepScales, TimeStepLimits, effective_nu_max


def land_step(dt: float, remaining: float) -> float:
    """The step that lands on the end of ``remaining`` in equal steps no longer than dt [s]."""
    if dt >= remaining:
        return remaining
    return remaining / math.ceil(remaining / dt - 1e-9)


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
    """"cpu", "cuda" (the first GPU) or "cuda:N", checked against what Warp sees; ValueError with a one-line reason."""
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


def step_limits(case: Case) -> TimeStepLimits:
    """The case's time-step limits, with its coefficients and with the defaults (the reference step)."""
    walls = [case.wall(side) for side in ("bottom", "top", "left", "right")]
    rho0 = [ph.rho0 for ph in case.phases]
    # a free surface feels the whole gravity (through its pressure under the hydrostatic split)
    g = case.gravity if free_surface(case) else body_acceleration(case)
    scales = StepScales(h=case.h, nu_max=effective_nu_max(rho0, [case.phase_mu(ph) for ph in case.phases]),
                        g=math.hypot(*g), rho_mean=sum(rho0) / len(rho0), sigma=case.sigma,
                        wall_speed=max([math.hypot(*w.velocity) for w in walls if w is not None] + [0.0]))
    return TimeStepLimits(scales, case.solver, Solver())


class Simulation:
    """A case set up on a device, ready to ``run()``; fields readable with ``fields()``."""

    def __init__(self, case: Case, device: str | None = "cpu", profile: bool = False):
        self.case = case
        self.device = resolve_device(device)
        warn_at_start(case)
        self.scheme = Scheme(case, self.device, profile)
        s = self.scheme
        nf = s.state.fluid_count
        rest_volume = np.bincount(s.host_phase, s.host_mass[:nf], len(case.phases)) / [ph.rho0 for ph in case.phases]
        self.health = RunHealth(case, rest_volume)
        self.on_step = [self.health.after_step]  # callbacks(sim, report) after every step
        self.on_output = [self.health.after_output]  # callbacks(sim, fields) after every output (fields: the writer's or None)
        self.limits = step_limits(case)
        self.check = StepCheck(nf, self.device)
        self.last_check = None  # the last step's reduction (sph/timestep.py: StepState)
        self.t = 0.0
        self.steps = 0
        self.u_max = float(np.sqrt((s.state.v.numpy()[:nf] ** 2).sum(axis=1).max()))  # the first step's CFL sees the start
        self.last_report: StepReport | None = None
        self.last_compressive: tuple | None = None  # ((steps, t), metrics.compressive's result) of its last call
        self.wall_before = 0.0  # the time loop's wall time before a resume (restore_checkpoint)
        self._run_t0 = None
        self.exact_velocity = (velocity_expressions("exact_velocity", case.exact_velocity, ("x", "y", "t"))
                               if case.exact_velocity is not None else None)

    @property
    def state(self):
        return self.scheme.state

    # ---- the clock -------------------------------------------------------------------------------
    def choose_dt(self, t_target: float) -> tuple[float, str]:
        """The step toward t_target and the limit that set it (landed on t_target in equal steps)."""
        limits = self.limits.limits(self.u_max)
        if limits:
            name = min(limits, key=limits.get)
            dt = limits[name]
        else:
            name, dt = "output interval", t_target - self.t
        return land_step(dt, t_target - self.t), name

    def step_fraction(self, dt: float, landed: bool = False) -> float:
        """gamma: this step as a share of the step the default time-step coefficients would take (their reference dt_ref).

        ``landed``: dt is choose_dt's step, the case's bound landed on the next output time; then gamma = 1 when that bound
        is dt_ref (the default coefficients give gamma = 1 exactly, landing included). Otherwise gamma = min(1, dt / dt_ref).
        A scene with no time-step bound has no reference: gamma = 1. gamma scales the PPE's two per-step relaxations into
        rates that do not depend on solver.cfl / visc / capillary / dt_max (Scheme.ppe_shares).
        """
        dt_ref = self.limits.reference_dt(self.u_max)
        if not math.isfinite(dt_ref):
            return 1.0
        if landed and min(self.limits.limits(self.u_max).values(), default=math.inf) >= dt_ref:
            return 1.0
        return min(1.0, dt / dt_ref)

    def advance_to(self, t_target: float, on_step=None) -> None:
        """Step until t_target (landing on it exactly); after every step the ``on_step`` callbacks, then on_step(sim, report)
        if given."""
        while self.t < t_target - 1e-12 * max(1.0, abs(t_target)):
            dt, limit = self.choose_dt(t_target)
            gamma = self.step_fraction(dt, landed=True)
            if dt < self.case.solver.dt_min:
                raise SimulationError(f"step {self.steps}, t = {self.t:.6g} s: time step {dt:.3g} s ({limit}) fell below "
                                      f"solver.dt_min = {self.case.solver.dt_min:g} s")
            try:
                rep = self.scheme.step(dt, gamma, self.u_max, limit)
            except PPEError as e:
                raise SimulationError(f"step {self.steps + 1}, t = {self.t:.6g} s: {e}") from None
            self.steps += 1
            self.t = t_target if abs(t_target - (self.t + dt)) < 1e-12 * max(1.0, t_target) else self.t + dt
            self.last_report = rep
            s = self.scheme
            self.last_check = self.check.read(s.state, s.params, s.theta, s.r2_closest, s.surface, s.near)
            self.u_max = self.last_check.u_max
            for callback in self.on_step + ([on_step] if on_step is not None else []):
                callback(self, rep)

    def run(self, writer=None, progress=None) -> RunSummary:
        """Advance to t_end: at every output time the writer's output (writer.output, which returns the output's fields)
        and the ``on_output`` callbacks; progress(sim, report) after every step."""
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
            self.advance_to(target, on_step=progress)
            f = writer.output(self) if writer is not None else None
            for callback in self.on_output:
                callback(self, f)
        wall = time.perf_counter() - t0
        self._run_t0 = None
        s = self.scheme.state
        return RunSummary(self.steps, self.t, wall, s.particle_count, s.fluid_count, self.device, self.wall_before + wall)

    def wall_elapsed(self) -> float:
        """Wall time of the time loop so far, the pieces before a resume included (from their checkpoint)."""
        return self.wall_before + (time.perf_counter() - self._run_t0 if self._run_t0 is not None else 0.0)

    # ---- what a user reads -------------------------------------------------------------------------
    def fields(self) -> dict[str, np.ndarray]:
        """x (N,2), v (N,2), p, rho, phase, tag as numpy arrays (fluid first, then walls); p is the whole pressure."""
        return self.scheme.fields()

    def frame_fields(self) -> dict[str, np.ndarray]:
        """The fields of a frame and of the metrics at the current positions: neighbours, number density and (two phases)
        the smoothed colour ``color`` are recomputed first."""
        self.scheme.refresh()
        f = self.fields()
        if self.scheme.colour is not None:
            f["color"] = self.scheme.colour.color_s.numpy().astype(np.float64)
        if self.scheme.free is not None:  # 1 on the free surface (fluid), 0 elsewhere
            f["surface"] = np.concatenate([self.scheme.surface.numpy(), np.zeros(self.state.wall_count, np.int32)])
        return f

    def metrics(self, f: dict | None = None) -> dict[str, float]:
        """The case's metrics; f: this output's frame_fields, when the caller has them (else they are made here)."""
        return evaluate(self, self.case.metrics, f)

    def plot(self, field: str | None = None):
        """A matplotlib Figure of the particles now, as ``warpsph render`` draws a frame: the phases (the default with two or
        more) or a field ("v", "vx", "vy", "p", "rho", "vorticity"), the walls and the interface."""
        field = field or ("phase" if len(self.case.phases) >= 2 else "v")
        return frame_figure(Frame.from_fields(self.fields(), self.t), Scene.from_resolved(case_to_dict(self.case)), field)

    # ---- the start, checkpoints and resume -----------------------------------------------------------
    def jitter(self, eps: float, seed: int) -> None:
        """Move every fluid particle by eps * dx * U(-1, 1) in x and y (numpy's default_rng(seed)): the start of a
        round-off ensemble member. Call before the first step."""
        s = self.scheme
        nf = s.state.fluid_count
        x = s.state.x.numpy()
        x[:nf] += jitter_offsets(nf, eps, self.case.dx, seed).astype(x.dtype)
        s.state.x.assign(x)
        s.x_old.assign(x[:nf])

    def checkpoint_arrays(self) -> dict[str, np.ndarray]:
        s = self.scheme.state
        return {"x": s.x.numpy(), "v": s.v.numpy(), "p": s.p.numpy(), "rho": s.rho.numpy(),
                **self.scheme.pressure.checkpoint_state(), "t": np.float64(self.t), "steps": np.int64(self.steps),
                "u_max": np.float64(self.u_max), "fluid_count": np.int64(s.fluid_count), "wall_s": np.float64(self.wall_elapsed())}

    def restore_checkpoint(self, data) -> None:
        sch = self.scheme
        s = sch.state
        if int(data["fluid_count"]) != s.fluid_count or len(data["x"]) != s.particle_count:
            raise ValueError("the checkpoint does not match this case (different particle count)")
        s.x.assign(data["x"])
        s.v.assign(data["v"])
        sch.x_old.assign(np.asarray(data["x"])[: s.fluid_count])
        s.p.assign(data["p"])
        s.rho.assign(data["rho"])
        sch.pressure.restore_state(data)
        self.t = float(data["t"])
        self.steps = int(data["steps"])
        self.u_max = float(data["u_max"])
        self.wall_before = float(data["wall_s"]) if "wall_s" in data else 0.0

    def after_checkpoint(self) -> None:
        """The PPE solver's part of a checkpoint (Scheme.after_checkpoint): a resumed run repeats this one's steps."""
        self.scheme.after_checkpoint()


def load_case(path, overrides=None, device: str | None = "cpu") -> Simulation:
    """Read a case file (with dotted-key overrides) and set it up on ``device``."""
    return Simulation(read_case(path, overrides), device=device)
