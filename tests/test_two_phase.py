"""Two-phase pieces: CSF curvature of a circle, a flat interface, shifting, and a short rising bubble."""

from pathlib import Path

import numpy as np
import pytest

from helpers import box_case
from warpsph.integrator import update_density
from warpsph.simulation import Simulation


def _two_phase(fill, sigma=1.0, dx=0.01, curvature="particle", **over):
    return box_case(
        dx=dx, nu=None, surface_tension={"sigma": sigma, "curvature": curvature},
        phase=[{"name": "heavy", "rho0": 1000.0, "mu": 1.0, "fill": "remaining"},
               {"name": "light", "rho0": 100.0, "mu": 0.1, "fill": fill}], **over)


def _interface(sim):
    sim.neighbors.build(sim.state.x, sim.params)
    update_density(sim)
    sim.interface.compute(sim)
    nf = sim.state.fluid_count
    return (sim.interface.curvature.numpy()[:nf].astype(float), sim.accel_extra.numpy()[:nf].astype(float),
            np.linalg.norm(sim.interface.unit.numpy()[:nf], axis=1) > 0)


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
    assert np.all(sim.accel_extra.numpy() == 0.0)
    one = Simulation(box_case(dx=0.05), device)
    assert one.interface is None


def test_shifting_conserves_mass_and_keeps_interface(device):
    """Shifting keeps every particle's mass and phase and moves interface particles < 0.05 dx normal to it per step."""
    sim = Simulation(_two_phase({"box": {"lower": [0.0, 0.0], "upper": [1.0, 0.5]}}, dx=0.02, gravity=[0.0, -1.0]), device)
    rng = np.random.default_rng(0)
    nf = sim.state.fluid_count
    x = sim.state.x.numpy()
    x[:nf] += rng.uniform(-0.15, 0.15, (nf, 2)) * 0.02
    sim.state.x.assign(x)
    sim.u_max = 0.1
    m0 = sim.state.m.numpy().copy()
    sim.advance_to(0.005)
    _, _, rel = _interface(sim)
    x0 = sim.state.x.numpy()[:nf].copy()
    sim.shifting.apply(sim, 0.005)
    dr = sim.state.x.numpy()[:nf] - x0
    assert np.array_equal(sim.state.m.numpy(), m0)
    assert np.abs(dr[rel, 1]).max() < 0.05 * 0.02


def test_shifting_conserve_centroid(device):
    """shifting.conserve_centroid subtracts each phase's mean shift: no phase's centroid moves, the velocity's
    Taylor correction follows the new shift, and the shift of each particle changes by its phase's mean only.

    A disordered light disc in a heavy box: Xu's shift moves the disc's particles by a mean of a few per cent of
    their rms shift (the measure below must see that, or the test could not fail)."""
    dx = 0.02
    shifts = {}
    for conserve in (False, True):
        case = _two_phase({"circle": {"center": [0.5, 0.4], "radius": 0.2}}, dx=dx, gravity=[0.0, -1.0],
                          shifting={"conserve_centroid": conserve})
        sim = Simulation(case, device)
        assert sim.shifting.conserve_centroid is conserve
        nf = sim.state.fluid_count
        x = sim.state.x.numpy()
        rng = np.random.default_rng(1)
        x[:nf] += rng.uniform(-0.15, 0.15, (nf, 2)) * dx
        inside = sim.state.phase.numpy()[:nf] == 1
        x[:nf][inside, 1] += 0.3 * (x[:nf][inside, 1] - 0.4)  # stretch the disc upward: a gap at its top, a crowd below
        sim.state.x.assign(x)
        v = sim.state.v.numpy()
        v[:nf, 0] = np.sin(3.0 * x[:nf, 1])
        v[:nf, 1] = np.cos(2.0 * x[:nf, 0])
        sim.state.v.assign(v)
        sim.u_max = 0.1
        _interface(sim)
        sim.shifting.apply(sim, 0.005)
        shifts[conserve] = (sim.shifting.dr.numpy()[:nf].astype(float), sim.shifting.dv.numpy()[:nf].astype(float),
                            sim.shifting.grad.numpy()[:nf].astype(float))
    phase = sim.state.phase.numpy()[:nf]
    dr0, dv0, _ = shifts[False]
    dr1, dv1, g = shifts[True]  # the velocity gradients are kept only with the option
    for k in (0, 1):
        sel = phase == k
        rms = np.sqrt((dr0[sel] ** 2).sum(1).mean())
        mean0 = dr0[sel].mean(0)
        if k == 1:
            assert np.abs(mean0).max() > 0.01 * rms  # Xu's shift alone moves the disc's centroid
        assert np.abs(dr1[sel].mean(0)).max() < 1e-4 * rms  # with the option it does not
        assert np.allclose(dr1[sel], dr0[sel] - mean0, atol=1e-4 * rms)
    assert np.allclose(dv1, np.einsum("nij,nj->ni", g, dr1), rtol=1e-4, atol=1e-6 * np.abs(dv0).max())


def test_short_bubble_rises(device):
    """A coarse Hysing-TC1-like bubble stays finite and rises for 0.1 s."""
    from warpsph.config import load_case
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
    0.125 ... 0.015625). With the projection at a rate (the default) the changes shrink as a first-order scheme's do
    (measured ratios 0.52, 0.52 with u^n's share at r^n since session 22; 0.51, 0.52 with it at r*, "rate_at_predicted";
    0.58, 0.61 before the step share near output times was fixed, 2026-12-18); with the
    seed's per-step projection of u^n they do not (0.92, 1.25; before 0.95, 1.19): that filter acts
    once per step, so more steps per second keep slowing the start-up (docs/validation.md section 2.6)."""
    from warpsph.config import load_case
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "cases" / "bubble_hysing_tc1.toml"
    for mode, lo, hi in (("rate", 0.0, 0.75), ("step", 0.85, np.inf)):
        v = []
        for visc in (0.125, 0.0625, 0.03125, 0.015625):
            case = load_case(path, ["dx=1/20", "t_end=0.2", "surface_tension.sigma=0", f"solver.visc={visc}",
                                    f"solver.reprojection={mode}"])
            sim = Simulation(case, "cpu")
            sim.advance_to(0.2)
            v.append(sim.metrics()["v_c"])
        d = np.abs(np.diff(v))
        ratios = d[1:] / d[:-1]
        assert 0.05 < v[-1] < 0.15  # it rose
        assert np.all((ratios > lo) & (ratios < hi)), (mode, v, ratios)


def test_closed_box_net_volume_flux_with_the_renormalised_divergence():
    """An incompressible flow filling a closed box has no net volume flux (sum V v_y = 0). Hysing TC1 at dx = 1/20 to
    t = 1 s: with the difference-form divergence the fluid's mean v_y reaches 2.9 % of v_c (0.9 s; 1.1 % at 1/40,
    0.29 % at 1/80: the PPE's compatibility defect, docs/validation.md section 2.7); with solver.divergence =
    "renormalised" it stays below 0.7 % (measured). Bound: 1 % of v_c, a third of the 3 % v_max acceptance, which the
    difference form must fail here (so the measurement can tell the two apart). At h = dx, where it was measured: with the
    case's h = 1.3 dx (since 2026-12-24) the 3.9 dx support spans most of this coarse bubble's radius (5 dx) and the two
    forms read 0.76 % and 1.57 %."""
    from warpsph.config import load_case
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "cases" / "bubble_hysing_tc1.toml"
    worst = {}
    for mode in ("difference", "renormalised"):
        sim = Simulation(load_case(path, ["dx=1/20", "t_end=1.0", "solver.h_factor=1", f"solver.divergence={mode}",
                                          'metrics=["bubble","net_flux"]']), "cpu")
        w = 0.0
        for t in np.arange(0.5, 1.0001, 0.1):
            sim.advance_to(t)
            m = sim.metrics()
            w = max(w, abs(m["flux_y"]) / m["v_c"])
        worst[mode] = w
    assert worst["difference"] > 0.01 and worst["renormalised"] < 0.01, worst


def test_net_flux_metric_is_the_volume_averaged_velocity():
    """metrics "net_flux": sum V u / sum V over the fluid, with V = m / rho0 of each particle's phase; the two phases'
    volumes weigh alike (same dx), so a field moving the light phase at (0.3, -0.2) and the heavy one at rest gives the
    light phase's area fraction times that velocity."""
    from warpsph.config import load_case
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
    estimate gave 0.984-0.989. Bound: 0.3 % (a fifth of the 1.5 % staircase error the old estimate had,
    and a seventh of the 2 % c_min acceptance bound).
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


def test_curvature_carried_to_the_interface(device):
    """surface_tension.curvature = "interface": both sides of a circle (R = 0.2, R/dx = 20) see its curvature.

    Eq. 29 at the particle gives the level set through it, 1/(R + d): |n|-weighted means over the heavy
    (outer) and light (inner) particles measured -0.754 / -1.264 (x 1/R) on the lattice disc, a gap of 0.51
    that the "mean" CSF force, which weights the heavy side 10:1, turns into a ~10 % short Laplace jump.
    Carried to C~ = 1/2: -0.925 / -1.118 (gap 0.19; the rest is the lattice staircase, which the particle
    form has too). Bounds: the gap at most half the particle form's, and the two sides' mean within 3 % of
    -1/R for both forms (as test_circle_curvature).
    """
    R = 0.2
    sides = {}
    for curvature in ("particle", "interface"):
        sim = Simulation(_two_phase({"circle": {"center": [0.5, 0.5], "radius": R}}, curvature=curvature), device)
        kappa, _, rel = _interface(sim)
        nf = sim.state.fluid_count
        n = np.linalg.norm(sim.interface.normal.numpy()[:nf], axis=1)
        phase = sim.state.phase.numpy()[:nf]
        sides[curvature] = [np.sum((kappa * n)[(phase == p) & rel]) / np.sum(n[(phase == p) & rel]) * R for p in (0, 1)]
    gap = {k: abs(v[0] - v[1]) for k, v in sides.items()}
    assert gap["interface"] < 0.5 * gap["particle"], sides
    assert all(abs(0.5 * (v[0] + v[1]) + 1.0) < 0.03 for v in sides.values()), sides


def test_fringe_extend_keeps_the_whole_force(device):
    """surface_tension.fringe: with "drop" (Morris) the particles whose normal fails Eq. 30 get no force, so the force
    falls short by their share of the colour gradient (circle_force_integral: 1 when the force covers all of it), 4.2 %
    at eps = 0.08 in the continuous limit (fringe_share; 0.34 % at 0.01); with "extend" they carry their reliable
    neighbours' curvature and the force integral does not depend on eps. Measured on the R = 0.2, R/dx = 20 lattice
    circle: drop 0.998 (eps 0.01) and 0.944 (0.08); extend 1.003 and 1.004 (TC1's bubble at dx = 1/40 ... 1/160: extend
    0.999-1.004 at both eps; the excess over 1 is the lattice staircase's). Bounds: drop at 0.08 short by 3-8 %, extend
    within 1 % of 1 at both eps and within 1 % of each other."""
    from warpsph.surface_tension import circle_force_integral, fringe_share

    assert abs(fringe_share(0.08) - 0.0425) < 0.001 and abs(fringe_share(0.01) - 0.0034) < 0.0002
    centre, R = (0.5, 0.5), 0.2
    got = {}
    for fringe in ("drop", "extend"):
        for eps in (0.01, 0.08):
            case = box_case(dx=0.01, nu=None, surface_tension={"sigma": 1.0, "eps_normal": eps, "fringe": fringe},
                            phase=[{"name": "heavy", "rho0": 1000.0, "mu": 1.0, "fill": "remaining"},
                                   {"name": "light", "rho0": 100.0, "mu": 0.1,
                                    "fill": {"circle": {"center": list(centre), "radius": R}}}])
            sim = Simulation(case, device)
            _interface(sim)
            got[fringe, eps] = circle_force_integral(sim, centre)
    assert 0.92 < got["drop", 0.08] < 0.97, got
    assert all(abs(got["extend", eps] - 1.0) < 0.01 for eps in (0.01, 0.08)), got
    assert abs(got["extend", 0.08] - got["extend", 0.01]) < 0.01, got


def test_a_costly_fringe_is_warned_of(caplog):
    """eps_normal above 0.025 with fringe = "drop" warns of the force it costs (4.2 % at 0.08); the default (0.34 %) and
    "extend" do not."""
    import logging

    from warpsph.config import load_case

    case = Path(__file__).resolve().parents[1] / "cases" / "bubble_hysing_tc1.toml"
    caplog.set_level(logging.WARNING, logger="warpsph")
    for sets in ([], ['surface_tension.fringe="extend"', "surface_tension.eps_normal=0.08"]):
        Simulation(load_case(case, ["dx=0.05", *sets]), "cpu")
    assert not any("fringe" in r.message for r in caplog.records)
    Simulation(load_case(case, ["dx=0.05", "surface_tension.eps_normal=0.08"]), "cpu")
    assert any("carry 4.2 % of the interface's colour gradient" in r.message for r in caplog.records)


def test_disc_takes_whole_shells_closest_to_its_area():
    """A circle fill takes the whole shells of lattice sites around its centre whose area is closest to pi r^2:
    never further from it than the sites whose centres are inside, symmetric, centroid on the centre.

    Hysing's bubble: 1,264 sites inside at dx = 1/80 (+0.59 % in area), 1,256 in whole shells (-0.05 %)."""
    from warpsph.cases import disc_sites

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


@pytest.mark.parametrize("mean", ["harmonic", "arithmetic"])
def test_layered_shear_viscosity_mean(mean):
    """Two layers sheared between walls (mu 1 below y = 0.5, 10 above, equal densities, periodic in x): the steady profile
    is piecewise linear with one shear stress tau = U / (0.5 / mu_1 + 0.5 / mu_2) in both layers, so Eq. 13 applied to it
    should give no acceleration. The harmonic pair mean (the seed's) is the layers' series resistance: at the interface
    rows it leaves 3.0 % of the layer terms' scale tau / (rho dx) (bound 5 %; the bulk rows give zero); the arithmetic
    mean (``solver.viscosity_mean = "arithmetic"``) over-weights the stiff layer and leaves 1.97 tau / (rho dx)."""
    from warpsph.integrator import predict_velocities

    mu1, mu2, u_top, dx = 1.0, 10.0, 1.0, 0.025
    case = box_case(dx=dx, nu=None, gravity=[0.0, 0.0],
                    domain={"lower": [0.0, 0.0], "upper": [0.25, 1.0], "periodic": [True, False]},
                    walls={"bottom": {"velocity": [0.0, 0.0]}, "top": {"velocity": [u_top, 0.0]}},
                    phase=[{"name": "soft", "rho0": 1.0, "mu": mu1, "fill": {"box": {"lower": [0.0, 0.0], "upper": [0.25, 0.5]}}},
                           {"name": "stiff", "rho0": 1.0, "mu": mu2, "fill": "remaining"}],
                    solver={"viscous_transpose": False, "viscosity_mean": mean})
    sim = Simulation(case, "cpu")
    nf = sim.state.fluid_count
    tau = u_top / (0.5 / mu1 + 0.5 / mu2)
    x = sim.state.x.numpy()
    y = x[:nf, 1]
    v = np.zeros((len(x), 2), dtype=np.float32)
    v[:nf, 0] = np.where(y < 0.5, tau / mu1 * y, tau / mu1 * 0.5 + tau / mu2 * (y - 0.5))
    sim.state.v.assign(v)
    sim.neighbors.build(sim.state.x, sim.params)
    update_density(sim)
    dt = 1e-6
    sim.dt_array.fill_(dt)
    predict_velocities(sim)
    acc = (sim.v_star.numpy()[:nf, 0] - v[:nf, 0]) / dt
    bulk = (np.abs(y - 0.5) > 3.5 * dx) & (y > 3.5 * dx) & (y < 1.0 - 3.5 * dx)
    near = np.abs(y - 0.5) < 3.0 * dx
    scale = tau / (1.0 * dx)  # the size of one layer's stress term on a particle
    assert np.abs(acc[bulk]).max() < 1e-3 * scale  # linear in each layer: Morris' operator is exact there
    worst = np.abs(acc[near]).max() / scale
    if mean == "harmonic":
        assert worst < 0.05, worst
    else:
        assert worst > 0.5, worst


def test_metrics_phase_names_the_measured_phase():
    """metrics_phase picks the phase the bubble metrics measure (a heavy drop in a light fluid); unset, the lightest; an
    unknown name is refused naming the key."""
    from warpsph.config import CaseError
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
