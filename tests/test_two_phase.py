"""Two-phase pieces: CSF curvature of a circle, a flat interface, shifting, and a short rising bubble."""

from pathlib import Path

import numpy as np
import pytest

from helpers import box_case

from warpsph.simulation import Simulation


def _two_phase(fill, sigma=1.0, dx=0.01, **over):
    return box_case(
        dx=dx, nu=None, surface_tension={"sigma": sigma},
        phase=[{"name": "heavy", "rho0": 1000.0, "mu": 1.0, "fill": "remaining"},
               {"name": "light", "rho0": 100.0, "mu": 0.1, "fill": fill}], **over)


def _interface(sim):
    """The CSF stage at the current positions: (curvature, acceleration, reliable normal) of the fluid particles."""
    s = sim.scheme
    s.refresh()
    s.surface_tension()
    nf = s.state.fluid_count
    return (s.csf.curvature.numpy()[:nf].astype(float), s.accel.numpy()[:nf].astype(float),
            np.linalg.norm(s.csf.unit.numpy()[:nf], axis=1) > 0)


def test_circle_curvature(device):
    """A circle of radius R = 0.2 resolved by R/dx = 20: reliable-normal curvature averages -1/R within 3 %.

    Measured: -4.93 at R/dx = 20 (1.4 % low); the scatter is the lattice staircase.
    """
    R = 0.2
    sim = Simulation(_two_phase({"circle": {"center": [0.5, 0.5], "radius": R}}), device)
    kappa, acc, rel = _interface(sim)
    assert rel.sum() > 50
    assert abs(np.mean(kappa[rel]) * R + 1.0) < 0.03
    # the force points into the light circle and sums to ~zero
    m = sim.state.m.numpy()[: sim.state.fluid_count].astype(float)
    net = np.abs((m[:, None] * acc).sum(0)).max()
    assert net < 1e-3 * np.abs(m[:, None] * acc).sum()


def test_flat_interface_no_force(device):
    """A flat horizontal interface (periodic in x, so no contact line) has zero curvature and no force."""
    sim = Simulation(_two_phase({"box": {"lower": [0.0, 0.0], "upper": [1.0, 0.5]}},
                                domain={"lower": [0.0, 0.0], "upper": [1.0, 1.0], "periodic": [True, False]}), device)
    kappa, acc, rel = _interface(sim)
    assert rel.sum() > 50
    assert np.abs(kappa).max() < 1e-3
    assert np.abs(acc).max() < 1e-3 * 1.0 / 0.01  # sigma / dx scale


def test_no_csf_without_sigma(device):
    """With sigma = 0 (or no [surface_tension]) the CSF kernels do not run: the extra acceleration stays 0."""
    sim = Simulation(_two_phase({"circle": {"center": [0.5, 0.5], "radius": 0.2}}, sigma=0.0, dx=0.02), device)
    sim.advance_to(0.002)
    assert np.all(sim.scheme.accel.numpy() == 0.0)
    assert sim.scheme.csf is None
    one = Simulation(box_case(dx=0.05), device)
    assert one.scheme.colour is None and one.scheme.csf is None


def test_shifting_keeps_the_interface(device):
    """Shifting moves the interface particles of a disordered two-phase box by less than 0.05 dx normal to the interface
    in a step (the shift is bounded by C U_max dt |R_i|)."""
    sim = Simulation(_two_phase({"box": {"lower": [0.0, 0.0], "upper": [1.0, 0.5]}}, dx=0.02, gravity=[0.0, -1.0]), device)
    rng = np.random.default_rng(0)
    nf = sim.state.fluid_count
    x = sim.state.x.numpy()
    x[:nf] += rng.uniform(-0.15, 0.15, (nf, 2)) * 0.02
    sim.state.x.assign(x)
    sim.u_max = 0.1
    sim.advance_to(0.005)
    _, _, rel = _interface(sim)
    x0 = sim.state.x.numpy()[:nf].copy()
    sim.scheme.set_shift(sim.u_max, 0.005)
    sim.scheme.shift()
    dr = sim.state.x.numpy()[:nf] - x0
    assert rel.sum() > 50 and np.abs(dr).max() > 0.0
    assert np.abs(dr[rel, 1]).max() < 0.05 * 0.02


def test_short_bubble_rises(device):
    """A coarse Hysing-TC1-like bubble stays finite and rises for 0.1 s."""
    from warpsph.case.load import load_case
    from pathlib import Path

    case = load_case(Path(__file__).resolve().parents[1] / "cases" / "bubble_hysing_tc1.toml", ["dx=0.05", "t_end=0.1"])
    sim = Simulation(case, device)
    y0 = sim.metrics()["y_c"]
    sim.advance_to(0.1)
    m = sim.metrics()
    f = sim.fields()
    assert all(np.all(np.isfinite(f[k])) for k in ("x", "v", "p"))
    assert m["y_c"] > y0 and m["v_c"] > 0


def test_start_up_converges_in_the_step_with_reprojection_at_a_rate():
    """Hysing TC1 without surface tension at dx = 1/20: v_c(0.2 s) with the steps halved three times (solver.visc =
    0.125 ... 0.015625). With the projection at a rate the changes shrink as a first-order scheme's do (measured ratios
    0.52, 0.52); with the seed's per-step projection of u^n they did not (0.92, 1.25): that filter acts once per step, so
    more steps per second kept slowing the start-up."""
    from warpsph.case.load import load_case

    path = Path(__file__).resolve().parents[1] / "cases" / "bubble_hysing_tc1.toml"
    v = []
    for visc in (0.125, 0.0625, 0.03125, 0.015625):
        case = load_case(path, ["dx=1/20", "t_end=0.2", "surface_tension.sigma=0", f"solver.visc={visc}"])
        sim = Simulation(case, "cpu")
        sim.advance_to(0.2)
        v.append(sim.metrics()["v_c"])
    d = np.abs(np.diff(v))
    ratios = d[1:] / d[:-1]
    assert 0.05 < v[-1] < 0.15  # it rose
    assert np.all((ratios > 0.0) & (ratios < 0.75)), (v, ratios)


def test_net_flux_metric_is_the_volume_averaged_velocity():
    """metrics "net_flux": sum V u / sum V over the fluid, with V = m / rho0 of each particle's phase; the two phases'
    volumes weigh alike (same dx), so a field moving the light phase at (0.3, -0.2) and the heavy one at rest gives the
    light phase's area fraction times that velocity."""
    from warpsph.case.load import load_case
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "cases" / "bubble_hysing_tc1.toml"
    sim = Simulation(load_case(path, ["dx=1/20", 'metrics=["bubble","net_flux"]']), "cpu")
    nf = sim.state.fluid_count
    light = sim.state.phase.numpy()[:nf] == 1
    v = sim.state.v.numpy()
    v[:nf][light] = (0.3, -0.2)
    sim.state.v.assign(v)
    m = sim.metrics()
    share = light.sum() / nf
    assert abs(m["flux_x"] - 0.3 * share) < 1e-6 and abs(m["flux_y"] + 0.2 * share) < 1e-6, (m, share)
    assert abs(m["v_c"] + 0.2) < 1e-6


def _lattice(dx, inside):
    g = np.arange(0.5 * dx, 1.0, dx)
    X, Y = np.meshgrid(g, np.arange(0.5 * dx, 2.0, dx))
    x = np.c_[X.ravel(), Y.ravel()]
    light = inside(x[:, 0] - 0.5, x[:, 1] - 0.5)
    return x, (~light).astype(np.float32), light


@pytest.mark.parametrize("n", [40, 80])
def test_circularity_of_lattice_shapes(device, n):
    """The bubble metric's circularity of a lattice disc (the Hysing bubble at t = 0) and of a 0.3 x 0.2 ellipse.

    Exact: 1 and 2 sqrt(ab) / (Ramanujan perimeter / pi) = 0.97007. The staircase of the lattice is
    the error; measured 0.9984-0.9988 for the disc at dx = 1/40..1/160, where the former griddata
    estimate gave 0.984-0.989. Bound: 0.3 % (a fifth of the 1.5 % staircase error of that estimate, and a seventh of the
    2 % c_min acceptance bound).
    """
    from warpsph.metrics import CONTOUR_H_FACTOR, circularity_of, colour_contour

    dx = 1.0 / n
    a, b = 0.3, 0.2
    hh = 3.0 * (a - b) ** 2 / (a + b) ** 2
    exact_ellipse = 2.0 * np.sqrt(a * b) / ((a + b) * (1.0 + hh / (10.0 + np.sqrt(4.0 - hh))))
    for inside, exact in ((lambda u, v: np.hypot(u, v) < 0.25, 1.0),
                          (lambda u, v: (u / a) ** 2 + (v / b) ** 2 < 1.0, exact_ellipse)):
        x, col, light = _lattice(dx, inside)
        c = circularity_of(colour_contour(x, col, dx, CONTOUR_H_FACTOR * dx, select=light, device=device))
        assert abs(c / exact - 1.0) < 3e-3, (n, c, exact)


def test_disc_takes_whole_shells_closest_to_its_area():
    """A circle fill takes the whole shells of lattice sites around its centre whose area is closest to pi r^2:
    never further from it than the sites whose centres are inside, symmetric, centroid on the centre.

    Hysing's bubble: 1,264 sites inside at dx = 1/80 (+0.59 % in area), 1,256 in whole shells (-0.05 %)."""
    from warpsph.case.particles import disc_sites

    for n, expect in ((40, 316), (80, 1256), (160, 5024)):
        dx = 1.0 / n
        g = (np.arange(n) + 0.5) * dx
        X, Y = np.meshgrid(g, (np.arange(2 * n) + 0.5) * dx)
        x, y = X.ravel(), Y.ravel()
        m = disc_sites((0.5, 0.5), 0.25, x, y, dx * dx, (0.0, 0.0), (1.0, 2.0))
        inside = np.hypot(x - 0.5, y - 0.5) < 0.25
        area = np.pi * 0.25**2
        assert m.sum() == expect
        assert abs(m.sum() * dx * dx - area) <= abs(inside.sum() * dx * dx - area)
        assert abs(x[m].mean() - 0.5) < 1e-12 and abs(y[m].mean() - 0.5) < 1e-12
    # a disc cut by the domain keeps the inside test
    m = disc_sites((0.1, 0.5), 0.25, x, y, dx * dx, (0.0, 0.0), (1.0, 2.0))
    assert np.array_equal(m, np.hypot(x - 0.1, y - 0.5) < 0.25)


def test_layered_shear_harmonic_viscosity_mean():
    """Two layers sheared between walls (mu 1 below y = 0.5, 10 above, equal densities, periodic in x): the steady profile
    is piecewise linear with one shear stress tau = U / (0.5 / mu_1 + 0.5 / mu_2) in both layers, so Eq. 13 applied to it
    should give no acceleration. The harmonic pair mean (the seed's) is the layers' series resistance: at the interface
    rows it leaves 3.0 % of the layer terms' scale tau / (rho dx) (bound 5 %; the arithmetic mean, which over-weights the
    stiff layer, left 1.97 tau / (rho dx)); the bulk rows give zero."""
    mu1, mu2, u_top, dx = 1.0, 10.0, 1.0, 0.025
    case = box_case(dx=dx, nu=None, gravity=[0.0, 0.0],
                    domain={"lower": [0.0, 0.0], "upper": [0.25, 1.0], "periodic": [True, False]},
                    walls={"bottom": {"velocity": [0.0, 0.0]}, "top": {"velocity": [u_top, 0.0]}},
                    phase=[{"name": "soft", "rho0": 1.0, "mu": mu1, "fill": {"box": {"lower": [0.0, 0.0], "upper": [0.25, 0.5]}}},
                           {"name": "stiff", "rho0": 1.0, "mu": mu2, "fill": "remaining"}])
    sim = Simulation(case, "cpu")
    nf = sim.state.fluid_count
    tau = u_top / (0.5 / mu1 + 0.5 / mu2)
    x = sim.state.x.numpy()
    y = x[:nf, 1]
    v = np.zeros((len(x), 2), dtype=np.float32)
    v[:nf, 0] = np.where(y < 0.5, tau / mu1 * y, tau / mu1 * 0.5 + tau / mu2 * (y - 0.5))
    sim.state.v.assign(v)
    s = sim.scheme
    s.refresh()
    dt = 1e-6
    s.dt.fill_(dt)
    s.velocity_gradient()
    s.predict_velocities()
    acc = (s.v_star.numpy()[:nf, 0] - v[:nf, 0]) / dt
    bulk = (np.abs(y - 0.5) > 3.5 * dx) & (y > 3.5 * dx) & (y < 1.0 - 3.5 * dx)
    near = np.abs(y - 0.5) < 3.0 * dx
    scale = tau / (1.0 * dx)  # the size of one layer's stress term on a particle
    assert np.abs(acc[bulk]).max() < 1e-3 * scale  # linear in each layer: Morris' operator is exact there
    assert np.abs(acc[near]).max() / scale < 0.05


def test_metrics_phase_names_the_measured_phase():
    """metrics_phase picks the phase the bubble metrics measure (a heavy drop in a light fluid); unset, the lightest; an
    unknown name is refused naming the key."""
    from warpsph.errors import CaseError
    from warpsph.metrics import _light_phase

    drop = {"circle": {"center": [0.5, 0.6], "radius": 0.15}}
    phases = [{"name": "air", "rho0": 1.0, "mu": 0.01, "fill": "remaining"}, {"name": "drop", "rho0": 1000.0, "mu": 0.1, "fill": drop}]
    assert _light_phase(box_case(nu=None, phase=phases)) == 0
    case = box_case(dx=0.02, nu=None, phase=phases, metrics_phase="drop", metrics=["bubble"])
    assert _light_phase(case) == 1
    sim = Simulation(case, "cpu")
    m = sim.metrics()
    assert abs(m["y_c"] - 0.6) < 0.01 and abs(m["bubble_area"] - np.pi * 0.15 ** 2) < 0.05 * np.pi * 0.15 ** 2
    with pytest.raises(CaseError, match="metrics_phase"):
        box_case(nu=None, phase=phases, metrics_phase="water")


def test_bubble_volume_follows_the_number_density():
    """bubble_volume = sum m / (m Theta) over the bubble: its area on the start lattice, and 2 % smaller when all the
    fluid is squeezed 1 % towards the box's centre (areas by 2 %); bubble_area stays fixed."""
    case = _two_phase({"circle": {"center": [0.5, 0.5], "radius": 0.25}}, dx=0.025, metrics=["bubble"])
    sim = Simulation(case, "cpu")
    m = sim.metrics()
    assert abs(m["bubble_volume"] / m["bubble_area"] - 1.0) < 1e-3
    nf = sim.state.fluid_count
    x = sim.state.x.numpy()
    x[:nf] = 0.5 + 0.99 * (x[:nf] - 0.5)
    sim.state.x.assign(x)
    m2 = sim.metrics()
    assert m2["bubble_area"] == m["bubble_area"]
    assert 0.975 < m2["bubble_volume"] / m["bubble_volume"] < 0.985
