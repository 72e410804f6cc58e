"""Slow physics validations (`make validate`): the benchmark cases against their references at the resolutions of
docs/validation.md's tables (TC1 at 1/40 and 1/80, the dam break at L/50 and L/100, the rest at one dx each).

Bounds are the acceptance bounds of docs/validation.md (set for dx = 1/80) or come from its convergence tables. TC1 runs
at 1/40 and 1/80 with its case's h = 1.3 dx, so that the errors must also fall; TC2 runs at 1/40, where the case (h = dx)
meets them (y_c(3) -0.33 %, first v_c maximum +0.01 %). A change of formulation that moves a headline quantity past them
fails here.
"""

from pathlib import Path

import pytest

from warpsph.case.load import load_case
from warpsph.reference.scores import HYSING_TC1, HYSING_TC2, bubble_errors, bubble_summary, two_peaks
from helpers import metric_series

CASES = Path(__file__).resolve().parents[1] / "cases"


def _series(case_file, overrides=()):
    return metric_series(load_case(CASES / case_file, list(overrides)))


@pytest.mark.slow
def test_hysing_tc1_errors_fall_from_dx40_to_dx80():
    """TC1 as the case stands (h = 1.3 dx) at 1/40 and 1/80. Measured (docs/validation.md, Hysing TC1): y_c(3) +0.47 /
    +0.08 %, v_c,max -1.30 / -0.65 %, c_min +2.52 / +0.67 %. Bounds: the acceptance bounds at 1/80; each error at 1/80 at
    most 3/4 of its 1/40 value in size (first order halves it; measured 0.16, 0.50, 0.27) and of the same sign, so that it
    approaches TP2D's value rather than crossing it. At h = dx the signs changed, which is how the errors there stopped
    falling at 1/160; 1/160 itself is too slow to run here. 16 minutes of CPU."""
    e = {}
    for dx in ("1/40", "1/80"):
        m, _ = _series("bubble_hysing_tc1.toml", [f"dx={dx}"])
        e[dx] = bubble_errors(bubble_summary(m["t"], m["y_c"], m["v_c"], m["circularity"]), HYSING_TC1)
    e80 = e["1/80"]
    assert abs(e80["err_y_c_3"]) <= 0.01 and abs(e80["err_v_max"]) <= 0.03 and abs(e80["err_c_min"]) <= 0.02, e
    for key in ("err_y_c_3", "err_v_max", "err_c_min"):
        assert abs(e80[key]) <= 0.75 * abs(e["1/40"][key]) and e80[key] * e["1/40"][key] > 0, (key, e)


@pytest.mark.slow
def test_hysing_tc2_dx40_density_ratio_1000():
    """TC2 at 1/40 within the acceptance bounds set for 1/80: y_c(3) within 1 %, the first v_c maximum within 3 %."""
    m, _ = _series("bubble_hysing_tc2.toml")
    s = bubble_summary(m["t"], m["y_c"], m["v_c"], m["circularity"]) | two_peaks(m["t"], m["v_c"])
    e = bubble_errors(s, HYSING_TC2)
    assert abs(e["err_y_c_3"]) <= 0.01 and abs(e["err_v_max1"]) <= 0.03, e


@pytest.mark.slow
def test_oscillating_drop_against_viscous_theory_dx_r25():
    """The n = 2 capillary mode of a 2D drop at R / dx = 25 against the linear viscous theory (reference.analytic's
    released drop, fitted like the run). Measured (docs/validation.md, the oscillating drop): from R/19 on omega within
    4 % and gamma within 20 % of the theory, R/20 an outlier of the lattice start; the damping scatters by tens of per cent
    between starts moved by round-off. Bounds from that table: |omega error| <= 5 % and |gamma error| <= 25 %; a drop without
    the viscous term stays undamped (-100 %). About 25 minutes of CPU."""
    from warpsph.reference.scores import drop_parameters, drop_scores

    m, sim = _series("oscillating_drop.toml", ["dx=0.2/25"])
    e = drop_scores(m["t"], m["deformation"], drop_parameters(sim.case))
    assert abs(e["err_omega"]) <= 0.05 and abs(e["err_gamma"]) <= 0.25, e


@pytest.mark.slow
def test_taylor_green_100_across():
    """The Taylor-Green vortex at Re = 100, 100 across (dx = 0.01) to t = 2 s. Measured (docs/validation.md, Taylor-Green):
    L1 / U 0.15 % at t = 2 s and 0.22 % at worst over the outputs (1.73 % at worst at 50 across, 4.3 % at 25), the kinetic
    energy's decay rate +0.02 % (+0.87 % at 50 across). Bounds: L1 <= 0.5 % at every output and the decay rate within
    0.5 %: a change that costs a halving of dx (the errors grow 3-8x) fails both."""
    from warpsph.reference.scores import decay_scores

    m, _ = _series("taylor_green.toml", ["dx=0.01"])
    e = decay_scores(m)
    assert e["l1_max"] <= 0.005 and abs(e["decay_err"]) <= 0.005, e


@pytest.mark.slow
def test_dam_break_converges_at_l50_and_l100():
    """The dam break (water alone) at L/50 and L/100 to T = 3: the fronts at T = 1, 2, 3 within 1 % of each other and
    within 5 % of Koshizuka & Oka's MPS run (the free-surface issue's acceptance). Measured (docs/validation.md): L/50
    -1.03 / -0.10 / +0.23 %, L/100 -0.51 / +0.71 / +0.09 %; the two 0.53 / 0.81 / 0.14 % apart. About 6 minutes."""
    from warpsph.reference.scores import dam_break_scores

    fronts = []
    for dx in ("0.00292", "0.00146"):
        m, _ = _series("dam_break.toml", [f"dx={dx}", "t_end=0.2587941"])
        s = dam_break_scores(m["t"], m["front_x"], 0.146, 9.81)
        assert all(abs(s[f"err_front_T{k}"]) < 0.05 for k in (1, 2, 3)), s
        fronts.append(s)
    for k in (1, 2, 3):
        assert fronts[1][f"front_T{k}"] == pytest.approx(fronts[0][f"front_T{k}"], rel=0.01), fronts


@pytest.mark.slow
def test_standing_wave_frequency_dx001():
    """The first sloshing mode at dx = 0.01 over three periods: omega within 2 % of linear theory (measured +0.16 %)."""
    import numpy as np

    from warpsph.reference.scores import wave_scores

    m, _ = _series("standing_wave.toml", ["dx=0.01"])
    s = wave_scores(m["t"], m["surface_left"], m["surface_right"], 9.81, np.pi, 0.5, 1e-3)
    assert abs(s["err_omega"]) < 0.02, s
