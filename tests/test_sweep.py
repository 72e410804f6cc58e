"""warpsph sweep: a 2 x 2 Couette sweep on a Dask LocalCluster writes sweep.csv and the chart; a rerun skips finished points."""

import csv
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
pytest.importorskip("dask.distributed")


def _sweep(out):
    return subprocess.run([sys.executable, "-m", "warpsph", "sweep", "cases/couette.toml", "--out", str(out),
                           "--grid", "dx=1/20,1/30", "--grid", "t_end=0.02,0.04", "--workers", "2"],
                          capture_output=True, text=True, cwd=ROOT, timeout=900)


def test_sweep_local_cluster(tmp_path):
    """Four points run on a LocalCluster; sweep.csv has one ok row per point with errors; plot draws the chart; rerun skips."""
    out = tmp_path / "sw"
    r = _sweep(out)
    assert r.returncode == 0, r.stderr
    assert "LocalCluster" in r.stderr or "processes=" in r.stderr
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
    from warpsph.config import load_case
    from warpsph.io.run import resolved_toml
    from warpsph.sweep import headline_errors

    (tmp_path / "resolved.toml").write_text(resolved_toml(load_case(ROOT / "cases" / "poiseuille.toml"), "cpu"))
    (tmp_path / "metrics.csv").write_text("t,step,velocity_l1,velocity_linf,exact_speed_max\n"
                                          "0.0,0,0.0,0.0,4.0\n0.1,10,0.01,0.04,2.0\n")
    e = headline_errors(tmp_path)
    assert e["velocity_linf_rel"] == pytest.approx(0.02) and e["velocity_l1_rel"] == pytest.approx(0.005)
