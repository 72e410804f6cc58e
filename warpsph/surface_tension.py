"""Interface colour, normals, curvature and the CSF surface-tension force (Morris 2000; seed Eqs. 18-31).

* colour C = 1 in the heavier phase, 0 in the lighter (Eq. 21);
* smoothed colour (Eq. 25) by number density, over fluid neighbours only
  C~_a = sum_b C_b W_ab / sum_b W_ab (walls carry no colour; normalising by the fluid-only sum keeps
  C~ = 1 against a wall instead of inventing an interface there);
* normal (Eq. 27) n_a = sum_b V_b (C~_b - C~_a) grad_a W_ab, V_b = 1 / Theta_b;
* reliable normals (Eq. 30): |n_a| > eps / h (eps = surface_tension.eps_normal; 0.01 in Morris 2000,
  0.08 in Zainali et al. 2013); the unit normal of an unreliable particle is 0;
* curvature from reliable normals only (Eq. 29 with Morris' normalisation for the missing
  neighbours): (div n^)_a = sum_b' V_b (n^_b - n^_a) . grad_a W_ab / sum_b' V_b W_ab, b' reliable;
* force (Eq. 31) as an acceleration, on particles with a reliable normal:
  - ``force = "seed"``: a_s = sigma kappa_a n_a / rho_a, Eq. 31 as printed;
  - ``force = "mean"``: a_s = sigma kappa_a n_a / rho_mean, rho_mean the mean of the two phases' rest
    densities (Brackbill et al. 1992's density scaling: the force density is shared by the two sides
    in proportion to their density);
  - ``force = "balanced"``: a_s = sigma kappa_a sum_b V_b 2/(rho_a + rho_b) (C~_b - C~_a) grad_a W_ab,
    i.e. Eq. 31 with 1/rho taken over the pair exactly as in the pressure gradient (projection.py),
    so a Laplace pressure p = sigma kappa C~ balances it term by term (the "balanced-force" idea of
    Francois et al. 2006). For equal densities the three forms are identical;
  - ``force = "auto"`` (default): "balanced" up to a density ratio of 100, "mean" above
    (config.CSF_AUTO_MAX_RATIO; resolved when the case loads).
  Measured (docs/validation.md): with Eq. 31 as printed the static 1:10 bubble's pressure jump doubled
  and spurious currents reached 0.25 m/s. "mean" weights the heavy (outer) side 10:1 on Hysing TC1, where
  Eq. 29 gives the level set through the particle, 1/(R + d), lower than the interface's: its Laplace
  jump is 10-16 % short and TC1 converges to a bubble 0.5 % low in y_c(3). "balanced" converges on TC1
  (errors within 0.25 % at dx = 1/160) but on TC2 (ratio 1000) puts the force on gas particles and
  overshoots the first v_c maximum by 6 % at 1/80, where "mean" is within 1.8 %.
* ``fringe``: the particles whose normal fails Eq. 30 (the interface's fringe, where C~ is near 0 or 1) carry a part
  of the colour gradient, which Morris (2000) gives no force (``"drop"``, the default: curvature 0 there). For the
  smoothed colour of a straight interface (the quintic kernel's marginal) that part is 0.34 % at eps = 0.01, 4.2 % at
  0.08 and 0.02 % at 0.001 (``fringe_share``), the same at every dx: the force, and with it the Laplace jump, falls
  short by it. ``"extend"`` gives a fringe particle with a nonzero normal the mean curvature of its reliable neighbours
  (Shepard, ``extend_curvature``), so the force covers the whole gradient and Eq. 30 filters only the curvature's
  inputs, as the seed states its purpose ("reliable normal to participate in calculation of the curvature").
* ``curvature = "interface"`` carries Eq. 29's curvature to the interface C~ = 1/2 along the normal
  (``compute_curvature``); "particle" (default) is Eq. 29 as printed. It brings the "mean" jump to within
  0-6 % but did not make TC1 converge (docs/validation.md), so it is an option.

The colour and the normal are computed whenever a scene has two or more phases (shifting uses the
normal to stay tangential at the interface); curvature and force only when sigma > 0.
"""

from __future__ import annotations

import numpy as np
import warp as wp

from .kernels import grad_w_quintic, w_quintic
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
    color_s: wp.array(dtype=float),
    theta: wp.array(dtype=float),
    tag: wp.array(dtype=wp.int32),
    start: wp.array(dtype=wp.int32),
    nbr: wp.array(dtype=wp.int32),
    prm: SphParams,
    to_interface: int,
    depth: wp.array(dtype=float),
    curvature: wp.array(dtype=float),
):
    """kappa = -div n^ from reliable normals only (Eqs. 22, 29; Morris' normalisation); 0 elsewhere.

    With to_interface = 1 the curvature of the level set through the particle is carried to the
    interface C~ = 1/2 along the normal: a curve at distance d (along n) from a curve of curvature
    kappa_0 has kappa_d = kappa_0 / (1 - kappa_0 d) in 2D, so kappa_0 = kappa_d / (1 + kappa_d d). The
    distance d comes from C~ through the smoothed colour of a straight interface, C~ = Phi(d / h)
    (``depth`` tabulates Phi^-1 on C~ = 0, 1/(K-1), ..., 1; so |d| <= 3h); the factor stays in [1/2, 2].
    """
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
        if to_interface != 0:
            u = wp.clamp(color_s[i], 0.0, 1.0) * float(depth.shape[0] - 1)
            k0 = wp.min(int(u), depth.shape[0] - 2)
            f = u - float(k0)
            d = prm.h * ((1.0 - f) * depth[k0] + f * depth[k0 + 1])
            kappa = kappa / wp.clamp(1.0 + kappa * d, 0.5, 2.0)
    curvature[i] = kappa


@wp.kernel
def extend_curvature(
    x: wp.array(dtype=wp.vec2),
    normal: wp.array(dtype=wp.vec2),
    unit: wp.array(dtype=wp.vec2),
    reliable_kappa: wp.array(dtype=float),
    theta: wp.array(dtype=float),
    tag: wp.array(dtype=wp.int32),
    start: wp.array(dtype=wp.int32),
    nbr: wp.array(dtype=wp.int32),
    prm: SphParams,
    curvature: wp.array(dtype=float),
):
    """A fringe particle (a nonzero normal that fails Eq. 30) takes the Shepard mean of its reliable neighbours'
    curvature; every other particle keeps its own (0 without a normal)."""
    i = wp.tid()
    kappa = reliable_kappa[i]
    ui = unit[i]
    ni = normal[i]
    if wp.dot(ui, ui) == 0.0 and wp.dot(ni, ni) > 0.0:
        num = float(0.0)
        den = float(0.0)
        for k in range(start[i], start[i + 1]):
            j = nbr[k]
            if tag[j] == TAG_FLUID:
                uj = unit[j]
                if wp.dot(uj, uj) > 0.0:
                    w = w_quintic(wp.length(pair_vector(x[i], x[j], prm)), prm.h) / theta[j]
                    num += w * reliable_kappa[j]
                    den += w
        if den > 0.0:
            kappa = num / den
    curvature[i] = kappa


@wp.kernel
def compute_csf_force(
    x: wp.array(dtype=wp.vec2),
    color_s: wp.array(dtype=float),
    normal: wp.array(dtype=wp.vec2),
    curvature: wp.array(dtype=float),
    theta: wp.array(dtype=float),
    rho: wp.array(dtype=float),
    tag: wp.array(dtype=wp.int32),
    start: wp.array(dtype=wp.int32),
    nbr: wp.array(dtype=wp.int32),
    prm: SphParams,
    sigma: float,
    mode: int,
    rho_mean: float,
    accel: wp.array(dtype=wp.vec2),
):
    """a_s = sigma kappa n / rho (Eq. 31), n weighted by the pressure gradient's pair density when balanced."""
    i = wp.tid()
    kappa = curvature[i]
    a = wp.vec2(0.0, 0.0)
    if kappa != 0.0:
        if mode == 1:
            g = wp.vec2(0.0, 0.0)
            for k in range(start[i], start[i + 1]):
                j = nbr[k]
                if tag[j] == TAG_FLUID:
                    r = pair_vector(x[i], x[j], prm)
                    rr = wp.length(r)
                    if rr > 0.0:
                        g += (1.0 / theta[j] * 2.0 / (rho[i] + rho[j]) * (color_s[j] - color_s[i])) * grad_w_quintic(r, rr, prm.h)
            a = (sigma * kappa) * g
        elif mode == 2:
            a = (sigma * kappa / rho_mean) * normal[i]  # density-scaled CSF (Brackbill et al. 1992)
        else:
            a = (sigma * kappa / rho[i]) * normal[i]  # Eq. 31 as printed
    accel[i] = a


def _kernel_marginal(n: int = 2401) -> tuple[np.ndarray, np.ndarray]:
    """The quintic kernel's one-dimensional marginal m(s) on s = -3 ... 3 (units of h), up to a constant factor: the
    profile of |grad C~| across a straight interface (continuous limit of Eqs. 25, 27)."""
    s = np.linspace(-3.0, 3.0, n)
    v = np.linspace(0.0, 3.0, (n + 1) // 2)
    q = np.hypot(s[:, None], v[None, :])
    w = np.where(q < 3, (3 - q) ** 5, 0) - 6 * np.where(q < 2, (2 - q) ** 5, 0) + 15 * np.where(q < 1, (1 - q) ** 5, 0)
    return s, w.sum(axis=1)  # uniform v: the marginal up to a constant factor


def fringe_share(eps: float) -> float:
    """The share of a straight interface's colour gradient carried by particles whose normal fails Eq. 30
    (|n| <= eps / h), in the continuous limit: what ``fringe = "drop"`` takes off the CSF force at every dx."""
    s, m = _kernel_marginal()
    m = m / np.trapezoid(m, s)  # |n| h of a unit colour step
    return float(np.trapezoid(np.where(m <= eps, m, 0.0), s))


def circle_force_integral(sim, centre) -> float:
    """(1 / 2 pi) sum_a V_a (-kappa_a) n_a . r^_a over the fluid particles, r^ the unit vector from ``centre`` [m], after
    ``sim.interface.compute``: the area integral of kappa |grad C~| around a circular interface, which is 2 pi in the
    continuous limit when every point carries the curvature of the level set through it (1 / (R + d)), so 1 when the
    CSF force covers the whole colour gradient (it sets the Laplace jump the balanced force delivers). A diagnostic of
    ``fringe`` (tests/test_two_phase.py, benchmarks/csf_force_integral.py); host-side, not used by a step."""
    nf = sim.state.fluid_count
    x = sim.state.x.numpy()[:nf].astype(np.float64) - np.asarray(centre, dtype=np.float64)
    r_hat = x / np.linalg.norm(x, axis=1)[:, None]
    kappa = sim.interface.curvature.numpy()[:nf].astype(np.float64)
    n = sim.interface.normal.numpy()[:nf].astype(np.float64)
    vol = 1.0 / sim.theta.numpy()[:nf].astype(np.float64)
    return float(np.sum(vol * -kappa * np.sum(n * r_hat, axis=1)) / (2.0 * np.pi))


def interface_depth_table(k: int = 257) -> np.ndarray:
    """Phi^-1 at C~ = 0, 1/(k-1), ..., 1: the distance / h from a straight interface at which the smoothed
    colour of a sharp step (C = 1 on the heavy side) equals C~. Phi is the cumulative integral of the
    quintic kernel's one-dimensional marginal (continuous limit of Eq. 25)."""
    s, marg = _kernel_marginal()  # normalised below
    phi = np.concatenate([[0.0], np.cumsum(0.5 * (marg[1:] + marg[:-1]) * np.diff(s))])
    phi /= phi[-1]
    keep = np.concatenate([[True], np.diff(phi) > 0])
    return np.interp(np.linspace(0.0, 1.0, k), phi[keep], s[keep]).astype(np.float32)


class Interface:
    """Colour, smoothed colour and normals of a scene with two or more phases (+ CSF when sigma > 0)."""

    def __init__(self, sim, sigma: float = 0.0, eps: float = 0.01, force: str = "mean", curvature: str = "particle",
                 fringe: str = "drop"):
        case = sim.case
        dev = sim.device
        nf = sim.state.fluid_count
        rho0 = np.array([ph.rho0 for ph in case.phases])
        heavy = int(np.argmax(rho0))
        phase = sim.state.phase.numpy()
        color = (phase == heavy).astype(np.float32)
        color[nf:] = 0.0
        self.color = wp.array(color, dtype=float, device=dev)
        n = sim.state.particle_count
        self.color_s = wp.zeros(n, dtype=float, device=dev)
        self.normal = wp.zeros(n, dtype=wp.vec2, device=dev)
        self.unit = wp.zeros(n, dtype=wp.vec2, device=dev)
        self.curvature = wp.zeros(n, dtype=float, device=dev)
        self.extend = fringe == "extend"
        # Eq. 29's curvature of the reliable particles, before extend_curvature gives it to the fringe ("extend" only)
        self.reliable_curvature = wp.zeros(n if self.extend else 1, dtype=float, device=dev)
        self.sigma = float(sigma)
        self.mode = {"seed": 0, "balanced": 1, "mean": 2}[force]
        self.rho_mean = float(0.5 * (rho0.max() + rho0.min()))
        self.eps = float(eps)
        self.to_interface = int(curvature == "interface")
        # Phi^-1 table for curvature = "interface" only (a placeholder of two entries otherwise)
        self.depth = wp.array(interface_depth_table() if self.to_interface else np.zeros(2, np.float32), dtype=float, device=dev)

    def compute(self, sim) -> None:
        s, nl, prm, dev = sim.state, sim.neighbors, sim.params, sim.device
        nf = s.fluid_count
        wp.launch(compute_color, dim=nf, inputs=[s.x, self.color, s.tag, nl.start, nl.nbr, prm], outputs=[self.color_s], device=dev)
        wp.launch(compute_normal, dim=nf, inputs=[s.x, self.color_s, sim.theta, s.tag, nl.start, nl.nbr, prm, self.eps],
                  outputs=[self.normal, self.unit], device=dev)
        if self.sigma > 0.0:
            kappa = self.reliable_curvature if self.extend else self.curvature
            wp.launch(compute_curvature, dim=nf, inputs=[s.x, self.unit, self.color_s, sim.theta, s.tag, nl.start, nl.nbr,
                                                          prm, self.to_interface, self.depth],
                      outputs=[kappa], device=dev)
            if self.extend:
                wp.launch(extend_curvature, dim=nf, inputs=[s.x, self.normal, self.unit, kappa, sim.theta, s.tag, nl.start,
                                                            nl.nbr, prm], outputs=[self.curvature], device=dev)
            wp.launch(compute_csf_force, dim=nf,
                      inputs=[s.x, self.color_s, self.normal, self.curvature, sim.theta, s.rho, s.tag, nl.start, nl.nbr, prm,
                              self.sigma, self.mode, self.rho_mean],
                      outputs=[sim.accel_extra], device=dev)

    def compute_color_only(self, sim) -> None:
        s, nl, prm, dev = sim.state, sim.neighbors, sim.params, sim.device
        wp.launch(compute_color, dim=s.fluid_count, inputs=[s.x, self.color, s.tag, nl.start, nl.nbr, prm],
                  outputs=[self.color_s], device=dev)

    def color_host(self, sim) -> np.ndarray:
        return self.color_s.numpy().astype(np.float64)
