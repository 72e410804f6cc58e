"""Predictor, seed Eq. 12: u* = u^n + dt (g + (mu/rho) lap u + a_s), a_s the CSF acceleration (Eq. 31).

The viscous term is Cleary's form of Morris' operator, seed Eq. 13:
(mu/rho lap u)_a = sum_b m_b / (rho_a rho_b) * 4 mu_a mu_b / (mu_a + mu_b)
                   * (u_ab . ...) r_ab . grad_a W_ab / (|r_ab|^2 + eta^2),
with the harmonic mean of mu across phases and eta^2 = solver.eta2_factor * h^2 (default 0.01 h^2).
Eq. 13 is the Laplacian form, i.e. div(mu grad u). Where the viscosity jumps between phases the
viscous stress also has div(mu (grad u)^T), which vanishes for a uniform mu and a divergence-free
field but not at an interface; it is added in the difference form
(1/rho_a) sum_b V_b (mu_b G_b^T - mu_a G_a^T) . grad_a W_ab, G the velocity gradient (one more
neighbour pass, run only in scenes whose phases have different mu). Without it the Hysing TC1
bubble rose ~9 % too fast at t = 1 at both dx = 1/40 and 1/80 (docs/validation.md).
The 1/rho in front of that sum is taken over the pair, 2/(rho_a + rho_b), exactly as in the pressure
gradient (``solver.viscous_transpose_density = "pair"``, the default). With 1/rho_a ("particle") a gas
particle beside the liquid feels mu_liquid / rho_gas: 10 m^2/s in Hysing TC2, 50 times any limit the
explicit step can honour, and TC2 blew up at t = 0.07 s (dx = 1/40) from the bubble's lower flank;
with the pair density it runs (docs/stability.md §3). On TC1 at dx = 1/40 "pair" also moved v_max and
c_min closer to the benchmark (+1.8 % and -1.2 % against +3.3 % and -1.8 %).

``solver.viscous = "morris"`` reads "u_ab r_ab ... grad W" as u_ab (r_ab . grad W) (Morris
et al. 1997); ``"cleary"`` reads it as (u_ab . r_ab) grad W with the factor xi = 2(d + 2) = 8 that makes it (mu/rho)(lap u + 2 grad div u) in 2D
(a central pair force, which conserves angular momentum as the seed says; for a divergence-free
field both reduce to (mu/rho) lap u). A wall neighbour b has the volume of a lattice cell, the density and viscosity of particle a, and
Morris' extrapolated velocity (boundaries.py).
"""

import warp as wp

from .boundaries import wall_relative_velocity
from .kernels import grad_w_quintic, two_sum_err
from .neighbors import pair_vector
from .state import TAG_FLUID, SphParams


@wp.func
def viscous_pair(mu_a: float, mu_b: float, f_ab: float, arithmetic: int) -> float:
    """4 mu_a mu_b / (mu_a + mu_b) * F_ab (twice the harmonic mean; Eq. 13), or (mu_a + mu_b) F_ab (twice the
    arithmetic mean, ``solver.viscosity_mean = "arithmetic"``)."""
    s = mu_a + mu_b
    w = float(0.0)
    if arithmetic != 0:
        w = s * f_ab
    elif s > 0.0:
        w = 4.0 * mu_a * mu_b / s * f_ab
    return w


@wp.kernel
def laplacian_normaliser(
    x: wp.array(dtype=wp.vec2),
    theta: wp.array(dtype=float),
    tag: wp.array(dtype=wp.int32),
    start: wp.array(dtype=wp.int32),
    nbr: wp.array(dtype=wp.int32),
    prm: SphParams,
    c: wp.array(dtype=float),
):
    """c_a = 4 / L_a(|x - x_a|^2) with L Eq. 13's sum (V_b = 1/Theta_b, walls V = the lattice cell): the factor that makes
    the sum exact for a quadratic field at particle a (solver.laplacian_correction)."""
    i = wp.tid()
    s = float(0.0)
    for k in range(start[i], start[i + 1]):
        j = nbr[k]
        r = pair_vector(x[i], x[j], prm)
        rr = wp.length(r)
        if rr > 0.0:
            vol = prm.wall_volume
            if tag[j] == TAG_FLUID:
                vol = 1.0 / theta[j]
            s += vol * rr * rr * wp.dot(r, grad_w_quintic(r, rr, prm.h)) / (rr * rr + prm.eta2)
    c[i] = 1.0
    if s < 0.0:
        c[i] = -2.0 / s


@wp.kernel
def compute_velocity_gradient(
    x: wp.array(dtype=wp.vec2),
    v: wp.array(dtype=wp.vec2),
    theta: wp.array(dtype=float),
    tag: wp.array(dtype=wp.int32),
    start: wp.array(dtype=wp.int32),
    nbr: wp.array(dtype=wp.int32),
    prm: SphParams,
    grad_v: wp.array(dtype=wp.mat22),
):
    """G_a[i][j] = d u_i / d x_j = sum_b V_b (u_b - u_a)_i (grad_a W_ab)_j over fluid neighbours."""
    i = wp.tid()
    g = wp.mat22(0.0, 0.0, 0.0, 0.0)
    for k in range(start[i], start[i + 1]):
        j = nbr[k]
        if tag[j] == TAG_FLUID:
            r = pair_vector(x[i], x[j], prm)
            rr = wp.length(r)
            if rr > 0.0:
                g += wp.outer(v[j] - v[i], grad_w_quintic(r, rr, prm.h)) * (1.0 / theta[j])
    grad_v[i] = g


@wp.kernel
def predict_velocity(
    x: wp.array(dtype=wp.vec2),
    v: wp.array(dtype=wp.vec2),
    m: wp.array(dtype=float),
    rho: wp.array(dtype=float),
    phase: wp.array(dtype=wp.int32),
    tag: wp.array(dtype=wp.int32),
    n_wall: wp.array(dtype=wp.vec2),
    d_wall: wp.array(dtype=float),
    v_wall: wp.array(dtype=wp.vec2),
    phase_mu: wp.array(dtype=float),
    accel_extra: wp.array(dtype=wp.vec2),
    start: wp.array(dtype=wp.int32),
    nbr: wp.array(dtype=wp.int32),
    prm: SphParams,
    dt: wp.array(dtype=float),
    central: int,
    arithmetic: int,
    transpose: int,
    grad_v: wp.array(dtype=wp.mat22),
    compensate: int,
    v_lo: wp.array(dtype=wp.vec2),
    lap_correct: int,
    lap_c: wp.array(dtype=float),
    v_star: wp.array(dtype=wp.vec2),
    v_star_err: wp.array(dtype=wp.vec2),
):
    i = wp.tid()
    xi = x[i]
    vi = v[i]
    rho_i = rho[i]
    mu_i = phase_mu[phase[i]]
    acc = wp.vec2(0.0, 0.0)
    c_i = float(1.0)  # 1 exactly unless solver.laplacian_correction: the plain sum is unchanged bit for bit
    if lap_correct != 0:
        c_i = lap_c[i]
    gt_i = wp.mat22(0.0, 0.0, 0.0, 0.0)
    if transpose != 0:
        gt_i = mu_i * wp.transpose(grad_v[i])
    for k in range(start[i], start[i + 1]):
        j = nbr[k]
        r = pair_vector(xi, x[j], prm)
        rr = wp.length(r)
        if rr > 0.0:
            gw = grad_w_quintic(r, rr, prm.h)
            vab = wp.vec2(0.0, 0.0)
            coef = float(0.0)
            if tag[j] == TAG_FLUID:
                vab = vi - v[j]
                coef = m[j] / (rho_i * rho[j]) * viscous_pair(mu_i, phase_mu[phase[j]], 1.0, arithmetic) * c_i
                if transpose != 0:  # div(mu grad u^T), the stress part a viscosity jump adds
                    w_t = m[j] / (rho_i * rho[j])  # transpose = 1: (1/rho_a) V_b
                    if transpose == 2:  # pair density, as the pressure gradient: 2/(rho_a + rho_b) V_b
                        w_t = m[j] / rho[j] * 2.0 / (rho_i + rho[j])
                    acc += w_t * ((phase_mu[phase[j]] * wp.transpose(grad_v[j]) - gt_i) * gw)
            else:
                vab = wall_relative_velocity(vi, r, tag[j], n_wall[j], d_wall[j], v_wall[j], prm)
                coef = prm.wall_volume / rho_i * 2.0 * mu_i * c_i
            if central != 0:
                # Cleary (1998): (u_ab . r_ab) grad W, xi = 2 (d + 2) = 8 in 2D; a central force
                acc += (8.0 * coef * wp.dot(vab, r) / (rr * rr + prm.eta2)) * gw
            else:
                acc += (coef * wp.dot(r, gw) / (rr * rr + prm.eta2)) * vab
    d = dt[0] * (prm.gravity + acc + accel_extra[i])
    v_star[i] = vi + d
    if compensate != 0:  # solver.compensated: what the sum lost, and the velocity's carried low part
        v_star_err[i] = two_sum_err(vi, d, vi + d) + v_lo[i]
