"""A few steps of small cases: fields stay finite, mass is exact, CPU runs are bit-for-bit reproducible."""

import numpy as np

from helpers import box_case, couette_case
from warpsph.simulation import Simulation


def _run(case, device, steps=3):
    sim = Simulation(case, device)
    for _ in range(steps):
        dt, lim = sim.choose_dt(sim.t + 1.0)
        sim.advance_to(sim.t + dt)
    return sim


def test_three_steps_finite_and_mass_exact(device):
    """Three steps of a closed tank under gravity: every field finite, particle count and total mass unchanged."""
    case = box_case(gravity=[0.0, -9.81], nu=1e-2)
    sim0 = Simulation(case, device)
    m0 = sim0.state.m.numpy().astype(np.float64).sum()
    sim = _run(case, device)
    f = sim.fields()
    for k in ("x", "v", "p", "rho"):
        assert np.all(np.isfinite(f[k])), k
    assert len(f["x"]) == sim0.state.particle_count
    assert sim.state.m.numpy().astype(np.float64).sum() == m0
    fl = f["tag"] == 0
    assert np.allclose(f["rho"][fl], 1.0, rtol=0.01)


def test_cpu_runs_bitwise_identical():
    """Two CPU runs of the same case give identical arrays, bit for bit."""
    a = _run(couette_case(dx=0.05), "cpu", steps=5).fields()
    b = _run(couette_case(dx=0.05), "cpu", steps=5).fields()
    for k in a:
        assert np.array_equal(a[k], b[k]), k
