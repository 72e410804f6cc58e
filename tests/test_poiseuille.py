"""Start-up plane Poiseuille flow (cases/poiseuille.toml; Morris, Fox & Zhu 1997) against its exact series.

The case writes the series out as its exact_velocity; the first test checks that text against the reference table
(shared/reference/README.md section 3.2, `poiseuille_startup_exact_nondim.csv`, six decimals of u / u_max). Thresholds of
the runs come from docs/validation.md section 9: L-inf |u - u_exact| / U(t_end) at t_end = 0.225 s (U: the exact field's
largest speed then) measured 0.068 % at 20 across and falling with dx; the fast test allows 0.15 %, which a viscosity
1 % off (0.72 %) fails.
"""

import csv
from pathlib import Path

import numpy as np
import pytest

from warpsph.config import load_case, velocity_expressions
from warpsph.simulation import Simulation

ROOT = Path(__file__).resolve().parents[1]
CASE = ROOT / "cases" / "poiseuille.toml"
TABLE = ROOT.parent / "shared" / "reference" / "poiseuille_startup_exact_nondim.csv"


def test_exact_field_matches_the_reference_table():
    """The case's exact_velocity (u_max = F L^2 / (8 nu) = 2.5e-5 m/s, L = 1e-3 m, tau = t) reproduces the tabulated
    u / u_max at every tabulated tau and eta to the table's rounding."""
    if not TABLE.is_file():
        pytest.skip(f"reference table not found: {TABLE}")
    case = load_case(CASE)
    ux, uy = velocity_expressions("exact_velocity", case.exact_velocity, ("x", "y", "t"))
    with open(TABLE) as f:
        rows = [r for r in csv.reader(f) if r and not r[0].startswith("#")]
    head, data = rows[0], np.array(rows[1:], dtype=float)
    eta = data[:, 0]
    checked = 0
    for k, name in enumerate(head[1:], start=1):
        if "steady" in name:
            continue
        tau = float(name.split("tau")[1].split("_")[0])
        u = ux(x=np.zeros_like(eta), y=eta * 1e-3, t=np.full_like(eta, tau)) / 2.5e-5
        assert np.abs(u - data[:, k]).max() < 1e-6, name
        assert np.all(uy(x=eta, y=eta, t=tau) == 0.0)
        checked += 1
    assert checked >= 5


def poiseuille_error(dx: float, device: str = "cpu") -> float:
    """L-inf |u - u_exact| over the exact field's largest speed at t_end."""
    case = load_case(CASE, [f"dx={dx!r}"])
    sim = Simulation(case, device)
    sim.advance_to(case.t_end)
    m = sim.metrics()
    return m["velocity_linf"] / m["exact_speed_max"]


def linf_over_umax(dx: float, *overrides: str) -> float:
    """L-inf |u - u_exact| / u_max (2.5e-5 m/s) at t_end, on the CPU."""
    case = load_case(CASE, [f"dx={dx!r}", *overrides])
    sim = Simulation(case, "cpu")
    sim.advance_to(case.t_end)
    return sim.metrics()["velocity_linf"] / 2.5e-5


def test_poiseuille_coarse(device):
    """20 particles across: L-inf / U(t_end) below 0.15 % (measured 0.068 %)."""
    assert poiseuille_error(5e-5, device) < 0.0015


def _row_gaps(sim) -> float:
    """Largest |gap - dx| / dx between neighbours in a row of the (periodic) channel."""
    f = sim.fields()
    fl = f["tag"] == 0
    x, y = f["x"][fl, 0].astype(np.float64), f["x"][fl, 1]
    dx, width = sim.case.dx, sim.case.domain.upper[0] - sim.case.domain.lower[0]
    row = np.round(y / dx - 0.5).astype(int)
    worst = 0.0
    for j in np.unique(row):
        s = np.sort(x[row == j])
        worst = max(worst, float(np.abs(np.diff(np.r_[s, s[0] + width]) - dx).max() / dx))
    return worst


@pytest.mark.parametrize("lower_x", [0.0, -2.5e-4])
def test_compensated_updates_keep_the_rows_even(lower_x):
    """solver.compensated carries the rounding errors of the position update: after 1,440 steps at 20 across (a quarter
    of the default step) the rows of the parallel flow stay evenly spaced to 4.3e-7 dx, where plain float32 updates
    had let them drift by 1.4e-5 dx (docs/validation.md section 9); the bound is 2e-6. Also with the periodic box off the
    origin, where a wrap by lower + (x - lower) would round every step."""
    case = load_case(CASE, ["dx=5e-5", "t_end=0.1125", "solver.visc=0.03125", "solver.compensated=true",
                            f"domain.lower=[{lower_x!r}, 0.0]", f"domain.upper=[{lower_x + 5e-4!r}, 1e-3]"])
    sim = Simulation(case, "cpu")
    sim.advance_to(case.t_end)
    assert _row_gaps(sim) < 2e-6


def test_compensated_resume_is_bit_exact():
    """A checkpoint carries the low parts: stopping and restoring gives the uninterrupted run's state bit for bit."""
    from warpsph.io.run import resumed_and_uninterrupted

    a, b, ck = resumed_and_uninterrupted(load_case(CASE, ["dx=5e-5", "solver.compensated=true"]), 0.01, 0.02)
    assert np.any(ck["v_lo"] != 0.0) and np.any(ck["x_lo"] != 0.0)
    fa, fb = a.fields(), b.fields()
    for k in ("x", "v", "p"):
        assert np.array_equal(fa[k], fb[k]), k


@pytest.mark.slow
def test_poiseuille_converges_early():
    """At Morris's first comparison time tau = 0.0225 the error falls at about second order over 20, 40, 80 across
    (measured L-inf / u_max 0.050, 0.015, 0.0039 %); later the lattice bias of the Laplacian sets a floor (section 9)."""
    e20, e40, e80 = (linf_over_umax(dx, "t_end=0.0225") for dx in (5e-5, 2.5e-5, 1.25e-5))
    assert e20 > 2.5 * e40 > 2.5 * 2.5 * e80
    assert e40 < 2.5e-4


def test_laplacian_normaliser_on_the_lattice():
    """solver.laplacian_correction: on the start lattice, away from the walls, c_a = 4 / L_a(|x - x_a|^2) equals
    Theta dx^2 / (S / 2) with S the plain lattice sum of benchmarks/lattice_laplacian.py (S / 2 = 1 + 7.27e-4 at h = dx),
    so the corrected operator's viscosity is nu / (Theta dx^2) = nu (1 - 6.3e-5) instead of nu (1 + 6.0e-4)."""
    import importlib.util

    import warp as wp

    from warpsph.viscosity import laplacian_normaliser

    spec = importlib.util.spec_from_file_location("lattice_laplacian", ROOT / "benchmarks" / "lattice_laplacian.py")
    ll = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(ll)
    s_half, theta_dx2, _ = (1.0 + v for v in ll.lattice_bias(1.0, 1e-4))
    sim = Simulation(load_case(CASE, ["dx=5e-5", "solver.laplacian_correction=true"]), "cpu")
    sim.refresh_diagnostics()  # neighbours and Theta at the start
    s, nl = sim.state, sim.neighbors
    wp.launch(laplacian_normaliser, dim=s.fluid_count, inputs=[s.x, sim.theta, s.tag, nl.start, nl.nbr, sim.params],
              outputs=[sim.lap_c], device=sim.device)
    c = sim.lap_c.numpy()
    y = s.x.numpy()[: s.fluid_count, 1]
    inner = (y > 3.5 * 5e-5) & (y < 1e-3 - 3.5 * 5e-5)  # full support of fluid
    assert np.allclose(c[inner], theta_dx2 / s_half, rtol=2e-6, atol=0.0)
    assert abs(theta_dx2 / s_half - 1.0 - (-6.64e-4)) < 1e-5
    assert np.all(np.isfinite(c)) and np.all(np.abs(c - 1.0) < 0.05)  # beside the walls too


@pytest.mark.slow
def test_corrected_laplacian_converges_at_tau_0225():
    """With solver.laplacian_correction the floor goes: L-inf / u_max at tau = 0.225 falls over 20, 40, 80 across
    (measured 0.073, 0.020, 0.0083 %, against 0.060, 0.030, 0.039 % with the plain sum; docs/validation.md section 9)."""
    e20, e40, e80 = (linf_over_umax(dx, "solver.laplacian_correction=true") for dx in (5e-5, 2.5e-5, 1.25e-5))
    assert e20 > e40 > e80
    assert e80 < 1.5e-4
