"""Particle shifting after Xu, Stansby & Laurence (2009), their Eq. 35, with the Taylor correction.

    dr_i = C alpha R_i,  alpha = U_max dt,  R_i = sum_j (rbar_i^2 / r_ij^2) r_ij / |r_ij|,
    rbar_i = (1 / N_i) sum_j |r_ij|

(C = shifting.coefficient, 0.04 as in PySPH's SimpleShift). Wall particles count as neighbours, so walls push particles
away. The velocity is carried to the shifted position by a first-order Taylor expansion, u_i <- u_i + (dr_i . grad) u_i,
grad u from fluid neighbours (difference form).

Particles never change phase, so shifting moves an interface only as far as it moves interface particles: the shift
vanishes on an evenly spaced band, grows only where particles cluster or leave a gap, and is bounded by C U_max dt |R_i|,
a small fraction of dx per step. Keeping only its part tangential to a fluid-fluid interface (Lind et al. 2012's
free-surface rule) opened voids along Hysing's 1:10 interface, so the whole shift is kept.

On a free surface only the shift's part along the surface is kept (Lind et al. 2012): its sum points out of the fluid
there, where a particle has no neighbours, and would move it into the empty space.

Shifting runs at r^{n+1} with the neighbour list built at r* of the same step: positions move by dt (u^{n+1} - u^n) / 2
between the two, far less than the support.
"""

from __future__ import annotations

import warp as wp

from .kernel import grad_w_quintic
from .neighbors import pair_vector
from .projection import wrap_periodic
from .state import TAG_FLUID, SphParams, walled


@wp.func
def keep_off_walls(x: wp.vec2, d: wp.vec2, prm: SphParams) -> wp.vec2:
    """The shift d less what would carry x closer than dx / 2 to a wall. Along a free surface that meets a wall the
    surface's normal leans off the wall's (the wall particles above the water count in it), and the tangential shift of
    the particle at the contact line pointed into the wall: at L/dx = 100 a dam break's corner particle crept through the
    left wall in 500 steps."""
    out = d
    gap = 0.5 * prm.dx
    for k in range(2):
        if walled(prm, k):
            lo = prm.lower[k] + gap - x[k]  # <= 0 while x keeps its gap
            hi = prm.upper[k] - gap - x[k]
            if out[k] < 0.0 and out[k] < lo:
                out[k] = wp.min(0.0, lo)
            if out[k] > 0.0 and out[k] > hi:
                out[k] = wp.max(0.0, hi)
    return out


def shift_kernel(free_surface: bool):
    """The shift's kernel, specialised once: with a free surface a surface particle keeps only the part along it."""

    @wp.kernel(module="unique")
    def compute_shift(
        x: wp.array(dtype=wp.vec2),
        v: wp.array(dtype=wp.vec2),
        theta: wp.array(dtype=float),
        tag: wp.array(dtype=wp.int32),
        surface: wp.array(dtype=wp.int32),
        inward: wp.array(dtype=wp.vec2),
        start: wp.array(dtype=wp.int32),
        nbr: wp.array(dtype=wp.int32),
        prm: SphParams,
        scale: wp.array(dtype=float),
        dr: wp.array(dtype=wp.vec2),
        dv: wp.array(dtype=wp.vec2),
    ):
        """dr_i = C alpha R_i (scale[0] = C U_max dt) and the velocity's Taylor correction dv_i = (grad u)_i dr_i."""
        i = wp.tid()
        coef_alpha = scale[0]
        xi = x[i]
        rsum = float(0.0)
        cnt = int(0)
        for k in range(start[i], start[i + 1]):
            dist = wp.length(pair_vector(xi, x[nbr[k]], prm))
            if dist > 0.0 and dist < prm.radius:
                rsum += dist
                cnt += 1
        d = wp.vec2(0.0, 0.0)
        gux = wp.vec2(0.0, 0.0)
        guy = wp.vec2(0.0, 0.0)
        if cnt > 0:
            rbar = rsum / float(cnt)
            R = wp.vec2(0.0, 0.0)
            for k in range(start[i], start[i + 1]):
                j = nbr[k]
                r = pair_vector(xi, x[j], prm)
                rr = wp.length(r)
                if rr > 0.0 and rr < prm.radius:
                    R += (rbar * rbar / (rr * rr * rr)) * r
                    if tag[j] == TAG_FLUID:
                        gw = grad_w_quintic(r, rr, prm.h)
                        du = v[j] - v[i]
                        gux += (du[0] / theta[j]) * gw
                        guy += (du[1] / theta[j]) * gw
            d = coef_alpha * R
        if wp.static(free_surface):
            g = inward[i]
            if surface[i] != 0 and wp.dot(g, g) > 0.0:
                n = wp.normalize(g)
                d = keep_off_walls(xi, d - wp.dot(d, n) * n, prm)
        dr[i] = d
        dv[i] = wp.vec2(wp.dot(gux, d), wp.dot(guy, d))

    return compute_shift


@wp.kernel
def apply_shift(dr: wp.array(dtype=wp.vec2), dv: wp.array(dtype=wp.vec2), prm: SphParams,
                x: wp.array(dtype=wp.vec2), v: wp.array(dtype=wp.vec2)):
    i = wp.tid()
    x[i] = wrap_periodic(x[i] + dr[i], prm)
    v[i] = v[i] + dv[i]


class Shifting:
    """The shifting stage: its two buffers, C and its kernel."""

    def __init__(self, coefficient: float, fluid_count: int, device, free_surface: bool = False):
        self.coefficient = coefficient
        self.kernel = shift_kernel(free_surface)
        self.fluid_count = fluid_count
        self.device = device
        self.dr = wp.zeros(fluid_count, dtype=wp.vec2, device=device)
        self.dv = wp.zeros(fluid_count, dtype=wp.vec2, device=device)
        self.scale = wp.zeros(1, dtype=float, device=device)  # C U_max dt, set before the step (read by the kernel)

    def set_step(self, u_max: float, dt: float) -> None:
        """This step's C U_max dt (Xu et al. 2009's alpha), before the stage runs (it may be replayed from a graph)."""
        self.scale.fill_(self.coefficient * u_max * dt)

    def apply(self, state, theta, surface, inward, nl, prm) -> None:
        """Shift the fluid particles of state (positions and velocities) in place; surface and inward: the free surface's
        flags and normals (read only with a free surface)."""
        s = state
        wp.launch(self.kernel, dim=self.fluid_count, inputs=[s.x, s.v, theta, s.tag, surface, inward, nl.start, nl.nbr, prm,
                                                             self.scale],
                  outputs=[self.dr, self.dv], device=self.device)
        wp.launch(apply_shift, dim=self.fluid_count, inputs=[self.dr, self.dv, prm], outputs=[s.x, s.v], device=self.device)
