"""Exact solutions used by the validation metrics.

Start-up Couette flow between walls y = 0 (velocity -V) and y = L (+V), fluid at rest at t = 0.
The seed's Eq. 32 misses a factor 1/j; the correct Fourier series (shared/reference/README.md
Section 3.1) is

    U(y, t) = V (2y/L - 1) + (4V/pi) sum_{j = 2, 4, ...} (1/j) sin(j pi y / L) exp(-j^2 pi^2 nu t / L^2).
"""

from __future__ import annotations

import numpy as np


def couette_antisymmetric(y: np.ndarray, t: float, v: float, nu: float, height: float = 1.0, y0: float = 0.0,
                          terms: int = 4000) -> np.ndarray:
    """u_x(y, t) [m/s] of start-up Couette flow with walls at y0 (-v) and y0 + height (+v)."""
    eta = (np.asarray(y, float) - y0) / height
    u = v * (2.0 * eta - 1.0)
    j = np.arange(2, 2 * terms + 1, 2, dtype=float)
    decay = np.exp(-(j**2) * np.pi**2 * nu * t / height**2)
    keep = decay > 1e-18
    j, decay = j[keep], decay[keep]
    if len(j):
        u = u + (4.0 * v / np.pi) * (np.sin(np.pi * np.outer(eta, j)) @ (decay / j))
    return u
