"""Time step limits (explicit predictor) and the per-step health check.

dt = min(cfl h / u_max, visc h^2 / nu_max (over phase pairs, see effective_nu_max), force sqrt(h / |g|), capillary sqrt(rho_mean h^3 / (2 pi sigma)),
dt_max), each coefficient from ``[solver]``; the limiting one is reported. u_max includes the wall
speeds, so a case that starts at rest with moving walls (Couette) gets a sensible first step.
The capillary limit follows Brackbill et al. (1992) / Morris (2000), with rho_mean the mean of the
two phases' rest densities.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import warp as wp

from .config import Case, Solver, body_acceleration
from .state import SphParams

BAD_NONFINITE = wp.constant(1)
BAD_OUTSIDE = wp.constant(2)


@wp.kernel
def reset_stats(stats: wp.array(dtype=float), flag: wp.array(dtype=wp.int32)):
    stats[0] = 0.0
    stats[1] = 1.0e30
    stats[2] = 1.0e30
    flag[0] = 0


@wp.kernel
def reduce_speed_and_check(
    x: wp.array(dtype=wp.vec2), v: wp.array(dtype=wp.vec2), p: wp.array(dtype=float), theta: wp.array(dtype=float),
    r2_closest: wp.array(dtype=float), prm: SphParams,
    stats: wp.array(dtype=float), flag: wp.array(dtype=wp.int32), where: wp.array(dtype=wp.int32),
):
    """stats = (max |v|^2, min Theta, min closest-pair distance^2) over fluid particles; flag non-finite fields and particles
    outside the fluid box."""
    i = wp.tid()
    vi = v[i]
    xi = x[i]
    v2 = wp.dot(vi, vi)
    bad = int(0)
    if not (wp.isfinite(v2) and wp.isfinite(p[i]) and wp.isfinite(xi[0]) and wp.isfinite(xi[1])):
        bad = BAD_NONFINITE
    else:
        wp.atomic_max(stats, 0, v2)
        wp.atomic_min(stats, 1, theta[i])
        wp.atomic_min(stats, 2, r2_closest[i])
        tol = 0.5 * prm.dx  # a particle this deep in a wall layer has gone through it
        if prm.periodic_x == 0 and (xi[0] < prm.lower[0] - tol or xi[0] > prm.upper[0] + tol):
            bad = BAD_OUTSIDE
        if prm.periodic_y == 0 and (xi[1] < prm.lower[1] - tol or xi[1] > prm.upper[1] + tol):
            bad = BAD_OUTSIDE
    if bad != 0:
        wp.atomic_max(flag, 0, bad)
        where[0] = i


@dataclass
class Health:
    """One step's check (TimeStepper.check): the fastest fluid speed, the smallest number density over the lattice's
    (Theta_a x cell; 1 on the start lattice) and the closest fluid pair over dx (both as the step's density pass saw them,
    at r*), and a flag with a bad particle's index."""

    u_max: float
    density_min: float
    closest_pair: float
    flag: int
    where: int


def effective_nu_max(case: Case) -> float:
    """Largest kinematic viscosity the viscous operator (Eq. 13) applies to any particle [m^2/s].

    A pair (a, b) contributes m_b / (rho_a rho_b) * 4 mu_a mu_b / (mu_a + mu_b) = V_b * 2 mu_ab / rho_a
    with mu_ab = 2 mu_a mu_b / (mu_a + mu_b) the harmonic mean: across an interface the light particle
    a feels mu_ab / rho_a, which can exceed every phase's own mu / rho. Hysing TC2 (rho 1000/1, mu 10/0.1)
    has mu_ab / rho_bubble = 0.198 m^2/s against max(mu / rho) = 0.1: a limit built from the phases
    alone let the explicit viscous update run at twice its stable step (docs/stability.md).
    With ``solver.viscosity_mean = "arithmetic"`` the pair's mean is (mu_a + mu_b) / 2 instead.
    """
    nu = 0.0
    for a in case.phases:
        for b in case.phases:
            mu_a, mu_b = case.phase_mu(a), case.phase_mu(b)
            if case.solver.viscosity_mean == "arithmetic":
                nu = max(nu, 0.5 * (mu_a + mu_b) / a.rho0)
            elif mu_a + mu_b > 0:
                nu = max(nu, 2.0 * mu_a * mu_b / (mu_a + mu_b) / a.rho0)
    return nu


class TimeStepper:
    def __init__(self, case: Case, fluid_count: int, device):
        self.fixed = self._fixed_limits(case, case.solver)
        # the same limits with the default coefficients: the reference step of the density-invariance term
        self.fixed_ref = self._fixed_limits(case, Solver())
        self.case = case
        self.device = device
        self.fluid_count = fluid_count
        walls = [case.wall(side) for side in ("bottom", "top", "left", "right")]
        self.wall_speed = max([math.hypot(*w.velocity) for w in walls if w is not None] + [0.0])
        self.stats = wp.zeros(3, dtype=float, device=device)
        self.flagwhere = wp.zeros(2, dtype=wp.int32, device=device)  # the flag, and the index of a bad particle
        self.flag = self.flagwhere[0:1]
        self.where = self.flagwhere[1:2]

    @staticmethod
    def _fixed_limits(case: Case, s: Solver) -> dict[str, float]:
        """The limits that do not depend on the flow, with the coefficients of s."""
        h = case.h
        fixed: dict[str, float] = {}
        nu_max = effective_nu_max(case)
        if nu_max > 0:
            fixed["viscous"] = s.visc * h * h / nu_max
        g = math.hypot(*body_acceleration(case))
        if g > 0:
            fixed["body force"] = s.force * math.sqrt(h / g)
        st = case.surface_tension
        if st is not None and st.sigma > 0:
            rho_mean = sum(ph.rho0 for ph in case.phases) / len(case.phases)
            fixed["capillary"] = s.capillary * math.sqrt(rho_mean * h**3 / (2 * math.pi * st.sigma))
        if math.isfinite(s.dt_max):
            fixed["dt_max"] = s.dt_max
        return fixed

    def check(self, state, prm: SphParams, theta, r2_closest) -> Health:
        """The step's health in one launch and two host read-backs."""
        wp.launch(reset_stats, dim=1, inputs=[], outputs=[self.stats, self.flag], device=self.device)
        wp.launch(reduce_speed_and_check, dim=self.fluid_count, inputs=[state.x, state.v, state.p, theta, r2_closest, prm],
                  outputs=[self.stats, self.flag, self.where], device=self.device)
        st = self.stats.numpy()
        fw = self.flagwhere.numpy()
        return Health(math.sqrt(max(float(st[0]), 0.0)), float(st[1]) * prm.wall_volume, math.sqrt(float(st[2])) / prm.dx,
                      int(fw[0]), int(fw[1]))

    def limits(self, u_max: float) -> dict[str, float]:
        return self._with_cfl(self.fixed, self.case.solver.cfl, u_max)

    def reference_dt(self, u_max: float) -> float:
        """The step the default coefficients (cfl, visc, force, capillary; no dt_max) would take now [s]."""
        return min(self._with_cfl(self.fixed_ref, Solver().cfl, u_max).values(), default=math.inf)

    def _with_cfl(self, fixed: dict[str, float], cfl: float, u_max: float) -> dict[str, float]:
        lim = dict(fixed)
        u = max(u_max, self.wall_speed)
        if u > 0:
            lim["CFL"] = cfl * self.case.h / u
        return lim
