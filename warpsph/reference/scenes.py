"""Which benchmark a run's scene is, from its resolved.toml: the reference data is drawn and scored only for its own
scene (the bubble and y_tip metrics measure any scene's lightest phase, and a drop, a wider box or another sigma is not
Hysing's benchmark)."""

from __future__ import annotations

import numpy as np


def _near(a, b, rel: float = 1e-3) -> bool:
    a, b = np.atleast_1d(np.asarray(a, float)), np.atleast_1d(np.asarray(b, float))
    return a.shape == b.shape and bool(np.all(np.abs(a - b) <= rel * np.maximum(np.abs(b), 1e-12) + 1e-12))


# the benchmark scenes whose reference data reference/data holds: (densities, viscosities as mu or nu, sigma, gravity)
_HYSING = {1: ((100.0, 1000.0), (1.0, 10.0), 24.5), 2: ((1.0, 1000.0), (0.1, 10.0), 1.96)}


def _box(fill) -> dict | None:
    return fill.get("box") if isinstance(fill, dict) else None


def dam_break_width(resolved: dict) -> float | None:
    """L, when the scene is a dam break (Martin & Moyce 1952; Koshizuka & Oka 1996): gravity along -y, the densest phase
    a column L wide and 2L high in the box's lower left corner, the column inside a box at least 2L wide and 2L high;
    else None. The front's data (z/L against t sqrt(2 g / L)) holds for it with or without air around the column."""
    phases = resolved.get("phase", [])
    if not phases:
        return None
    g = resolved.get("gravity", [0.0, 0.0])
    if not (abs(g[0]) < 1e-12 and g[1] < 0.0):
        return None
    heavy = max(phases, key=lambda ph: ph["rho0"])
    box = _box(heavy.get("fill"))
    dom = resolved.get("domain", {})
    lower, upper = dom.get("lower", [0.0, 0.0]), dom.get("upper", [1.0, 1.0])
    if box is None or not _near(box["lower"], lower):
        return None
    width, height = box["upper"][0] - lower[0], box["upper"][1] - lower[1]
    if width <= 0.0 or not _near(height, 2.0 * width) or upper[0] - lower[0] < 2.0 * width or upper[1] - lower[1] < height:
        return None
    return float(width)


def standing_wave_mode(resolved: dict) -> tuple[float, float] | None:
    """(k [1/m], H [m]) when the scene is a standing gravity wave: one phase under empty space, filled below a sine whose
    half-wavelength divides the box's width (a mode of the tank), gravity along -y; else None."""
    phases = resolved.get("phase", [])
    if len(phases) != 1 or not isinstance(phases[0].get("fill"), dict) or "sine" not in phases[0]["fill"]:
        return None
    s = phases[0]["fill"]["sine"]
    g = resolved.get("gravity", [0.0, 0.0])
    dom = resolved.get("domain", {})
    lower, upper = dom.get("lower", [0.0, 0.0]), dom.get("upper", [1.0, 1.0])
    lam = float(s.get("wavelength", 1.0))
    modes = 2.0 * (upper[0] - lower[0]) / lam
    if s.get("side", "below") != "below" or abs(modes - round(modes)) > 1e-6 or not (abs(g[0]) < 1e-12 and g[1] < 0.0):
        return None
    return 2.0 * np.pi / lam, float(s["y0"]) - lower[1]


def scene_reference(resolved: dict) -> str | None:
    """Which reference a run's scene is the scene of: "hysing1", "hysing2" (Hysing et al. 2009's test cases: the box
    [0, 1] x [0, 2], g = 0.98, the densities, viscosities and sigma of the case, the lighter phase a circle of radius 0.25
    at (0.5, 0.5)), "rayleigh_taylor" (the box, rho 1.8 / 1, nu = 1/420, g = 1), "dam_break" (``dam_break_width``),
    "standing_wave" (``standing_wave_mode``), or None. The metrics of any other scene are drawn and scored without a
    reference (the bubble and y_tip metrics measure any scene's lightest phase, and comparing them with a benchmark it is
    not would mislead)."""
    if dam_break_width(resolved) is not None:
        return "dam_break"
    if standing_wave_mode(resolved) is not None:
        return "standing_wave"
    dom = resolved.get("domain", {})
    if not (_near(dom.get("lower", [0.0, 0.0]), [0.0, 0.0]) and _near(dom.get("upper", [1.0, 1.0]), [1.0, 2.0])):
        return None
    phases = resolved.get("phase", [])
    if len(phases) != 2:
        return None
    order = sorted(range(2), key=lambda k: phases[k]["rho0"])
    rho = [phases[k]["rho0"] for k in order]
    nu_all = resolved.get("nu")
    mu = [phases[k].get("mu", None if nu_all is None else nu_all * phases[k]["rho0"]) for k in order]
    sigma = (resolved.get("surface_tension") or {}).get("sigma", 0.0)
    g = resolved.get("gravity", [0.0, 0.0])
    circle = (phases[order[0]].get("fill") or {}).get("circle") if isinstance(phases[order[0]].get("fill"), dict) else None
    bubble = circle is not None and _near(circle.get("center", []), [0.5, 0.5]) and _near(circle.get("radius", 0.0), 0.25)
    for k, (r, m, s) in _HYSING.items():
        if bubble and _near(rho, r) and None not in mu and _near(mu, m) and _near(sigma, s) and _near(g, [0.0, -0.98]):
            return f"hysing{k}"
    if _near(rho, [1.0, 1.8]) and nu_all is not None and _near(nu_all, 1.0 / 420.0) and _near(g, [0.0, -1.0]) and not sigma:
        return "rayleigh_taylor"
    return None
