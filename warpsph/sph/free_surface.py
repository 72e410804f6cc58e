"""Free surfaces: which particles lie on one, the direction out of the fluid there, and the pressure they take.

A scene whose phases do not fill the box has empty space above (or around) the fluid. A particle there sees a truncated
kernel support, which the divergence of position measures (Lee et al. 2008; Lind et al. 2012):

    div r_a = sum_b V_b (r_b - r_a) . grad_a W_ab,   2 with a full support in 2D,

V_b = 1 / Theta_b for fluid and the lattice cell for wall particles (a wall completes the support, so it is no surface).
div r < SURFACE_DIV marks a free-surface particle: its pressure is the ambient one (a Dirichlet row of the PPE), so an
isolated particle or a splash gets no pressure spike, and shifting moves it only along the surface (Lind et al. 2012), so
that it does not leave it. On the start lattice the top row reads 1.41-1.44 (h = dx ... 1.3 dx; its particles sit half a
spacing below the surface) and the row under it 1.97-2.10, interior rows 2.00; Lind et al.'s 1.5, set for particles on
the surface itself, leaves too little margin, so the threshold is their middle, 1.7.
The kernel-gradient sum G_a = sum_b V_b grad_a W_ab points into the fluid: the free surface's normal (seed Eq. 24 with the
colour 1 in the fluid and 0 in the empty space).
"""

from __future__ import annotations

import warp as wp

from .kernel import grad_w_quintic
from .neighbors import pair_vector
from .state import TAG_FLUID, SphParams

SURFACE_DIV = 1.7  # div r below this: a free-surface particle
SURFACE_DIV_K = wp.constant(SURFACE_DIV)


@wp.kernel
def detect_free_surface(
    x: wp.array(dtype=wp.vec2),
    theta: wp.array(dtype=float),
    tag: wp.array(dtype=wp.int32),
    start: wp.array(dtype=wp.int32),
    nbr: wp.array(dtype=wp.int32),
    prm: SphParams,
    surface: wp.array(dtype=wp.int32),
    inward: wp.array(dtype=wp.vec2),
    div_r: wp.array(dtype=float),
):
    """surface = 1 on a free surface (div r < SURFACE_DIV), else 0; inward = G_a, the kernel-gradient sum [1/m]."""
    i = wp.tid()
    d = float(0.0)
    g = wp.vec2(0.0, 0.0)
    for k in range(start[i], start[i + 1]):
        j = nbr[k]
        r = pair_vector(x[i], x[j], prm)
        rr = wp.length(r)
        if rr > 0.0:
            vol = prm.wall_volume
            if tag[j] == TAG_FLUID:
                vol = 1.0 / theta[j]
            gw = grad_w_quintic(r, rr, prm.h)
            d -= vol * wp.dot(r, gw)
            g += vol * gw
    flag = int(0)
    if d < SURFACE_DIV_K:
        flag = 1
    surface[i] = flag
    inward[i] = g
    div_r[i] = d



@wp.kernel
def mark_near_surface(surface: wp.array(dtype=wp.int32), tag: wp.array(dtype=wp.int32), start: wp.array(dtype=wp.int32),
                      nbr: wp.array(dtype=wp.int32), near: wp.array(dtype=wp.int32)):
    """near = 1 where the particle or a fluid neighbour is on the free surface: a support the surface truncates, whose
    number density reads low without a void (the void and volume checks, the density-invariance term skip it)."""
    i = wp.tid()
    flag = surface[i]
    for k in range(start[i], start[i + 1]):
        j = nbr[k]
        if tag[j] == TAG_FLUID and surface[j] != 0:
            flag = 1
    near[i] = flag


NORMAL_MIN = 0.2  # |G| h above which a particle's free-surface normal is reliable (top row 0.47-0.52, the next <= 0.08)
NORMAL_MIN_K = wp.constant(NORMAL_MIN)


@wp.kernel
def surface_pressure(
    x: wp.array(dtype=wp.vec2),
    m: wp.array(dtype=float),
    surface: wp.array(dtype=wp.int32),
    inward: wp.array(dtype=wp.vec2),
    g_w: wp.vec2,
    split: float,
    prm: SphParams,
    p_dirichlet: wp.array(dtype=wp.float64),
):
    """The pressure a free-surface particle's PPE row takes [Pa]. The surface lies half a spacing beyond the particle
    (delta = dx / 2 along the outward normal -G / |G|), where the pressure is the ambient one, 0; the particle's own is
    the hydrostatic weight of the half spacing, -rho0 g_w . delta n (with p = 0 at the particle itself a tank's pressure
    was rho0 g dx / 2 short). Under the hydrostatic split (split = 1) the PPE's unknown is p - rho0 g_w . x."""
    i = wp.tid()
    p = float(0.0)
    if surface[i] != 0:
        g = inward[i]
        lg = wp.length(g)
        shift = wp.vec2(0.0, 0.0)
        if lg * prm.h > NORMAL_MIN_K:
            shift = (-0.5 * prm.dx / lg) * g
        p = -m[i] / prm.wall_volume * wp.dot(g_w, shift + split * x[i])
    p_dirichlet[i] = wp.float64(p)


class FreeSurface:
    """The free-surface stage of a scene with empty space: each step's surface flags, normals and the supports the surface
    truncates, and the pressures the PPE's Dirichlet rows take."""

    def __init__(self, fluid_count: int, g_w, split: bool, surface: wp.array, near: wp.array, device):
        self.fluid_count = fluid_count
        self.g_w = wp.vec2(*g_w)  # the gravity across walls, which the surface's hydrostatic half spacing feels
        self.split = 1.0 if split else 0.0
        self.device = device
        self.surface = surface  # the scheme's flags (length fluid_count)
        self.near = near  # 1 on the surface and where a surface particle lies within the support
        self.inward = wp.zeros(fluid_count, dtype=wp.vec2, device=device)
        self.div_r = wp.zeros(fluid_count, dtype=float, device=device)
        self.p_dirichlet = wp.zeros(fluid_count, dtype=wp.float64, device=device)

    def detect(self, state, theta, nl, prm) -> None:
        """Flag the surface at the current positions and set its particles' pressures."""
        s, nf, dev = state, self.fluid_count, self.device
        wp.launch(detect_free_surface, dim=nf, inputs=[s.x, theta, s.tag, nl.start, nl.nbr, prm],
                  outputs=[self.surface, self.inward, self.div_r], device=dev)
        wp.launch(mark_near_surface, dim=nf, inputs=[self.surface, s.tag, nl.start, nl.nbr], outputs=[self.near], device=dev)
        wp.launch(surface_pressure, dim=nf, inputs=[s.x, s.m, self.surface, self.inward, self.g_w, self.split, prm],
                  outputs=[self.p_dirichlet], device=dev)
