"""Start-up Couette flow against the exact series (shared/reference/README.md Section 3).

Thresholds come from the convergence study in docs/validation.md (measured L-inf / V at t = 1.14 s:
0.19 % at 20 across, 0.049 % at 40, second order): the fast test allows 1.5x the 20-across value;
the slow ones check the acceptance bound (<= 0.5 % at 40 across) and that the error falls with dx.
"""

import pytest

from helpers import couette_case
from warpsph.simulation import Simulation


def couette_error(dx, device="cpu"):
    sim = Simulation(couette_case(dx=dx), device)
    sim.advance_to(1.14)
    return sim.metrics()["couette_linf"]


def test_couette_coarse(device):
    """20 particles across: L-inf |u_x - U| / V at t = 1.14 s below 0.3 %."""
    assert couette_error(0.05, device) < 0.003


@pytest.mark.slow
def test_couette_converges():
    """40 across meets the 0.5 % acceptance bound and the error falls over 20, 40, 80 across."""
    e20, e40, e80 = (couette_error(dx) for dx in (0.05, 0.025, 0.0125))
    assert e40 <= 0.005
    assert e20 > e40 > e80
