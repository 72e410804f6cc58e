"""Off-screen rendering and plots of a small two-phase run: PNGs exist, are not blank, show the interface colours."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def bubble_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("r") / "bubble"
    r = subprocess.run([sys.executable, "-m", "warpsph", "run", "cases/bubble_hysing_tc1.toml", "--out", str(out), "--dx", "0.05",
                        "--t-end", "0.1", "--quiet"], capture_output=True, text=True, cwd=ROOT, timeout=900)
    assert r.returncode == 0, r.stderr
    return out


def test_render_frame_offscreen(bubble_run):
    """warpsph render writes a PNG of the last frame that is large and has many colours (not one flat colour)."""
    r = subprocess.run([sys.executable, "-m", "warpsph", "render", str(bubble_run), "--frames", "last"],
                       capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert r.returncode == 0, r.stderr
    png = Path(r.stdout.strip().splitlines()[-1])
    assert png.is_file() and png.stat().st_size > 20000
    import matplotlib.image as mpimg

    img = mpimg.imread(png)[..., :3]
    colours = np.unique((img.reshape(-1, 3) * 255).astype(np.uint8), axis=0)
    assert len(colours) > 20
    red = (img[..., 0] > 0.6) & (img[..., 2] < 0.4)   # the bubble (phase 1 in coolwarm)
    blue = (img[..., 2] > 0.6) & (img[..., 0] < 0.4)  # the liquid
    assert red.mean() > 0.01 and blue.mean() > 0.1


def test_render_bad_field(bubble_run):
    """An unknown --field exits 2 with a one-line message."""
    r = subprocess.run([sys.executable, "-m", "warpsph", "render", str(bubble_run), "--frames", "last", "--field", "nope"],
                       capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert r.returncode == 2 and "nope" in r.stderr and "Traceback" not in r.stderr


def test_plot_bubble(bubble_run):
    """warpsph plot draws the bubble metrics over the MooNMD series and the shape plot."""
    r = subprocess.run([sys.executable, "-m", "warpsph", "plot", str(bubble_run)], capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert r.returncode == 0, r.stderr
    names = {Path(p).name for p in r.stdout.split()}
    assert {"bubble_metrics.png", "bubble_shape.png"} <= names


def test_plot_overlays_several_runs(tmp_path):
    """`warpsph plot A B --out D` overlays two runs' curves over the reference; a missing folder exits 2."""
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]

    def cli(*a):
        return subprocess.run([sys.executable, "-m", "warpsph", *a], capture_output=True, text=True, cwd=root, timeout=600)

    runs = []
    for shift in ("true", "false"):
        out = tmp_path / f"rt_{shift}"
        r = cli("run", "cases/rayleigh_taylor.toml", "--dx", "0.1", "--t-end", "0.3", "--out", str(out), "--quiet", "--no-vtk",
                "--set", f"shifting.enabled={shift}")
        assert r.returncode == 0, r.stderr
        runs.append(str(out))
    r = cli("plot", *runs, "--out", str(tmp_path / "cmp"))
    assert r.returncode == 0, r.stderr
    for name in ("compare_rt_tip.png", "compare_disorder.png"):
        assert (tmp_path / "cmp" / name).stat().st_size > 5000
    bad = cli("plot", runs[0], str(tmp_path / "nope"), "--out", str(tmp_path / "cmp2"))
    assert bad.returncode == 2 and "Traceback" not in bad.stderr


def test_interface_lines_draw_no_false_edge():
    """Light fluid below, heavy above, on a lattice set half a spacing in from the box's edges: the 0.5 contour is the
    one line at the interface. (Grid nodes outside the particles' hull used to count as heavy, which drew a contour
    along every edge the light fluid touched.)"""
    from warpsph.post.render import interface_lines

    dx = 0.05
    g = np.arange(dx / 2, 1.0, dx)
    X, Y = np.meshgrid(g, g)
    x = np.c_[X.ravel(), Y.ravel()]
    color = (x[:, 1] > 0.5).astype(float)
    lines = [ln for ln in interface_lines(x, color, [0.0, 0.0], [1.0, 1.0], 0.5 * dx) if len(ln) >= 2]
    assert len(lines) == 1
    assert np.allclose(lines[0][:, 1], 0.5, atol=0.5 * dx)
    assert lines[0][:, 0].min() < 0.01 and lines[0][:, 0].max() > 0.99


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
