"""Pictures and plots, off-screen on the CPU: a two-phase frame (phases, legend, interface), a one-phase field view with
its colour bar, a movie (GIF and MP4 with frames of one size), the figures of warpsph plot, and a notebook's figure."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]


def cli(*args):
    return subprocess.run([sys.executable, "-m", "warpsph", *args], capture_output=True, text=True, cwd=ROOT, timeout=900)


def _image(path):
    import matplotlib.image as mpimg

    return mpimg.imread(path)[..., :3]


def _not_blank(img) -> bool:
    """Many colours and a spread of brightness: a picture, not a flat or empty canvas."""
    colours = np.unique((img.reshape(-1, 3) * 255).astype(np.uint8), axis=0)
    return len(colours) > 20 and img.std() > 0.05


@pytest.fixture(scope="module")
def bubble_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("r") / "bubble"
    r = cli("run", "cases/bubble_hysing_tc1.toml", "--out", str(out), "--dx", "0.05", "--t-end", "0.1", "--quiet")
    assert r.returncode == 0, r.stderr
    return out


@pytest.fixture(scope="module")
def couette_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("r") / "couette"
    r = cli("run", "cases/couette.toml", "--out", str(out), "--dx", "0.05", "--t-end", "0.5", "--output-every", "0.1", "--quiet")
    assert r.returncode == 0, r.stderr
    return out


def test_two_phase_frame(bubble_run):
    """warpsph render draws the last frame with each phase in its palette colour (the liquid blue, the bubble orange, both
    named in the legend), the walls grey and the interface black, at the size the layout gives a 1 x 2 box."""
    r = cli("render", str(bubble_run), "--frames", "last")
    assert r.returncode == 0, r.stderr
    png = Path(r.stdout.split()[0])
    img = _image(png)
    assert _not_blank(img) and img.shape[1] % 2 == 0 and img.shape[0] % 2 == 0
    assert img.shape[0] > img.shape[1]  # the box is taller than wide
    blue = (img[..., 2] > 0.6) & (img[..., 0] < 0.3)  # #1f77b4
    orange = (img[..., 0] > 0.9) & (img[..., 1] > 0.4) & (img[..., 1] < 0.6) & (img[..., 2] < 0.2)  # #ff7f0e
    black = img.max(axis=2) < 0.15
    assert blue.mean() > 0.1 and orange.mean() > 0.005 and black.mean() > 0.002


def test_one_phase_field_view_and_movie(couette_run):
    """warpsph render --field v draws the speed as an image with a colour bar, on one colour scale for every frame, and a
    movie of the frames: an animated GIF with one picture per frame and an MP4 of the same size."""
    import imageio.v2 as imageio

    r = cli("render", str(couette_run), "--field", "vx")
    assert r.returncode == 0, r.stderr
    paths = [Path(p) for p in r.stdout.split()]
    pngs = [p for p in paths if p.suffix == ".png"]
    assert len(pngs) == 6 and all(p.name.endswith("_vx.png") for p in pngs)
    first, last = _image(pngs[0]), _image(pngs[-1])
    assert first.shape == last.shape and _not_blank(last)
    gif = [p for p in paths if p.suffix == ".gif"][0]
    mp4 = [p for p in paths if p.suffix == ".mp4"][0]
    assert len(imageio.mimread(gif)) == 6
    reader = imageio.get_reader(mp4)
    frame = reader.get_data(0)
    assert frame.shape[:2] == last.shape[:2] and reader.count_frames() == 6


def test_render_bad_field(bubble_run):
    """An unknown --field exits 2 with a one-line message."""
    r = cli("render", str(bubble_run), "--frames", "last", "--field", "nope")
    assert r.returncode == 2 and "nope" in r.stderr and "Traceback" not in r.stderr


def test_plot_bubble_and_profiles(bubble_run, couette_run):
    """warpsph plot draws the bubble's metrics over the MooNMD series and its shape, and a channel flow's profiles over the
    exact ones; each picture is a picture."""
    r = cli("plot", str(bubble_run))
    assert r.returncode == 0, r.stderr
    names = {Path(p).name: Path(p) for p in r.stdout.split()}
    assert {"bubble_metrics.png", "bubble_shape.png", "metrics.png"} <= set(names)
    r = cli("plot", str(couette_run))
    assert r.returncode == 0, r.stderr
    profiles = [Path(p) for p in r.stdout.split() if p.endswith("profiles.png")]
    assert profiles and _not_blank(_image(profiles[0]))


def test_rayleigh_taylor_snapshots_and_overlay(tmp_path):
    """A Rayleigh-Taylor run's interface at the frames nearest t* = 1, 2, 3 side by side, and `warpsph plot A B --out D`
    overlaying two runs' tip heights over the model; a missing folder exits 2."""
    runs = []
    for dx in ("0.1", "0.05"):
        out = tmp_path / f"rt_{dx}"
        r = cli("run", "cases/rayleigh_taylor.toml", "--dx", dx, "--t-end", "3", "--output-every", "1", "--out", str(out), "--quiet")
        assert r.returncode == 0, r.stderr
        runs.append(str(out))
    r = cli("plot", runs[1])
    assert r.returncode == 0, r.stderr
    snaps = [Path(p) for p in r.stdout.split() if p.endswith("rt_snapshots.png")]
    assert snaps and _not_blank(_image(snaps[0]))
    r = cli("plot", *runs, "--out", str(tmp_path / "cmp"))
    assert r.returncode == 0, r.stderr
    assert _not_blank(_image(tmp_path / "cmp" / "compare_rt_tip.png"))
    bad = cli("plot", runs[0], str(tmp_path / "nope"), "--out", str(tmp_path / "cmp2"))
    assert bad.returncode == 2 and "Traceback" not in bad.stderr


def test_interface_contour_draws_no_false_edge():
    """Light fluid below, heavy above, on a lattice half a spacing in from the box's edges: the interface is the one line at
    y = 0.5 across the box (a grid node out of every particle's reach must not count as one phase)."""
    from warpsph.post.frames import Frame, Scene
    from warpsph.post.render import interface_contours

    dx = 0.05
    g = np.arange(dx / 2, 1.0, dx)
    X, Y = np.meshgrid(g, g)
    x = np.c_[X.ravel(), Y.ravel()]
    n = len(x)
    frame = Frame(0.0, x, np.zeros((n, 2)), np.zeros(n), np.ones(n), (x[:, 1] > 0.5).astype(int), np.zeros(n, int))
    scene = Scene("s", ["light", "heavy"], [1.0, 2.0], (0.0, 0.0), (1.0, 1.0), dx, dx, None)
    lines = interface_contours(frame, scene)
    assert len(lines) == 1
    assert np.allclose(lines[0][:, 1], 0.5, atol=0.5 * dx)
    assert lines[0][:, 0].min() < 0.05 and lines[0][:, 0].max() > 0.95


def test_a_notebook_gets_figures():
    """Simulation.plot() returns a matplotlib Figure of the particles now, and the plot functions return figures too."""
    from matplotlib.figure import Figure

    from warpsph.case.load import load_case
    from warpsph.post.plot import metrics_figure
    from warpsph.simulation import Simulation

    sim = Simulation(load_case(ROOT / "cases/bubble_hysing_tc1.toml", ["dx=0.05"]), "cpu")
    assert isinstance(sim.plot(), Figure) and isinstance(sim.plot("p"), Figure)
    m = {"t": np.array([0.0, 1.0]), "step": np.array([0, 5]), "v_max": np.array([0.0, 1.0])}
    assert isinstance(metrics_figure(m, {"name": "x", "dx": 0.1}), Figure)


def test_overlay_of_runs_without_reference_data(tmp_path):
    """Several runs of a scene with no reference data (here only kinetic_energy and v_max) overlay their shared metric
    columns in compare_metrics.png instead of being refused."""
    from warpsph.post.plot import plot_compare

    dirs = []
    for k, dx in enumerate((0.04, 0.02)):
        d = tmp_path / f"r{k}"
        d.mkdir()
        (d / "metrics.csv").write_text("t,step,kinetic_energy,v_max\n0.0,0,1.0,1.0\n1.0,10,0.5,0.7\n")
        (d / "resolved.toml").write_text(f'name = "x"\ndx = {dx}\n')
        dirs.append(d)
    paths = plot_compare(dirs, tmp_path / "cmp")
    assert [p.name for p in paths] == ["compare_metrics.png"] and paths[0].is_file()


def test_the_docs_pictures_are_pictures():
    """Every picture the README and the docs show exists, is not blank and is at least 600 x 400 pixels (what make figures
    and make charts draw)."""
    import re

    pages = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
    shown = {(page.parent / m).resolve() for page in pages for m in re.findall(r"!\[[^\]]*\]\(([^)]+\.png)\)", page.read_text())}
    assert len(shown) >= 10
    for path in sorted(shown):
        assert path.is_file(), path
        img = _image(path)
        assert img.shape[1] >= 600 and img.shape[0] >= 400 and _not_blank(img), path


def test_free_surface_line_follows_the_water_not_the_walls():
    """A tank at rest under empty space: the free-surface line is one line at the water's level H = 0.6 m across the tank,
    and none traces the dry walls above it (the wall particles' share of the kernel sum is taken out)."""
    from warpsph.post.frames import Frame, Scene
    from warpsph.post.render import interface_contours
    from warpsph.simulation import Simulation
    from test_free_surface import tank

    sim = Simulation(tank(dx=0.05), "cpu")
    f = sim.frame_fields()
    frame = Frame.from_fields(f, 0.0)
    c = sim.case
    scene = Scene("tank", ["water"], [1000.0], c.domain.lower, c.domain.upper, c.dx, c.h, None, free_surface=True)
    lines = interface_contours(frame, scene)
    assert len(lines) == 1
    assert np.allclose(lines[0][:, 1], 0.6, atol=0.5 * c.dx)
    assert lines[0][:, 0].min() < 0.05 and lines[0][:, 0].max() > 0.95
