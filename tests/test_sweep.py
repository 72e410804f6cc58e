"""warpsph sweep: a 2 x 2 Couette sweep, two points at a time, writes sweep.csv and the chart; a rerun skips finished points."""

import csv
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _sweep(out):
    return subprocess.run([sys.executable, "-m", "warpsph", "sweep", "cases/couette.toml", "--out", str(out),
                           "--grid", "dx=1/20,1/30", "--grid", "t_end=0.02,0.04", "--workers", "2"],
                          capture_output=True, text=True, cwd=ROOT, timeout=900)


def test_sweep_points_at_once(tmp_path):
    """Four points run two at a time; sweep.csv has one ok row per point with errors; plot draws the chart; rerun skips."""
    out = tmp_path / "sw"
    r = _sweep(out)
    assert r.returncode == 0, r.stderr
    assert "4 points, 2 at a time on cpu" in r.stderr
    rows = list(csv.DictReader(open(out / "sweep.csv")))
    assert len(rows) == 4 and all(row["status"] == "ok" for row in rows)
    assert all(float(row["couette_linf"]) > 0 and int(row["particles"]) > 0 for row in rows)
    p = subprocess.run([sys.executable, "-m", "warpsph", "plot", str(out)], capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert p.returncode == 0, p.stderr
    png = out / "speed_accuracy.png"
    assert png.is_file() and png.stat().st_size > 10000
    before = {d.name: (d / "final.npz").stat().st_mtime_ns for d in out.iterdir() if d.is_dir()}
    r2 = _sweep(out)
    assert r2.returncode == 0, r2.stderr
    assert r2.stderr.count("skipped") == 4
    assert before == {d.name: (d / "final.npz").stat().st_mtime_ns for d in out.iterdir() if d.is_dir()}
    # a sweep of another grid (or device) into the same folder keeps the earlier rows
    r3 = subprocess.run([sys.executable, "-m", "warpsph", "sweep", "cases/couette.toml", "--out", str(out),
                         "--grid", "dx=1/20", "--grid", "t_end=0.01"], capture_output=True, text=True, cwd=ROOT, timeout=900)
    assert r3.returncode == 0, r3.stderr
    rows = list(csv.DictReader(open(out / "sweep.csv")))
    assert len(rows) == 5 and len({row["point"] for row in rows}) == 5


def test_a_sweep_that_loses_points_says_so(tmp_path):
    """A point that fails (here stopped by its solver.dt_min) does not stop the others; the sweep then exits 3 and names
    the failed point, and sweep.csv records it as failed."""
    out = tmp_path / "sw"
    r = subprocess.run([sys.executable, "-m", "warpsph", "sweep", "cases/couette.toml", "--out", str(out), "--grid", "dx=1/20",
                        "--grid", "solver.dt_min=1e-12,1.0", "--set", "t_end=0.02", "--workers", "2"],
                       capture_output=True, text=True, cwd=ROOT, timeout=900)
    assert r.returncode == 3, r.stderr
    assert "1 sweep point(s) failed: t_end=0.02_dx=0.05_solver.dt_min=1" in r.stderr and "fell below solver.dt_min" in r.stderr
    rows = {row["point"]: row["status"] for row in csv.DictReader(open(out / "sweep.csv"))}
    assert sorted(rows.values()) == ["failed", "ok"]


def test_sweep_on_a_dask_scheduler(tmp_path):
    """--scheduler ADDRESS runs the points on that Dask cluster (here a LocalCluster of one worker started by the test)."""
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        out = tmp_path / "sw"
        r = subprocess.run([sys.executable, "-m", "warpsph", "sweep", "cases/couette.toml", "--out", str(out), "--grid",
                            "dx=1/20", "--set", "t_end=0.02", "--scheduler", cluster.scheduler_address],
                           capture_output=True, text=True, cwd=ROOT, timeout=900)
    assert r.returncode == 0, r.stderr
    assert "1 points on <Client" in r.stderr
    assert [row["status"] for row in csv.DictReader(open(out / "sweep.csv"))] == ["ok"]


def test_point_folder_names_the_device():
    from warpsph.sweep import point_folder

    assert point_folder({"dx": 0.025}, "cpu") == "dx=0.025"
    assert point_folder({"dx": 0.025}, "cuda:0") == "dx=0.025_device=cuda-0"


def test_sweep_bad_grid(tmp_path):
    """A bad grid value exits 2 naming the key, before anything runs."""
    r = subprocess.run([sys.executable, "-m", "warpsph", "sweep", "cases/couette.toml", "--out", str(tmp_path / "s"),
                        "--grid", "dx=-1,0.05"], capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert r.returncode == 2 and "dx" in r.stderr
    assert not (tmp_path / "s").exists()


def test_headline_errors_of_an_exact_field(tmp_path):
    """A case with exact_velocity gets velocity_linf_rel and velocity_l1_rel: the last row's errors over the exact field's
    largest speed then (not the run's largest)."""
    from warpsph.case.load import load_case
    from warpsph.output.folder import resolved_toml
    from warpsph.sweep import headline_errors

    (tmp_path / "resolved.toml").write_text(resolved_toml(load_case(ROOT / "cases" / "poiseuille.toml"), "cpu"))
    (tmp_path / "metrics.csv").write_text("t,step,velocity_l1,velocity_linf,exact_speed_max\n"
                                          "0.0,0,0.0,0.0,4.0\n0.1,10,0.01,0.04,2.0\n")
    e = headline_errors(tmp_path)
    assert e["velocity_linf_rel"] == pytest.approx(0.02) and e["velocity_l1_rel"] == pytest.approx(0.005)


def test_reference_only_for_its_own_scene(tmp_path):
    """The bubble and y_tip metrics measure any scene's lightest phase; only the benchmark's own scene is scored and drawn
    against its reference. The shipped Hysing and Rayleigh-Taylor cases (the dimensionless form too) are recognised; the
    same parameters with the drop heavy instead of light, another sigma, or a wider box are not. Any run can be plotted:
    its metrics figure draws every metrics.csv column."""
    import tomllib

    from warpsph.case.load import load_case
    from warpsph.output.folder import resolved_toml
    from warpsph.post.plot import metrics_figure
    from warpsph.reference.scenes import scene_reference

    cases = Path(__file__).resolve().parents[1] / "cases"

    def ref(name, *sets):
        return scene_reference(tomllib.loads(resolved_toml(load_case(cases / name, list(sets)), "cpu")))

    assert ref("bubble_hysing_tc1.toml") == "hysing1" and ref("bubble_hysing_tc1_dimensionless.toml") == "hysing1"
    assert ref("bubble_hysing_tc2.toml") == "hysing2" and ref("rayleigh_taylor.toml") == "rayleigh_taylor"
    assert ref("bubble_hysing_tc1.toml", "dx=0.05") == "hysing1"  # the resolution is not the scene
    assert ref("bubble_hysing_tc1.toml", "surface_tension.sigma=10.0") is None
    assert ref("bubble_hysing_tc1.toml", "domain.upper=[2.0, 2.0]") is None
    assert ref("bubble_hysing_tc1.toml", "phase.bubble.rho0=1000.0", "phase.liquid.rho0=100.0") is None  # a heavy drop
    assert ref("rayleigh_taylor.toml", "nu=0.01") is None
    assert ref("taylor_green.toml") is None
    m = {"t": [0.0, 1.0], "step": [0, 5], "kinetic_energy": [1.0, 0.5], "v_max": [1.0, 0.7]}
    import numpy as np

    fig = metrics_figure({k: np.array(v, float) for k, v in m.items()}, {"name": "x", "dx": 0.1})
    assert len([ax for ax in fig.axes if ax.get_visible()]) == 2


def test_grid_list_values_stay_whole():
    """--grid splits its values at the commas outside brackets: a list value (gravity) is one value."""
    from warpsph.sweep import parse_grid

    assert parse_grid(["gravity=[0,-1],[0, -2]", "dx=0.05,0.025"]) == [("gravity", [[0, -1], [0, -2]]),
                                                                      ("dx", [0.05, 0.025])]


def test_sweep_set_is_a_one_valued_grid_key(tmp_path):
    """warpsph sweep --set KEY=VALUE applies to every point, names the point folders and is a sweep.csv column."""
    out = tmp_path / "s"
    r = subprocess.run([sys.executable, "-m", "warpsph", "sweep", "cases/couette.toml", "--out", str(out), "--grid", "dx=0.05,0.025",
                        "--set", "t_end=0.05", "--workers", "1"], capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert r.returncode == 0, r.stderr
    with open(out / "sweep.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 2 and all(row["t_end"] == "0.05" and row["status"] == "ok" for row in rows)
    assert all("t_end=0.05" in row["point"] for row in rows)
    r = subprocess.run([sys.executable, "-m", "warpsph", "sweep", "cases/couette.toml", "--out", str(out), "--grid", "dx=0.05",
                        "--set", "t_end"], capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert r.returncode == 2 and "--set t_end: expected KEY=VALUE" in r.stderr


@pytest.mark.parametrize("args, says", [
    (["--grid", "=1,2"], "--grid =1,2: empty key"),
    (["--grid", "dx=0.05,0.05"], "a value is given twice"),
    (["--grid", "dx=0.05", "--grid", "dx=0.1"], "given twice"),
    (["--set", "dx=0.1", "--grid", "dx=0.05"], "--set and --grid both give dx"),
    (["--set", "t_end=0.1,0.2", "--grid", "dx=0.1"], "one value expected"),
])
def test_sweep_refuses_a_grid_that_runs_a_folder_twice_or_drops_a_key(tmp_path, args, says):
    """Repeated keys or values would run one folder twice at once (or silently drop a --set): exit 2, one line, no folder."""
    r = subprocess.run([sys.executable, "-m", "warpsph", "sweep", "cases/couette.toml", "--out", str(tmp_path / "s"), *args],
                       capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert r.returncode == 2 and says in r.stderr and "Traceback" not in r.stderr, r.stderr
    assert not (tmp_path / "s").exists()


def test_logged_wall_of_a_resumed_point(tmp_path):
    """sweep.csv's wall_s of a resumed point is the total of its pieces that the last 'done' line gives."""
    from warpsph.sweep import _logged_wall

    (tmp_path / "run.log").write_text(
        "1970-01-01 10:00:00,000 INFO done: 6 steps to t = 0.03 s in 12.5 s on cpu; outputs in x\n"
        "1970-01-01 10:01:00,000 INFO done: 17 steps to t = 0.1 s in 20.0 s on cuda:0 (31.5 s with the pieces before the resume); "
        "outputs in x\n")
    assert _logged_wall(tmp_path) == 31.5
    (tmp_path / "run.log").write_text("1970-01-01 10:00:00,000 INFO done: 6 steps to t = 0.03 s in 12.5 s on cpu; outputs in x\n")
    assert _logged_wall(tmp_path) == 12.5


def test_cuda_points_spread_over_the_gpus(monkeypatch):
    """On a host with several GPUs the points of a CUDA sweep go to cuda:0, cuda:1, ... in turn (before, all to cuda:0);
    a named device or one GPU is used as given."""
    import warp as wp

    from warpsph.sweep import point_device

    monkeypatch.setattr(wp, "get_cuda_device_count", lambda: 3)
    assert [point_device("cuda", i) for i in range(4)] == ["cuda:0", "cuda:1", "cuda:2", "cuda:0"]
    assert point_device("cuda:1", 2) == "cuda:1" and point_device("cpu", 5) == "cpu"
    monkeypatch.setattr(wp, "get_cuda_device_count", lambda: 1)
    assert point_device("cuda", 3) == "cuda"


def test_ctrl_c_stops_a_sweep(tmp_path):
    """Ctrl-C (SIGINT to the sweep) stops the running point as a run stops after Ctrl-C (its checkpoint kept, run.log
    says where) and starts no other point; the sweep exits 130. The points run in their own sessions, so a terminal's
    Ctrl-C reaches each of them once, through the sweep."""
    import signal
    import time

    out = tmp_path / "sw"
    sweep = subprocess.Popen([sys.executable, "-m", "warpsph", "sweep", "cases/couette.toml", "--out", str(out), "--grid",
                              "dx=0.0125,0.0126,0.0127", "--set", "t_end=5.0", "--set", "output.every=0.05", "--workers", "1"],
                             cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 300
    while time.time() < deadline and not list(out.glob("*/checkpoints/ckpt_*.npz")):
        time.sleep(0.1)
    assert list(out.glob("*/checkpoints/ckpt_*.npz")), "the first point wrote no checkpoint"
    sweep.send_signal(signal.SIGINT)
    _, err = sweep.communicate(timeout=120)
    assert sweep.returncode == 130, err
    started = [d for d in out.iterdir() if d.is_dir()]
    assert len(started) == 1, started
    assert "interrupted at t = " in (started[0] / "run.log").read_text()
