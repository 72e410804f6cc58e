"""Every shipped case scored against its reference at a coarse resolution, with a bound taken from its row of
docs/validation.md's convergence table (the error measured there, times 1.5): a change that makes a case less accurate at
the resolution the fast suite can afford fails here. (Couette, Poiseuille and the Taylor-Green vortex have theirs in
test_couette.py, test_poiseuille.py and test_fields.py; the finer resolutions are the slow tests of test_validation.py.)"""

from pathlib import Path

import numpy as np
import pytest

from helpers import metric_series
from warpsph.case.load import load_case
from warpsph.reference.scores import HYSING_TC1, HYSING_TC2, bubble_errors, bubble_summary, drop_parameters, drop_scores, two_peaks

CASES = Path(__file__).resolve().parents[1] / "cases"
MARGIN = 1.5  # the bound: this x the error of the case's table row at the resolution run here


def test_hysing_tc1_at_dx20():
    """Hysing TC1 at 1/20 to t = 3 s against TP2D. The table's row: y_c(3) +1.06 %, v_c,max -2.35 %, c_min +6.43 %."""
    m, _ = metric_series(load_case(CASES / "bubble_hysing_tc1.toml", ["dx=1/20"]))
    e = bubble_errors(bubble_summary(m["t"], m["y_c"], m["v_c"], m["circularity"]), HYSING_TC1)
    assert abs(e["err_y_c_3"]) <= MARGIN * 0.0106 and abs(e["err_v_max"]) <= MARGIN * 0.0235, e
    assert abs(e["err_c_min"]) <= MARGIN * 0.0643, e


def test_hysing_tc2_at_dx20():
    """Hysing TC2 (density ratio 1000) at 1/20 to t = 3 s against TP2D. The table's row: y_c(3) -6.39 %, first v_c maximum
    -3.89 %."""
    m, _ = metric_series(load_case(CASES / "bubble_hysing_tc2.toml", ["dx=1/20"]))
    s = bubble_summary(m["t"], m["y_c"], m["v_c"], m["circularity"]) | two_peaks(m["t"], m["v_c"])
    e = bubble_errors(s, HYSING_TC2)
    assert abs(e["err_y_c_3"]) <= MARGIN * 0.0639 and abs(e["err_v_max1"]) <= MARGIN * 0.0389, e


def test_rayleigh_taylor_at_dx002():
    """Rayleigh-Taylor at dx = 0.02 to t* = 5: the light fluid's tip against the finest run of the table (y_tip(5) = 1.8284
    at dx = 0.005, H200). The table's row: 1.7511, 0.077 m below it."""
    m, _ = metric_series(load_case(CASES / "rayleigh_taylor.toml", ["dx=0.02"]))
    assert abs(m["y_tip"][-1] - 1.8284) <= MARGIN * 0.077, m["y_tip"][-1]
    assert np.all(np.diff(m["y_tip"][m["t"] >= 1.0]) > -0.01)  # the spike rises


def test_oscillating_drop_at_r10():
    """The oscillating drop at R/10 (the case's dx) over its two periods: the frequency against the linear viscous theory.
    The table's row: omega -0.8 % (the damping is not resolved at R/10, as its row says). Round-off moves the fit at this
    coarse resolution by half a point (-1.3 % here, where no checkpoint restarts the PPE's hierarchy), so the bound is the
    4 % the table's rows from R/15 on keep, less a point: 3 %. A CSF force 10 % off moves omega by 5 %."""
    m, sim = metric_series(load_case(CASES / "oscillating_drop.toml"))
    e = drop_scores(m["t"], m["deformation"], drop_parameters(sim.case))
    assert abs(e["err_omega"]) <= 0.03, e


def test_static_drop_at_r10():
    """The static drop at R/10 (the case as shipped) to t = 2 s: the pressure jump against Laplace's sigma / R averaged over
    the second half of the run, and the spurious currents there. The table's row: -0.58 %, 0.058 m/s."""
    m, _ = metric_series(load_case(CASES / "static_drop.toml"))
    late = m["t"] >= 1.0
    err = np.mean(m["pressure_jump"][late]) / np.mean(m["laplace_jump"][late]) - 1.0
    assert abs(err) <= MARGIN * 0.0058, err
    assert np.max(m["v_max"][late]) <= MARGIN * 0.058
