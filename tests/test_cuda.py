"""The CUDA paths (marked ``cuda``; skipped where Warp sees no GPU): a run on the device gives the CPU's run to float32
round-off, resumes bit for bit, solves its PPE on the device inside a captured graph, and runs through the command line.
The PPE solver's own device tests are in test_ppe.py (parametrised over the devices)."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import warp as wp

from helpers import resumed_and_uninterrupted
from warpsph.case.load import load_case
from warpsph.simulation import Simulation

ROOT = Path(__file__).resolve().parents[1]
CASES = ROOT / "cases"

pytestmark = [pytest.mark.cuda,
              pytest.mark.skipif(wp.get_cuda_device_count() == 0, reason="no CUDA device (Warp sees only the CPU)")]


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.abs(a - b).max() / (np.abs(a).max() or 1.0))


@pytest.mark.parametrize("case, sets", [("couette.toml", ["dx=0.05", "t_end=0.2"]),
                                        ("bubble_hysing_tc1.toml", ["dx=0.05", "t_end=0.15"]),
                                        ("bubble_hysing_tc2.toml", ["dx=0.05", "t_end=0.03"])])
def test_cuda_run_matches_the_cpu_to_round_off(case, sets):
    """The same run on the CPU and on CUDA (device PPE, CUDA graph) differs by no more than round-off grows to: within 20x
    the difference a one-ulp nudge of the CPU run's start makes (the two devices order floating-point sums differently),
    and the positions and velocities within 1e-4 of their scale (a pressure near zero, as Couette's, amplifies round-off
    relative to its own scale: 1.5e-3 on CUDA against 1.1e-3 for the nudge)."""
    c = load_case(CASES / case, sets)
    cpu, cuda = Simulation(c, "cpu"), Simulation(c, "cuda:0")
    nudged = Simulation(c, "cpu")
    x = nudged.state.x.numpy()
    nf = nudged.state.fluid_count
    x[:nf] = np.nextafter(x[:nf], np.float32(np.inf))
    nudged.state.x.assign(x)
    for sim in (cpu, cuda, nudged):
        sim.run()
    assert cuda.scheme.pressure.kind == "device-amg+graph"
    assert cpu.steps == cuda.steps
    a, b, n = cpu.fields(), cuda.fields(), nudged.fields()
    for k in ("x", "v", "p"):
        assert _rel(a[k], b[k]) <= max(20 * _rel(a[k], n[k]), 1e-6), (k, _rel(a[k], b[k]), _rel(a[k], n[k]))
    assert _rel(a["x"], b["x"]) < 1e-4 and _rel(a["v"], b["v"]) < 1e-4


def test_cuda_resume_repeats_the_run():
    """A run restored from its checkpoint on CUDA ends where the uninterrupted one does, to the device's own repeatability
    (two uninterrupted runs)."""
    case = load_case(CASES / "taylor_green.toml", ["dx=0.04", "solver.ppe_tol=1e-6"])
    a, b, _ = resumed_and_uninterrupted(case, 0.05, 0.1, device="cuda:0")
    again = Simulation(case, "cuda:0")
    again.advance_to(0.1)
    fa, fb, fc = a.fields(), b.fields(), again.fields()
    for k in ("x", "v", "p"):
        assert _rel(fa[k], fb[k]) <= max(_rel(fa[k], fc[k]), 1e-7), k


def test_cuda_step_reductions_match_the_host():
    """The per-step reduction on the device (fastest speed, smallest number density, closest pair) equals numpy's over the
    same arrays."""
    sim = Simulation(load_case(CASES / "bubble_hysing_tc1.toml", ["dx=0.05"]), "cuda:0")
    sim.advance_to(0.05)
    s = sim.scheme
    st = sim.check.read(s.state, s.params, s.theta, s.r2_closest, s.surface, s.near)
    nf = s.state.fluid_count
    v = s.state.v.numpy()[:nf].astype(np.float64)
    assert st.u_max == pytest.approx(np.sqrt((v**2).sum(axis=1).max()), rel=1e-6)
    assert st.density_min == pytest.approx(s.theta.numpy()[:nf].min() * s.params.wall_volume, rel=1e-6)
    assert st.closest_pair == pytest.approx(np.sqrt(s.r2_closest.numpy()[:nf].min()) / sim.case.dx, rel=1e-6)
    assert st.flag == 0


def test_cuda_run_through_the_command_line(tmp_path):
    """warpsph run --device cuda writes the run folder; resolved.toml names the device."""
    out = tmp_path / "run"
    r = subprocess.run([sys.executable, "-m", "warpsph", "run", "cases/couette.toml", "--out", str(out), "--dx", "0.05",
                        "--t-end", "0.1", "--device", "cuda", "--quiet", "--no-vtk"], capture_output=True, text=True, cwd=ROOT,
                       timeout=900)
    assert r.returncode == 0, r.stderr
    assert (out / "final.npz").is_file() and 'device = "cuda:0"' in (out / "resolved.toml").read_text()


def test_cuda_free_surface_on_the_device_ppe():
    """A free surface on CUDA with the device PPE (its Dirichlet rows, no gauge): the tank at rest stays at rest
    (max |v| <= 1e-3 m/s over 0.5 s) and the dam break at L/dx = 25 gives the CPU's front at T = 1 and 2 to 1 %."""
    from test_free_surface import tank

    from helpers import metric_series
    from warpsph.reference.scores import dam_break_scores

    sim = Simulation(tank(dx=0.05, t_end=0.5), "cuda:0")
    assert sim.case.solver.ppe_backend == "auto" and type(sim.scheme.pressure).__name__ == "DevicePressureSolver"
    v_max = 0.0
    while sim.t < 0.5 - 1e-12:
        dt, _ = sim.choose_dt(0.5)
        sim.advance_to(sim.t + dt)
        v_max = max(v_max, float(np.linalg.norm(sim.state.v.numpy()[: sim.state.fluid_count], axis=1).max()))
    assert v_max <= 1e-3
    c = load_case(CASES / "dam_break.toml", ["t_end=0.1725294"])
    fronts = [dam_break_scores(m["t"], m["front_x"], 0.146, 9.81) for m, _ in (metric_series(c, d) for d in ("cpu", "cuda:0"))]
    for k in ("front_T1", "front_T2"):
        assert fronts[1][k] == pytest.approx(fronts[0][k], rel=0.01), fronts


def test_cuda_step_replays_its_graphs():
    """On CUDA the stages before and after the PPE run from captured graphs (replay.py), replayed every step with their
    per-step scalars in device arrays; the run equals the profiled one, whose stages are launched one by one."""
    case = load_case(CASES / "bubble_hysing_tc1.toml", ["dx=0.05"])
    a = Simulation(case, "cuda:0")
    a.advance_to(0.05)
    assert a.scheme.before_ppe.graph is not None and a.scheme.after_ppe.graph is not None
    b = Simulation(case, "cuda:0", profile=True)
    b.advance_to(0.05)
    assert b.scheme.before_ppe.graph is None and a.steps == b.steps
    fa, fb = a.fields(), b.fields()
    for k in ("x", "v", "p"):
        assert _rel(fa[k], fb[k]) <= 1e-6, k


def test_cuda_checkpoint_keeps_the_hierarchy():
    """A checkpoint on CUDA carries the device PPE's hierarchy (no rebuild in the run that goes on), and the resumed run
    restores it: both end where they would have without the checkpoint, to the device's repeatability."""
    case = load_case(CASES / "bubble_hysing_tc1.toml", ["dx=0.05"])
    a, b, ck = resumed_and_uninterrupted(case, 0.05, 0.1, device="cuda:0")
    assert "ppe_n" in ck and len(ck["ppe_n"]) >= 2
    assert a.scheme.pressure.amg is not None and b.scheme.pressure.amg is not None
    fa, fb = a.fields(), b.fields()
    for k in ("x", "v", "p"):
        assert _rel(fa[k], fb[k]) <= 1e-6, k
