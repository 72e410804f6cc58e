"""Start-up plane Poiseuille flow (cases/poiseuille.toml; Morris, Fox & Zhu 1997) against its exact series.

The case writes the series out as its exact_velocity; the first test checks that text against the reference table
(shared/reference/README.md section 3.2, `poiseuille_startup_exact_nondim.csv`, six decimals of u / u_max). Thresholds of
the runs come from docs/validation.md's table: L-inf |u - u_exact| / U(t_end) at t_end = 0.225 s (U: the exact field's
largest speed then) measured 0.068 % at 20 across; the fast test allows 0.15 %, which a viscosity 1 % off (0.72 %) fails.
"""

import csv
from pathlib import Path

import numpy as np
import pytest

from warpsph.case.load import load_case
from warpsph.case.checks import velocity_expressions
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


@pytest.mark.slow
def test_poiseuille_converges_early():
    """At Morris's first comparison time tau = 0.0225 the error falls at about second order over 20, 40, 80 across
    (measured L-inf / u_max 0.050, 0.015, 0.0039 %); later the lattice bias of the Laplacian sets a floor (docs/validation.md)."""
    e20, e40, e80 = (linf_over_umax(dx, "t_end=0.0225") for dx in (5e-5, 2.5e-5, 1.25e-5))
    assert e20 > 2.5 * e40 > 2.5 * 2.5 * e80
    assert e40 < 2.5e-4
