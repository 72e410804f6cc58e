"""Free surfaces: a case whose phases leave part of the box empty (sph/free_surface.py). The tank at rest holds to the
issue's bars (max |v| <= 1e-3 m/s, the pressure within 1 % of rho g (H - y), the surface flat within dx / 2), the dam
break's front lies within 5 % of Koshizuka & Oka's MPS run of the same water-only scene at L/dx = 25 (measured:
-2.0 % at T = 1, -0.2 % at T = 2; docs/validation.md), the first sloshing mode's frequency within 2 % of linear theory at
dx = 0.02 (measured +1.8 %); the surface's particles, the PPE's Dirichlet rows, a splash's free flight and the bad
inputs."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import warp as wp

from helpers import metric_series
from warpsph.case.load import case_from_dict, load_case
from warpsph.errors import CaseError
from warpsph.metrics import evaluate
from warpsph.ppe.device import DevicePressureSolver
from warpsph.ppe.host import HostPressureSolver
from warpsph.reference.analytic import standing_wave
from warpsph.reference.scores import dam_break_scores, wave_scores
from warpsph.simulation import Simulation

ROOT = Path(__file__).resolve().parents[1]
G = 9.81


def tank(dx=0.05, **over):
    d = {"name": "tank", "dx": dx, "t_end": 1.0, "gravity": [0.0, -G], "domain": {"lower": [0.0, 0.0], "upper": [1.0, 0.8]},
         "phase": [{"name": "water", "rho0": 1000.0, "mu": 1e-3, "fill": {"box": {"lower": [0.0, 0.0], "upper": [1.0, 0.6]}}}]}
    d.update(over)
    return case_from_dict(d)


def test_start_lattice_surface_is_the_top_row():
    """On the start lattice the particles flagged are exactly the top row (div r < 1.7; the walls complete the support at
    the sides and the floor), their inward normals point down, and the supports that reach them are the rows within 3h."""
    sim = Simulation(tank(), "cpu")
    s = sim.scheme
    s.refresh()
    x = s.state.x.numpy()[: s.state.fluid_count]
    top = np.isclose(x[:, 1], x[:, 1].max())
    surf = s.surface.numpy() == 1
    assert np.array_equal(surf, top)
    g = s.inward.numpy()[surf]
    assert np.all(g[:, 1] < -0.9 * np.linalg.norm(g, axis=1))
    near = s.near.numpy() == 1
    assert np.array_equal(near, x[:, 1] > x[:, 1].max() - 3.0 * s.case.h - 1e-9)


def test_tank_at_rest():
    """Water 0.6 m deep at rest under empty space for 1 s: nothing moves (max |v| <= 1e-3 m/s: the hydrostatic split makes
    the surface's Dirichlet pressure uniform, and the PPE's solution constant), the pressure is rho g (H - y) to 1 % (the
    ambient pressure half a spacing above the top row), the surface flat within dx / 2."""
    case = tank()
    sim = Simulation(case, "cpu")
    v_max = 0.0
    while sim.t < case.t_end - 1e-12:
        dt, _ = sim.choose_dt(case.t_end)
        sim.advance_to(sim.t + dt)
        v_max = max(v_max, float(np.linalg.norm(sim.state.v.numpy()[: sim.state.fluid_count], axis=1).max()))
    assert v_max <= 1e-3
    f = sim.frame_fields()
    fl = f["tag"] == 0
    x, p = f["x"][fl], f["p"][fl]
    exact = 1000.0 * G * (0.6 - x[:, 1])
    bottom = x[:, 1] < 0.1
    assert np.all(np.abs(p[bottom] / exact[bottom] - 1.0) < 0.01)
    fs = evaluate(sim, ["free_surface"], f)
    assert fs["surface_spread"] <= 0.5 * case.dx
    assert fs["surface_particles"] == 20


def test_dirichlet_rows_make_the_ppe_nonsingular_on_both_solvers():
    """With a free surface A has no null space: the host (pyamg/LU) and the device-code solver (run on the CPU) give the
    same absolute pressure, without a gauge, and the surface particles take their Dirichlet values."""
    sim = Simulation(tank(dx=0.1), "cpu")
    s = sim.scheme
    dt, _ = sim.choose_dt(1.0)
    sim.advance_to(sim.t + dt)
    system = s.assembler.assemble(s.state, s.theta, s.v_star, s.x_old, s.surface, s.near, s.p_dirichlet, s.neighbors, s.params,
                                  s.dt, 0.0, 0.0)
    out = []
    for solver in (HostPressureSolver(system.n, 1e-10, 200, singular=False),
                   DevicePressureSolver(system.n, "cpu", 1e-10, 200, graph=False, singular=False)):
        p = wp.zeros(system.n, dtype=float, device="cpu")
        rep = solver.solve(system, s.theta, p)
        assert rep.converged
        out.append(p.numpy().astype(np.float64))
    surf = s.surface.numpy() == 1
    np.testing.assert_allclose(out[0][surf], s.p_dirichlet.numpy()[surf], rtol=1e-6)
    np.testing.assert_allclose(out[1], out[0], rtol=1e-5, atol=1e-3)
    assert out[0].mean() > 1000.0  # absolute: under the split the constant rho g H, not a zero-mean gauge


def test_dam_break_front():
    """Koshizuka & Oka's dam break at L/dx = 25 to T = 2: the front within 5 % of their MPS run of the same scene."""
    m, _ = metric_series(load_case(ROOT / "cases/dam_break.toml", ["t_end=0.1725294"]))
    assert m["front_x"][0] == pytest.approx(0.146)
    s = dam_break_scores(m["t"], m["front_x"], 0.146, G)
    assert abs(s["err_front_T1"]) < 0.05 and abs(s["err_front_T2"]) < 0.05, s


def test_standing_wave_frequency():
    """The first sloshing mode of a 1 m tank, 0.5 m deep, at dx = 0.02 over two periods: omega within 2 % of
    omega^2 = g k tanh(k H)."""
    m, _ = metric_series(load_case(ROOT / "cases/standing_wave.toml", ["t_end=2.4"]))
    s = wave_scores(m["t"], m["surface_left"], m["surface_right"], G, np.pi, 0.5, 1e-3)
    assert s["omega_theory"] == pytest.approx(standing_wave(G, np.pi, 0.5, 0.0)[0])
    assert abs(s["err_omega"]) < 0.02, s


def test_splash_flies_free():
    """A lone particle high above the water has too few neighbours for a pressure gradient: it falls at g, no pressure
    spike throws it (its pressure is the ambient one)."""
    case = tank(dx=0.05, domain={"lower": [0.0, 0.0], "upper": [1.0, 1.5]},
                phase=[{"name": "water", "rho0": 1000.0, "mu": 1e-3,
                        "fill": [{"box": {"lower": [0.0, 0.0], "upper": [1.0, 0.3]}},
                                 {"box": {"lower": [0.5, 0.95], "upper": [0.55, 1.0]}}]}])
    sim = Simulation(case, "cpu")
    x0 = sim.state.x.numpy()[: sim.state.fluid_count]
    lone = int(np.argmax(x0[:, 1]))
    t_fall = 0.1
    while sim.t < t_fall - 1e-12:
        dt, _ = sim.choose_dt(t_fall)
        sim.advance_to(sim.t + dt)
    v = sim.state.v.numpy()[lone]
    assert sim.scheme.surface.numpy()[lone] == 1
    assert v[1] == pytest.approx(-G * sim.t, rel=0.02) and abs(v[0]) < 1e-3
    # the ambient pressure, at r* of the last step: 0 less its weight over the last step's fall
    assert abs(sim.frame_fields()["p"][lone]) <= 1.01 * 1000.0 * G * abs(v[1]) * sim.last_report.dt


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "warpsph", *args], capture_output=True, text=True, cwd=ROOT, timeout=600)


def test_thin_film_stops(tmp_path):
    """A film one particle thick is all surface: the run stops at once with exit 3 and says why; its start is written."""
    case = tmp_path / "film.toml"
    case.write_text('name = "film"\ndx = 0.05\nt_end = 0.5\ngravity = [0.0, -9.81]\n'
                    'domain = { lower = [0.0, 0.0], upper = [1.0, 0.5] }\n'
                    '[[phase]]\nname = "water"\nrho0 = 1000.0\nmu = 1e-3\n'
                    'fill = { box = { lower = [0.0, 0.0], upper = [1.0, 0.05] } }\n')
    out = tmp_path / "o"
    r = run_cli("run", str(case), "--out", str(out), "--quiet")
    assert r.returncode == 3, r.stderr
    assert "on a free surface" in r.stderr and "refine dx" in r.stderr and "Traceback" not in r.stderr
    assert (out / "metrics.csv").is_file()


@pytest.mark.parametrize("over, key", [
    ({"surface_tension": {"sigma": 0.07}}, "surface_tension"),
    ({"phase": [{"name": "water", "rho0": 1000.0, "mu": 1e-3, "fill": {"box": {"lower": [0.0, 0.9], "upper": [1.0, 0.95]}}}]},
     "phase[0].fill"),
])
def test_bad_free_surface_input(over, key):
    """Surface tension on a free surface, and a phase that fills no lattice site, are refused naming the key."""
    d = {"dx": 0.05, "domain": {"lower": [0.0, 0.0], "upper": [1.0, 0.8]}, "gravity": [0.0, -G],
         "phase": [{"name": "water", "rho0": 1000.0, "mu": 1e-3, "fill": {"box": {"lower": [0.0, 0.0], "upper": [1.0, 0.6]}}}]}
    d.update(over)
    with pytest.raises(CaseError, match=key.replace("[", r"\[").replace("]", r"\]")):
        Simulation(case_from_dict(d), "cpu")
