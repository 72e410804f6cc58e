"""The reference comparisons of warpsph/reference/scores.py on synthetic series whose answer is known."""

import numpy as np
import pytest

from warpsph.reference.tables import hysing_series
from warpsph.reference.scores import series_errors


@pytest.mark.parametrize("case", [1, 2])
def test_series_errors_of_the_reference_itself_and_of_known_offsets(case):
    """Sampled at its own times the reference is 0 from itself; a constant offset d gives rms d; an offset on the
    second half of the span only gives d / sqrt(2) (to the trapezoid rule's half-sample at the step)."""
    ref = hysing_series(case)
    t = ref["t"][ref["t"] <= 3.0]
    y, v, c = (np.interp(t, ref["t"], ref[k]) for k in ("y_c", "v_c", "circularity"))
    assert all(e < 1e-12 for e in series_errors(t, y, v, c, case).values())
    e = series_errors(t, y + 1e-3, v - 2e-3, c + 5e-4, case)
    assert e["rms_y_c"] == pytest.approx(1e-3, rel=1e-9)
    assert e["rms_v_c"] == pytest.approx(2e-3, rel=1e-9)
    assert e["rms_circularity"] == pytest.approx(5e-4, rel=1e-9)
    half = t > 0.5 * (t[1] + t[-1])
    e = series_errors(t, y, np.where(half, v + 2e-3, v), c, case)
    assert e["rms_v_c"] == pytest.approx(2e-3 / np.sqrt(2.0), rel=0.02)


def test_series_errors_skip_t0_missing_circularity_and_times_past_the_series():
    """t = 0 (the set-up, equal by construction) and NaN circularities are left out; output times past the series'
    end are not compared (nothing to compare with)."""
    ref = hysing_series(1)
    t = np.arange(0.0, ref["t"][-1] + 0.5, 0.05)
    y, v, c = (np.interp(t, ref["t"], ref[k]) for k in ("y_c", "v_c", "circularity"))
    v_bad = v.copy()
    v_bad[0] += 1.0  # t = 0
    v_bad[t > ref["t"][-1]] += 1.0  # past the series
    c_nan = c.copy()
    c_nan[5] = np.nan
    e = series_errors(t, y, v_bad, c_nan)
    assert e["rms_v_c"] < 1e-6
    assert e["rms_circularity"] < 1e-6


def test_a_series_that_stops_early_has_no_y_c_3():
    """A run stopped before t = 3 s has no y_c(3): NaN, not its last y_c under that name; the maximum it has reached
    is still its v_c,max, and a series that reaches t = 3 s (to float noise) has y_c(3)."""
    from warpsph.reference.scores import bubble_summary

    ref = hysing_series(1)
    t = np.arange(0.0, 2.1 + 1e-9, 0.05)
    y, v, c = (np.interp(t, ref["t"], ref[k]) for k in ("y_c", "v_c", "circularity"))
    s = bubble_summary(t, y, v, c)
    assert np.isnan(s["y_c_3"]) and s["v_max"] == pytest.approx(0.2417, rel=0.01)
    t = np.arange(61) * 0.05  # ends at 3.0000000000000004 or 2.9999999999999996, either way t = 3 s
    y, v, c = (np.interp(np.minimum(t, 3.0), ref["t"], ref[k]) for k in ("y_c", "v_c", "circularity"))
    assert bubble_summary(t, y, v, c)["y_c_3"] == pytest.approx(float(np.interp(3.0, ref["t"], ref["y_c"])), rel=1e-9)
    assert bubble_summary(t * (1 - 1e-12), y, v, c)["y_c_3"] == pytest.approx(float(np.interp(3.0, ref["t"], ref["y_c"])), rel=1e-9)
