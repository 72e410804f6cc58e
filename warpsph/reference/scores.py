"""The headline errors of a run against its reference: Hysing et al. (2009), the oscillating drop's theory, an exact
decaying field, the dam break's front, a standing wave's theory."""

from __future__ import annotations

import numpy as np

from .analytic import drop_frequency, drop_response, fit_damped_cosine, standing_wave
from .tables import dam_break_front, hysing_series

# Hysing et al. (2009), TP2D finest grid (shared/reference/README.md Section 1.2)
HYSING_TC1 = {"y_c_3": 1.0813, "v_max": 0.2417, "t_v_max": 0.9213, "c_min": 0.9013, "t_c_min": 1.9041}
HYSING_TC2 = {"y_c_3": 1.1380, "v_max1": 0.2524, "t_v_max1": 0.7332, "v_max2": 0.2434, "t_v_max2": 2.0705}


def _peak(t, y, fn=np.argmax):
    """Extremum of a sampled series refined by a parabola through the three samples around it."""
    i = int(fn(y))
    if 0 < i < len(y) - 1:
        t0, t1, t2 = t[i - 1 : i + 2]
        y0, y1, y2 = y[i - 1 : i + 2]
        den = (t0 - t1) * (t0 - t2) * (t1 - t2)
        if den != 0:
            a = (t2 * (y1 - y0) + t1 * (y0 - y2) + t0 * (y2 - y1)) / den
            b = (t2**2 * (y0 - y1) + t1**2 * (y2 - y0) + t0**2 * (y1 - y2)) / den
            if a != 0:
                tv = -b / (2 * a)
                if t0 <= tv <= t2:
                    c = y1 - a * t1**2 - b * t1
                    return float(tv), float(a * tv**2 + b * tv + c)
    return float(t[i]), float(y[i])


def _reaches(t, t_end: float) -> bool:
    """Whether output times t (ascending) reach t_end, to float noise in the landed clock."""
    return len(t) > 0 and t[-1] >= t_end - 1e-9


def bubble_summary(t: np.ndarray, y_c: np.ndarray, v_c: np.ndarray, circ: np.ndarray, t_end: float = 3.0) -> dict[str, float]:
    """y_c(3), v_c,max and its time, c_min and its time from metric series. y_c(3) is NaN for a series that ends before
    t_end (a run stopped early: np.interp would return its last y_c, labelled as y_c(3))."""
    out = {"y_c_3": float(np.interp(t_end, t, y_c)) if _reaches(t, t_end) else float("nan")}
    out["t_v_max"], out["v_max"] = _peak(t, v_c)
    ok = np.isfinite(circ)
    out["t_c_min"], out["c_min"] = _peak(t[ok], circ[ok], np.argmin)
    return out


def series_errors(t: np.ndarray, y_c: np.ndarray, v_c: np.ndarray, circ: np.ndarray, case: int = 1) -> dict[str, float]:
    """How far a run's whole curves lie from MooNMD's series (Hysing's group 3, finest level): the root-mean-square in
    time of the difference, sqrt(int d^2 dt / T) by the trapezoid rule over the run's output times from the first one
    after t = 0 to the last one (at most the series' end), T the length of that span; y_c [m], v_c [m/s],
    circularity [-]. Unlike y_c(3), v_c,max and c_min, which are one point of a curve whose error changes sign along
    it, this measures every output time."""
    ref = hysing_series(case)
    out = {}
    for key, y in (("y_c", y_c), ("v_c", v_c), ("circularity", circ)):
        y = np.asarray(y, dtype=float)
        ok = (t > 0.0) & (t <= ref["t"][-1] + 1e-9) & np.isfinite(y)
        tt = np.asarray(t, dtype=float)[ok]
        if len(tt) < 2:
            continue
        d2 = (y[ok] - np.interp(tt, ref["t"], ref[key])) ** 2
        out[f"rms_{key}"] = float(np.sqrt(np.trapezoid(d2, tt) / (tt[-1] - tt[0])))
    return out


TC2_V_SPLIT = 1.45  # [s] MooNMD's v_c minimum between TC2's two maxima (0.2218 m/s at t = 1.4489 s)


def two_peaks(t: np.ndarray, v_c: np.ndarray, t_split: float = TC2_V_SPLIT) -> dict[str, float]:
    """TC2's two rise-velocity maxima: the largest v_c before and after t_split."""
    out = {}
    for k, sel in ((1, t <= t_split), (2, t > t_split)):
        if sel.sum() >= 2:
            out[f"t_v_max{k}"], out[f"v_max{k}"] = _peak(t[sel], v_c[sel])
    return out


def bubble_errors(summary: dict[str, float], ref: dict[str, float] = HYSING_TC1) -> dict[str, float]:
    """Relative errors (signed) of y_c(3), v_max (TC2: v_max1, v_max2) and c_min against TP2D."""
    keys = ("y_c_3", "v_max", "c_min", "v_max1", "v_max2")
    return {f"err_{k}": (summary[k] - ref[k]) / ref[k] for k in keys if k in ref and k in summary}


def hysing_scores(m: dict[str, np.ndarray], case: int, t_end: float = 3.0) -> tuple[dict[str, float], dict[str, float]]:
    """A Hysing run's metric series m (metrics.csv columns) scored against the benchmark: (summary, scores), the
    summary with TC2's two v_c maxima, the scores the signed errors against TP2D (err_*) and the whole curves' rms
    against MooNMD (rms_*)."""
    s = bubble_summary(m["t"], m["y_c"], m["v_c"], m["circularity"], t_end=t_end)
    if case == 2:
        s.update(two_peaks(m["t"], m["v_c"]))
    scores = bubble_errors(s, HYSING_TC1 if case == 1 else HYSING_TC2)
    return s, scores | series_errors(m["t"], m["y_c"], m["v_c"], m["circularity"], case)


def drop_parameters(case) -> tuple[float, float, float, float, float, float]:
    """(sigma, R, rho_in, mu_in, rho_out, mu_out) of an oscillating-drop case (cases/oscillating_drop.toml) for the theory of
    warpsph.reference.analytic: the drop is the last phase, filled by an ellipse or a circle (R the radius of its area), the
    outer fluid the first."""
    drop, ambient = case.phases[-1], case.phases[0]
    f = drop.fill
    if f.ellipse is not None:
        radius = float(np.sqrt(f.ellipse.semi_axes[0] * f.ellipse.semi_axes[1]))
    elif f.circle is not None:
        radius = f.circle.radius
    else:
        raise ValueError("drop_parameters: the last phase's fill must be an ellipse or a circle")
    if case.surface_tension is None:
        raise ValueError("drop_parameters: the case has no surface tension")
    return (case.surface_tension.sigma, radius, drop.rho0, case.phase_mu(drop), ambient.rho0, case.phase_mu(ambient))


def drop_scores(t: np.ndarray, d: np.ndarray, params: tuple) -> dict[str, float]:
    """A drop run's deformation D(t) against the linear viscous theory (warpsph.reference.analytic.drop_response for params, the
    tuple of ``drop_parameters``), both fitted with c + A exp(-gamma t) cos(omega t + phi) at the run's output times:
    the fits, their relative errors, the rms of D/D(0) - eta/eta(0), D(0) and the inviscid omega_2."""
    sigma, radius, rho_in, _, rho_out, _ = params
    omega0 = drop_frequency(sigma, radius, rho_in, rho_out)
    eta = drop_response(t, *params)
    fit, ref = fit_damped_cosine(t, d, omega0), fit_damped_cosine(t, eta, omega0)
    return {"omega_fit": fit["omega"], "gamma_fit": fit["gamma"], "omega_theory": ref["omega"], "gamma_theory": ref["gamma"],
            "err_omega": fit["omega"] / ref["omega"] - 1.0, "err_gamma": fit["gamma"] / ref["gamma"] - 1.0,
            "rms_shape": float(np.sqrt(np.mean((d / d[0] - eta) ** 2))), "D0": float(d[0]), "omega_inviscid": omega0,
            "amplitude": fit["amplitude"], "offset": fit["offset"], "rms_residual": fit["rms_residual"]}


def decay_scores(m: dict[str, np.ndarray]) -> dict[str, float]:
    """A decaying flow with an exact solution (the Taylor-Green vortex) at the last output time of a metrics series with
    the velocity_error and kinetic_energy columns, each relative to the exact field's largest speed U(t)
    (exact_speed_max): l1 = mean |u - u_exact| / U, linf = max |u - u_exact| / U, l1_max their largest l1 over the
    outputs; ke_err = KE / (KE(0) U^2 / U(0)^2) - 1; decay_rate, the fitted rate of ln KE over [t_end / 10, t_end]
    [1/s], and decay_err, its ratio to the exact field's rate of ln U^2 minus 1."""
    t, u, ke = m["t"], m["exact_speed_max"], m["kinetic_energy"]
    ke_exact = ke[0] * (u / u[0]) ** 2
    fit = t >= t[-1] / 10.0
    rate = -np.polyfit(t[fit], np.log(ke[fit]), 1)[0]
    rate_exact = -np.polyfit(t[fit], np.log(ke_exact[fit]), 1)[0]
    return {"t": float(t[-1]), "l1": float(m["velocity_l1"][-1] / u[-1]), "linf": float(m["velocity_linf"][-1] / u[-1]),
            "l1_max": float(np.max(m["velocity_l1"] / u)), "ke_err": float(ke[-1] / ke_exact[-1] - 1.0),
            "decay_rate": float(rate), "decay_err": float(rate / rate_exact - 1.0)}


DAM_BREAK_TIMES = (1.0, 2.0, 3.0)  # T = t sqrt(2 g / L) at which a dam break's front is scored


def dam_break_scores(t: np.ndarray, front_x: np.ndarray, width: float, g: float) -> dict[str, float]:
    """A dam break's front (metrics.front: front_x [m] at output times t [s]) against the data at T = 1, 2, 3: z/L
    (front_T1 ...), its relative error against Koshizuka & Oka's MPS run of the water-only scene (err_front_T1 ...) and
    against their experiment (err_exp_T1 ...; the data's T up to 3.1). A time the run did not reach is left out."""
    scale = np.sqrt(2.0 * g / width)
    T, z = np.asarray(t) * scale, np.asarray(front_x) / width
    ref = dam_break_front()
    out = {}
    for tq in DAM_BREAK_TIMES:
        if not _reaches(T, tq):
            continue
        zq = float(np.interp(tq, T, z))
        k = f"T{tq:g}"
        out[f"front_{k}"] = zq
        out[f"err_front_{k}"] = zq / float(np.interp(tq, ref["koshizuka_oka_mps"]["T"], ref["koshizuka_oka_mps"]["z"])) - 1.0
        out[f"err_exp_{k}"] = zq / float(np.interp(tq, ref["koshizuka_oka_exp"]["T"], ref["koshizuka_oka_exp"]["z"])) - 1.0
    return out


def wave_scores(t: np.ndarray, left: np.ndarray, right: np.ndarray, g: float, k: float, depth: float,
                nu: float) -> dict[str, float]:
    """A standing wave's elevation at the side walls (metrics.free_surface: surface_left, surface_right [m]) fitted with
    c + A exp(-gamma t) cos(omega t + phi), its half difference (the first mode's amplitude, the mean level removed):
    omega and gamma and their relative errors against linear theory (analytic.standing_wave)."""
    omega, gamma = standing_wave(g, k, depth, nu)
    fit = fit_damped_cosine(t, (np.asarray(right) - np.asarray(left)) / 2.0, omega)
    return {"omega_fit": fit["omega"], "gamma_fit": fit["gamma"], "omega_theory": omega, "gamma_theory": gamma,
            "err_omega": fit["omega"] / omega - 1.0, "err_gamma": fit["gamma"] / gamma - 1.0 if gamma > 0 else float("nan")}
