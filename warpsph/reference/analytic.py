"""Exact solutions used by the validation metrics.

Capillary oscillation of a 2D drop (a liquid cylinder's cross-section), small amplitude, inviscid (Rayleigh 1879;
Lamb 1932, Hydrodynamics, Sec. 275, with the outer fluid's inertia): mode n of a drop of radius R has

    omega_n^2 = n (n^2 - 1) sigma / ((rho_in + rho_out) R^3).

With viscosity (both fluids viscous; linearised Navier-Stokes in polar coordinates, as Prosperetti (1980) does for the
3D drop): in each fluid u = grad phi + curl(psi e_z), phi = r^{+-n} cos(n theta), psi = {I_n, K_n}(q r) sin(n theta),
q^2 = s rho / mu, pressure -rho s phi; at r = R the velocity and the tangential stress are continuous, the normal stress
jumps by sigma's curvature (n^2 - 1) eta / R^2, and s eta = u_r. ``drop_mode`` solves det = 0 for the normal mode
s = -gamma + i omega; ``drop_response`` is the shape's answer to the start of the benchmark (deformed, at rest):
eta(t) / eta(0), by inverting its Laplace transform on Talbot's contour (the fixed Talbot rule, Abate & Valko 2004).
The viscous correction scales as sqrt(Oh), not Oh: with the outer fluid the interface is a vortex sheet whose
boundary layer, sqrt(2 nu / omega) thick, sets the damping (Oh = mu / sqrt(rho sigma R) = 0.045: the mode's omega is
11.5 % below omega_n).

A standing gravity wave (linear, small amplitude; Lamb 1932, Sections 227 and 348) of wavenumber k on water of depth H:

    omega^2 = g k tanh(k H),   the amplitude decaying at gamma = 2 nu k^2

(the dissipation of the irrotational motion; free-slip walls and bottom add no boundary layer).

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
    if len(j) and eta.size:
        w = decay / j
        step = max(1, 2**22 // len(j))  # points per block: the sine table stays ~32 MB however many particles
        series = np.concatenate([np.sin(np.pi * np.outer(eta.ravel()[i:i + step], j)) @ w for i in range(0, eta.size, step)])
        u = u + (4.0 * v / np.pi) * series.reshape(eta.shape)
    return u


def drop_frequency(sigma: float, radius: float, rho_in: float, rho_out: float, mode: int = 2) -> float:
    """Angular frequency omega_n [rad/s] of mode n of a 2D drop (inviscid, small amplitude, unbounded outer fluid)."""
    return float(np.sqrt(mode * (mode**2 - 1) * sigma / ((rho_in + rho_out) * radius**3)))


def fit_damped_cosine(t: np.ndarray, y: np.ndarray, omega_guess: float) -> dict[str, float]:
    """Least-squares fit y = c + A exp(-gamma t) cos(omega t + phi) (scipy); the fitted parameters and the rms residual."""
    from scipy.optimize import curve_fit

    t, y = np.asarray(t, float), np.asarray(y, float)

    def model(t, c, a, gamma, omega, phi):
        return c + a * np.exp(-gamma * t) * np.cos(omega * t + phi)

    p0 = [float(np.mean(y)), float(y[0] - np.mean(y)), 0.0, omega_guess, 0.0]
    p, _ = curve_fit(model, t, y, p0=p0, maxfev=20000)
    c, a, gamma, omega, phi = (float(v) for v in p)
    if a < 0:  # the same curve with a positive amplitude
        a, phi = -a, phi + np.pi
    return {"offset": c, "amplitude": a, "gamma": gamma, "omega": abs(omega), "phi": float(phi),
            "rms_residual": float(np.sqrt(np.mean((y - model(t, *p)) ** 2)))}


def _drop_system(s: complex, mode: int, radius: float, sigma: float, rho_in: float, mu_in: float, rho_out: float,
                 mu_out: float) -> np.ndarray:
    """The 5 x 5 linear system of the viscous drop's mode at Laplace variable s; unknowns: the amplitudes of phi_in,
    phi_out, psi_in, psi_out and eta. Rows: u_r, u_theta and tau_r_theta continuous, the normal-stress jump, s eta = u_r."""
    from scipy.special import ive, kve  # exponentially scaled: a column's common factor does not change eta

    n, r = mode, radius
    m = np.zeros((5, 5), complex)
    for j, (inside, rotational) in enumerate(((True, False), (False, False), (True, True), (False, True))):
        rho, mu = (rho_in, mu_in) if inside else (rho_out, mu_out)
        f = fp = fpp = g = gp = gpp = 0.0
        if rotational:
            q = np.sqrt(complex(s) * rho / mu)  # the principal root, Re q >= 0: I_n regular inside, K_n decaying outside
            z = q * r
            if inside:
                g, gp = ive(n, z), q * 0.5 * (ive(n - 1, z) + ive(n + 1, z))
            else:
                g, gp = kve(n, z), -q * 0.5 * (kve(n - 1, z) + kve(n + 1, z))
            gpp = q * q * g * (1.0 + n * n / z**2) - gp / r  # the modified Bessel equation
        else:
            k = n if inside else -n
            f, fp, fpp = r**k, k * r ** (k - 1), k * (k - 1) * r ** (k - 2)
        ur, ut = fp + n * g / r, -n * f / r - gp
        urp, utp = fpp + n * gp / r - n * g / r**2, -n * fp / r + n * f / r**2 - gpp
        tau = mu * (utp - ut / r - n * ur / r)
        srr = rho * s * f + 2.0 * mu * urp
        sign = 1.0 if inside else -1.0
        m[0:4, j] = sign * np.array([ur, ut, tau, -srr])
        m[4, j] = ur if inside else 0.0
    m[3, 4] = -sigma * (n * n - 1) / r**2
    m[4, 4] = -s
    return m


def drop_mode(sigma: float, radius: float, rho_in: float, mu_in: float, rho_out: float, mu_out: float,
              mode: int = 2) -> complex:
    """Normal mode s = -gamma + i omega [1/s] of a viscous 2D drop in a viscous unbounded fluid (det of the system = 0)."""
    from scipy.optimize import fsolve

    args = (mode, radius, sigma, rho_in, mu_in, rho_out, mu_out)
    w0 = drop_frequency(sigma, radius, rho_in, rho_out, mode)

    def residual(v):
        m = _drop_system(complex(v[0], v[1]) * w0, *args)
        d = np.linalg.det(m / np.abs(m).max(axis=0))
        return [d.real, d.imag]

    v, _, ier, msg = fsolve(residual, [-0.01, 1.0], xtol=1e-13, full_output=True)
    s_mode = complex(v[0], v[1]) * w0
    if ier != 1 or abs(s_mode) < 0.05 * w0:  # s = 0 is a trivial root; very viscous drops (Oh ~ 0.5) end there
        raise ValueError(f"drop_mode: no oscillating mode found near omega_n = {w0:.4g} rad/s ({' '.join(msg.split())}); "
                         f"Oh = {mu_out / np.sqrt(rho_out * sigma * radius):.3g} may be past critical damping")
    return s_mode


TALBOT_MAX_NODES = 64


def drop_response(t: np.ndarray, sigma: float, radius: float, rho_in: float, mu_in: float, rho_out: float, mu_out: float,
                  mode: int = 2, nodes: int = 32) -> np.ndarray:
    """eta(t) / eta(0) of mode n of a viscous 2D drop released at rest from a small deformation (linear theory).

    The fixed Talbot contour with M nodes reaches the mode's pole at s ~ i omega only while omega t is below about
    0.6 M: M = max(nodes, 2 omega_n t) per time; past M = TALBOT_MAX_NODES the rule's e^{2M/5} amplifies round-off
    beyond 1e-4 and a ValueError says so (t <= 1.65 s for omega_n = 19.4 rad/s)."""
    args = (mode, radius, sigma, rho_in, mu_in, rho_out, mu_out)
    w0 = drop_frequency(sigma, radius, rho_in, rho_out, mode)
    rhs = np.zeros(5, complex)
    rhs[4] = -1.0  # s eta_hat - eta(0) = u_r_hat, eta(0) = 1

    def eta_hat(s):
        return np.linalg.solve(_drop_system(s, *args), rhs)[4]

    out = []
    for tt in np.atleast_1d(np.asarray(t, float)):
        if tt <= 0.0:
            out.append(1.0)
            continue
        m = max(nodes, int(np.ceil(2.0 * w0 * tt)))
        if m > TALBOT_MAX_NODES:
            raise ValueError(f"drop_response: t = {tt:g} s is {w0 * tt:.3g} radians of the mode, past what the fixed Talbot "
                             f"rule resolves in double precision ({TALBOT_MAX_NODES // 2} radians)")
        r = 2.0 * m / (5.0 * tt)
        acc = 0.5 * (eta_hat(complex(r)) * np.exp(r * tt)).real
        for k in range(1, m):
            th = k * np.pi / m
            cot = 1.0 / np.tan(th)
            sk = r * th * (cot + 1j)
            acc += (np.exp(tt * sk) * eta_hat(sk) * (1.0 + 1j * (th + (th * cot - 1.0) * cot))).real
        out.append(r / m * acc)
    return np.array(out)


def standing_wave(g: float, k: float, depth: float, nu: float) -> tuple[float, float]:
    """(omega [rad/s], gamma [1/s]) of a linear standing gravity wave of wavenumber k on water of the given depth."""
    return float(np.sqrt(g * k * np.tanh(k * depth))), float(2.0 * nu * k * k)
