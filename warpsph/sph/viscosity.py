"""Predictor, seed Eq. 12: u* = u^n + dt (g + (mu/rho) lap u + a), a the CSF acceleration (Eq. 31) where there is one.

The viscous term is Morris et al. (1997)'s form of seed Eq. 13:
(mu/rho lap u)_a = sum_b m_b / (rho_a rho_b) * 4 mu_a mu_b / (mu_a + mu_b) * u_ab r_ab . grad_a W_ab / (|r_ab|^2 + eta^2),
with the harmonic mean of mu across phases and eta^2 = 1e-4 h^2 (0.01 h^2, the customary value, made the effective
viscosity ~1 % low: the Couette error stalled at 0.16 % at 80 across).
Eq. 13 is the Laplacian form, div(mu grad u). Where the viscosity jumps between phases the viscous stress also has
div(mu (grad u)^T), which vanishes for a uniform mu and a divergence-free field but not at an interface; the kernel
built for such scenes (``predict_velocity_kernel(viscosity_jump=True)``) adds it in the difference form
(2 / (rho_a + rho_b)) sum_b V_b (mu_b G_b^T - mu_a G_a^T) . grad_a W_ab, G the velocity gradient, with the pair density
of the pressure gradient. Without it the Hysing TC1 bubble rose ~9 % too fast; with 1 / rho_a in front instead of the
pair density a gas particle beside the liquid feels mu_liquid / rho_gas and Hysing TC2 blew up at t = 0.07 s.
A wall neighbour b has the volume of a lattice cell, the density and viscosity of particle a, and Morris'
extrapolated velocity (walls.py).
"""

import warp as wp

from .walls import wall_relative_velocity
from .kernel import grad_w_quintic
from .neighbors import pair_vector
from .state import TAG_FLUID, SphParams


@wp.func
def harmonic_pair(mu_a: float, mu_b: float) -> float:
    """4 mu_a mu_b / (mu_a + mu_b): twice the harmonic mean of the pair's viscosities (Eq. 13); 0 for two inviscid ones."""
    s = mu_a + mu_b
    w = float(0.0)
    if s > 0.0:
        w = 4.0 * mu_a * mu_b / s
    return w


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


def predict_velocity_kernel(viscosity_jump: bool):
    """The predictor kernel u* = u^n + dt (g + viscous + accel) (Eqs. 12-13), specialised once for the scene: with
    ``viscosity_jump`` (phases of different mu) it adds the transpose stress from grad_v (compute_velocity_gradient)."""

    @wp.kernel(module="unique")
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
        accel: wp.array(dtype=wp.vec2),
        grad_v: wp.array(dtype=wp.mat22),
        start: wp.array(dtype=wp.int32),
        nbr: wp.array(dtype=wp.int32),
        prm: SphParams,
        dt: wp.array(dtype=float),
        v_star: wp.array(dtype=wp.vec2),
    ):
        i = wp.tid()
        xi = x[i]
        vi = v[i]
        rho_i = rho[i]
        mu_i = phase_mu[phase[i]]
        acc = wp.vec2(0.0, 0.0)
        gt_i = wp.mat22(0.0, 0.0, 0.0, 0.0)
        if wp.static(viscosity_jump):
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
                    coef = m[j] / (rho_i * rho[j]) * harmonic_pair(mu_i, phase_mu[phase[j]])
                    if wp.static(viscosity_jump):  # div(mu grad u^T), the stress a viscosity jump adds, at the pair density
                        w_t = m[j] / rho[j] * 2.0 / (rho_i + rho[j])
                        acc += w_t * ((phase_mu[phase[j]] * wp.transpose(grad_v[j]) - gt_i) * gw)
                else:
                    vab = wall_relative_velocity(vi, r, tag[j], n_wall[j], d_wall[j], v_wall[j], prm)
                    coef = prm.wall_volume / rho_i * 2.0 * mu_i
                acc += (coef * wp.dot(r, gw) / (rr * rr + prm.eta2)) * vab
        v_star[i] = vi + dt[0] * (prm.gravity + acc + accel[i])

    return predict_velocity
