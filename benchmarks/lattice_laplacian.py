"""How far the Morris Laplacian (seed Eq. 13) is off on the particles' start lattice, with the quintic spline at h = h_factor dx.

On a square lattice of spacing dx the operator applied to u = y^2 (exact Laplacian 2) at a particle is
L = sum_b V_b 2 (u_a - u_b) (r_ab . grad_a W_ab) / (r_ab^2 + eta^2), with V_b = 1 / Theta_b and the viscosity mu / rho_a =
mu / (m Theta_a) (summation density, seed Eq. 26); m = rho0 dx^2. So the effective viscosity of a uniform fluid on the
lattice is nu (S / 2) / (Theta dx^2)^2 with S the plain lattice sum (V_b = dx^2). Both depend only on h / dx: the error does
not fall as dx does at a fixed h_factor (Quinlan, Basa & Lastiwka 2006), and it is the floor of a flow whose profile is
curved (Poiseuille start-up, docs/validation.md section 9). Pure numpy, the kernel of warpsph/kernels.py.

Usage: python benchmarks/lattice_laplacian.py [--eta2 1e-4]
"""

from __future__ import annotations

import argparse

import numpy as np


def quintic(r: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """W and dW/dr of the quintic spline (warpsph/kernels.py), support 3h."""
    q = r / h
    t3, t2, t1 = np.clip(3 - q, 0, None), np.clip(2 - q, 0, None), np.clip(1 - q, 0, None)
    c = 7.0 / (478.0 * np.pi * h * h)
    return c * (t3**5 - 6 * t2**5 + 15 * t1**5), c / h * (-5 * t3**4 + 30 * t2**4 - 75 * t1**4)


def lattice_bias(h_factor: float, eta2_factor: float) -> tuple[float, float, float]:
    """(S / 2 - 1, Theta dx^2 - 1, nu_eff / nu - 1) on the unit lattice."""
    h = h_factor
    n = int(np.ceil(3 * h)) + 1
    i, j = np.meshgrid(np.arange(-n, n + 1), np.arange(-n, n + 1))
    x, y = i.ravel().astype(float), j.ravel().astype(float)
    r = np.hypot(x, y)
    w, dw = quintic(r, h)
    theta = w.sum()  # includes the particle itself (r = 0)
    m = (r > 0) & (r < 3 * h)
    s = -2.0 * np.sum(y[m] ** 2 * dw[m] * r[m] / (r[m] ** 2 + eta2_factor * h * h))
    return s / 2 - 1, theta - 1, (s / 2) / theta**2 - 1


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--eta2", type=float, default=1e-4, help="eta^2 / h^2 (solver.eta2_factor)")
    args = ap.parse_args()
    print(f"eta^2 = {args.eta2:g} h^2")
    print("h/dx   lattice sum S/2 - 1   Theta dx^2 - 1   nu_eff/nu - 1")
    for hf in (1.0, 1.1, 1.2, 1.3, 1.5, 2.0):
        a, b, c = lattice_bias(hf, args.eta2)
        print(f"{hf:4.1f}   {a:+.2e}             {b:+.2e}         {c:+.2e}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
