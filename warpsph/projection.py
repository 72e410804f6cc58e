"""Projection and position update, seed Eqs. 16-17.

Correction (Eq. 16): u^{n+1}_a = u*_a - dt (grad p / rho)_a, with the pair-density difference form

    (grad p / rho)_a = sum_b V_b * 2 / (rho_a + rho_b) * (p_b - p_a) grad_a W_ab
                       + sum_B V_B / rho_a * (p_B - p_a) grad_a W_aB,

which is the gradient the Laplacian of Eq. 15 discretises (the same pair mean of 1/rho), exact for
a constant pressure on any particle arrangement, and bounded at a 1:1000 density jump. p_B - p_a
is the wall's pairwise ghost-pressure jump (boundaries.py).

Position (Eq. 17): r^{n+1} = r^n + dt (u^{n+1} + u^n) / 2, then wrapped into periodic boxes.
"""

import warp as wp

from .boundaries import wall_pressure_jump
from .kernels import grad_w_quintic, two_sum_err
from .neighbors import pair_vector
from .state import TAG_FLUID, SphParams


@wp.func
def pressure_gradient_pair(vol_j: float, rho_i: float, rho_j: float, dp: float, gw: wp.vec2) -> wp.vec2:
    """Fluid pair b's share of grad p / rho at a (Eq. 16): V_b 2 / (rho_a + rho_b) (p_b - p_a) grad_a W_ab."""
    return (vol_j * 2.0 / (rho_i + rho_j) * dp) * gw


@wp.kernel
def correct_velocity(
    x: wp.array(dtype=wp.vec2),
    v_star: wp.array(dtype=wp.vec2),
    v_old: wp.array(dtype=wp.vec2),
    keep: float,
    p: wp.array(dtype=float),
    theta: wp.array(dtype=float),
    rho: wp.array(dtype=float),
    tag: wp.array(dtype=wp.int32),
    n_wall: wp.array(dtype=wp.vec2),
    corner: wp.array(dtype=wp.int32),
    v_wall: wp.array(dtype=wp.vec2),
    start: wp.array(dtype=wp.int32),
    nbr: wp.array(dtype=wp.int32),
    prm: SphParams,
    dt: wp.array(dtype=float),
    compensate: int,
    v_star_err: wp.array(dtype=wp.vec2),
    v_new: wp.array(dtype=wp.vec2),
    v_new_err: wp.array(dtype=wp.vec2),
):
    i = wp.tid()
    xi = x[i]
    ui = v_star[i]
    rho_i = rho[i]
    g = wp.vec2(0.0, 0.0)
    for k in range(start[i], start[i + 1]):
        j = nbr[k]
        r = pair_vector(xi, x[j], prm)
        rr = wp.length(r)
        if rr > 0.0:
            gw = grad_w_quintic(r, rr, prm.h)
            if tag[j] == TAG_FLUID:
                g += pressure_gradient_pair(1.0 / theta[j], rho_i, rho[j], p[j] - p[i], gw)
            else:
                jump = wall_pressure_jump(r, n_wall[j], corner[j], rho_i, ui, v_old[i], keep, v_wall[j], prm.gravity, dt[0])
                g += (prm.wall_volume / rho_i * jump) * gw
    v_new[i] = ui - dt[0] * g
    if compensate != 0:  # solver.compensated: the errors of both updates and the carried low part, together
        v_new_err[i] = two_sum_err(ui, -(dt[0] * g), ui - dt[0] * g) + v_star_err[i]


@wp.kernel
def relax_displacement(
    x: wp.array(dtype=wp.vec2),
    p_relax: wp.array(dtype=float),
    theta: wp.array(dtype=float),
    rho: wp.array(dtype=float),
    tag: wp.array(dtype=wp.int32),
    start: wp.array(dtype=wp.int32),
    nbr: wp.array(dtype=wp.int32),
    prm: SphParams,
    dt: wp.array(dtype=float),
    dr: wp.array(dtype=wp.vec2),
):
    """solver.density_relaxation_form = "position": the density term's displacement -dt^2 grad p_alpha / rho, with
    correct_velocity's gradient over fluid pairs (the walls mirror p_alpha: the term has no Neumann jump) [m]."""
    i = wp.tid()
    xi = x[i]
    rho_i = rho[i]
    g = wp.vec2(0.0, 0.0)
    for k in range(start[i], start[i + 1]):
        j = nbr[k]
        if tag[j] == TAG_FLUID:
            r = pair_vector(xi, x[j], prm)
            rr = wp.length(r)
            if rr > 0.0:
                g += pressure_gradient_pair(1.0 / theta[j], rho_i, rho[j], p_relax[j] - p_relax[i], grad_w_quintic(r, rr, prm.h))
    dr[i] = -(dt[0] * dt[0]) * g


@wp.kernel
def displace(dr: wp.array(dtype=wp.vec2), prm: SphParams, x: wp.array(dtype=wp.vec2)):
    i = wp.tid()
    x[i] = wrap_periodic(x[i] + dr[i], prm)


@wp.kernel
def compute_divergence(
    x: wp.array(dtype=wp.vec2),
    v: wp.array(dtype=wp.vec2),
    theta: wp.array(dtype=float),
    tag: wp.array(dtype=wp.int32),
    start: wp.array(dtype=wp.int32),
    nbr: wp.array(dtype=wp.int32),
    prm: SphParams,
    div: wp.array(dtype=float),
):
    """Difference-form div u over fluid neighbours (the PPE right-hand side's operator with solver.divergence = "difference") [1/s]."""
    i = wp.tid()
    acc = float(0.0)
    for k in range(start[i], start[i + 1]):
        j = nbr[k]
        if tag[j] == TAG_FLUID:
            r = pair_vector(x[i], x[j], prm)
            rr = wp.length(r)
            if rr > 0.0:
                acc += 1.0 / theta[j] * wp.dot(v[j] - v[i], grad_w_quintic(r, rr, prm.h))
    div[i] = acc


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
def advance_position_compensated(
    x_old: wp.array(dtype=wp.vec2),
    v_old: wp.array(dtype=wp.vec2),
    v_new: wp.array(dtype=wp.vec2),
    v_new_err: wp.array(dtype=wp.vec2),
    prm: SphParams,
    dt: wp.array(dtype=float),
    x: wp.array(dtype=wp.vec2),
    v: wp.array(dtype=wp.vec2),
    x_lo: wp.array(dtype=wp.vec2),
    v_lo: wp.array(dtype=wp.vec2),
):
    """advance_position with solver.compensated: u^{n+1} = v + v_lo and r^{n+1} = x + x_lo as float32 pairs, the low part the
    rounding errors carried from step to step (TwoSum), so they do not add up over many steps. The kernels read v and x."""
    i = wp.tid()
    e = v_new_err[i]
    hi = v_new[i] + e
    lo = two_sum_err(v_new[i], e, hi)
    inc = 0.5 * dt[0] * ((hi + v_old[i]) + (lo + v_lo[i]))
    v_lo[i] = lo
    v[i] = hi
    s = x_old[i] + inc
    ex = two_sum_err(x_old[i], inc, s) + x_lo[i]
    xh = s + ex
    xl = two_sum_err(s, ex, xh)
    # periodic wrap by whole box lengths, only where a particle has left the box, the shift's rounding kept in the low part
    # (wrap_periodic's lower + (x - lower) would round every step where lower != 0)
    shift = wp.vec2(0.0, 0.0)
    if prm.periodic_x != 0:
        lx = prm.upper[0] - prm.lower[0]
        if xh[0] < prm.lower[0]:
            shift = wp.vec2(lx, 0.0)
        elif xh[0] >= prm.upper[0]:
            shift = wp.vec2(-lx, 0.0)
    if prm.periodic_y != 0:
        ly = prm.upper[1] - prm.lower[1]
        if xh[1] < prm.lower[1]:
            shift = wp.vec2(shift[0], ly)
        elif xh[1] >= prm.upper[1]:
            shift = wp.vec2(shift[0], -ly)
    xw = xh + shift
    x_lo[i] = xl + two_sum_err(xh, shift, xw)
    x[i] = xw


@wp.kernel
def wrap_positions(prm: SphParams, x: wp.array(dtype=wp.vec2)):
    i = wp.tid()
    x[i] = wrap_periodic(x[i], prm)
