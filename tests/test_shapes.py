"""Fill shapes (ellipse, a list of shapes as their union) and the shape metric of the drop ("deformation")."""

import math
import types

import numpy as np
import pytest
import tomli_w
import tomllib

from warpsph.case.particles import build_particles
from warpsph.errors import CaseError
from warpsph.case.load import case_from_dict, case_to_dict
from warpsph.metrics import _light_phase, deformation


def _case(drop_fill, rho=(1000.0, 1.0), dx=0.01, upper=(1.0, 1.0)):
    return case_from_dict({"dx": dx, "nu": 0.01, "domain": {"upper": list(upper)},
                           "phase": [{"name": "liquid", "rho0": rho[0], "fill": "remaining"},
                                     {"name": "drop", "rho0": rho[1], "fill": drop_fill}]})


def _measure(case):
    f, nf = build_particles(case)
    sim = types.SimpleNamespace(case=case, scheme=types.SimpleNamespace(host_mass=f["m"]))
    return f, nf, deformation(sim, f)["deformation"]


def test_ellipse_fill_area_and_deformation():
    """A lattice ellipse holds pi a b within its boundary cells (area error below perimeter x dx / 2) and the metric
    reads its continuous value (a^2 - b^2) / (a^2 + b^2) to the same relative bound; transposed, the sign flips."""
    a, b, dx = 0.3, 0.15, 0.005
    for axes, sign in (((a, b), 1.0), ((b, a), -1.0)):
        case = _case({"ellipse": {"center": [0.5, 0.5], "semi_axes": list(axes)}}, dx=dx)
        f, nf, d = _measure(case)
        n = int(np.sum(f["phase"][:nf] == 1))
        perimeter = math.pi * (3 * (a + b) - math.sqrt((3 * a + b) * (a + 3 * b)))  # Ramanujan
        bound = perimeter * dx / 2 / (math.pi * a * b)
        assert abs(n * dx * dx / (math.pi * a * b) - 1.0) < bound
        exact = (a * a - b * b) / (a * a + b * b)
        assert abs(d - sign * exact) < bound * exact, (d, exact)


def test_circle_has_no_deformation():
    """A circle's lattice (whole shells, symmetric) has equal second moments: D = 0 to round-off."""
    _, _, d = _measure(_case({"circle": {"center": [0.5, 0.5], "radius": 0.2}}, dx=0.02))
    assert abs(d) < 1e-12


def test_union_of_shapes_is_every_site_of_any():
    """A list of fills is their union: two disjoint circles hold the sites of each; overlapping ones count a site once."""
    c1 = {"circle": {"center": [0.3, 0.3], "radius": 0.1}}
    c2 = {"circle": {"center": [0.7, 0.6], "radius": 0.12}}
    count = lambda fill: int(np.sum(build_particles(_case(fill))[0]["phase"] == 1))  # noqa: E731
    assert count([c1, c2]) == count(c1) + count(c2)
    c3 = {"circle": {"center": [0.35, 0.3], "radius": 0.1}}
    both = count([c1, c3])
    assert max(count(c1), count(c3)) < both < count(c1) + count(c3)


def test_union_round_trips_through_resolved_toml():
    """resolved.toml writes a union as the list a case file gives, and it loads back to the same case."""
    case = _case([{"circle": {"center": [0.3, 0.3], "radius": 0.1}},
                  {"ellipse": {"center": [0.7, 0.6], "semi_axes": [0.15, 0.08]}}])
    d = case_to_dict(case)
    assert isinstance(d["phase"][1]["fill"], list) and "union" not in tomli_w.dumps(d)
    assert case_from_dict(tomllib.loads(tomli_w.dumps(d))) == case


@pytest.mark.parametrize("fill, key", [
    ([], "phase[1].fill"),
    (["remaining"], "phase[1].fill[0]"),
    ([{"remaining": True}], "phase[1].fill[0]"),
    ([[{"circle": {"center": [0.3, 0.3], "radius": 0.1}}]], "phase[1].fill[0]"),
    ({"ellipse": {"center": [0.5, 0.5], "semi_axes": [0.1, 0.0]}}, "phase[1].fill.ellipse.semi_axes"),
    ({"ellipse": {"center": [1.5, 0.5], "semi_axes": [0.1, 0.1]}}, "phase[1].fill.ellipse.center"),
    ([{"circle": {"center": [0.5, 0.5], "radius": 0.1}, "box": {"lower": [0, 0], "upper": [0.1, 0.1]}}], "phase[1].fill[0]"),
    ([{"circel": {"center": [0.5, 0.5], "radius": 0.1}}], "phase[1].fill[0].circel"),
    ({"union": [{"circle": {"center": [0.5, 0.5], "radius": 0.1}}]}, "phase[1].fill.union"),
])
def test_bad_fills_named(fill, key):
    with pytest.raises(CaseError) as e:
        _case(fill)
    assert str(e.value).startswith(key), str(e.value)


def test_override_inside_a_list_fill_is_a_one_line_error():
    """--set into a fill that is a list (or "remaining") names the key and says to override the fill whole."""
    from warpsph.case.load import apply_overrides

    data = {"dx": 0.02, "nu": 0.01, "phase": [{"name": "l", "rho0": 1000.0, "fill": "remaining"},
                                                {"name": "drop", "rho0": 1.0, "fill": [{"circle": {"center": [0.3, 0.3], "radius": 0.1}}]}]}
    for key in ("phase.drop.fill.circle.radius=0.2", "phase.l.fill.circle.radius=0.2"):
        with pytest.raises(CaseError, match="not a table; override it whole"):
            apply_overrides(data, [key])
    whole = apply_overrides(data, ["phase.drop.fill=[{circle={center=[0.5,0.5],radius=0.2}}]"])
    assert case_from_dict(whole).phases[1].fill.union[0].circle.radius == 0.2


def test_bubble_metrics_measure_the_drop_among_equal_densities():
    """The bubble metrics measure the lightest phase; of equally light phases the one a shape fills, in either order."""
    drop = {"circle": {"center": [0.5, 0.5], "radius": 0.2}}
    assert _light_phase(_case(drop, rho=(1.0, 1.0))) == 1
    swapped = case_from_dict({"dx": 0.02, "nu": 0.01, "phase": [{"name": "drop", "rho0": 1.0, "fill": drop},
                                                                  {"name": "ambient", "rho0": 1.0, "fill": "remaining"}]})
    assert _light_phase(swapped) == 0
    assert _light_phase(_case(drop, rho=(1.0, 1000.0))) == 0  # the lighter ambient around a heavy drop


def test_viscous_drop_theory_limits():
    """The viscous drop theory (warpsph.reference.analytic) in its known limits: without viscosity the released drop follows
    cos(omega_2 t); without an outer fluid a 2D drop's mode 2 decays at 2 n (n - 1) nu / R^2 = 4 nu / R^2 to leading order
    in Oh (Lamb's free-drop result; the theory gives 0.98 of it at Oh = 0.002); and with a viscous outer fluid the correction is a
    boundary layer's, with equal parts in the frequency and the damping (s - s_inviscid proportional to sqrt(i))."""
    from warpsph.reference.analytic import drop_frequency, drop_mode, drop_response

    w0 = drop_frequency(1.0, 0.2, 1.0, 1.0)
    t = np.linspace(0.0, 0.3, 31)
    assert np.abs(drop_response(t, 1.0, 0.2, 1.0, 1e-9, 1.0, 1e-9) - np.cos(w0 * t)).max() < 1e-3
    s = drop_mode(1.0, 0.2, 1.0, 1e-3, 1e-8, 1e-11)
    assert abs(-s.real / (4 * 1e-3 / 0.2**2) - 1.0) < 0.03 and abs(s.imag / drop_frequency(1.0, 0.2, 1.0, 0.0) - 1.0) < 0.01
    s = drop_mode(1.0, 0.2, 1.0, 1e-4, 1.0, 1e-4)
    assert abs((w0 - s.imag) / -s.real - 1.0) < 0.05, s
    with pytest.raises(ValueError, match="no oscillating mode"):  # Oh = 1.1: past critical damping, fsolve finds s = 0
        drop_mode(1.0, 0.2, 1.0, 0.5, 1.0, 0.5)
    with pytest.raises(ValueError, match="Talbot"):  # 39 radians: past what the fixed Talbot rule resolves
        drop_response([2.0], 1.0, 0.2, 1.0, 0.02, 1.0, 0.02)
