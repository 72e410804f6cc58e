"""Fail loudly, lose nothing: blow-ups stop with exit 3 and one diagnostic; a SIGKILLed run resumes bit for bit."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]


def run_cli(*args, **kw):
    return subprocess.run([sys.executable, "-m", "warpsph", *args], capture_output=True, text=True, cwd=ROOT, timeout=900, **kw)


@pytest.mark.parametrize("sets, expect", [
    # a body force along the channel 1e4 x Couette's, with a step 200 x its limit (a step above the viscous limit is
    # refused at load instead)
    (["gravity=[1e5, 0.0]", "solver.force=50", "t_end=0.5"], ("outside the fluid box", "non-finite", "a void has opened")),
    (["solver.ppe_maxiter=1", "solver.ppe_tol=1e-17"], ("PPE did not reach",)),  # a tolerance below round-off
    (["solver.dt_min=1.0"], ("fell below solver.dt_min",)),
])
def test_blow_up_reported(tmp_path, sets, expect):
    """Provoked failures exit 3 with one diagnostic naming step and time; earlier frames stay readable."""
    out = tmp_path / "run"
    args = ["run", "cases/couette.toml", "--out", str(out), "--dx", "0.05", "--quiet"]
    for s in sets:
        args += ["--set", s]
    r = run_cli(*args)
    assert r.returncode == 3, (r.returncode, r.stderr)
    assert any(e in r.stderr for e in expect) and "step" in r.stderr and "t = " in r.stderr
    assert "Traceback" not in r.stderr
    assert (out / "metrics.csv").is_file() and (out / "resolved.toml").is_file()
    assert not (out / "final.npz").exists()


def test_particle_through_wall_reported(tmp_path):
    """A column of heavy fluid over a light one under a huge body force with an oversized step pushes particles through the
    floor: exit 3, 'outside'. (Two fluids: the gravity acts on the particles. One fluid would stay at rest, its weight carried
    by the pressure alone under the hydrostatic split.)"""
    case = tmp_path / "tank.toml"
    case.write_text('name = "tank"\ndx = 0.05\nt_end = 1.0\ngravity = [0.0, -1e4]\nnu = 1e-6\n'
                    'domain = { lower = [0.0, 0.0], upper = [1.0, 1.0] }\nshifting = { enabled = false }\n'
                    'solver = { force = 20.0, dt_max = 0.05 }\n'
                    '[[phase]]\nname = "light"\nrho0 = 1.0\nfill = "remaining"\n'
                    '[[phase]]\nname = "heavy"\nrho0 = 10.0\nfill = { box = { lower = [0.0, 0.5], upper = [1.0, 1.0] } }\n')
    r = run_cli("run", str(case), "--out", str(tmp_path / "o"), "--quiet")
    assert r.returncode == 3, r.stderr
    assert ("outside the fluid box" in r.stderr) or ("non-finite" in r.stderr) or ("PPE" in r.stderr)


def test_sigkill_resume_matches_uninterrupted(tmp_path):
    """Kill a Couette run with SIGKILL after its first checkpoint, resume it: final state equals an uninterrupted run bit for bit."""
    common = ["cases/couette.toml", "--dx", "0.025", "--t-end", "0.6", "--output-every", "0.1", "--quiet", "--no-vtk"]
    full = tmp_path / "full"
    r = run_cli("run", *common, "--out", str(full))
    assert r.returncode == 0, r.stderr
    cut = tmp_path / "cut"
    proc = subprocess.Popen([sys.executable, "-m", "warpsph", "run", *common, "--out", str(cut)], cwd=ROOT,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 300
    while time.time() < deadline:
        cks = list((cut / "checkpoints").glob("ckpt_*.npz")) if (cut / "checkpoints").is_dir() else []
        if len(cks) >= 2:
            break
        if proc.poll() is not None:
            break
        time.sleep(0.05)
    killed = proc.poll() is None
    if killed:
        os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert killed, "the run finished before it could be killed"
    assert not (cut / "final.npz").exists()
    r = run_cli("run", *common, "--out", str(cut), "--resume")
    assert r.returncode == 0, r.stderr
    a, b = np.load(full / "final.npz"), np.load(cut / "final.npz")
    for k in ("x", "v", "p", "rho"):
        assert np.array_equal(a[k], b[k]), k
    ma = (full / "metrics.csv").read_text()
    mb = (cut / "metrics.csv").read_text()
    assert ma == mb


def test_refused_resume_changes_nothing_and_a_cut_checkpoint_is_skipped(tmp_path):
    """A resume is checked against its checkpoint before anything is written: a t_end before the checkpoint's time, or a
    checkpoint of another scene (here with the run's resolved.toml gone, so only the particle count can tell), exit 2 with one
    line and leave resolved.toml as it was; a newest checkpoint cut short (a run killed while writing it) is skipped for the
    one kept before it, and the resumed run ends where an unbroken one does."""
    common = ["cases/couette.toml", "--dx", "0.05", "--output-every", "0.1", "--quiet", "--no-vtk"]
    full, run = tmp_path / "full", tmp_path / "run"
    assert run_cli("run", *common, "--t-end", "0.6", "--out", str(full)).returncode == 0
    assert run_cli("run", *common, "--t-end", "0.4", "--out", str(run)).returncode == 0
    resolved = (run / "resolved.toml").read_text()
    r = run_cli("run", *common, "--t-end", "0.3", "--out", str(run), "--resume")
    assert r.returncode == 2 and "Traceback" not in r.stderr, r.stderr
    ours = [ln for ln in r.stderr.splitlines() if not ln.startswith("Warp CUDA warning")]  # warp's own, on machines without a GPU
    assert len(ours) == 1 and "t_end = 0.3 s is before the checkpoint's t = 0.4 s" in ours[0], r.stderr
    assert (run / "resolved.toml").read_text() == resolved
    moved = tmp_path / "resolved.toml"
    (run / "resolved.toml").rename(moved)
    r = run_cli("run", *common, "--dx", "0.025", "--t-end", "0.6", "--out", str(run), "--resume")
    assert r.returncode == 2 and "Traceback" not in r.stderr, r.stderr
    assert "different particle count" in r.stderr and not (run / "resolved.toml").exists()
    moved.rename(run / "resolved.toml")
    cks = sorted((run / "checkpoints").glob("ckpt_*.npz"))
    assert len(cks) == 2
    cks[-1].write_bytes(cks[-1].read_bytes()[:1000])  # cut short
    r = run_cli("run", *common, "--t-end", "0.6", "--out", str(run), "--resume")
    assert r.returncode == 0, r.stderr
    assert "cannot be read" in (run / "run.log").read_text()  # the warning (--quiet keeps it off the console)
    a, b = np.load(full / "final.npz"), np.load(run / "final.npz")
    for k in ("x", "v", "p", "rho"):
        assert np.array_equal(a[k], b[k]), k
    assert (full / "metrics.csv").read_text() == (run / "metrics.csv").read_text()


def test_sigint_is_recorded_in_the_run_log(tmp_path):
    """Ctrl-C (SIGINT) during a run exits 130 and leaves a line in run.log saying where it stopped and which checkpoint
    --resume continues from."""
    out = tmp_path / "run"
    # a shell without job control starts background commands with SIGINT ignored, and children inherit that (`make test &`
    # made this test fail): the run gets the default disposition, as from a terminal
    proc = subprocess.Popen([sys.executable, "-m", "warpsph", "run", "cases/couette.toml", "--dx", "0.0125", "--t-end", "1.0",
                             "--output-every", "0.05", "--quiet", "--no-vtk", "--out", str(out)], cwd=ROOT,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.time() + 300
    while time.time() < deadline and proc.poll() is None:
        if (out / "checkpoints").is_dir() and len(list((out / "checkpoints").glob("ckpt_*.npz"))) >= 2:
            break
        time.sleep(0.05)
    assert proc.poll() is None, "the run finished before it could be interrupted"
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    log = (out / "run.log").read_text()
    assert "interrupted at t = " in log and "--resume continues from ckpt_" in log


@pytest.mark.skipif(not Path("/proc/self/stat").is_file(), reason="reads process states from /proc (Linux)")
def test_a_sweep_point_stops_when_its_parent_dies(tmp_path):
    """A point of `warpsph sweep` (WARPSPH_EXIT_WITH_PARENT=1) whose parent is killed stops as after Ctrl-C: exit through
    the interrupt path, run.log says where, its checkpoints stay."""
    out = tmp_path / "run"
    starter = (  # the parent: starts the run with SIGINT ignored, as a shell without job control would, prints its pid, waits
        "import os, signal, subprocess, sys, time; signal.signal(signal.SIGINT, signal.SIG_IGN); "
        f"p = subprocess.Popen([sys.executable, '-m', 'warpsph', 'run', 'cases/couette.toml', '--dx', '0.0125', '--t-end', '5.0', "
        f"'--output-every', '0.05', '--quiet', '--no-vtk', '--out', {str(out)!r}], "
        "env=dict(os.environ, WARPSPH_EXIT_WITH_PARENT='1'), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL); "
        "print(p.pid, flush=True); time.sleep(600)")
    parent = subprocess.Popen([sys.executable, "-c", starter], cwd=ROOT, stdout=subprocess.PIPE, text=True)
    child = int(parent.stdout.readline())
    deadline = time.time() + 300
    while time.time() < deadline and not (out / "checkpoints").is_dir():
        time.sleep(0.05)
    assert (out / "checkpoints").is_dir(), "the run wrote no checkpoint"
    parent.kill()
    parent.wait()

    def alive(pid):
        try:
            return Path(f"/proc/{pid}/stat").read_text().split(")")[-1].split()[0] not in ("Z", "X")
        except FileNotFoundError:
            return False

    deadline = time.time() + 60
    while time.time() < deadline and alive(child):
        time.sleep(0.1)
    assert not alive(child), "the run went on after its parent died"
    log = (out / "run.log").read_text()
    assert "is gone: stopping" in log and "interrupted at t = " in log, log[-2000:]


@pytest.mark.parametrize("backend", ["host", "device"])
def test_resume_is_bit_exact_in_process(backend):
    """A run restored from its checkpoint and the run that went on agree bit for bit (the Taylor-Green vortex, off the
    lattice): the host's solver starts a fresh hierarchy at a checkpoint as a resume does; the device's solver (here on the
    CPU) hands its hierarchy to the checkpoint and keeps it, and the resume restores it."""
    from warpsph.case.load import load_case

    from helpers import resumed_and_uninterrupted

    case = load_case(ROOT / "cases/taylor_green.toml", ["dx=0.04", "solver.ppe_tol=1e-6", f"solver.ppe_backend={backend!r}"])
    a, b, ck = resumed_and_uninterrupted(case, 0.05, 0.1)
    assert ("ppe_n" in ck) == (backend == "device") and (backend == "host" or len(ck["ppe_n"]) >= 2)
    fa, fb = a.fields(), b.fields()
    for k in ("x", "v", "p"):
        assert np.array_equal(fa[k], fb[k]), k


def _times(run):
    import csv

    with open(run / "metrics.csv") as f:
        return [round(float(r["t"]), 9) for r in csv.DictReader(f)]


def test_resume_from_the_first_checkpoint_writes_t0_once(tmp_path):
    """A run stopped before its second checkpoint resumes from the one written with the t = 0 output: that output is not
    written again."""
    out = tmp_path / "r"
    common = ["cases/couette.toml", "--out", str(out), "--dx", "0.05", "--t-end", "0.1", "--output-every", "0.05", "--quiet",
              "--no-vtk", "--set", "output.checkpoint_every=1"]
    assert run_cli("run", *common).returncode == 0
    cks = sorted((out / "checkpoints").glob("ckpt_*.npz"))
    assert cks[0].name == "ckpt_000000000.npz" and len(cks) == 2
    cks[-1].unlink()  # as if the run had been killed after its first output
    (out / "final.npz").unlink()
    r = run_cli("run", *common, "--resume")
    assert r.returncode == 0, r.stderr
    assert _times(out) == [0.0, 0.05, 0.1]


def test_resume_with_a_new_output_interval(tmp_path):
    """A resume may change output.every: the outputs go on from the checkpoint's time at the new interval, none skipped
    (round(t / every) would skip 0.04 here: 0.03 / 0.02 = 1.5 rounds up)."""
    out = tmp_path / "r"
    common = ["cases/couette.toml", "--out", str(out), "--dx", "0.05", "--quiet", "--no-vtk"]
    assert run_cli("run", *common, "--t-end", "0.03", "--output-every", "0.01").returncode == 0
    r = run_cli("run", *common, "--t-end", "0.1", "--output-every", "0.02", "--resume")
    assert r.returncode == 0, r.stderr
    assert _times(out) == [0.0, 0.01, 0.02, 0.03, 0.04, 0.06, 0.08, 0.1]
    text = (out / "run.log").read_text()
    assert "with the pieces before the resume" in text  # the done line's total, which warpsph sweep reads
    assert text.count("resumed from") == 1  # the set-up warnings' replay into run.log repeats nothing
