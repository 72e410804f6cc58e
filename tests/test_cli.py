"""The command line: exit codes, the run folder, resolved.toml round trip, VTK frames readable."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]


def run_cli(*args, cwd=ROOT, env=None):
    return subprocess.run([sys.executable, "-m", "warpsph", *args], capture_output=True, text=True, cwd=cwd, timeout=600,
                          env=env)


@pytest.fixture(scope="module")
def couette_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("runs") / "couette"
    r = run_cli("run", "cases/couette.toml", "--out", str(out), "--dx", "0.05", "--t-end", "0.05", "--output-every", "0.025", "--quiet")
    assert r.returncode == 0, r.stderr
    return out


def test_run_folder(couette_run):
    """A run writes resolved.toml, metrics.csv (t first), final.npz with the documented arrays, run.log and frames."""
    out = couette_run
    for name in ("resolved.toml", "metrics.csv", "final.npz", "run.log", "run.pvd"):
        assert (out / name).is_file(), name
    header = (out / "metrics.csv").read_text().splitlines()[0].split(",")
    assert header[0] == "t" and "couette_linf" in header
    f = np.load(out / "final.npz")
    n = len(f["x"])
    assert f["x"].shape == (n, 2) and f["v"].shape == (n, 2)
    for k in ("p", "rho", "phase", "tag"):
        assert f[k].shape == (n,)
    assert set(np.unique(f["tag"])) <= {0, 1, 2} and np.any(f["tag"] == 0)


def test_pvd_lists_every_vtp_and_vtk_reads(couette_run):
    """run.pvd names every frame file, and each .vtp reads back with pyvista with the documented fields."""
    pv = pytest.importorskip("pyvista")
    from warpsph.output.vtk import read_pvd

    frames = read_pvd(couette_run / "run.pvd")
    files = sorted(p.name for p in (couette_run / "frames").glob("*.vtp"))
    assert sorted(Path(f).name for _, f in frames) == files and len(files) == 3
    mesh = pv.read(couette_run / frames[-1][1])
    for k in ("v", "p", "rho", "phase", "tag"):
        assert k in mesh.point_data
    assert mesh.n_points == len(np.load(couette_run / "final.npz")["x"])


def test_resolved_toml_reproduces_run(couette_run, tmp_path):
    """resolved.toml loads back as a case, and running it gives the same final state bit for bit."""
    out2 = tmp_path / "again"
    r = run_cli("run", str(couette_run / "resolved.toml"), "--out", str(out2), "--quiet", "--no-vtk")
    assert r.returncode == 0, r.stderr
    a, b = np.load(couette_run / "final.npz"), np.load(out2 / "final.npz")
    for k in ("x", "v", "p"):
        assert np.array_equal(a[k], b[k])


@pytest.mark.parametrize("args", [
    ["run", "cases/couette.toml", "--bogus"],
    ["run", "cases/couette.toml", "--dx", "-1"],
    ["run", "cases/couette.toml", "--dx", "abc"],
    ["run", "cases/couette.toml", "--device", "tpu"],
    ["run", "cases/couette.toml", "--set", "solver.nope=1"],
    ["run", "cases/couette.toml", "--set", "dx"],
    ["run", "cases/couette.toml", "--png", "--no-vtk"],
    ["run", "cases/couette.toml", "--resume", "--overwrite"],
    ["run", "cases/couette.toml", "--png", "--png-every", "0"],
    ["run", "cases/couette.toml", "--dx", "1e-300"],  # a mistyped dx: refused before any array is allocated
    ["run", "cases/couette.toml", "--dx", "1e-5"],  # 5e9 sites
    ["run", "no/such/case.toml"],
    ["frobnicate"],
    [],
])
def test_bad_usage_exits_2(args, tmp_path):
    """Bad flags, values, keys and files exit 2 with a short message and no traceback; nothing is written."""
    out = tmp_path / "o"
    extra = ["--out", str(out)] if args[:1] == ["run"] else []
    r = run_cli(*args, *extra)
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert "Traceback" not in r.stderr
    assert 0 < len(r.stderr.strip().splitlines()) <= 3
    assert not out.exists()


def test_non_empty_out_refused(couette_run):
    """run into a non-empty folder without --resume/--overwrite exits 2 and leaves it untouched."""
    before = {p: p.stat().st_mtime_ns for p in couette_run.rglob("*")}
    r = run_cli("run", "cases/couette.toml", "--out", str(couette_run))
    assert r.returncode == 2 and "not empty" in r.stderr
    assert before == {p: p.stat().st_mtime_ns for p in couette_run.rglob("*")}


def test_info():
    """warpsph info prints the versions and the devices."""
    r = run_cli("info")
    assert r.returncode == 0 and "warp" in r.stdout and "devices" in r.stdout


def test_info_build(tmp_path):
    """warpsph info --build runs the three build scenes on the CPU into the kernel cache it names; after it a free-surface
    run compiles nothing (no module is added to the cache); an unknown device is a one-line error, exit 2."""
    env = {**os.environ, "WARP_CACHE_PATH": str(tmp_path / "cache")}
    r = subprocess.run([sys.executable, "-m", "warpsph", "info", "--build", "--device", "cpu"], capture_output=True,
                       text=True, cwd=ROOT, env=env, timeout=600)
    assert r.returncode == 0, r.stderr
    assert "build 3/3: free surface on cpu" in r.stderr and str(tmp_path / "cache") in r.stdout
    built = sorted(p.name for p in (tmp_path / "cache").rglob("*"))
    assert len(built) > 10
    r = run_cli("run", "cases/tank_at_rest.toml", "--out", str(tmp_path / "tank"), "--set", "t_end=0.002", "--no-vtk", env=env)
    assert r.returncode == 0, r.stderr
    assert sorted(p.name for p in (tmp_path / "cache").rglob("*")) == built
    r = run_cli("info", "--build", "--device", "tpu")
    assert r.returncode == 2 and "Traceback" not in r.stderr and "--device tpu" in r.stderr.strip().splitlines()[-1]


def test_provenance_marks_uncommitted_changes(tmp_path):
    """resolved.toml's git_dirty: a run made from a modified checkout must not pass for its commit's."""
    import shutil

    from warpsph.output.folder import git_dirty

    if shutil.which("git") is None:
        pytest.skip("git not installed")
    env = {"GIT_AUTHOR_NAME": "t", "GIT_AUTHOR_EMAIL": "t@t", "GIT_COMMITTER_NAME": "t", "GIT_COMMITTER_EMAIL": "t@t",
           "PATH": os.environ.get("PATH", ""), "HOME": str(tmp_path)}
    (tmp_path / "a.py").write_text("x = 1\n")
    for cmd in (["init", "-q"], ["add", "a.py"], ["commit", "-qm", "c"]):
        subprocess.run(["git", "-C", str(tmp_path), *cmd], check=True, env=env)
    assert not git_dirty(tmp_path)
    (tmp_path / "a.py").write_text("x = 2\n")
    assert git_dirty(tmp_path)


def test_build_time_case_error_names_the_file(tmp_path):
    """A case error found while the particles are built (a fill that covers no lattice site) is one line that names the
    file, as the errors found while reading it do."""
    case = tmp_path / "c.toml"
    case.write_text('dx = 0.05\nt_end = 0.1\nnu = 0.01\n[[phase]]\nname = "a"\nrho0 = 1.0\n[[phase]]\nname = "b"\nrho0 = 2.0\n'
                    'fill = { circle = { center = [0.5, 0.5], radius = 0.01 } }\n')
    r = run_cli("run", str(case), "--out", str(tmp_path / "o"))
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert f"warpsph: error: {case}: phase[1].fill: covers no lattice site" in r.stderr


def test_set_up_warnings_reach_run_log(tmp_path):
    """Warnings said before run.log exists (the case's outputs, the lattice) are in run.log too, which keeps everything
    the run reported."""
    out = tmp_path / "o"
    r = run_cli("run", "cases/couette.toml", "--out", str(out), "--dx", "0.03", "--t-end", "0.005", "--quiet", "--no-vtk")
    assert r.returncode == 0, r.stderr
    log = (out / "run.log").read_text()
    assert "does not divide the box along x" in log and "does not divide the box along y" in log


def test_python_api_run_log_has_info_lines(tmp_path):
    """A run through the Python API with no logging set up still writes its info lines into run.log, prints none of them,
    and leaves the logger's level as it was."""
    out = tmp_path / "api"
    code = ("import logging; from warpsph.case.load import load_case; from warpsph.output.folder import RunWriter; "
            "from warpsph.simulation import Simulation; "
            "case = load_case('cases/couette.toml', overrides={'dx': 0.05, 't_end': 0.01}); sim = Simulation(case); "
            f"w = RunWriter({str(out)!r}, case, 'cpu', vtk=False); w.start(sim); sim.run(writer=w); w.finish(sim); w.close(); "
            "assert logging.getLogger('warpsph').level == logging.NOTSET")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert r.returncode == 0, r.stderr
    log = (out / "run.log").read_text()
    assert "output t = 0.01 s" in log
    assert "output t = " not in r.stderr + r.stdout


def _leaves(d: dict) -> int:
    return sum(_leaves(v) if isinstance(v, dict) else 1 for v in d.values())


def test_resolved_toml_holds_only_the_keys_a_scene_uses(couette_run):
    """The Couette run's resolved.toml (every value it used, defaults included) holds at most 40 keys besides its
    provenance."""
    import tomllib

    d = tomllib.loads((couette_run / "resolved.toml").read_text())
    d.pop("provenance")
    assert _leaves(d) <= 40, _leaves(d)


def test_a_retired_key_exits_2_naming_it(tmp_path):
    """A case file that sets a retired key stops before anything runs: exit 2, one line naming the key and saying that it
    was retired."""
    case = tmp_path / "c.toml"
    case.write_text((ROOT / "cases/couette.toml").read_text() + '\n[solver]\nreprojection = "step"\n')
    r = run_cli("run", str(case), "--out", str(tmp_path / "o"))
    ours = [ln for ln in r.stderr.splitlines() if not ln.startswith("Warp CUDA warning")]
    assert r.returncode == 2 and len(ours) == 1, r.stderr
    assert "solver.reprojection: this key was retired" in ours[0]
    assert not (tmp_path / "o").exists()


def test_output_times_are_written_without_float_noise():
    """metrics.csv's t and run.pvd's times are the output times as a user types them: 12 * 0.05 is written 0.6, not
    0.6000000000000001 (the landed clock k * every), while a time that is not near a short decimal keeps 12 digits."""
    from warpsph.output.folder import output_time

    for every in (0.05, 0.1, 0.025, 1 / 3):
        for k in range(1, 200):
            t = output_time(k * every)
            assert abs(t - k * every) <= 5e-12 * k * every  # 12 significant digits
            if every != 1 / 3:
                assert repr(t) == repr(round(k * every, 6)), (every, k, repr(k * every))
    assert repr(output_time(12 * 0.05)) == "0.6"
