"""What watches a run: checks after every step and at every output, and the warnings at its start (docs/limits.md).

A check that finds the run cannot go on raises SimulationError naming the step, time, quantity and place; one that finds
it degrading warns once, then again each time the symptom grows by a set factor.
"""

from __future__ import annotations

import logging
import math

import numpy as np

from .metrics import compressive
from .case.schema import Case
from .errors import SimulationError
from .sph.timestep import BAD_NONFINITE, StepState

log = logging.getLogger("warpsph")

ORDER_WARN = 0.25  # closest fluid pair / dx below which a run warns of particle clustering
VOID_WARN = 0.65  # smallest fluid number density / the lattice's below which a run warns that a void is opening
VOID_STOP = 0.4  # ... and below which it stops: the void has opened
# The Ohnesorge number below which a scene with surface tension gets a warning at the start. Measured (docs/limits.md):
# failing at 6.4e-4 (Hysing TC1's bubble at rest with both viscosities / 100: voids) and 1.8e-4 (a periodic shear layer:
# the kinetic energy doubled in 2 s); passing at 0.02 (the oscillating drop), 0.064 (TC1), 0.23 (TC2).
OHNESORGE_WARN = 3e-3
# the share of the fluid particles on a free surface above which a run stops: most of its pressure is then imposed, the
# fluid films and drops under two supports thick (a dam break at L/dx = 25: 15 % at the impact on the far wall)
SURFACE_SHARE_STOP = 0.5
COMPRESSIVE_SHARE_WARN = 0.5  # rms div u / rms |grad u| (metrics.compressive) above which, with the next, a run warns
COMPRESSIVE_STRAIN_WARN = 1e-3  # rms div u times the step: the volume change per step that the compression must exceed
# a phase's volume sum m / rho (rho = m Theta at the particles, seed Eq. 26) this far from its rest volume sum m / rho0:
# its particles have spread apart or crowded together and the projection does not restore their spacing (a two-fluid
# dam break at dx = 0.04: +9.2 % at t = 1 s without the density-invariance term; the shipped cases at most 1.3 %)
VOLUME_WARN = 0.03


def ohnesorge(case: Case) -> tuple[float, float]:
    """(Oh, L): the largest over the phases of mu / sqrt(rho0 sigma L), L the box's smaller side (the most viscous phase is
    the one that damps the CSF's spurious currents)."""
    length = min(u - lo for u, lo in zip(case.domain.upper, case.domain.lower))
    return max(case.phase_mu(ph) / math.sqrt(ph.rho0 * case.sigma * length) for ph in case.phases), length


def warn_at_start(case: Case) -> None:
    """The scene's known limits, said before the first step."""
    if case.sigma > 0:
        oh, length = ohnesorge(case)
        if oh < OHNESORGE_WARN:
            log.warning("surface_tension: the Ohnesorge number mu / sqrt(rho sigma L) is %.2g at most over the phases (L = %g m, "
                        "the box's smaller side), below %g: at such viscosities the CSF's spurious currents grew until voids "
                        "opened or the flow gained energy it has no source for (docs/limits.md); watch kinetic_energy",
                        oh, length, OHNESORGE_WARN)


class RunHealth:
    """The checks of one run, with what each has warned of so far."""

    def __init__(self, case: Case, rest_volume: np.ndarray):
        self.case = case
        self.rest_volume = rest_volume  # each phase's sum m / rho0 [m^2]
        self.order_warned = math.inf
        self.void_warned = 1.0
        self.compressive_warned = 0.0
        self.volume_warned = [0.0] * len(case.phases)

    # -- after every step --------------------------------------------------------------------------
    def after_step(self, sim, report) -> None:
        """The checks of a step, from its report and the reduction the clock read after it (sim.last_check)."""
        st: StepState = sim.last_check
        if st.flag:
            xw = sim.scheme.state.x.numpy()[st.where]
            what = ("a non-finite velocity, pressure or position" if st.flag == BAD_NONFINITE
                    else "a particle outside the fluid box (through a wall)")
            raise SimulationError(f"step {sim.steps}, t = {sim.t:.6g} s: {what} at particle {st.where}, "
                                  f"x = ({xw[0]:.4g}, {xw[1]:.4g}) m")
        if not report.ppe_converged:
            raise SimulationError(f"step {sim.steps}, t = {sim.t:.6g} s: the PPE did not reach solver.ppe_tol = "
                                  f"{self.case.solver.ppe_tol:g} in {report.ppe_iterations} iterations (residual "
                                  f"{report.ppe_residual:.3g})")
        if st.surface_share > SURFACE_SHARE_STOP:
            raise SimulationError(f"step {sim.steps}, t = {sim.t:.6g} s: {st.surface_share:.0%} of the fluid's particles are on "
                                  "a free surface: the fluid has broken up into films and drops thinner than the kernel's "
                                  "support, whose pressure is imposed rather than solved; refine dx")
        self.check_order(sim, st.closest_pair)  # every step: a collision that heals before the next output is still seen
        self.check_voids(sim, st.density_min)

    def check_order(self, sim, q: float) -> None:
        """Closest fluid pair / dx q (as the step's density pass saw it); warns (once, then each time it halves) below
        ORDER_WARN. Without shifting the projection method clusters particles along streamlines until voids open and the
        time step collapses (Rayleigh-Taylor at dx = 0.01: closest pair 0.17 dx at t* = 2, a stop at t* = 4.87)."""
        if q < ORDER_WARN and q < 0.5 * self.order_warned:
            self.order_warned = q
            hint = "particle shifting is off (shifting.enabled)" if not self.case.shifting.enabled else "consider a smaller time step"
            log.warning("t = %.4g s (step %d): particles are clustering (closest pair %.3g dx); results degrade and the time "
                        "step may collapse: %s; docs/limits.md", sim.t, sim.steps, q, hint)

    def check_voids(self, sim, q: float) -> None:
        """Smallest fluid number density over the lattice's q (1 on the start lattice); warns below VOID_WARN (then each
        time it falls another 0.1) and stops below VOID_STOP. In a confined incompressible flow it stays near 1 (0.73
        for Hysing TC1 at dx = 1/40, 0.90 for Rayleigh-Taylor at dx = 0.02); a void makes the particles on its rim see an
        emptied kernel support. The place is looked up only to report it."""

        def quiet(q: float) -> bool:  # nothing new to report
            return q >= VOID_STOP and (q >= VOID_WARN or q > self.void_warned - 0.1)

        if quiet(q):
            return
        s = sim.scheme
        q_all = s.theta.numpy()[: s.state.fluid_count] * s.params.wall_volume
        q_all[s.near.numpy() != 0] = np.inf  # a support that reaches a free surface is truncated, not a void
        i = int(np.argmin(q_all))
        q = float(q_all[i])
        if quiet(q):
            return
        x = s.state.x.numpy()[i]
        sh = self.case.shifting
        hint = ("particle shifting is off (shifting.enabled)" if not sh.enabled
                else f"particle shifting may be too weak for this flow (shifting.coefficient = {sh.coefficient:g})")
        digits = 4 if q < VOID_STOP else 2  # a stop never reads "0.40 ... below 0.4"
        where = f"near x = ({x[0]:.4g}, {x[1]:.4g}) m: number density {q:.{digits}f} of the lattice's"
        if q < VOID_STOP:
            raise SimulationError(f"step {sim.steps}, t = {sim.t:.6g} s: a void has opened {where} (below {VOID_STOP:g}); "
                                  f"{hint}; docs/limits.md")
        self.void_warned = q
        log.warning("t = %.4g s (step %d): a void is opening %s; results degrade: %s; docs/limits.md", sim.t, sim.steps,
                    where, hint)

    # -- at every output -------------------------------------------------------------------------
    def after_output(self, sim, f: dict | None) -> None:
        """The checks of an output (f: its fields, when the writer made them)."""
        self.check_compressive(sim, f)
        self.check_volume(sim)

    def check_compressive(self, sim, f: dict | None = None) -> dict[str, float]:
        """Warns (once, then each time it grows tenfold) when the velocity is mostly compression (metrics.compressive:
        div_share above COMPRESSIVE_SHARE_WARN) and that compression changes particle volumes by more than
        COMPRESSIVE_STRAIN_WARN per step. An incompressible flow keeps div_share at a few hundredths; stably stratified
        layers at low viscosity grow such a mode until voids open (docs/limits.md)."""
        memo = sim.last_compressive  # the "compressive" metric of this output, when the case lists it
        c = memo[1] if memo is not None and memo[0] == (sim.steps, sim.t) else compressive(sim, f)
        if c["div_share"] > COMPRESSIVE_SHARE_WARN and c["div_strain"] > max(COMPRESSIVE_STRAIN_WARN, 10.0 * self.compressive_warned):
            self.compressive_warned = c["div_strain"]
            log.warning("t = %.4g s (step %d): the velocity is mostly compression (rms div u = %.2f of rms |grad u|, changing "
                        "particle volumes by %.2g per step): the projection is not holding the flow incompressible and the "
                        "results are not to be trusted; docs/limits.md", sim.t, sim.steps, c["div_share"], c["div_strain"])
        return c

    def phase_volume_change(self, sim) -> list[float]:
        """Per phase, sum m / rho over its particles (rho = m Theta where they are now) over sum m / rho0, minus 1, away
        from a free surface (particles whose support reaches it: truncated). Reads rho as the last density update left it: call after an
        output or a refresh."""
        s = sim.scheme
        nf = s.state.fluid_count
        inside = s.near.numpy() == 0
        n_ph = len(self.case.phases)
        rest = self.rest_volume
        if not inside.all():
            rest = np.bincount(s.host_phase[inside], s.host_mass[:nf][inside], n_ph) / [ph.rho0 for ph in self.case.phases]
        vol = np.bincount(s.host_phase[inside], (s.host_mass[:nf] / s.state.rho.numpy()[:nf])[inside], n_ph)
        return [float(v / r - 1.0) if r > 0 else 0.0 for v, r in zip(vol, rest)]

    def check_volume(self, sim) -> list[float]:
        """Warns when a phase's volume has changed by more than VOLUME_WARN, and again each time the change doubles."""
        change = self.phase_volume_change(sim)
        for k, c in enumerate(change):
            if abs(c) > max(VOLUME_WARN, 2.0 * self.volume_warned[k]):
                self.volume_warned[k] = abs(c)
                log.warning("t = %.4g s (step %d): the volume of phase %s (sum m / rho at its particles' number density) is "
                            "%.1f %% %s its rest volume: its particles have %s and the projection is not restoring their "
                            "spacing; raise solver.density_relaxation (the density-invariance term, now %g); docs/limits.md",
                            sim.t, sim.steps, self.case.phases[k].name, 100.0 * abs(c), "above" if c > 0 else "below",
                            "spread apart" if c > 0 else "crowded together", self.case.solver.density_relaxation)
        return change
