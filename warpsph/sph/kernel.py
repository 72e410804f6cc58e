"""The smoothing kernel: Morris (1997) quintic spline in 2D, seed Eq. 5 (support 3h).

W(q) = n_d [(3-q)^5 - 6 (2-q)^5 + 15 (1-q)^5] (q < 1), ... , 0 (q >= 3), q = r / h,
n_d = 7 / (478 pi h^2).
"""

import warp as wp

SUPPORT = 3.0  # kernel support in units of h


@wp.func
def w_quintic(r: float, h: float) -> float:
    """Quintic spline W(r, h) [1/m^2] (seed Eq. 5)."""
    q = r / h
    w = float(0.0)
    if q < 3.0:
        t = 3.0 - q
        w = t * t * t * t * t
    if q < 2.0:
        t = 2.0 - q
        w -= 6.0 * t * t * t * t * t
    if q < 1.0:
        t = 1.0 - q
        w += 15.0 * t * t * t * t * t
    return 7.0 / (478.0 * wp.pi * h * h) * w


@wp.func
def dw_quintic(r: float, h: float) -> float:
    """dW/dr [1/m^3] of the quintic spline (<= 0)."""
    q = r / h
    d = float(0.0)
    if q < 3.0:
        t = 3.0 - q
        d = -5.0 * t * t * t * t
    if q < 2.0:
        t = 2.0 - q
        d += 30.0 * t * t * t * t
    if q < 1.0:
        t = 1.0 - q
        d -= 75.0 * t * t * t * t
    return 7.0 / (478.0 * wp.pi * h * h * h) * d


@wp.func
def grad_w_quintic(r_ab: wp.vec2, r: float, h: float) -> wp.vec2:
    """grad_a W_ab for r_ab = x_a - x_b, |r_ab| = r > 0 [1/m^3]."""
    return r_ab * (dw_quintic(r, h) / r)
