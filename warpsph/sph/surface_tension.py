"""Interface colour, normals, curvature and the CSF surface-tension force (Morris 2000; seed Eqs. 18-31).

* colour C = 1 in the heaviest phase, 0 elsewhere (Eq. 21);
* smoothed colour (Eq. 25) over fluid neighbours only, C~_a = sum_b C_b W_ab / sum_b W_ab (walls carry no colour;
  normalising by the fluid-only sum keeps C~ = 1 against a wall instead of inventing an interface there);
* normal (Eq. 27) n_a = sum_b V_b (C~_b - C~_a) grad_a W_ab, V_b = 1 / Theta_b;
* reliable normals (Eq. 30): |n_a| > eps / h with eps = EPS_NORMAL (Morris 2000's 0.01); the unit normal of an
  unreliable particle is 0;
* curvature from reliable normals only (Eq. 29 with Morris' normalisation for the missing neighbours):
  (div n^)_a = sum_b' V_b (n^_b - n^_a) . grad_a W_ab / sum_b' V_b W_ab, b' reliable; kappa = -div n^ (Eq. 22);
* force (Eq. 31) as an acceleration on particles with a reliable normal, with one of two densities chosen for the
  scene (schema.csf_balanced):
  - balanced (density ratios up to 100): a_s = sigma kappa_a sum_b V_b 2/(rho_a + rho_b) (C~_b - C~_a) grad_a W_ab, Eq. 31
    with 1/rho taken over the pair exactly as in the pressure gradient (projection.py), so a Laplace pressure
    p = sigma kappa C~ balances it term by term (the balanced-force idea of Francois et al. 2006);
  - density-scaled (larger ratios): a_s = sigma kappa_a n_a / rho_mean, rho_mean the mean of the two phases' rest
    densities (Brackbill et al. 1992: the force density is shared by the two sides in proportion to their density).
  With Eq. 31 as printed (1 / rho_a) the static 1:10 bubble's pressure jump doubled and its spurious currents reached
  0.25 m/s; the balanced form puts the force on the gas particles at a ratio of 1000 and overshot Hysing TC2's first
  rise-velocity maximum by 6 % (docs/method.md).
"""

from __future__ import annotations

import numpy as np
import warp as wp

from .kernel import grad_w_quintic, w_quintic
from .neighbors import pair_vector
from .state import TAG_FLUID, SphParams


@wp.kernel
def compute_color(
    x: wp.array(dtype=wp.vec2),
    color: wp.array(dtype=float),
    tag: wp.array(dtype=wp.int32),
    start: wp.array(dtype=wp.int32),
    nbr: wp.array(dtype=wp.int32),
    prm: SphParams,
    color_s: wp.array(dtype=float),
):
    i = wp.tid()
    w0 = w_quintic(0.0, prm.h)
    num = color[i] * w0
    den = w0
    for k in range(start[i], start[i + 1]):
        j = nbr[k]
        if tag[j] == TAG_FLUID:
            w = w_quintic(wp.length(pair_vector(x[i], x[j], prm)), prm.h)
            num += color[j] * w
            den += w
    color_s[i] = num / den  # Eq. 25


@wp.kernel
def compute_normal(
    x: wp.array(dtype=wp.vec2),
    color_s: wp.array(dtype=float),
    theta: wp.array(dtype=float),
    tag: wp.array(dtype=wp.int32),
    start: wp.array(dtype=wp.int32),
    nbr: wp.array(dtype=wp.int32),
    prm: SphParams,
    eps: float,
    normal: wp.array(dtype=wp.vec2),
    unit: wp.array(dtype=wp.vec2),
):
    i = wp.tid()
    n = wp.vec2(0.0, 0.0)
    for k in range(start[i], start[i + 1]):
        j = nbr[k]
        if tag[j] == TAG_FLUID:
            r = pair_vector(x[i], x[j], prm)
            rr = wp.length(r)
            if rr > 0.0:
                n += (1.0 / theta[j] * (color_s[j] - color_s[i])) * grad_w_quintic(r, rr, prm.h)  # Eq. 27
    normal[i] = n
    ln = wp.length(n)
    u = wp.vec2(0.0, 0.0)
    if ln > eps / prm.h:  # Eq. 30
        u = n / ln
    unit[i] = u


@wp.kernel
def compute_curvature(
    x: wp.array(dtype=wp.vec2),
    unit: wp.array(dtype=wp.vec2),
    theta: wp.array(dtype=float),
    tag: wp.array(dtype=wp.int32),
    start: wp.array(dtype=wp.int32),
    nbr: wp.array(dtype=wp.int32),
    prm: SphParams,
    curvature: wp.array(dtype=float),
):
    """kappa = -div n^ from reliable normals only (Eqs. 22, 29; Morris' normalisation); 0 elsewhere."""
    i = wp.tid()
    ui = unit[i]
    kappa = float(0.0)
    if wp.dot(ui, ui) > 0.0:
        num = float(0.0)
        den = w_quintic(0.0, prm.h) / theta[i]
        for k in range(start[i], start[i + 1]):
            j = nbr[k]
            if tag[j] == TAG_FLUID:
                uj = unit[j]
                if wp.dot(uj, uj) > 0.0:
                    r = pair_vector(x[i], x[j], prm)
                    rr = wp.length(r)
                    if rr > 0.0:
                        vj = 1.0 / theta[j]
                        num += vj * wp.dot(uj - ui, grad_w_quintic(r, rr, prm.h))  # Eq. 29
                        den += vj * w_quintic(rr, prm.h)
        kappa = -num / den  # Eq. 22
    curvature[i] = kappa


@wp.kernel
def compute_csf_force_balanced(
    x: wp.array(dtype=wp.vec2),
    color_s: wp.array(dtype=float),
    curvature: wp.array(dtype=float),
    theta: wp.array(dtype=float),
    rho: wp.array(dtype=float),
    tag: wp.array(dtype=wp.int32),
    start: wp.array(dtype=wp.int32),
    nbr: wp.array(dtype=wp.int32),
    prm: SphParams,
    sigma: float,
    accel: wp.array(dtype=wp.vec2),
):
    """a_s = sigma kappa grad C~ / rho with the pressure gradient's pair density (Eq. 31, balanced)."""
    i = wp.tid()
    kappa = curvature[i]
    a = wp.vec2(0.0, 0.0)
    if kappa != 0.0:
        g = wp.vec2(0.0, 0.0)
        for k in range(start[i], start[i + 1]):
            j = nbr[k]
            if tag[j] == TAG_FLUID:
                r = pair_vector(x[i], x[j], prm)
                rr = wp.length(r)
                if rr > 0.0:
                    g += (1.0 / theta[j] * 2.0 / (rho[i] + rho[j]) * (color_s[j] - color_s[i])) * grad_w_quintic(r, rr, prm.h)
        a = (sigma * kappa) * g
    accel[i] = a


@wp.kernel
def compute_csf_force_scaled(
    normal: wp.array(dtype=wp.vec2),
    curvature: wp.array(dtype=float),
    sigma: float,
    rho_mean: float,
    accel: wp.array(dtype=wp.vec2),
):
    """a_s = sigma kappa n / rho_mean (Eq. 31, density-scaled as Brackbill et al. 1992)."""
    i = wp.tid()
    kappa = curvature[i]
    a = wp.vec2(0.0, 0.0)
    if kappa != 0.0:
        a = (sigma * kappa / rho_mean) * normal[i]
    accel[i] = a


EPS_NORMAL = 0.01  # the reliable-normal filter |n| > eps / h of Eq. 30 (Morris 2000)


class Colour:
    """C (Eq. 21: 1 in the heaviest phase, 0 in the others and on the walls) and its smoothed value C~ (Eq. 25), of a scene
    with two or more phases: the CSF's input, and the interface the frames and pictures show."""

    def __init__(self, phase: np.ndarray, fluid_count: int, rho0: list[float], device):
        color = (phase == int(np.argmax(rho0))).astype(np.float32)
        color[fluid_count:] = 0.0
        self.fluid_count = fluid_count
        self.device = device
        self.color = wp.array(color, dtype=float, device=device)
        self.color_s = wp.zeros(len(phase), dtype=float, device=device)

    def smooth(self, state, nl, prm) -> None:
        """color_s = C~ at the current positions (Eq. 25)."""
        wp.launch(compute_color, dim=self.fluid_count, inputs=[state.x, self.color, state.tag, nl.start, nl.nbr, prm],
                  outputs=[self.color_s], device=self.device)


class SurfaceTension:
    """The CSF stage of a two-phase scene with sigma > 0: normals, curvature and the force from the colour, built once."""

    def __init__(self, sigma: float, rho0: list[float], balanced: bool, colour: Colour):
        n = colour.color_s.shape[0]
        device = colour.device
        self.colour = colour
        self.fluid_count = colour.fluid_count
        self.normal = wp.zeros(n, dtype=wp.vec2, device=device)
        self.unit = wp.zeros(n, dtype=wp.vec2, device=device)
        self.curvature = wp.zeros(n, dtype=float, device=device)
        self.sigma = float(sigma)
        self.rho_mean = float(0.5 * (max(rho0) + min(rho0)))
        self.device = device
        self.apply_force = self._balanced_force if balanced else self._scaled_force  # the scene's Eq. 31, chosen once

    def compute(self, state, theta, nl, prm, accel) -> None:
        """accel = the CSF acceleration at the current positions (Eqs. 25-31)."""
        s, nf, dev = state, self.fluid_count, self.device
        self.colour.smooth(state, nl, prm)
        wp.launch(compute_normal, dim=nf, inputs=[s.x, self.colour.color_s, theta, s.tag, nl.start, nl.nbr, prm, EPS_NORMAL],
                  outputs=[self.normal, self.unit], device=dev)
        wp.launch(compute_curvature, dim=nf, inputs=[s.x, self.unit, theta, s.tag, nl.start, nl.nbr, prm],
                  outputs=[self.curvature], device=dev)
        self.apply_force(state, theta, nl, prm, accel)

    def _balanced_force(self, s, theta, nl, prm, accel) -> None:
        wp.launch(compute_csf_force_balanced, dim=self.fluid_count, inputs=[s.x, self.colour.color_s, self.curvature, theta,
                  s.rho, s.tag, nl.start, nl.nbr, prm, self.sigma], outputs=[accel], device=self.device)

    def _scaled_force(self, s, theta, nl, prm, accel) -> None:
        wp.launch(compute_csf_force_scaled, dim=self.fluid_count, inputs=[self.normal, self.curvature, self.sigma,
                  self.rho_mean], outputs=[accel], device=self.device)
