"""Metric curves of a run against the reference data shipped in warpsph/reference/data (matplotlib, Agg).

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
import math
from pathlib import Path

import numpy as np

from ..errors import PlotError
from ..output.read import read_metrics, read_resolved
from ..output.vtk import have_pyvista, read_pvd
from ..reference.analytic import couette_antisymmetric
from ..reference.scenes import scene_reference
from ..reference.tables import hysing_series, hysing_shape, layzer_tip
from .render import interface_lines


def _mpl():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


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


def plot_run(run_dir: Path, out: Path | None = None) -> list[Path]:
    """The plots of a run folder (into RUN/plots), or a sweep folder's chart (into the folder, or ``out``)."""
    run_dir = Path(run_dir)
    if (run_dir / "sweep.csv").is_file():
        return plot_sweep(run_dir, out)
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


def plot_sweep(sweep_dir: Path, out_dir: Path | None = None) -> list[Path]:
    """Speed-accuracy chart (error vs wall time, log-log, marker per device, joined by resolution) and convergence plot,
    into out_dir (default: the sweep folder) as speed_accuracy.png."""
    plt = _mpl()
    with open(Path(sweep_dir) / "sweep.csv") as f:
        rows = [r for r in csv.DictReader(f) if r.get("status") == "ok"]
    if not rows:
        raise PlotError(f"{sweep_dir}: sweep.csv has no finished point")
    err_keys = [k for k in ("couette_linf", "velocity_linf_rel", "velocity_l1_rel", "err_y_c_3", "err_v_max", "err_c_min",
                            "err_v_max1", "err_omega", "err_gamma", "err_jump")
                if rows[0].get(k) not in (None, "")]
    if not err_keys:
        err_keys = [k for k in rows[0] if k.startswith("y_tip_err")][-1:]
    if not err_keys:
        raise PlotError(f"{sweep_dir}: sweep.csv has no error against a reference to chart (the scene has no reference data); "
                        "its metrics are in each point's metrics.csv (warpsph plot POINT_DIR)")
    # the grid's keys are sweep.csv's columns before "point": points that differ in a key other than dx get lines of their own
    cols = list(rows[0])
    others = [k for k in cols[: cols.index("point")] if k != "dx"] if "point" in cols else []
    groups = sorted({tuple(r[k] for k in others) for r in rows})
    out = []
    markers = {"cpu": "o", "cuda": "s"}
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    ci = 0
    for key in err_keys:
        for grp in groups:
            colour = f"C{ci % 10}"
            ci += 1
            tag = key + (" [" + ", ".join(f"{k}={v}" for k, v in zip(others, grp)) + "]" if len(groups) > 1 else "")
            have = [r for r in rows if r.get(key) not in ("", None) and tuple(r[k] for k in others) == grp]
            for dev in sorted({r["device"] for r in have}):
                rr = sorted([r for r in have if r["device"] == dev], key=lambda r: -float(r.get("dx", 0) or 0))
                mk = markers.get(dev.split(":")[0], "^")
                axes[0].loglog([float(r["wall_s"]) for r in rr], [abs(float(r[key])) for r in rr], mk + "-", color=colour,
                               label=f"{tag} ({dev})")
            # convergence: every device's points of a key on one line (the resolution decides the error, not the device)
            if have and "dx" in have[0]:
                rr = sorted(have, key=lambda r: -float(r["dx"]))
                dxs = [float(r["dx"]) for r in rr]
                e = [abs(float(r[key])) for r in rr]
                label = tag
                if len(rr) >= 2 and e[0] > 0 and e[-1] > 0 and dxs[0] != dxs[-1]:
                    label += f", order {math.log(e[0] / e[-1]) / math.log(dxs[0] / dxs[-1]):.2f} (first to last)"
                axes[1].loglog(dxs, e, "-", color=colour, label=label)
                for r, x_, y_ in zip(rr, dxs, e):
                    axes[1].loglog([x_], [y_], markers.get(r["device"].split(":")[0], "^"), color=colour)
    axes[0].set_xlabel("wall time [s]")
    axes[0].set_ylabel("|error| (relative)")
    axes[0].set_title("speed vs accuracy")
    axes[1].set_xlabel("dx [m]")
    axes[1].set_title("convergence (o CPU, s CUDA)")
    for ax in axes:
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
    p = Path(out_dir or sweep_dir) / "speed_accuracy.png"
    p.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(p, dpi=120, bbox_inches="tight")
    plt.close(fig)
    out.append(p)
    return out
