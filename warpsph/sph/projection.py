"""Projection and position update, seed Eqs. 16-17.

Correction (Eq. 16): u^{n+1}_a = u*_a - dt (grad p / rho)_a, with the pair-density difference form

    (grad p / rho)_a = sum_b V_b * 2 / (rho_a + rho_b) * (p_b - p_a) grad_a W_ab
                       + sum_B V_B / rho_a * (p_B - p_a) grad_a W_aB,

which is the gradient the Laplacian of Eq. 15 discretises (the same pair mean of 1/rho), exact for
a constant pressure on any particle arrangement, and bounded at a 1:1000 density jump. p_B - p_a
is the wall's pairwise ghost-pressure jump (walls.py).

On a free surface the particles of the surface correct their gradient for their truncated support
(correct_velocity_kernel).

Position (Eq. 17): r^{n+1} = r^n + dt (u^{n+1} + u^n) / 2, then wrapped into periodic boxes.
"""

import warp as wp

from .walls import wall_pressure_jump
from .kernel import grad_w_quintic
from .neighbors import pair_vector
from .state import TAG_FLUID, SphParams


@wp.func
def pressure_gradient_pair(vol_j: float, rho_i: float, rho_j: float, dp: float, gw: wp.vec2) -> wp.vec2:
    """Fluid pair b's share of grad p / rho at a (Eq. 16): V_b 2 / (rho_a + rho_b) (p_b - p_a) grad_a W_ab."""
    return (vol_j * 2.0 / (rho_i + rho_j) * dp) * gw


CORRECTABLE = 0.1  # det L^-1 above which a surface particle's support is corrected (a flat surface's top row: ~0.5)
CORRECTABLE_K = wp.constant(CORRECTABLE)


def correct_velocity_kernel(free_surface: bool):
    """The correction's kernel (Eq. 16), specialised once: with a free surface a surface particle's pressure gradient
    carries the Bonet & Lok (1999) correction matrix L_a = (sum_b V_b grad_a W_ab (x) (r_b - r_a))^-1 of its truncated
    support, so that the hydrostatic pressure below it holds it up (without it the top row fell at half of g); a particle
    with too few neighbours for it (a splash, a lone droplet) is in free flight: the ambient pressure around it, it feels
    the whole gravity."""

    @wp.kernel(module="unique")
    def correct_velocity(
        x: wp.array(dtype=wp.vec2),
        v_star: wp.array(dtype=wp.vec2),
        v_old: wp.array(dtype=wp.vec2),
        keep_arr: wp.array(dtype=float),
        p: wp.array(dtype=float),
        theta: wp.array(dtype=float),
        rho: wp.array(dtype=float),
        tag: wp.array(dtype=wp.int32),
        n_wall: wp.array(dtype=wp.vec2),
        corner: wp.array(dtype=wp.int32),
        v_wall: wp.array(dtype=wp.vec2),
        surface: wp.array(dtype=wp.int32),
        start: wp.array(dtype=wp.int32),
        nbr: wp.array(dtype=wp.int32),
        prm: SphParams,
        dt: wp.array(dtype=float),
        v_new: wp.array(dtype=wp.vec2),
    ):
        i = wp.tid()
        xi = x[i]
        ui = v_star[i]
        rho_i = rho[i]
        keep = keep_arr[0]
        g = wp.vec2(0.0, 0.0)
        m = wp.mat22(0.0, 0.0, 0.0, 0.0)
        for k in range(start[i], start[i + 1]):
            j = nbr[k]
            r = pair_vector(xi, x[j], prm)
            rr = wp.length(r)
            if rr > 0.0:
                gw = grad_w_quintic(r, rr, prm.h)
                if tag[j] == TAG_FLUID:
                    g += pressure_gradient_pair(1.0 / theta[j], rho_i, rho[j], p[j] - p[i], gw)
                    if wp.static(free_surface):
                        m += (1.0 / theta[j]) * wp.outer(gw, -r)
                else:
                    jump = wall_pressure_jump(r, n_wall[j], corner[j], rho_i, ui, v_old[i], keep, v_wall[j], prm.gravity, dt[0])
                    g += (prm.wall_volume / rho_i * jump) * gw
                    if wp.static(free_surface):
                        m += prm.wall_volume * wp.outer(gw, -r)
        if wp.static(free_surface):
            if surface[i] != 0:
                if wp.determinant(m) > CORRECTABLE_K:
                    g = wp.inverse(m) * g
                else:
                    g = -prm.gravity_split  # too few neighbours to measure a gradient: ambient pressure, free flight
        v_new[i] = ui - dt[0] * g

    return correct_velocity


@wp.kernel
def predict_position(x: wp.array(dtype=wp.vec2), v: wp.array(dtype=wp.vec2), dt: wp.array(dtype=float), x_old: wp.array(dtype=wp.vec2)):
    """r* = r^n + dt u^n (Eq. 11); keeps r^n in x_old."""
    i = wp.tid()
    x_old[i] = x[i]
    x[i] = x[i] + dt[0] * v[i]


@wp.func
def wrap_periodic(x: wp.vec2, prm: SphParams) -> wp.vec2:
    out = x
    if prm.periodic_x != 0:
        lx = prm.upper[0] - prm.lower[0]
        out = wp.vec2(prm.lower[0] + (out[0] - prm.lower[0]) - lx * wp.floor((out[0] - prm.lower[0]) / lx), out[1])
    if prm.periodic_y != 0:
        ly = prm.upper[1] - prm.lower[1]
        out = wp.vec2(out[0], prm.lower[1] + (out[1] - prm.lower[1]) - ly * wp.floor((out[1] - prm.lower[1]) / ly))
    return out


@wp.kernel
def advance_position(
    x_old: wp.array(dtype=wp.vec2),
    v_old: wp.array(dtype=wp.vec2),
    v_new: wp.array(dtype=wp.vec2),
    prm: SphParams,
    dt: wp.array(dtype=float),
    x: wp.array(dtype=wp.vec2),
    v: wp.array(dtype=wp.vec2),
):
    """r^{n+1} = r^n + dt (u^{n+1} + u^n) / 2 (Eq. 17); v <- u^{n+1}."""
    i = wp.tid()
    x[i] = wrap_periodic(x_old[i] + 0.5 * dt[0] * (v_new[i] + v_old[i]), prm)
    v[i] = v_new[i]


@wp.kernel
def wrap_positions(prm: SphParams, x: wp.array(dtype=wp.vec2)):
    i = wp.tid()
    x[i] = wrap_periodic(x[i], prm)
