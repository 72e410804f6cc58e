"""Pictures of a run (matplotlib, off-screen): a frame's phases or one of its fields, the interface, the walls and the
benchmark's reference; movies of a run (GIF and MP4).

* **Phases** (the default with two or more): each phase a colour of a categorical palette, named in the legend as the case
  names it. Particles are discs of their spacing's diameter; where they would be smaller than a few pixels the picture is
  an image of the phase nearest each pixel instead. Walls are drawn subdued, the interface (the 0.5 contour of each
  phase's indicator smoothed with the kernel) as a crisp line.
* **Fields** (``field = "v"``, the default with one phase; ``"vx"``, ``"vy"``, ``"p"``, ``"rho"``, ``"vorticity"``): the
  particles' values averaged onto a grid with the kernel (sph/interpolate.py) and shown as an image with a colour bar
  naming the quantity and its unit, the interface on top. The vorticity is the curl of the gridded velocity.
* For Hysing's benchmark scenes the reference bubble (MooNMD's interface at t = 3) is drawn over the frame at t = 3.

Every picture has the scene's name and the time in its title. A movie's frames share one colour scale (the range over
all of them) and one size, so that they play as a film.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import RenderError
from ..reference.tables import hysing_shape
from ..sph.interpolate import Grid, GridSampler
from .frames import Frame, Scene, read_frame, run_frames

WALL_COLOUR = "#dedede"
INTERFACE_COLOUR = "black"
DPI = 150
AXES_WIDTH_IN = 5.0  # the domain's width on the page; its height follows its aspect (clamped)
MIN_DISC_PX = 3.0  # particles drawn smaller than this become an image of the nearest phase
# field -> (label, unit, signed: a diverging colour map centred on 0)
FIELDS = {
    "v": ("speed |v|", "m/s", False), "vx": ("velocity u_x", "m/s", True), "vy": ("velocity u_y", "m/s", True),
    "p": ("pressure p", "Pa", True), "rho": ("density ρ", "kg/m³", False), "vorticity": ("vorticity ω", "1/s", True),
}


def pyplot():
    """matplotlib's pyplot on the Agg backend (no display)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def phase_colours(n: int) -> list[str]:
    """A categorical colour for each of n phases (matplotlib's tab10 cycle)."""
    cycle = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#7f7f7f"]
    return [cycle[k % len(cycle)] for k in range(n)]


@dataclass
class Layout:
    """A fixed page for one scene: the axes' place in the figure and the pixels per metre (equal for every frame)."""

    fig_size: tuple[float, float]  # inches
    axes_rect: tuple[float, float, float, float]  # figure fractions
    side_rect: tuple[float, float, float, float]  # the colour bar's or the legend's strip
    px_per_m: float
    view: tuple[float, float, float, float]  # x0, x1, y0, y1 [m]: the domain and its first wall layers

    @staticmethod
    def of(scene: Scene) -> "Layout":
        pad = [0.0 if scene.periodic[k] else 2.0 * scene.dx for k in (0, 1)]  # the first wall layers
        x0, y0 = scene.lower[0] - pad[0], scene.lower[1] - pad[1]
        x1, y1 = scene.upper[0] + pad[0], scene.upper[1] + pad[1]
        w_in = AXES_WIDTH_IN
        h_in = w_in * (y1 - y0) / (x1 - x0)
        if h_in > 8.0:  # a tall box: fit the height instead
            w_in, h_in = w_in * 8.0 / h_in, 8.0
        h_in = max(h_in, 1.5)
        left, right, top, bottom = 0.8, 1.9, 0.55, 0.5  # margins [in]: axes labels, the side strip, the title
        fw, fh = w_in + left + right, h_in + top + bottom
        fw, fh = (round(v * DPI / 2) * 2 / DPI for v in (fw, fh))  # even pixel counts (MP4 wants them)
        rect = (left / fw, bottom / fh, w_in / fw, h_in / fh)
        side = ((left + w_in + 0.25) / fw, bottom / fh, 0.18 / fw, h_in / fh)
        return Layout((fw, fh), rect, side, w_in * DPI / (x1 - x0), (x0, x1, y0, y1))


def interface_contours(frame: Frame, scene: Scene, step: float | None = None) -> list[np.ndarray]:
    """Polylines (each (n, 2)) of the interfaces: the 0.5 contour of each phase's indicator smoothed with the kernel at 1.5h
    (for two phases, the one between them), on a grid of spacing dx/4 over the domain."""
    import contourpy

    fl = frame.fluid
    phases = [k for k in range(len(scene.phase_names)) if np.any(frame.phase[fl] == k)]
    grid = Grid.covering(scene.lower, scene.upper, step or 0.25 * scene.dx)
    X, Y = np.meshgrid(*grid.axes())
    lines = free_surface_contours(frame, scene, grid, X, Y) if scene.free_surface else []
    if len(phases) < 2:
        return lines
    x, phase = scene.with_images(frame.x[fl], frame.phase[fl], reach=4.5 * scene.h)
    sampler = GridSampler(x, 1.5 * scene.h)
    for k in (phases[1:] if len(phases) == 2 else phases):
        z = sampler.average((phase == k).astype(np.float32), grid)
        z[z < 0.0] = np.nan  # no particle within reach
        lines += list(contourpy.contour_generator(X, Y, z).lines(0.5))
    return [ln for ln in lines if len(ln) >= 2]


def free_surface_contours(frame: Frame, scene: Scene, grid: Grid, X: np.ndarray, Y: np.ndarray) -> list[np.ndarray]:
    """Polylines of the free surface: the 0.5 contour of the fluid's volume fraction a / (1 - b), a and b the kernel sums
    (at 1.5h, times the particle volume dx^2) of the fluid and of the wall particles, so that a wetted wall reads 1 and a
    dry one 0 rather than tracing the wall."""
    import contourpy

    cell = scene.dx * scene.dx
    parts = []
    for sel in (frame.fluid, ~frame.fluid):
        if not sel.any():
            parts.append(np.zeros(X.shape))
            continue
        (x,) = scene.with_images(frame.x[sel], reach=4.5 * scene.h)
        parts.append(GridSampler(x, 1.5 * scene.h).density(grid) * cell)
    a, b = parts
    z = a / np.maximum(1.0 - b, 0.05)
    return list(contourpy.contour_generator(X, Y, z).lines(0.5))


def field_grid(frame: Frame, scene: Scene, field: str) -> tuple[Grid, np.ndarray]:
    """The field averaged onto a grid over the domain (spacing dx/2, at most 800 nodes across): (grid, (ny, nx) values, NaN
    outside the fluid)."""
    if field not in FIELDS:
        raise RenderError(f"--field {field}: unknown; use phase or one of {', '.join(FIELDS)}")
    span = max(scene.upper[0] - scene.lower[0], scene.upper[1] - scene.lower[1])
    grid = Grid.covering(scene.lower, scene.upper, max(0.5 * scene.dx, span / 800.0))
    fl = frame.fluid
    x, vel, p, rho = scene.with_images(frame.x[fl], frame.v[fl], frame.p[fl], frame.rho[fl], reach=3.0 * scene.h)
    sampler = GridSampler(x, scene.h)
    empty = sampler.density(grid) * scene.dx**2 < 0.3  # far from every particle
    if field == "vorticity":
        u, v = (sampler.average(vel[:, k], grid) for k in (0, 1))
        z = np.gradient(v, grid.step, axis=1) - np.gradient(u, grid.step, axis=0)
    else:
        values = {"v": np.linalg.norm(vel, axis=1), "vx": vel[:, 0], "vy": vel[:, 1], "p": p, "rho": rho}[field]
        z = sampler.average(values, grid)
    z[empty] = np.nan
    return grid, z


def field_range(z: np.ndarray, signed: bool) -> tuple[float, float]:
    finite = z[np.isfinite(z)]
    if not finite.size:
        return (-1.0, 1.0) if signed else (0.0, 1.0)
    if signed:
        m = float(np.abs(finite).max()) or 1.0
        return -m, m
    lo, hi = float(finite.min()), float(finite.max())
    return (lo, hi) if hi > lo else (lo, lo + 1.0)


def _draw_phase_discs(ax, frame: Frame, scene: Scene, colours: list[str]) -> None:
    from matplotlib.collections import EllipseCollection

    fl = frame.fluid
    fc = np.array(colours, dtype=object)[frame.phase[fl]]
    ax.add_collection(EllipseCollection(widths=0.92 * scene.dx, heights=0.92 * scene.dx, angles=0, units="xy",
                                        offsets=frame.x[fl], offset_transform=ax.transData, facecolors=list(fc),
                                        edgecolors="none"))


def _draw_phase_image(ax, frame: Frame, scene: Scene, colours: list[str], px_per_m: float) -> None:
    """Each pixel the colour of the nearest fluid particle's phase (within 1.5 dx), white elsewhere."""
    from matplotlib.colors import ListedColormap
    from scipy.spatial import cKDTree

    fl = frame.fluid
    step = max(1.0 / px_per_m, 0.25 * scene.dx)
    grid = Grid.covering(scene.lower, scene.upper, step)
    X, Y = np.meshgrid(*grid.axes())
    dist, idx = cKDTree(frame.x[fl]).query(np.c_[X.ravel(), Y.ravel()])
    img = frame.phase[fl][idx].astype(float)
    img[dist > 1.5 * scene.dx] = np.nan
    ax.imshow(img.reshape(X.shape), origin="lower", extent=(grid.lo[0], X.max(), grid.lo[1], Y.max()), interpolation="nearest",
              cmap=ListedColormap(colours), vmin=-0.5, vmax=len(colours) - 0.5)


def draw_frame(ax, frame: Frame, scene: Scene, field: str, layout: Layout, limits: tuple[float, float] | None = None):
    """Draw a frame into ax: the phases or the field, the walls, the interface, the reference; the field's image (for its
    colour bar) or None."""
    colours = phase_colours(len(scene.phase_names))
    disc_px = scene.dx * layout.px_per_m
    _draw_walls_band(ax, frame, scene, disc_px)
    image = None
    if field == "phase":
        if disc_px >= MIN_DISC_PX:
            _draw_phase_discs(ax, frame, scene, colours)
        else:
            _draw_phase_image(ax, frame, scene, colours, layout.px_per_m)
    else:
        grid, z = field_grid(frame, scene, field)
        label, unit, signed = FIELDS[field]
        lo, hi = limits or field_range(z, signed)
        xs, ys = grid.axes()
        image = ax.imshow(z, origin="lower", extent=(xs[0], xs[-1], ys[0], ys[-1]), interpolation="bilinear",
                          cmap="RdBu_r" if signed else "viridis", vmin=lo, vmax=hi)
    for ln in interface_contours(frame, scene):
        ax.plot(ln[:, 0], ln[:, 1], "-", color=INTERFACE_COLOUR, lw=1.2)
    if scene.reference in ("hysing1", "hysing2") and abs(frame.t - 3.0) < 1e-6:
        pts = hysing_shape(int(scene.reference[-1]))
        ax.plot(np.r_[pts[:, 0], 1.0 - pts[:, 0]], np.r_[pts[:, 1], pts[:, 1]], ".", color="#d62728", ms=1.0)
    x0, x1, y0, y1 = layout.view
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]", fontsize=8)
    ax.set_ylabel("y [m]", fontsize=8)
    ax.tick_params(labelsize=7)
    return image


def _draw_walls_band(ax, frame: Frame, scene: Scene, disc_px: float) -> None:
    """The wall particles, subdued: grey discs, or grey squares where discs would be too small to see."""
    from matplotlib.collections import EllipseCollection

    walls = ~frame.fluid
    if not walls.any():
        return
    if disc_px >= MIN_DISC_PX:
        ax.add_collection(EllipseCollection(widths=0.92 * scene.dx, heights=0.92 * scene.dx, angles=0, units="xy",
                                            offsets=frame.x[walls], offset_transform=ax.transData, facecolors=WALL_COLOUR,
                                            edgecolors="none"))
    else:
        size_pt = disc_px * 72.0 / DPI
        ax.scatter(frame.x[walls, 0], frame.x[walls, 1], s=max(size_pt, 0.5) ** 2, c=WALL_COLOUR, marker="s", linewidths=0)


def _legend(fig, layout: Layout, scene: Scene, frame: Frame, field: str) -> None:
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles = []
    if field == "phase":
        handles += [Patch(color=c, label=name) for c, name in zip(phase_colours(len(scene.phase_names)), scene.phase_names)]
    if np.any(~frame.fluid):
        handles.append(Patch(color=WALL_COLOUR, label="wall"))
    lines = [name for name, has in (("interface", len(scene.phase_names) >= 2), ("free surface", scene.free_surface)) if has]
    if lines:
        handles.append(Line2D([], [], color=INTERFACE_COLOUR, lw=1.2, label=" and ".join(lines)))
    if scene.reference in ("hysing1", "hysing2") and abs(frame.t - 3.0) < 1e-6:
        handles.append(Line2D([], [], color="#d62728", marker=".", ls="", label="MooNMD t = 3 s\n(Hysing et al. 2009)"))
    x, y, w, h = layout.side_rect
    fig.legend(handles=handles, loc="upper left", bbox_to_anchor=(x - 0.02, y + h + 0.02 if field == "phase" else y + 0.3 * h),
               fontsize=7, frameon=False)


def frame_figure(frame: Frame, scene: Scene, field: str = "phase", limits: tuple[float, float] | None = None):
    """A matplotlib Figure of one frame (for a notebook, or to save)."""
    plt = pyplot()
    layout = Layout.of(scene)
    fig = plt.figure(figsize=layout.fig_size, dpi=DPI)
    ax = fig.add_axes(layout.axes_rect)
    image = draw_frame(ax, frame, scene, field, layout, limits)
    what = "" if field == "phase" else f": {FIELDS[field][0]}"
    ax.set_title(f"{scene.name}{what}   t = {frame.t:.3f} s", fontsize=10)
    if image is not None:
        x, y, w, h = layout.side_rect
        cax = fig.add_axes((x, y + 0.35 * h, w, 0.65 * h))
        bar = fig.colorbar(image, cax=cax)
        bar.set_label(f"{FIELDS[field][0]} [{FIELDS[field][1]}]", fontsize=8)
        bar.ax.tick_params(labelsize=7)
    _legend(fig, layout, scene, frame, field)
    return fig


def save_figure(fig, path: Path, tight: bool = False) -> Path:
    """Write a figure atomically (a killed render leaves no half-written picture); ``tight`` trims its margins (plots; a
    movie's frames keep the page's size)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.tmp{path.suffix}")
    fig.savefig(tmp, dpi=DPI, bbox_inches="tight" if tight else None)
    os.replace(tmp, path)
    pyplot().close(fig)
    return path


def _chosen(n: int, frames: str, every: int) -> list[int]:
    if frames == "last":
        return [n - 1]
    if frames == "all":
        chosen = list(range(0, n, max(1, every)))
        return chosen if chosen[-1] == n - 1 else chosen + [n - 1]
    try:
        chosen = [int(k) for k in frames.split(",")]
    except ValueError:
        raise RenderError(f"--frames {frames}: expected all, last or a comma list of numbers") from None
    bad = [k for k in chosen if not 0 <= k < n]
    if bad:
        raise RenderError(f"--frames: frame {bad[0]} does not exist (0..{n - 1})")
    return chosen


def write_movie(pictures: list[Path], stem: Path, fps: float = 10.0) -> list[Path]:
    """The pictures as an animated GIF and an MP4 (H.264, imageio-ffmpeg) beside them: [stem.gif, stem.mp4]."""
    import imageio.v2 as imageio

    images = [imageio.imread(p) for p in pictures]
    gif, mp4 = stem.with_suffix(".gif"), stem.with_suffix(".mp4")
    imageio.mimsave(gif, images, duration=1.0 / fps, loop=0)
    with imageio.get_writer(mp4, fps=fps, codec="libx264", quality=8, macro_block_size=2) as w:
        for im in images:
            w.append_data(im[..., :3])
    return [gif, mp4]


def render_run(run_dir: Path, field: str | None = None, frames: str = "all", every: int = 1, movie: bool = True) -> list[Path]:
    """Pictures of a run folder's frames, RUN/png/frame_NNNNN.png (with a field, frame_NNNNN_FIELD.png), and with several
    frames a movie of them (run.gif and run.mp4, or run_FIELD.*), on one colour scale."""
    import tomllib

    run_dir = Path(run_dir)
    items = run_frames(run_dir)
    try:
        scene = Scene.from_resolved(tomllib.loads((run_dir / "resolved.toml").read_text()))
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise RenderError(f"{run_dir / 'resolved.toml'}: cannot read ({e})") from None
    field = field or ("phase" if len(scene.phase_names) >= 2 else "v")
    if field != "phase" and field not in FIELDS:
        raise RenderError(f"--field {field}: unknown; use phase or one of {', '.join(FIELDS)}")
    chosen = _chosen(len(items), frames, every)
    loaded = [(k, read_frame(items[k][1], items[k][0])) for k in chosen]
    limits = None
    if field != "phase":  # one colour scale over the pictures
        ranges = [field_range(field_grid(f, scene, field)[1], FIELDS[field][2]) for _, f in loaded]
        limits = (min(r[0] for r in ranges), max(r[1] for r in ranges))
    tag = "" if field == ("phase" if len(scene.phase_names) >= 2 else "v") else f"_{field}"
    out = [save_figure(frame_figure(f, scene, field, limits), run_dir / "png" / f"frame_{k:05d}{tag}.png") for k, f in loaded]
    if movie and len(out) > 1:
        out += write_movie(out, run_dir / "png" / f"run{tag}")
    return out
