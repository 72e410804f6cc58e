"""Off-screen PNG images of a run's VTK frames (pyvista; no display needed).

Particles are coloured by phase (or any point field), the interface is drawn as the 0.5 contour of
the smoothed colour, the time sits in a corner, a colour bar explains the colours and the camera
fits the domain and stays fixed. One PNG per frame under ``RUN/png/``; an animated GIF as well
when imageio is installed.
"""

from __future__ import annotations

import os
import tomllib
from pathlib import Path

import numpy as np

from ..errors import RenderError
from ..output.vtk import read_pvd


def _pyvista():
    try:
        import pyvista as pv
        import vtk
    except Exception as e:  # pragma: no cover - depends on the machine
        raise RenderError(f"pyvista is not available ({e}); install warpsph with its dependencies") from None
    # VTK tries an X display first and falls back to off-screen EGL; keep its warning off the console
    vtk.vtkLogger.SetStderrVerbosity(vtk.vtkLogger.VERBOSITY_OFF)
    pv.OFF_SCREEN = True
    return pv


def interface_lines(x: np.ndarray, color: np.ndarray, lower, upper, spacing: float) -> list[np.ndarray]:
    """Polylines of the smoothed colour's 0.5 contour (scipy griddata + contourpy). Grid nodes outside the particles' hull
    (the half spacing between the outer particles and the box's edges) take their nearest particle's colour: filled with
    the heavy phase's 1, a light phase touching a wall or a periodic edge drew a false contour along the edge."""
    import contourpy
    from scipy.interpolate import griddata

    gx = np.arange(lower[0], upper[0] + 0.5 * spacing, spacing)
    gy = np.arange(lower[1], upper[1] + 0.5 * spacing, spacing)
    X, Y = np.meshgrid(gx, gy)
    Z = griddata(x, color, (X, Y), method="linear")
    gap = np.isnan(Z)
    if gap.any():
        Z[gap] = griddata(x, color, (X[gap], Y[gap]), method="nearest")
    return contourpy.contour_generator(X, Y, Z).lines(0.5)


def render_frame(vtp: Path, png: Path, t: float, resolved: dict, field: str | None = None, size=(900, None)) -> Path:
    pv = _pyvista()
    mesh = pv.read(str(vtp))
    lo = resolved["domain"]["lower"]
    hi = resolved["domain"]["upper"]
    dx = resolved["dx"]
    nphase = len(resolved.get("phase", []))
    if field is None:
        field = "phase" if nphase >= 2 else "v"
    if field not in mesh.point_data:
        raise RenderError(f"--field {field}: not in the frame (has {', '.join(mesh.point_data.keys())})")
    scalars = np.asarray(mesh.point_data[field])
    title = field
    if scalars.ndim == 2:
        scalars = np.linalg.norm(scalars, axis=1)
        title = f"|{field}|"
    tag = np.asarray(mesh.point_data["tag"])
    fluid = mesh.extract_points(np.nonzero(tag == 0)[0], adjacent_cells=False)
    walls = mesh.extract_points(np.nonzero(tag != 0)[0], adjacent_cells=False) if np.any(tag != 0) else None
    w = size[0]
    aspect = (hi[1] - lo[1] + 8 * dx) / (hi[0] - lo[0] + 8 * dx)
    hgt = size[1] or int(min(1600, max(400, w * aspect * 0.9 + 60)))
    # the domain fills the left ~80 % of the window, the colour bar sits in the strip to its right
    scale = 0.5 * (hi[1] - lo[1] + 8 * dx) * 1.04  # half the visible height [m]
    ppm = hgt / (2.0 * scale)  # pixels per metre
    dom_px = (hi[0] - lo[0] + 8 * dx) * ppm
    win_w = int(dom_px / 0.8) + 20
    p = pv.Plotter(off_screen=True, window_size=(win_w, hgt))
    pts_px = max(2.0, 0.8 * hgt / ((hi[1] - lo[1]) / dx + 8))
    # two phases: blue and red; more: a qualitative map, since coolwarm's middle is near white on the white background
    cmap = ("coolwarm" if nphase <= 2 else "tab10") if field == "phase" else "viridis"
    kw = dict(scalars=scalars[tag == 0], cmap=cmap, point_size=pts_px, render_points_as_spheres=False,
              scalar_bar_args={"title": title, "color": "black", "vertical": True, "position_x": (dom_px + 15) / win_w,
                                "position_y": 0.25, "height": 0.5, "width": min(0.08, 40 / win_w)})
    if field == "phase":
        kw["clim"] = [0, max(nphase - 1, 1)]
        kw["n_colors"] = max(nphase, 2)
        kw["scalar_bar_args"].update({"n_labels": max(nphase, 2), "fmt": "%.0f"})
    p.add_points(fluid.points, **kw)
    if walls is not None and walls.n_points:
        p.add_points(walls.points, color="gray", point_size=pts_px, render_points_as_spheres=False)
    if "color" in mesh.point_data and nphase >= 2:
        col = np.asarray(mesh.point_data["color"])[tag == 0]
        for ln in interface_lines(np.asarray(fluid.points)[:, :2], col, lo, hi, 0.5 * dx):
            if len(ln) >= 2:
                pts = np.column_stack([ln, np.full(len(ln), 0.01)])
                p.add_mesh(pv.lines_from_points(pts), color="black", line_width=2)
    p.add_text(f"t = {t:.3f} s", position=(8, hgt - 30), color="black", font_size=12)  # pixels; "upper_left" clipped its top
    p.view_xy()
    p.camera.parallel_projection = True
    cy = 0.5 * (lo[1] + hi[1])
    cx = lo[0] - 4 * dx - 10 / ppm + 0.5 * win_w / ppm  # the domain's left edge 10 px from the window's
    p.camera.focal_point = (cx, cy, 0.0)
    p.camera.position = (cx, cy, 10.0)
    p.camera.parallel_scale = scale
    png.parent.mkdir(parents=True, exist_ok=True)
    tmp = png.with_name(f".{png.stem}.tmp.png")
    p.screenshot(str(tmp))
    p.close()
    os.replace(tmp, png)
    return png


def render_run(run_dir: Path, field: str | None = None, frames: str = "all", every: int = 1) -> list[Path]:
    """Render frames of a run folder to RUN/png/frame_NNNNN.png (and RUN/png/run.gif with imageio); with ``field`` given,
    frame_NNNNN_<field>.png and run_<field>.gif, so that they do not replace the default images."""
    run_dir = Path(run_dir)
    pvd = run_dir / "run.pvd"
    if not run_dir.is_dir():
        raise RenderError(f"{run_dir}: no such run folder")
    if not pvd.is_file():
        raise RenderError(f"{run_dir}: no run.pvd (was the run made with --no-vtk?)")
    try:
        resolved = tomllib.loads((run_dir / "resolved.toml").read_text())
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise RenderError(f"{run_dir / 'resolved.toml'}: cannot read ({e})") from None
    items = read_pvd(pvd)
    if not items:
        raise RenderError(f"{pvd}: lists no frames")
    if frames == "last":
        chosen = [len(items) - 1]
    elif frames == "all":
        chosen = list(range(0, len(items), max(1, every)))
        if chosen[-1] != len(items) - 1:
            chosen.append(len(items) - 1)
    else:
        try:
            chosen = [int(k) for k in frames.split(",")]
        except ValueError:
            raise RenderError(f"--frames {frames}: expected all, last or a comma list of numbers") from None
        bad = [k for k in chosen if not 0 <= k < len(items)]
        if bad:
            raise RenderError(f"--frames: frame {bad[0]} does not exist (0..{len(items) - 1})")
    out = []
    tag = f"_{field}" if field is not None else ""  # a --field's images go beside the default ones, not over them
    for k in chosen:
        t, name = items[k]
        out.append(render_frame(run_dir / name, run_dir / "png" / f"frame_{k:05d}{tag}.png", t, resolved, field))
    if len(out) > 1:
        try:
            import imageio.v2 as imageio
        except ImportError:
            pass
        else:
            gif = run_dir / "png" / f"run{tag}.gif"
            imageio.mimsave(gif, [imageio.imread(p) for p in out], duration=0.1)
            out.append(gif)
    return out
