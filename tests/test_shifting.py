"""Particle shifting (Xu et al. 2009, seed's shifting): it orders a disordered box, scales with C U_max dt, and is zero
on a perfect lattice."""

import numpy as np
import pytest

from helpers import box_case
from warpsph.simulation import Simulation

DX = 0.05
PERIODIC = {"lower": [0.0, 0.0], "upper": [1.0, 1.0], "periodic": [True, True]}


def _shift(sim, u_max=1.0, dt=0.01):
    """The shift of every fluid particle at the present positions (positions left as they are)."""
    s = sim.scheme
    nf = s.state.fluid_count
    x0 = s.state.x.numpy().copy()
    v0 = s.state.v.numpy().copy()
    s.refresh()
    s.set_shift(u_max, dt)
    s.shift()
    dr = s.shifting.dr.numpy()[:nf].astype(float)
    s.state.x.assign(x0)
    s.state.v.assign(v0)
    return dr


def _disordered_box(device, amplitude=0.2, h_factor=1.0, **shift):
    sim = Simulation(box_case(dx=DX, domain=PERIODIC, shifting=shift, solver={"h_factor": h_factor}), device)
    nf = sim.state.fluid_count
    x = sim.state.x.numpy()
    x[:nf] += np.random.default_rng(3).uniform(-amplitude, amplitude, (nf, 2)) * DX
    sim.state.x.assign(x)
    return sim


def test_no_shift_on_the_lattice(device):
    """On the perfect periodic lattice every particle's neighbourhood is symmetric: the shift is zero to round-off. (At
    h = 1.3 dx no lattice neighbour sits at the support's edge 3h, where Xu's sum stops hard and round-off decides
    whether a neighbour counts.)"""
    dr = _shift(_disordered_box(device, amplitude=0.0, h_factor=1.3))
    assert np.abs(dr).max() < 1e-6 * DX


def test_shift_scales_with_its_coefficient_and_speed(device):
    """dr = C U_max dt R_i: doubling C or U_max doubles the shift of the same arrangement."""
    base = _shift(_disordered_box(device))
    assert np.abs(base).max() > 1e-3 * DX
    np.testing.assert_allclose(_shift(_disordered_box(device, coefficient=0.08)), 2 * base, rtol=1e-5, atol=1e-9)
    np.testing.assert_allclose(_shift(_disordered_box(device), u_max=2.0), 2 * base, rtol=1e-5, atol=1e-9)


def test_shifting_orders_a_disordered_box(device):
    """Shifting alone (no flow solve) makes a disordered periodic box more even: the spread of the number density falls
    by half within 40 shifts and the closest pair moves apart (measured: spread 5.8 % -> 0.53 %)."""
    sim = _disordered_box(device)
    s = sim.scheme
    nf = s.state.fluid_count

    def spread_and_closest():
        s.refresh()
        th = s.theta.numpy()[:nf].astype(float)
        return th.std() / th.mean(), np.sqrt(s.r2_closest.numpy()[:nf].min()) / DX

    s0, c0 = spread_and_closest()
    for _ in range(40):
        s.refresh()
        s.set_shift(1.0, 0.01)
        s.shift()
    s1, c1 = spread_and_closest()
    assert s1 < 0.5 * s0
    assert c1 > c0


@pytest.mark.parametrize("key", ["form", "interface_factor"])
def test_a_retired_shifting_key_is_refused(key):
    from warpsph.errors import CaseError

    with pytest.raises(CaseError, match=f"shifting.{key}: this key was retired"):
        box_case(shifting={key: "xu" if key == "form" else 1.0})
