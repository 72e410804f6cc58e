"""Walls: layers of fixed dummy particles outside the fluid box (Morris, Fox & Zhu 1997).

Each wall particle B stores the unit normal n_B of its wall (into the fluid), its distance d_B
behind the wall surface and the wall velocity v_w. For a fluid particle a at distance
d_A = (x_a - x_B) . n_B - d_B from that wall:

* **velocity** (viscous term, seed Eq. 13): Morris' extrapolated no-slip velocity
  v_B = v_w - (d_B / d_A)(v_a - v_w), i.e. v_a - v_B = beta (v_a - v_w) with
  beta = min(beta_max, 1 + d_B / d_A). A free-slip wall applies this to the normal component only,
  so the tangential shear stress vanishes.
* **pressure** (PPE and correction, seed Eqs. 14-16): the pairwise ghost pressure
  p_B = p_a - ((x_a - x_B) . n_B) rho_a ((u*_a - v_w) . n_B) / dt - rho_a g_t . (x_a - x_B)_t,
  whose normal part imposes the Neumann condition dp/dn = rho (u* - v_w) . n / dt that makes
  u^{n+1} . n = v_w . n at the wall, and whose tangential part is the hydrostatic estimate (for a
  fluid at rest p_B = p_a + rho_a g . (x_B - x_a) exactly). The wall terms are
  known once u* is, so they go to the right-hand side and the matrix couples fluid particles
  only (it stays symmetric). See ppe/assemble.py for the null space this leaves.
* **divergence**: with that ghost pressure the ghost velocity's normal part mirrors u*_a, so wall
  particles add nothing to div u*; the wall enters through the Neumann pressure.

Corner particles (where two walls meet) have the diagonal normal for the velocity and apply both
walls' normal conditions for the pressure (``corner`` field).

Walls may move tangentially (Couette); wall particles themselves stay where they are.
"""

import warp as wp

from .state import TAG_FREESLIP, SphParams

BETA_MAX = 10.0  # cap on beta = 1 + d_B / d_A for a particle very close to the wall; 1.5 cost ~30x in Couette's accuracy


@wp.func
def wall_distance(r_ab: wp.vec2, n_b: wp.vec2, d_b: float) -> float:
    """Distance d_A of fluid particle a from the wall of wall particle b (r_ab = x_a - x_b) [m]."""
    return wp.dot(r_ab, n_b) - d_b


@wp.func
def wall_relative_velocity(
    va: wp.vec2, r_ab: wp.vec2, tag_b: int, n_b: wp.vec2, d_b: float, vw_b: wp.vec2, prm: SphParams
) -> wp.vec2:
    """v_a - v_B for Morris' extrapolated ghost velocity of wall particle b [m/s]."""
    d_a = wall_distance(r_ab, n_b, d_b)
    beta = prm.beta_max
    if d_a * (prm.beta_max - 1.0) > d_b:
        beta = 1.0 + d_b / d_a
    rel = va - vw_b
    if tag_b == TAG_FREESLIP:
        rel = wp.dot(rel, n_b) * n_b
    return beta * rel


@wp.func
def wall_pressure_jump(
    r_ab: wp.vec2, n_b: wp.vec2, corner_b: int, rho_a: float, u_star_a: wp.vec2, u_old_a: wp.vec2, keep: float, vw_b: wp.vec2,
    g: wp.vec2, dt: float
) -> float:
    """p_B - p_a of the pairwise ghost pressure [Pa].

    Normal to the wall: the Neumann condition dp/dn = rho (u* - v_w).n / dt. Along the wall: the
    hydrostatic estimate dp/dt = rho g.t (as in Adami et al. 2012), so a wall beside a column of
    fluid carries its weight. A corner particle belongs to both walls, so both normal conditions
    apply: the jump uses the whole vector, -rho_a r_ab . u*_a / dt (both walls' normal velocities are 0).
    keep: the share of u^n_a's own relative velocity u^n_a - v_w taken out of u*_a - v_w, 1 - gamma (the projection at a
    rate, ppe/assemble.py; 0 at the default step).
    """
    du = (u_star_a - vw_b) - keep * (u_old_a - vw_b)
    jump = float(0.0)
    if corner_b != 0:
        # walls move only tangentially, so each wall's normal velocity is 0: the corner's too, along both normals. (Its
        # v_w, the top or bottom wall's tangential velocity, is the side wall's normal one; with it a moving lid beside a
        # side wall demanded a flow into that wall, and a lid-driven cavity blew up at its corner.)
        jump = -wp.dot(r_ab, u_star_a - keep * u_old_a) * rho_a / dt
    else:
        rn = wp.dot(r_ab, n_b)
        jump = -rn * rho_a * wp.dot(du, n_b) / dt - rho_a * (wp.dot(g, r_ab) - wp.dot(g, n_b) * rn)
    return jump
