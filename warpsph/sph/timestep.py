"""Time-step limits of the explicit predictor, and the per-step reduction that feeds them (and the health checks).

dt = min(cfl h / u_max, visc h^2 / nu_max, force sqrt(h / |g|), capillary sqrt(rho_mean h^3 / (2 pi sigma)), dt_max), each
coefficient from ``[solver]``; the limiting one is reported. u_max includes the wall speeds, so a case that starts at
rest with moving walls (Couette) gets a sensible first step. nu_max is over phase pairs (effective_nu_max). The capillary
limit follows Brackbill et al. (1992) / Morris (2000), with rho_mean the mean of the phases' rest densities.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import warp as wp

from .state import SphParams

BAD_NONFINITE = wp.constant(1)
BAD_OUTSIDE = wp.constant(2)


@wp.kernel
def reset_stats(stats: wp.array(dtype=float), flag: wp.array(dtype=wp.int32)):
    stats[0] = 0.0
    stats[1] = 1.0e30
    stats[2] = 1.0e30
    stats[3] = 0.0
    flag[0] = 0


@wp.kernel
def reduce_speed_and_check(
    x: wp.array(dtype=wp.vec2), v: wp.array(dtype=wp.vec2), p: wp.array(dtype=float), theta: wp.array(dtype=float),
    r2_closest: wp.array(dtype=float), surface: wp.array(dtype=wp.int32), near: wp.array(dtype=wp.int32), prm: SphParams,
    stats: wp.array(dtype=float), flag: wp.array(dtype=wp.int32), where: wp.array(dtype=wp.int32),
):
    """stats = (max |v|^2, min Theta away from a free surface, min closest-pair distance^2, free-surface particles) over
    fluid particles; flag
    non-finite fields and particles outside the fluid box."""
    i = wp.tid()
    vi = v[i]
    xi = x[i]
    v2 = wp.dot(vi, vi)
    bad = int(0)
    if not (wp.isfinite(v2) and wp.isfinite(p[i]) and wp.isfinite(xi[0]) and wp.isfinite(xi[1])):
        bad = BAD_NONFINITE
    else:
        wp.atomic_max(stats, 0, v2)
        if near[i] == 0:  # a support that reaches a free surface is truncated, not a void
            wp.atomic_min(stats, 1, theta[i])
        wp.atomic_min(stats, 2, r2_closest[i])
        if surface[i] != 0:
            wp.atomic_add(stats, 3, 1.0)
        tol = 0.5 * prm.dx  # a particle this deep in a wall layer has gone through it
        if prm.periodic_x == 0 and (xi[0] < prm.lower[0] - tol or xi[0] > prm.upper[0] + tol):
            bad = BAD_OUTSIDE
        if prm.periodic_y == 0 and (xi[1] < prm.lower[1] - tol or xi[1] > prm.upper[1] + tol):
            bad = BAD_OUTSIDE
    if bad != 0:
        wp.atomic_max(flag, 0, bad)
        where[0] = i


@wp.kernel
def pack_check(stats: wp.array(dtype=float), flagwhere: wp.array(dtype=wp.int32), out: wp.array(dtype=wp.float64)):
    """The reduction's four statistics and the flag and index in one array (exact: float32 and int32 fit float64), so
    that the host reads it in one copy."""
    for k in range(4):
        out[k] = wp.float64(stats[k])
    out[4] = wp.float64(flagwhere[0])
    out[5] = wp.float64(flagwhere[1])


@dataclass
class StepState:
    """One step's reduction (StepCheck.read): the fastest fluid speed [m/s], the smallest number density over the
    lattice's (Theta_a x cell; 1 on the start lattice) and the closest fluid pair over dx (both as the step's density pass
    saw them, at r*), the share of the fluid particles on a free surface, and a flag (BAD_NONFINITE, BAD_OUTSIDE or 0) with
    a bad particle's index."""

    u_max: float
    density_min: float
    closest_pair: float
    flag: int
    where: int
    surface_share: float = 0.0


class StepCheck:
    """The per-step reduction: two launches and one small host read-back."""

    def __init__(self, fluid_count: int, device):
        self.fluid_count = fluid_count
        self.device = device
        self.stats = wp.zeros(4, dtype=float, device=device)
        self.flagwhere = wp.zeros(2, dtype=wp.int32, device=device)  # the flag, and the index of a bad particle
        self.flag = self.flagwhere[0:1]
        self.where = self.flagwhere[1:2]
        self.packed = wp.zeros(6, dtype=wp.float64, device=device)

    def read(self, state, prm: SphParams, theta, r2_closest, surface, near) -> StepState:
        wp.launch(reset_stats, dim=1, inputs=[], outputs=[self.stats, self.flag], device=self.device)
        wp.launch(reduce_speed_and_check, dim=self.fluid_count, inputs=[state.x, state.v, state.p, theta, r2_closest, surface, near, prm],
                  outputs=[self.stats, self.flag, self.where], device=self.device)
        wp.launch(pack_check, dim=1, inputs=[self.stats, self.flagwhere], outputs=[self.packed], device=self.device)
        st = self.packed.numpy()
        return StepState(math.sqrt(max(float(st[0]), 0.0)), float(st[1]) * prm.wall_volume, math.sqrt(float(st[2])) / prm.dx,
                         int(st[4]), int(st[5]), float(st[3]) / self.fluid_count)


def effective_nu_max(rho0: list[float], mu: list[float]) -> float:
    """Largest kinematic viscosity the viscous operator (Eq. 13) applies to any particle [m^2/s].

    A pair (a, b) contributes m_b / (rho_a rho_b) * 4 mu_a mu_b / (mu_a + mu_b) = V_b * 2 mu_ab / rho_a with mu_ab the
    harmonic mean: across an interface the light particle a feels mu_ab / rho_a, which can exceed every phase's own
    mu / rho. Hysing TC2 (rho 1000/1, mu 10/0.1) has mu_ab / rho_bubble = 0.198 m^2/s against max(mu / rho) = 0.1: a
    limit built from the phases alone let the explicit viscous update run at twice its stable step.
    """
    nu = 0.0
    for rho_a, mu_a in zip(rho0, mu):
        for mu_b in mu:
            if mu_a + mu_b > 0:
                nu = max(nu, 2.0 * mu_a * mu_b / (mu_a + mu_b) / rho_a)
    return nu


@dataclass(frozen=True)
class StepScales:
    """What the time-step limits need from the scene."""

    h: float  # smoothing length [m]
    nu_max: float  # effective_nu_max [m^2/s]
    g: float  # |body acceleration| [m/s^2]
    rho_mean: float  # mean of the phases' rest densities [kg/m^3]
    sigma: float  # surface tension [N/m]
    wall_speed: float  # fastest wall [m/s]


class TimeStepLimits:
    """The limits with a scene's coefficients, and the same limits with the default coefficients (the reference step of
    the PPE's per-step relaxations, Simulation.step_fraction). ``coefficients`` and ``reference`` have the attributes
    cfl, visc, force, capillary and dt_max (a [solver] table; the defaults' dt_max is infinite)."""

    def __init__(self, scales: StepScales, coefficients, reference):
        self.scales = scales
        self.cfl, self.cfl_ref = coefficients.cfl, reference.cfl
        self.fixed = self._fixed(coefficients)
        self.fixed_ref = self._fixed(reference)

    def _fixed(self, c) -> dict[str, float]:
        """The limits that do not depend on the flow [s]."""
        sc, h = self.scales, self.scales.h
        fixed: dict[str, float] = {}
        if sc.nu_max > 0:
            fixed["viscous"] = c.visc * h * h / sc.nu_max
        if sc.g > 0:
            fixed["body force"] = c.force * math.sqrt(h / sc.g)
        if sc.sigma > 0:
            fixed["capillary"] = c.capillary * math.sqrt(sc.rho_mean * h**3 / (2 * math.pi * sc.sigma))
        if math.isfinite(c.dt_max):
            fixed["dt_max"] = c.dt_max
        return fixed

    def limits(self, u_max: float) -> dict[str, float]:
        return self._with_cfl(self.fixed, self.cfl, u_max)

    def reference_dt(self, u_max: float) -> float:
        """The step the default coefficients (cfl, visc, force, capillary; no dt_max) would take now [s]."""
        return min(self._with_cfl(self.fixed_ref, self.cfl_ref, u_max).values(), default=math.inf)

    def _with_cfl(self, fixed: dict[str, float], cfl: float, u_max: float) -> dict[str, float]:
        lim = dict(fixed)
        u = max(u_max, self.scales.wall_speed)
        if u > 0:
            lim["CFL"] = cfl * self.scales.h / u
        return lim
