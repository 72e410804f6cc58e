"""Metric curves of a run against the reference data shipped in warpsph/data (matplotlib, Agg).

* bubble runs: y_c, v_c and circularity over the MooNMD series (Hysing case 1 or 2, chosen by the
  density ratio), and the final interface over the MooNMD shape at t = 3;
* Rayleigh-Taylor: y_tip over the Layzer-model curve;
* Couette: u_x(y) profiles at the output times over the exact series;
* any run: every metrics.csv column against t (plots/metrics.png).
A reference is drawn only for its own scene (scene_reference): the bubble and y_tip metrics measure any scene's
lightest phase, and a drop, a wider box or another sigma is not Hysing's benchmark.
Figures go to RUN/plots/*.png.
"""

from __future__ import annotations

import csv
import tomllib
from pathlib import Path

import numpy as np


class PlotError(RuntimeError):
    """The run folder cannot be plotted (one-line message)."""


def _mpl():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def read_metrics(run_dir: Path) -> dict[str, np.ndarray]:
    path = Path(run_dir) / "metrics.csv"
    if not path.is_file():
        raise PlotError(f"{run_dir}: no metrics.csv")
    with open(path) as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise PlotError(f"{path}: has no rows")
    return {k: np.array([float(r[k]) if r[k] not in ("", None) else np.nan for r in rows]) for k in rows[0]}


def read_resolved(run_dir: Path) -> dict:
    try:
        return tomllib.loads((Path(run_dir) / "resolved.toml").read_text())
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise PlotError(f"{run_dir}: cannot read resolved.toml ({e})") from None


def hysing_case_of(resolved: dict) -> int:
    rho = sorted(ph["rho0"] for ph in resolved.get("phase", []))
    return 2 if len(rho) >= 2 and rho[-1] / rho[0] > 100 else 1


def _near(a, b, rel: float = 1e-3) -> bool:
    a, b = np.atleast_1d(np.asarray(a, float)), np.atleast_1d(np.asarray(b, float))
    return a.shape == b.shape and bool(np.all(np.abs(a - b) <= rel * np.maximum(np.abs(b), 1e-12) + 1e-12))


# the benchmark scenes whose reference data warpsph/data holds: (densities, viscosities as mu or nu, sigma, gravity)
_HYSING = {1: ((100.0, 1000.0), (1.0, 10.0), 24.5), 2: ((1.0, 1000.0), (0.1, 10.0), 1.96)}


def scene_reference(resolved: dict) -> str | None:
    """Which reference a run's scene is the scene of: "hysing1", "hysing2" (Hysing et al. 2009's test cases: the box
    [0, 1] x [0, 2], g = 0.98, the densities, viscosities and sigma of the case, the lighter phase a circle of radius 0.25
    at (0.5, 0.5)), "rayleigh_taylor" (the box, rho 1.8 / 1,
    nu = 1/420, g = 1), or None. The metrics of any other scene are drawn and scored without a reference (the bubble and
    y_tip metrics measure any scene's lightest phase, and comparing them with a benchmark it is not would mislead)."""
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


def _hysing_case_among(runs) -> int | None:
    """The Hysing test case (1 or 2) of the first run whose scene is one, or None: the reference the overlay draws."""
    scenes = [scene_reference(res) for _, _, res in runs]
    return next((int(s[-1]) for s in scenes if s in ("hysing1", "hysing2")), None)


def _save(fig, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120, bbox_inches="tight")
    return path


def plot_bubble(run_dir: Path, m: dict, resolved: dict) -> list[Path]:
    runs = [(Path(run_dir), m, resolved)]
    plots = Path(run_dir) / "plots"
    out = [_bubble_metrics_figure(runs, plots / "bubble_metrics.png", lambda d, r: f"warpsph dx = {r['dx']:.4g}")]
    shape = _shape_figure(runs, plots / "bubble_shape.png", lambda d, r: "warpsph")
    return out + ([shape] if shape else [])


def _bubble_metrics_figure(runs, path: Path, label) -> Path:
    """y_c, v_c, circularity of each run over the MooNMD series."""
    from .reference import hysing_series

    plt = _mpl()
    case = _hysing_case_among(runs)
    ref = hysing_series(case) if case else None
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    for ax, key, name in zip(axes, ("y_c", "v_c", "circularity"), ("centre of mass y_c [m]", "rise velocity v_c [m/s]", "circularity [-]")):
        if ref is not None:
            ax.plot(ref["t"], ref[key], "k-", lw=2, label=f"MooNMD (Hysing case {case})")
        for d, m, res in runs:
            ax.plot(m["t"], m[key], "-", lw=1.2, label=label(d, res))
        ax.set_xlabel("t [s]")
        ax.set_ylabel(name)
        ax.grid(alpha=0.3)
    axes[1].legend(fontsize=7)
    fig.suptitle(f"{runs[0][2].get('name', '')}: " + ("the bubble, with the benchmark's reference for the runs of its scene"
                 if ref is not None else "the bubble phase (no reference data for this scene)"))
    _save(fig, path)
    plt.close(fig)
    return path


def _shape_figure(runs, path: Path, label) -> Path | None:
    """Each run's final interface over the MooNMD shape at t = 3 (None when no run has one)."""
    from .reference import hysing_shape

    shapes = [(d, res, _final_interface(d, res)) for d, m, res in runs]
    shapes = [x for x in shapes if x[2] is not None]
    if not shapes:
        return None
    plt = _mpl()
    fig, ax = plt.subplots(figsize=(5, 6))
    case = _hysing_case_among(runs)
    if case:
        ref_pts = hysing_shape(case)
        ax.plot(np.r_[ref_pts[:, 0], 1.0 - ref_pts[:, 0]], np.r_[ref_pts[:, 1], ref_pts[:, 1]], "k.", ms=1.5, label="MooNMD t = 3")
    for d, res, (t, lines) in shapes:
        color = None
        for k, ln in enumerate(lines):
            line = ax.plot(ln[:, 0], ln[:, 1], "-", lw=1.0, color=color, label=f"{label(d, res)}, t = {t:.3g}" if k == 0 else None)[0]
            color = line.get_color()
    ax.set_aspect("equal")
    dom = runs[0][2].get("domain", {})
    ax.set_xlim(dom.get("lower", [0.0])[0], dom.get("upper", [1.0])[0])
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.15))
    ax.set_title("bubble shape")
    _save(fig, path)
    plt.close(fig)
    return path


def _tip_figure(runs, path: Path, label) -> Path:
    """Rayleigh-Taylor y_tip of each run over the Layzer-type model."""
    from .reference import layzer_tip

    plt = _mpl()
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    if any(scene_reference(res) == "rayleigh_taylor" for _, _, res in runs):
        ref = layzer_tip()
        ax.plot(ref["t"], ref["y_tip"], "k-", lw=2, label="Layzer-type model (inviscid, derived)")
    for d, m, res in runs:
        ax.plot(m["t"], m["y_tip"], "-", lw=1.2, label=label(d, res))
    ax.set_xlabel("t* = t sqrt(g/H)")
    ax.set_ylabel("highest point of the light fluid [m]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    _save(fig, path)
    plt.close(fig)
    return path


def _final_interface(run_dir: Path, resolved: dict):
    from .io.vtk import have_pyvista, read_pvd
    from .render import interface_lines

    pvd = Path(run_dir) / "run.pvd"
    if not pvd.is_file() or not have_pyvista():
        return _final_npz_interface(run_dir, resolved)
    import pyvista as pv

    t, name = read_pvd(pvd)[-1]
    mesh = pv.read(str(Path(run_dir) / name))
    if "color" not in mesh.point_data:
        return None
    tag = np.asarray(mesh.point_data["tag"])
    x = np.asarray(mesh.points)[tag == 0, :2]
    col = np.asarray(mesh.point_data["color"])[tag == 0]
    return t, interface_lines(x, col, resolved["domain"]["lower"], resolved["domain"]["upper"], 0.5 * resolved["dx"])


def _final_npz_interface(run_dir: Path, resolved: dict):
    """Run folders without VTK frames (--no-vtk, sweeps): the 0.5 contour of the raw phase indicator of
    final.npz (1 in the heaviest phase), linearly interpolated between particles (within dx/2 of the
    smoothed-colour contour)."""
    from .render import interface_lines

    f = Path(run_dir) / "final.npz"
    phases = resolved.get("phase", [])
    if not f.is_file() or len(phases) < 2:
        return None
    d = np.load(f)
    heavy = int(np.argmax([ph["rho0"] for ph in phases]))
    fluid = d["tag"] == 0
    col = (d["phase"][fluid] == heavy).astype(float)
    t = float(d["t"]) if "t" in d else float(resolved.get("t_end", 0.0))
    return t, interface_lines(d["x"][fluid], col, resolved["domain"]["lower"], resolved["domain"]["upper"], 0.5 * resolved["dx"])


def plot_rt(run_dir: Path, m: dict, resolved: dict) -> list[Path]:
    return [_tip_figure([(Path(run_dir), m, resolved)], Path(run_dir) / "plots" / "rt_tip.png", lambda d, r: f"warpsph dx = {r['dx']:.4g}")]


def plot_couette(run_dir: Path, m: dict, resolved: dict) -> list[Path]:
    from .analytic import couette_antisymmetric
    from .io.vtk import have_pyvista, read_pvd

    pvd = Path(run_dir) / "run.pvd"
    if not pvd.is_file() or not have_pyvista():
        return []
    import pyvista as pv

    plt = _mpl()
    frames = read_pvd(pvd)
    lo, hi = resolved["domain"]["lower"][1], resolved["domain"]["upper"][1]
    v = resolved["walls"]["top"]["velocity"][0]
    nu = resolved["nu"] if "nu" in resolved else resolved["phase"][0]["mu"] / resolved["phase"][0]["rho0"]
    fig, ax = plt.subplots(figsize=(6, 5))
    yy = np.linspace(lo, hi, 200)
    pick = frames[1:: max(1, (len(frames) - 1) // 5)] + ([frames[-1]] if len(frames) > 1 else [])
    seen = set()
    for k, (t, name) in enumerate(pick):
        if t in seen:
            continue
        seen.add(t)
        mesh = pv.read(str(Path(run_dir) / name))
        tag = np.asarray(mesh.point_data["tag"])
        y = np.asarray(mesh.points)[tag == 0, 1]
        u = np.asarray(mesh.point_data["v"])[tag == 0, 0]
        line = ax.plot(couette_antisymmetric(yy, t, v, nu, hi - lo, lo), yy, "-", lw=1)[0]
        ax.plot(u[::7], y[::7], "o", ms=2.5, color=line.get_color(), label=f"t = {t:.3g} s")
    ax.set_xlabel("u_x [m/s]")
    ax.set_ylabel("y [m]")
    ax.set_title("start-up Couette: particles (dots) and exact series (lines)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    out = [_save(fig, Path(run_dir) / "plots" / "couette_profiles.png")]
    plt.close(fig)
    if "couette_linf" in m:
        fig, ax = plt.subplots(figsize=(6, 4))
        ax.semilogy(m["t"][1:], 100 * m["couette_linf"][1:], "o-")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("L-inf |u_x - U| / V [%]")
        ax.grid(alpha=0.3)
        out.append(_save(fig, Path(run_dir) / "plots" / "couette_error.png"))
        plt.close(fig)
    return out


def _run_label(run_dir: Path, resolved: dict) -> str:
    prov = resolved.get("provenance")
    dev = prov.get("device", "") if isinstance(prov, dict) else ""
    return f"{Path(run_dir).name}: dx = {resolved['dx']:.4g}" + (f" ({dev})" if dev else "")


def plot_compare(run_dirs: list[Path], out_dir: Path) -> list[Path]:
    """Overlay the metric curves of several runs (a resolution study, on/off variants) over the reference."""
    plt = _mpl()
    runs = []
    for d in run_dirs:
        d = Path(d)
        if not (d / "metrics.csv").is_file():
            raise PlotError(f"{d}: no metrics.csv")
        runs.append((d, read_metrics(d), read_resolved(d)))
    out: list[Path] = []
    out_dir = Path(out_dir)
    bubbles = [r for r in runs if "y_c" in r[1]]
    if bubbles:
        out.append(_bubble_metrics_figure(bubbles, out_dir / "compare_bubble.png", _run_label))
        shape = _shape_figure(bubbles, out_dir / "compare_shape.png", _run_label)
        if shape:
            out.append(shape)
    tips = [r for r in runs if "y_tip" in r[1]]
    if tips:
        out.append(_tip_figure(tips, out_dir / "compare_rt_tip.png", _run_label))
    dis = [r for r in runs if "min_pair_dx" in r[1]]
    if dis:
        fig, axes = plt.subplots(1, 2, figsize=(11, 4))
        for d, m, res in dis:
            axes[0].plot(m["t"], m["min_pair_dx"], "-", label=_run_label(d, res))
            axes[1].plot(m["t"], m["theta_spread"], "-", label=_run_label(d, res))
        axes[0].set_ylabel("minimum pair distance / dx")
        axes[1].set_ylabel("spread of the number density (std / mean)")
        for ax in axes:
            ax.set_xlabel("t [s]")
            ax.grid(alpha=0.3)
        axes[0].legend(fontsize=7)
        out.append(_save(fig, out_dir / "compare_disorder.png"))
        plt.close(fig)
    common = [k for k in runs[0][1] if k not in ("t", "step") and all(k in m for _, m, _ in runs)]
    if common:  # every column the runs share, one panel each
        cols = min(3, len(common))
        rows = -(-len(common) // cols)
        fig, axes = plt.subplots(rows, cols, figsize=(4.6 * cols, 3.2 * rows), squeeze=False)
        for ax, key in zip(axes.ravel(), common):
            for d, m, res in runs:
                ax.plot(m["t"], m[key], "-", lw=1.2, label=_run_label(d, res))
            ax.set_title(key, fontsize=9)
            ax.set_xlabel("t [s]")
            ax.grid(alpha=0.3)
        for ax in axes.ravel()[len(common):]:
            ax.set_visible(False)
        axes.ravel()[0].legend(fontsize=7)
        fig.tight_layout()
        out.append(_save(fig, out_dir / "compare_metrics.png"))
        plt.close(fig)
    if not out:
        raise PlotError("the runs share no metric column to compare")
    return out


def plot_run(run_dir: Path) -> list[Path]:
    run_dir = Path(run_dir)
    if (run_dir / "sweep.csv").is_file():
        from .sweep import plot_sweep

        return plot_sweep(run_dir)
    m = read_metrics(run_dir)
    resolved = read_resolved(run_dir)
    out: list[Path] = []
    if "y_c" in m:
        out += plot_bubble(run_dir, m, resolved)
    if "y_tip" in m:
        out += plot_rt(run_dir, m, resolved)
    if "couette_linf" in m:
        out += plot_couette(run_dir, m, resolved)
    return out + [plot_metrics(run_dir, m, resolved)]


def plot_metrics(run_dir: Path, m: dict, resolved: dict) -> Path:
    """Every column of metrics.csv against t, one panel each (plots/metrics.png): any scene, any metrics."""
    keys = [k for k in m if k not in ("t", "step")]
    if not keys:
        raise PlotError(f"{run_dir}: metrics.csv has no metric columns (the case's metrics list is empty)")
    plt = _mpl()
    cols = min(3, len(keys))
    rows = -(-len(keys) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.6 * cols, 3.2 * rows), squeeze=False)
    for ax, key in zip(axes.ravel(), keys):
        ax.plot(m["t"], m[key], "-", lw=1.2)
        ax.set_title(key, fontsize=9)
        ax.set_xlabel("t [s]")
        ax.grid(alpha=0.3)
    for ax in axes.ravel()[len(keys):]:
        ax.set_visible(False)
    fig.suptitle(f"{resolved.get('name', '')}: metrics.csv, dx = {resolved.get('dx', float('nan')):.4g}")
    fig.tight_layout()
    path = _save(fig, Path(run_dir) / "plots" / "metrics.png")
    plt.close(fig)
    return path
