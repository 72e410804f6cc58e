"""A few steps of small cases: fields stay finite and in the box, CPU runs are bit-for-bit reproducible."""

import numpy as np

from helpers import box_case, couette_case
from warpsph.simulation import Simulation


def _run(case, device, steps=3):
    sim = Simulation(case, device)
    for _ in range(steps):
        dt, lim = sim.choose_dt(sim.t + 1.0)
        sim.advance_to(sim.t + dt)
    return sim


def test_three_steps_finite_and_in_the_box(device):
    """Three steps of a closed tank of two fluids of one density under gravity (the gravity on the particles): every field
    finite, every fluid particle inside the box, the summation density within 1 % of the rest density."""
    water = [{"name": "water", "rho0": 1.0}, {"name": "tracer", "rho0": 1.0, "fill": {"box": {"lower": [0.3, 0.3], "upper": [0.7, 0.7]}}}]
    sim = _run(box_case(gravity=[0.0, -9.81], nu=1e-2, phase=water), device)
    f = sim.fields()
    for k in ("x", "v", "p", "rho"):
        assert np.all(np.isfinite(f[k])), k
    fl = f["tag"] == 0
    assert np.all((f["x"][fl] > 0.0) & (f["x"][fl] < 1.0))
    assert np.allclose(f["rho"][fl], 1.0, rtol=0.01)


def test_cpu_runs_bitwise_identical():
    """Two CPU runs of the same case give identical arrays, bit for bit."""
    a = _run(couette_case(dx=0.05), "cpu", steps=5).fields()
    b = _run(couette_case(dx=0.05), "cpu", steps=5).fields()
    for k in a:
        assert np.array_equal(a[k], b[k]), k


def test_disorder_metric_at_the_start_of_a_one_phase_run(device):
    """The disorder metric at t = 0 (before any step has computed the number density) is finite in a one-phase scene:
    an evenly spaced box reads a spread of ~0 and a closest pair of 1 dx."""
    sim = Simulation(box_case(dx=0.05, metrics=["disorder"]), device)
    m = sim.metrics()
    assert np.isfinite(m["theta_spread"]) and m["theta_spread"] < 1e-3
    assert abs(m["min_pair_dx"] - 1.0) < 1e-5


def test_lid_driven_cavity_corner(device):
    """A lid (the top wall moving at 1 m/s) beside stationary side walls: the corner particles belong to both walls, and the
    PPE's corner condition must ask for no flow through either (walls move only tangentially). When it took the lid's
    velocity as the corner's, it demanded 1 m/s into the side wall, and at 20 across a particle left the box through
    the top-right corner at t = 0.19 s. Re = 20 here; the flow must stay below the lid's speed."""
    case = box_case(dx=0.05, t_end=0.5, nu=0.05, walls={"top": {"velocity": [1.0, 0.0]}}, metrics=["v_max", "disorder", "compressive"])
    sim = Simulation(case, device)
    sim.advance_to(0.5)
    f = sim.fields()
    v = f["v"][: sim.state.fluid_count]
    assert np.all(np.isfinite(v))
    assert np.linalg.norm(v, axis=1).max() < 1.0
    m = sim.metrics()
    assert m["min_pair_dx"] > 0.5
    assert m["div_share"] < 0.2  # an incompressible flow: little of its velocity gradient is compression
