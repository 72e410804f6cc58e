"""Figures of runs against their reference data (matplotlib, Agg). Each ``*_figure`` function returns a Figure, for a
notebook; ``plot_run`` and ``plot_compare`` save them as a command-line ``warpsph plot`` does.

* bubble runs (metric ``bubble``): y_c, v_c and the circularity over MooNMD's curves, and the last interface over
  MooNMD's bubble at t = 3;
* Rayleigh-Taylor (``y_tip``): the tip height over the Layzer-type model, and the interface at t* = 1 ... 5 side by side;
* channel flows (Couette, Poiseuille): u_x(y) at several output times over the exact profile;
* a sweep folder: the speed-accuracy chart (error against wall time and against dx);
* any run: every metrics.csv column against t.
A reference is drawn only for its own scene (reference/scenes.py): the bubble and y_tip metrics measure any scene's
lightest phase, and a drop, a wider box or another sigma is not Hysing's benchmark.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from ..case.expression import Expression
from ..errors import PlotError
from ..output.read import read_metrics, read_resolved
from ..reference.analytic import couette_antisymmetric
from ..reference.scenes import dam_break_width, scene_reference
from ..reference.tables import dam_break_front, hysing_series, hysing_shape, layzer_tip
from .frames import Scene, last_frame, read_frame, run_frames
from .render import Layout, draw_frame, interface_contours, phase_colours, pyplot, save_figure

# sweep.csv's error columns, as the charts name them
ERROR_LABELS = {"couette_linf": "L∞ / V", "velocity_linf_rel": "L∞ / U", "velocity_l1_rel": "L1 / U", "err_y_c_3": "y_c(3)",
                "err_v_max": "v_c,max", "err_c_min": "c_min", "err_v_max1": "first v_c max", "err_omega": "ω",
                "err_gamma": "γ", "err_jump": "Laplace jump", "err_front_T1": "front at T = 1 (MPS)",
                "err_front_T2": "front at T = 2 (MPS)", "p_bottom_err": "bottom pressure"}


def _hysing_case_among(runs) -> int | None:
    """The Hysing test case (1 or 2) of the first run whose scene is one, or None: the reference the overlay draws."""
    scenes = [scene_reference(res) for _, _, res in runs]
    return next((int(s[-1]) for s in scenes if s in ("hysing1", "hysing2")), None)


def _run_label(run_dir: Path, resolved: dict) -> str:
    prov = resolved.get("provenance")
    dev = prov.get("device", "") if isinstance(prov, dict) else ""
    return f"dx = {resolved['dx']:.4g}" + (f" ({dev})" if dev and dev != "cpu" else "")


def bubble_figure(runs):
    """y_c, v_c and the circularity of each run (run_dir, metrics, resolved) over MooNMD's series."""
    plt = pyplot()
    case = _hysing_case_among(runs)
    ref = hysing_series(case) if case else None
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8), constrained_layout=True)
    for ax, key, name in zip(axes, ("y_c", "v_c", "circularity"),
                             ("centre of mass y_c [m]", "rise velocity v_c [m/s]", "circularity [-]")):
        if ref is not None:
            ax.plot(ref["t"], ref[key], "k-", lw=2, label=f"MooNMD (Hysing et al. 2009, case {case})")
        for d, m, res in runs:
            ax.plot(m["t"], m[key], "-", lw=1.2, label=f"warpsph {_run_label(d, res)}")
        ax.set_xlabel("t [s]")
        ax.set_ylabel(name)
        ax.grid(alpha=0.3)
    axes[1].legend(fontsize=7)
    fig.suptitle(f"{runs[0][2].get('name', '')}: the bubble" + ("" if ref is not None else " (no reference data for this scene)"))
    return fig


def shape_figure(runs):
    """Each run's last interface over MooNMD's bubble at t = 3 (None when no run has a frame or final.npz)."""
    shapes = []
    for d, _, res in runs:
        frame = last_frame(d)
        if frame is not None:
            shapes.append((d, res, frame.t, interface_contours(frame, Scene.from_resolved(res))))
    if not shapes:
        return None
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.5, 4.5), constrained_layout=True)
    case = _hysing_case_among(runs)
    if case:
        pts = hysing_shape(case)
        ax.plot(np.r_[pts[:, 0], 1.0 - pts[:, 0]], np.r_[pts[:, 1], pts[:, 1]], "k.", ms=1.5, label="MooNMD t = 3 s")
    for d, res, t, lines in shapes:
        colour = None
        for k, ln in enumerate(lines):
            colour = ax.plot(ln[:, 0], ln[:, 1], "-", lw=1.0, color=colour,
                             label=f"warpsph {_run_label(d, res)}, t = {t:.3g} s" if k == 0 else None)[0].get_color()
    dom = runs[0][2].get("domain", {})
    ax.set_xlim(dom.get("lower", [0.0])[0], dom.get("upper", [1.0])[0])
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ys = np.concatenate([ln[:, 1] for _, _, _, lines in shapes for ln in lines] or [np.zeros(1)])
    ax.set_ylim(ys.min() - 0.15, ys.max() + 0.05)
    ax.legend(fontsize=7, loc="lower center")
    ax.set_title(f"{runs[0][2].get('name', '')}: the bubble's interface")
    return fig


def tip_figure(runs):
    """Rayleigh-Taylor's tip height of each run over the Layzer-type model."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.5, 4.2), constrained_layout=True)
    if any(scene_reference(res) == "rayleigh_taylor" for _, _, res in runs):
        ref = layzer_tip()
        ax.plot(ref["t"], ref["y_tip"], "k-", lw=2, label="Layzer-type model (inviscid)")
    for d, m, res in runs:
        ax.plot(m["t"], m["y_tip"], "-", lw=1.2, label=f"warpsph {_run_label(d, res)}")
    ax.set_xlabel("t* = t √(g/H)")
    ax.set_ylabel("highest point of the light fluid [m]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    return fig


DATA_LABELS = {"martin_moyce_a2.25": ("Martin & Moyce 1952, a = 2.25 in", "o"),
               "martin_moyce_a1.125": ("Martin & Moyce 1952, a = 1.125 in", "s"),
               "koshizuka_oka_exp": ("Koshizuka & Oka 1996, experiment", "^"),
               "koshizuka_oka_mps": ("Koshizuka & Oka 1996, MPS (water only)", "-")}


def front_figure(runs):
    """A dam break's front z/L against T = t sqrt(2 g / L) of each run (run_dir, metrics, resolved) over the experiments
    and Koshizuka & Oka's MPS computation (reference/data/dam_break_front.csv)."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.5, 4.4), constrained_layout=True)
    t_max, z_max = 0.0, 0.0
    for d, m, res in runs:
        width = dam_break_width(res)
        if width is None:
            continue
        g = -float(res["gravity"][1])
        phases = "water alone" if len(res.get("phase", [])) == 1 else "with " + ", ".join(ph["name"] for ph in res["phase"][1:])
        T, z = m["t"] * np.sqrt(2.0 * g / width), m["front_x"] / width
        ax.plot(T, z, "-", lw=1.5, label=f"warpsph L/dx = {width / res['dx']:.0f}, {phases}" + _device_note(res))
        t_max, z_max = max(t_max, float(T[-1])), max(z_max, float(np.nanmax(z)))
    for src, d in dam_break_front().items():  # the data over the runs' span (Martin & Moyce's tank was longer)
        label, style = DATA_LABELS.get(src, (src, "x"))
        keep = d["T"] <= (t_max if t_max > 0 else np.inf) + 0.3
        if style == "-":
            ax.plot(d["T"][keep], d["z"][keep], "k--", lw=1.2, label=label)
        else:
            ax.plot(d["T"][keep], d["z"][keep], style, mfc="none", color="0.35", ms=5, label=label)
    ax.set_xlabel("T = t √(2g/L)")
    ax.set_ylabel("front z / L")
    ax.set_xlim(left=0.0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    return fig


def _device_note(resolved: dict) -> str:
    prov = resolved.get("provenance")
    dev = prov.get("device", "") if isinstance(prov, dict) else ""
    return f" ({dev})" if dev and dev != "cpu" else ""


def snapshots_figure(run_dir: Path, resolved: dict, times=(1.0, 2.0, 3.0, 4.0, 5.0)):
    """The phases and the interface at the frames nearest the times given, side by side (Rayleigh-Taylor's t* = 1 ... 5);
    None without VTK frames."""
    if not (Path(run_dir) / "run.pvd").is_file():
        return None
    items = run_frames(run_dir)
    picks = sorted({min(range(len(items)), key=lambda k: abs(items[k][0] - t)) for t in times if t <= items[-1][0] + 1e-9})
    if not picks:
        return None
    plt = pyplot()
    scene = Scene.from_resolved(resolved)
    layout = Layout.of(scene)
    w, h = layout.view[1] - layout.view[0], layout.view[3] - layout.view[2]
    fig, axes = plt.subplots(1, len(picks), figsize=(2.2 * len(picks), 2.2 * h / w + 0.8), constrained_layout=True, squeeze=False)
    for ax, k in zip(axes[0], picks):
        t, path = items[k]
        draw_frame(ax, read_frame(path, t), scene, "phase", layout)
        ax.set_title(f"t = {t:.3g} s", fontsize=9)
    from matplotlib.patches import Patch

    fig.legend(handles=[Patch(color=c, label=n) for c, n in zip(phase_colours(len(scene.phase_names)), scene.phase_names)],
               loc="outside lower center", ncol=len(scene.phase_names), fontsize=8, frameon=False)
    fig.suptitle(f"{scene.name}: the interface")
    return fig


def _exact_profile(resolved: dict):
    """u_x(y, t) of a channel flow's exact solution: the Couette series, or the case's exact_velocity; None without one."""
    if resolved.get("exact_velocity"):
        ex = Expression(resolved["exact_velocity"][0], ("x", "y", "t"))
        return lambda y, t: ex(x=np.zeros_like(y), y=y, t=np.full_like(y, t))
    walls = resolved.get("walls", {})
    if "couette_linf" in resolved.get("metrics", []) and "top" in walls:
        lo, hi = resolved["domain"]["lower"][1], resolved["domain"]["upper"][1]
        v = walls["top"]["velocity"][0]
        nu = resolved["nu"] if "nu" in resolved else resolved["phase"][0]["mu"] / resolved["phase"][0]["rho0"]
        return lambda y, t: couette_antisymmetric(y, t, v, nu, hi - lo, lo)
    return None


def profiles_figure(run_dir: Path, resolved: dict):
    """A channel flow's u_x(y) at about five output times (particles as dots) over its exact profile (lines); None
    without VTK frames or an exact profile."""
    periodic = resolved.get("domain", {}).get("periodic", [False, False])
    exact = _exact_profile(resolved) if periodic[0] and not periodic[1] else None  # a channel along x
    if exact is None or not (Path(run_dir) / "run.pvd").is_file():
        return None
    items = run_frames(run_dir)[1:]
    picks = sorted(set(items[max(1, len(items) // 5) - 1:: max(1, len(items) // 5)] + items[-1:]))
    plt = pyplot()
    lo, hi = resolved["domain"]["lower"][1], resolved["domain"]["upper"][1]
    yy = np.linspace(lo, hi, 200)
    fig, ax = plt.subplots(figsize=(6, 5), constrained_layout=True)
    for t, path in picks:
        frame = read_frame(path, t)
        fl = frame.fluid
        line = ax.plot(exact(yy, t), yy, "-", lw=1)[0]
        step = max(1, int(fl.sum()) // 400)
        ax.plot(frame.v[fl, 0][::step], frame.x[fl, 1][::step], "o", ms=2.5, color=line.get_color(), label=f"t = {t:.3g} s")
    ax.set_xlabel("u_x [m/s]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"{resolved.get('name', '')}: particles (dots) over the exact profile (lines)", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return fig


def metrics_figure(m: dict, resolved: dict):
    """Every column of metrics.csv against t, one panel each."""
    keys = [k for k in m if k not in ("t", "step")]
    if not keys:
        raise PlotError("metrics.csv has no metric columns (the case's metrics list is empty)")
    plt = pyplot()
    cols = min(3, len(keys))
    rows = -(-len(keys) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.6 * cols, 3.2 * rows), squeeze=False, constrained_layout=True)
    for ax, key in zip(axes.ravel(), keys):
        ax.plot(m["t"], m[key], "-", lw=1.2)
        ax.set_title(key, fontsize=9)
        ax.set_xlabel("t [s]")
        ax.grid(alpha=0.3)
    for ax in axes.ravel()[len(keys):]:
        ax.set_visible(False)
    fig.suptitle(f"{resolved.get('name', '')}: metrics.csv, dx = {resolved.get('dx', float('nan')):.4g}")
    return fig


def sweep_figure(sweep_dir: Path):
    """Speed against accuracy (|error| against wall time, log-log, a marker per device, joined by resolution) and
    convergence (|error| against dx) of a sweep folder's sweep.csv."""
    with open(Path(sweep_dir) / "sweep.csv") as f:
        rows = [r for r in csv.DictReader(f) if r.get("status") == "ok"]
    if not rows:
        raise PlotError(f"{sweep_dir}: sweep.csv has no finished point")
    err_keys = [k for k in ERROR_LABELS if rows[0].get(k) not in (None, "")]
    if not err_keys:
        err_keys = [k for k in rows[0] if k.startswith("y_tip_err")][-1:]
    if not err_keys:
        raise PlotError(f"{sweep_dir}: sweep.csv has no error against a reference to chart (the scene has no reference data); "
                        "its metrics are in each point's metrics.csv (warpsph plot POINT_DIR)")
    cols = list(rows[0])  # the grid's keys are the columns before "point": a key other than dx gets lines of its own
    others = [k for k in cols[: cols.index("point")] if k != "dx"] if "point" in cols else []
    groups = sorted({tuple(r[k] for k in others) for r in rows})
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
    markers = {"cpu": "o", "cuda": "s"}
    for ci, (key, grp) in enumerate((k, g) for k in err_keys for g in groups):
        colour = f"C{ci % 10}"
        tag = ERROR_LABELS.get(key, key.replace("y_tip_err_t", "y_tip at t* = ")) + (
            " [" + ", ".join(f"{k}={v}" for k, v in zip(others, grp)) + "]" if len(groups) > 1 else "")
        have = sorted((r for r in rows if r.get(key) not in ("", None) and tuple(r[k] for k in others) == grp),
                      key=lambda r: -float(r["dx"]))
        for dev in sorted({r["device"] for r in have}):
            rr = [r for r in have if r["device"] == dev]
            axes[0].loglog([float(r["wall_s"]) for r in rr], [abs(float(r[key])) for r in rr], markers.get(dev.split(":")[0], "^") + "-",
                           color=colour, label=f"{tag} ({dev})")
        if have:
            dxs, e = [float(r["dx"]) for r in have], [abs(float(r[key])) for r in have]
            label = tag
            if len(have) >= 2 and e[0] > 0 and e[-1] > 0 and dxs[0] != dxs[-1]:
                label += f", order {math.log(e[0] / e[-1]) / math.log(dxs[0] / dxs[-1]):.2f} (first to last)"
            axes[1].loglog(dxs, e, "-", color=colour, label=label)
            for r, x_, y_ in zip(have, dxs, e):
                axes[1].loglog([x_], [y_], markers.get(r["device"].split(":")[0], "^"), color=colour)
    axes[0].set_xlabel("wall time [s]")
    axes[0].set_ylabel("|error| (relative, or [m] for a tip height)")
    axes[0].set_title("speed against accuracy")
    axes[1].set_xlabel("dx [m]")
    axes[1].set_title("convergence (o CPU, s CUDA)")
    name = rows[0].get("case") or Path(sweep_dir).name
    fig.suptitle(f"{name}: error against wall time and against dx")
    for ax in axes:
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
    return fig


def _runs(run_dirs) -> list:
    out = []
    for d in run_dirs:
        d = Path(d)
        if not (d / "metrics.csv").is_file():
            raise PlotError(f"{d}: no metrics.csv")
        out.append((d, read_metrics(d), read_resolved(d)))
    return out


def plot_compare(run_dirs: list[Path], out_dir: Path) -> list[Path]:
    """Overlay several runs (a resolution study) over their reference: the bubble's curves and shapes, the tip heights,
    and every metrics.csv column they share; PNGs in out_dir."""
    runs = _runs(run_dirs)
    out_dir = Path(out_dir)
    figs = {}
    bubbles = [r for r in runs if "y_c" in r[1]]
    if bubbles:
        figs["compare_bubble"] = bubble_figure(bubbles)
        figs["compare_shape"] = shape_figure(bubbles)
    tips = [r for r in runs if "y_tip" in r[1]]
    if tips:
        figs["compare_rt_tip"] = tip_figure(tips)
    fronts = [r for r in runs if "front_x" in r[1] and dam_break_width(r[2]) is not None]
    if fronts:
        figs["compare_front"] = front_figure(fronts)
    common = {k: None for k in runs[0][1] if all(k in m for _, m, _ in runs)}
    if len(common) > 2:
        figs["compare_metrics"] = _overlay_figure(runs, [k for k in common if k not in ("t", "step")])
    out = [save_figure(fig, out_dir / f"{name}.png", tight=True) for name, fig in figs.items() if fig is not None]
    if not out:
        raise PlotError("the runs share no metric column to compare")
    return out


def _overlay_figure(runs, keys):
    plt = pyplot()
    cols = min(3, len(keys))
    rows = -(-len(keys) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.6 * cols, 3.2 * rows), squeeze=False, constrained_layout=True)
    for ax, key in zip(axes.ravel(), keys):
        for d, m, res in runs:
            ax.plot(m["t"], m[key], "-", lw=1.2, label=f"{d.name}: {_run_label(d, res)}")
        ax.set_title(key, fontsize=9)
        ax.set_xlabel("t [s]")
        ax.grid(alpha=0.3)
    for ax in axes.ravel()[len(keys):]:
        ax.set_visible(False)
    axes.ravel()[0].legend(fontsize=7)
    return fig


def plot_run(run_dir: Path, out: Path | None = None) -> list[Path]:
    """The figures of a run folder (into RUN/plots, or ``out``), or of a sweep folder (its speed-accuracy chart)."""
    run_dir = Path(run_dir)
    if (run_dir / "sweep.csv").is_file():
        return [save_figure(sweep_figure(run_dir), Path(out or run_dir) / "speed_accuracy.png", tight=True)]
    (d, m, res), = _runs([run_dir])
    plots = Path(out or run_dir / "plots")
    figs = {"metrics": metrics_figure(m, res)}
    if "y_c" in m:
        figs |= {"bubble_metrics": bubble_figure([(d, m, res)]), "bubble_shape": shape_figure([(d, m, res)])}
    if "y_tip" in m:
        figs |= {"rt_tip": tip_figure([(d, m, res)]), "rt_snapshots": snapshots_figure(d, res)}
    if "front_x" in m and dam_break_width(res) is not None:
        figs["dam_break_front"] = front_figure([(d, m, res)])
    figs["profiles"] = profiles_figure(d, res)
    return [save_figure(fig, plots / f"{name}.png", tight=True) for name, fig in figs.items() if fig is not None]
