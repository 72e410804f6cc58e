"""Regression tests for the limits of docs/limits.md and the cures in the scheme (each cheap; the studies behind them are
longer runs)."""

import logging
from pathlib import Path

import numpy as np
import pytest

from warpsph.case.load import load_case
from warpsph.errors import SimulationError
from warpsph.health import VOID_WARN
from warpsph.metrics import closest_pair
from warpsph.simulation import Simulation
from warpsph.sph.timestep import effective_nu_max

CASES = Path(__file__).resolve().parents[1] / "cases"
G = 0.98  # Hysing's gravity [m/s^2]


def test_density_ratio_1000_transpose_stress_pair_density():
    """Hysing TC2 (rho 1000/1) from rest: no particle may outrun a massless bubble's added-mass bound 2 g t (a bubble in an
    inviscid liquid accelerates at most at 2 g). The transpose viscous stress divided by the gas particle's own density
    (1/rho_a) made gas particles beside the liquid feel mu_liquid / rho_gas = 10 m^2/s, broke the bound several times over
    and blew the run up at t = 0.07-0.1 s at dx = 1/40; with the pair density 2/(rho_a + rho_b) they stay inside it."""
    t = 0.1
    sim = Simulation(load_case(CASES / "bubble_hysing_tc2.toml", ["dx=0.05", f"t_end={t}"]), "cpu")
    sim.advance_to(t)
    v = sim.fields()["v"][: sim.state.fluid_count]
    assert np.all(np.isfinite(v))
    assert float(np.linalg.norm(v, axis=1).max()) < 2.0 * G * t


def test_viscous_limit_counts_interface_pairs():
    """The viscous dt limit uses the largest mu_ab / rho_a over phase pairs, not only each phase's mu / rho."""
    def nu_max(case):
        return effective_nu_max([ph.rho0 for ph in case.phases], [case.phase_mu(ph) for ph in case.phases])

    assert nu_max(load_case(CASES / "bubble_hysing_tc2.toml")) == pytest.approx(2 * 10 * 0.1 / 10.1 / 1.0)  # 0.198 > 0.1
    assert nu_max(load_case(CASES / "couette.toml")) == pytest.approx(0.0321)


def _rt_closest_pair(shifting: bool, t: float = 1.5) -> float:
    case = load_case(CASES / "rayleigh_taylor.toml", ["dx=0.05", f"t_end={t}", f"shifting.enabled={str(shifting).lower()}"])
    sim = Simulation(case, "cpu")
    sim.advance_to(t)
    return closest_pair(sim.state.x.numpy()[: sim.state.fluid_count]) / sim.case.dx


def test_shifting_keeps_rayleigh_taylor_ordered(caplog):
    """Without shifting the projection clusters particles (RT at dx = 0.01: closest pair 0.17 dx at t* = 2,
    time-step collapse at t* = 4.87); with Xu's shifting the closest pair stays above half a spacing.
    The clustering is reported as a warning long before the run fails."""
    with caplog.at_level(logging.WARNING, logger="warpsph"):
        assert _rt_closest_pair(False) < 0.25
    assert any("particles are clustering" in r.message for r in caplog.records)
    assert _rt_closest_pair(True) > 0.5


def _ring_void(squeeze: float):
    """TC1 at dx = 0.05 with the particles of the disc r < 0.3 m around (0.5, 1) squeezed toward its centre by the factor
    given, all but one, which is left alone in the middle of the emptied ring."""
    sim = Simulation(load_case(CASES / "bubble_hysing_tc1.toml", ["dx=0.05"]), "cpu")
    nf = sim.state.fluid_count
    x = sim.state.x.numpy()
    c = np.array([0.5, 1.0], np.float32)
    d = x[:nf] - c
    inside = np.flatnonzero(np.linalg.norm(d, axis=1) < 0.3)
    x[inside] = c + d[inside] / squeeze
    x[inside[0]] = c + np.array([0.2, 0.0], np.float32)  # the lone particle
    sim.state.x.assign(x)
    sim.scheme.refresh()
    return sim


def _density_min(sim) -> float:
    s = sim.scheme
    return float(s.theta.numpy()[: s.state.fluid_count].min() * s.params.wall_volume)


def test_a_void_warns_then_stops(caplog):
    """An opening void is reported (smallest number density / lattice's below 0.65, where the validation runs stay at 0.73
    or above) and stops the run with a one-line diagnostic below 0.4; the start lattice reads above 0.95."""
    opening = _ring_void(1.6)  # squeezed a little: the ring's rim at 0.60
    with caplog.at_level(logging.WARNING, logger="warpsph"):
        opening.health.check_voids(opening, _density_min(opening))
    assert _density_min(opening) < VOID_WARN
    assert any("a void is opening near x = " in r.message for r in caplog.records)
    deep = _ring_void(3.0)  # the lone particle in an emptied ring: 0.26
    with pytest.raises(SimulationError, match="a void has opened near x = \\(0.7"):
        deep.health.check_voids(deep, _density_min(deep))
    lattice = Simulation(load_case(CASES / "bubble_hysing_tc1.toml", ["dx=0.05"]), "cpu")
    lattice.scheme.refresh()
    assert _density_min(lattice) > 0.95


@pytest.mark.parametrize("h_factor, visc, max_steps", [(1.0, 0.5, 61), (1.3, 0.433, 41)])
def test_bubble_survives_steps_at_twice_the_capillary_bound(h_factor, visc, max_steps):
    """Hysing TC1 at dx = 1/40 with cfl 1 and capillary 3, the step set by the viscous bound at about 2.2-2.3x Brackbill's
    capillary bound sqrt(rho_mean h^3 / (2 pi sigma)), 10x the default step (docs/limits.md). At h = dx the viscous
    coefficient at its cap (0.5) gives dt = 0.0167 s; at the case's h = 1.3 dx both bounds grow (h^2, h^1.5), and
    visc = 0.433 gives dt = 0.025 s, about 2.3x (the cap, 0.5, would give 2.6x: a particle then leaves through the side
    wall at t = 0.97 s). The run stays ordered and without voids and rises as the reference does to within the time-step
    error measured there (y_c(1) +1.9 % against MooNMD at h = dx, +0.2 % with the default steps; +0.21 % at 1.3 dx)."""
    from warpsph.reference.tables import hysing_series

    case = load_case(CASES / "bubble_hysing_tc1.toml", ["dx=1/40", "t_end=1", f"solver.visc={visc}", "solver.cfl=1",
                                                        "solver.capillary=3", f"solver.h_factor={h_factor}"])
    sim = Simulation(case, "cpu")
    sim.advance_to(1.0)
    assert sim.steps <= max_steps  # every step at the viscous bound
    f = sim.fields()
    assert all(np.all(np.isfinite(f[k])) for k in ("x", "v", "p"))
    sim.scheme.refresh()
    assert _density_min(sim) > 0.65 and closest_pair(f["x"][: sim.state.fluid_count]) / sim.case.dx > 0.5
    ref = hysing_series(1)
    y_ref = float(np.interp(1.0, ref["t"], ref["y_c"]))
    assert abs(sim.metrics()["y_c"] / y_ref - 1) < 0.03


def test_static_bubble_mid_box_stays_put(tmp_path):
    """Without gravity a bubble at the box's centre (the geometry up-down symmetric) must not move: at dx = 1/40
    and 1/80 its y_c stayed within 2e-5 m over 0.5 s with the density-invariance term off, 1.8e-8 m here (dx = 0.05,
    0.3 s) with the default alpha = 0.01; at Hysing's (0.5, 0.5), 0.25 m above the floor, the same run moves 3.1e-4 m
    and would fail (docs/limits.md; the next test bounds that drift at dx = 1/40)."""
    text = (CASES / "bubble_hysing_tc1.toml").read_text().replace("center = [0.5, 0.5]", "center = [0.5, 1.0]")
    (tmp_path / "mid.toml").write_text(text)
    case = load_case(tmp_path / "mid.toml", ["dx=0.05", "t_end=0.3", "gravity=[0.0, 0.0]"])
    sim = Simulation(case, "cpu")
    sim.advance_to(0.3)
    m = sim.metrics()
    assert abs(m["y_c"] - 1.0) < 1e-4 and abs(m["v_c"]) < 1e-3


def test_static_bubble_near_the_floor_does_not_drift():
    """Without gravity Hysing's bubble, 0.25 m above the floor, must stay at rest. With the PPE's density-invariance
    term off (solver.density_relaxation = 0, the seed's divergence-only PPE) it drifts away from the floor, 7.4 mm
    by t = 1 s at dx = 1/40 and still growing; with the default alpha for a scene with surface tension, 0.01, it stays within
    1.45 mm over 3 s (docs/limits.md). The bound sits between the two. ~10 s of CPU."""
    case = load_case(CASES / "bubble_hysing_tc1.toml", ["dx=0.025", "t_end=1.0", "gravity=[0.0, 0.0]"])
    assert case.solver.density_relaxation > 0
    sim = Simulation(case, "cpu")
    sim.advance_to(1.0)
    assert abs(sim.metrics()["y_c"] - 0.5) < 3e-3


def _taylor_green(jitter: float, t: float = 0.25):
    """The Taylor-Green vortex at 50 across (dx = 0.02, default step 0.005 s): the velocity error L1 / U(t) at t (the
    clustering and void checks run every step, in advance_to)."""
    case = load_case(CASES / "taylor_green.toml", [f"jitter={jitter}", f"t_end={t}"])
    sim = Simulation(case, "cpu")
    sim.advance_to(t)
    m = sim.metrics()
    return m["velocity_l1"] / m["exact_speed_max"]


def test_taylor_green_lattice_start_clusters_loudly(caplog):
    """From the perfect lattice the vortices' hyperbolic points squeeze lattice rows together at a uniform strain, which
    Xu's shift does not see (its sum vanishes on any evenly strained lattice); at the default step a pair of particles met
    at t = 0.2 s (closest pair 0.003 dx at the output) and, checked at output times only, the run went on with a velocity
    error of 29 % of U, above 10 % to t = 2 s. Checked every step, the number density there falls below 0.4 (0.327 at step
    41) and the run stops, after the clustering warning (step 39). Started 5 % of dx off the lattice (the case's jitter) the
    run has no warning and an error of 0.6 % at t = 0.25 s."""
    import logging

    with caplog.at_level(logging.WARNING, logger="warpsph"):
        with pytest.raises(SimulationError, match="a void has opened"):
            _taylor_green(0.0)
    assert any("particles are clustering" in r.message for r in caplog.records)
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger="warpsph"):
        e_jitter = _taylor_green(0.05)
    assert not any("clustering" in r.message or "void" in r.message for r in caplog.records)
    assert e_jitter < 0.02


def _tank(layers=False, t_end=1.25):
    """A closed 1.6 x 0.9 m tank of water at rest (nu = 1e-3, g = 9.81, dx = 0.025); with ``layers`` the water lies
    under 0.6 m of a lighter fluid (rho 800)."""
    from helpers import box_case

    phases = [{"name": "water", "rho0": 1000.0, "fill": "remaining"}]
    if layers:
        phases = [{"name": "light", "rho0": 800.0, "fill": "remaining"},
                  {"name": "water", "rho0": 1000.0, "fill": {"box": {"lower": [0.0, 0.0], "upper": [1.6, 0.3]}}}]
    return box_case(dx=0.025, t_end=t_end, nu=1e-3, gravity=[0.0, -9.81], domain={"lower": [0.0, 0.0], "upper": [1.6, 0.9]},
                    phase=phases, metrics=["v_max", "compressive"], output={"every": 0.05})


def test_tank_at_rest_stays_at_rest(caplog):
    """docs/limits.md. With the gravity on the particles (the seed's form) the approximate projection leaves a residue that
    a compressive mode of whole rows feeds on: the tank's largest speed grew from 4e-4 m/s at 0.25 s to 0.23 m/s at 1.5 s
    and voids opened by 2 s. One fluid takes the hydrostatic split: the PPE carries only the dynamic pressure, the tank
    stays at rest to the last bit (its solved pressure is zero), and the pressure written out has the hydrostatic part
    added back (rho g (H - y) to 1e-5)."""
    caplog.set_level(logging.WARNING, logger="warpsph")
    split = Simulation(_tank(), "cpu")
    assert split.scheme.hydrostatic[0] == 1000.0
    split.run()
    f = split.fields()
    fl = f["tag"] == 0
    assert np.abs(f["v"][fl]).max() == 0.0 and np.abs(split.state.p.numpy()).max() == 0.0
    assert not any("mostly compression" in r.message for r in caplog.records)
    fit = np.linalg.lstsq(np.c_[f["x"][fl], np.ones(fl.sum())], f["p"][fl], rcond=None)[0]
    assert abs(fit[1] / (-1000.0 * 9.81) - 1.0) < 1e-5 and abs(fit[0]) < 1e-3


def test_stable_layers_warn_of_compression(caplog):
    """docs/limits.md, a limit: two layers at rest, water under a lighter fluid (rho 800), grow the same mode
    from the interface (the pair-mean density cannot balance the hydrostatic pressure for pairs the interface does not
    bisect: 0.5-0.7 % of g dt after the first step in the rows beside it). The run must say so before it has moved far:
    the warning comes by t = 0.5 s, while the largest speed is still below 0.05 m/s."""
    import logging

    caplog.set_level(logging.WARNING, logger="warpsph")
    sim = Simulation(_tank(layers=True, t_end=0.5), "cpu")
    sim.run()
    assert any("mostly compression" in r.message for r in caplog.records)
    assert sim.metrics()["v_max"] < 0.05


def test_low_ohnesorge_warns_at_the_start(caplog):
    """docs/limits.md: with surface tension and little viscosity the CSF's spurious currents grow. A scene
    whose Ohnesorge number mu / sqrt(rho sigma L) is below 3e-3 (TC1's bubble with both viscosities / 100: 6.4e-4) is
    warned of when it is set up; TC1 itself (0.064) is not."""
    import logging

    caplog.set_level(logging.WARNING, logger="warpsph")
    Simulation(load_case(CASES / "bubble_hysing_tc1.toml", ["dx=0.05"]), "cpu")
    assert not any("Ohnesorge" in r.message for r in caplog.records)
    Simulation(load_case(CASES / "bubble_hysing_tc1.toml", ["dx=0.05", "phase.liquid.mu=0.1", "phase.bubble.mu=0.01"]), "cpu")
    assert any("Ohnesorge number mu / sqrt(rho sigma L) is 0.00064" in r.message for r in caplog.records)


DAM = """
name = "dam"
dx = 0.04
t_end = 0.8
gravity = [0.0, -9.81]
domain = { lower = [-1.0, 2.0], upper = [1.0, 3.0] }
output = { every = 0.1, vtk = false }
[[phase]]
name = "light"
rho0 = 100.0
mu = 0.05
fill = "remaining"
[[phase]]
name = "water"
rho0 = 1000.0
mu = 0.5
fill = { box = { lower = [-1.0, 2.0], upper = [-0.4, 2.6] } }
"""


@pytest.mark.parametrize("alpha, warns", [(0.0, True), (0.1, False)])
def test_phase_volume_drift_warns(tmp_path, caplog, alpha, warns):
    """A two-fluid dam break in a closed box without the density-invariance term: the water's particles spread apart (its
    volume sum m / rho +4.0 % at t = 0.7 s, +5.0 % at 0.8 s; docs/limits.md) and the run says so, naming
    solver.density_relaxation; with alpha = 0.1 the water keeps its volume to 0.4 % and no warning comes."""
    path = tmp_path / "dam.toml"
    path.write_text(DAM)
    sim = Simulation(load_case(path, [f"solver.density_relaxation={alpha}"]), "cpu")
    with caplog.at_level(logging.WARNING, logger="warpsph"):
        sim.run()
    said = [r.message for r in caplog.records if "its rest volume" in r.message]
    assert bool(said) == warns, said
    if warns:
        assert "phase water" in said[0] and "above its rest volume" in said[0] and "solver.density_relaxation" in said[0]
    change = sim.health.phase_volume_change(sim)[1]
    assert (change > 0.03) == warns, change
