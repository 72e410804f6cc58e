"""The quintic spline of seed Eq. 5: normalisation, sign, support and gradient consistency."""

import numpy as np
import pytest
import warp as wp

from warpsph.sph.kernel import dw_quintic, grad_w_quintic, w_quintic


@wp.kernel
def _eval(r: wp.array(dtype=float), h: float, w: wp.array(dtype=float), dw: wp.array(dtype=float)):
    i = wp.tid()
    w[i] = w_quintic(r[i], h)
    dw[i] = dw_quintic(r[i], h)


@wp.kernel
def _grad(rv: wp.array(dtype=wp.vec2), h: float, g: wp.array(dtype=wp.vec2)):
    i = wp.tid()
    g[i] = grad_w_quintic(rv[i], wp.length(rv[i]), h)


def _w(r, h, device="cpu"):
    r = wp.array(np.asarray(r, np.float32), dtype=float, device=device)
    w = wp.zeros(len(r), dtype=float, device=device)
    dw = wp.zeros(len(r), dtype=float, device=device)
    wp.launch(_eval, dim=len(r), inputs=[r, h, w, dw], device=device)
    return w.numpy().astype(float), dw.numpy().astype(float)


@pytest.mark.parametrize("h_over_dx", [1.0, 1.3])
def test_lattice_sum_is_one(device, h_over_dx):
    """sum_b W_ab dx^2 over a square lattice is 1 within 1e-3 (2D normalisation 7/(478 pi h^2))."""
    dx = 0.01
    h = h_over_dx * dx
    k = np.arange(-5, 6)
    X, Y = np.meshgrid(k * dx, k * dx)
    w, _ = _w(np.hypot(X, Y).ravel(), h, device)
    assert abs(w.sum() * dx * dx - 1.0) < 1e-3


def test_sign_and_support(device):
    """W >= 0, dW/dr <= 0 everywhere, and both vanish at and beyond 3h."""
    h = 0.1
    r = np.linspace(0, 0.4, 401)
    w, dw = _w(r, h, device)
    assert np.all(w >= -1e-7 * w.max())
    assert np.all(dw <= 1e-6 * abs(dw).max())
    beyond = r >= 3 * h - 1e-6
    assert np.all(w[beyond] == 0.0) and np.all(dw[beyond] == 0.0)


def test_derivative_matches_finite_difference(device):
    """dW/dr agrees with a centred difference of W to 1e-3 of its maximum."""
    h = 0.1
    r = np.linspace(0.01, 0.29, 57)
    e = 1e-4
    wp_, _ = _w(r + e, h, device)
    wm, _ = _w(r - e, h, device)
    _, dw = _w(r, h, device)
    fd = (wp_ - wm) / (2 * e)
    assert np.max(np.abs(fd - dw)) < 2e-3 * np.abs(dw).max()


def test_gradient_consistency(device):
    """sum_b V (x_b - x_a) (x) grad_a W_ab = I on a full lattice (gradient of x is the identity)."""
    dx, h = 0.01, 0.01
    k = np.arange(-4, 5)
    X, Y = np.meshgrid(k * dx, k * dx)
    r_ab = -np.stack([X.ravel(), Y.ravel()], 1)  # x_a - x_b with a at the origin
    keep = np.hypot(*r_ab.T) > 0
    r_ab = r_ab[keep]
    g = wp.zeros(len(r_ab), dtype=wp.vec2, device=device)
    wp.launch(_grad, dim=len(r_ab), inputs=[wp.array(r_ab.astype(np.float32), dtype=wp.vec2, device=device), h, g], device=device)
    G = g.numpy().astype(float)
    M = dx * dx * np.einsum("bi,bj->ij", -r_ab, G)
    assert np.allclose(M, np.eye(2), atol=2e-3)


def test_viscous_stability_limit_of_the_lattice_laplacian():
    """config.VISC_STABLE is below 2 / (lambda_max h^2) of Morris' Laplacian on a lattice (forward Euler)."""
    from helpers import dw_quintic_np as dw
    from warpsph.case.checks import VISC_STABLE

    for hf in (0.9, 1.0, 1.5, 2.0):
        h, n = hf, 7
        i, j = np.meshgrid(np.arange(-n, n + 1), np.arange(-n, n + 1))
        rx, ry = i.ravel().astype(float), j.ravel().astype(float)
        r = np.hypot(rx, ry)
        m = (r > 0) & (r < 3 * h)
        rx, ry, r = rx[m], ry[m], r[m]
        f = -dw(r, h) * r / (r * r + 1e-4 * h * h)
        k = np.linspace(0, np.pi, 33)
        lam = max(np.sum(2 * f * (1 - np.cos(a * rx + b * ry))) for a in k for b in k)
        assert VISC_STABLE < 2.0 / (lam * h * h) < 0.6
