"""Case files: every shipped case loads; unknown keys and bad values fail with one line naming the key."""

from pathlib import Path

import pytest

from warpsph.case.load import RETIRED, case_from_dict, case_to_dict, load_case
from warpsph.errors import CaseError

CASES = sorted(Path(__file__).resolve().parents[1].joinpath("cases").glob("*.toml"))
BASE = {"dx": 0.05, "t_end": 0.1, "nu": 0.01}


def test_cases_load():
    """Every cases/*.toml loads and validates."""
    assert CASES
    for path in CASES:
        load_case(path)


def test_round_trip():
    """case_to_dict(case) loads back to an equal case."""
    for path in CASES:
        c = load_case(path)
        again = case_from_dict(case_to_dict(c), source=c.source)
        assert again == c


def _err(d):
    with pytest.raises(CaseError) as e:
        case_from_dict(d)
    msg = str(e.value)
    assert "\n" not in msg
    return msg


@pytest.mark.parametrize("bad, key", [
    ({"output": {"evry": 1}}, "output.evry"),
    ({"solver": {"ppe_tol": 1e-8, "bogus": 1}}, "solver.bogus"),
    ({"wat": 1}, "wat"),
    ({"walls": {"bottom": {"tipe": "no-slip"}}}, "walls.bottom.tipe"),
    ({"phase": [{"name": "a", "rho0": 1, "colour": 2}]}, "phase[0].colour"),
])
def test_unknown_key_named(bad, key):
    """An unknown key at any level is an error naming its dotted path."""
    msg = _err({**BASE, **bad})
    assert msg.startswith(key) and "unknown key" in msg


@pytest.mark.parametrize("bad, key", [
    ({"dx": -1.0}, "dx"),
    ({"dx": 5.0}, "dx"),
    ({"dx": 0.2}, "dx"),  # 5 particles across a walled 1 m box: less than twice the kernel support
    ({"dx": "0.1"}, "dx"),
    ({"t_end": 0.0}, "t_end"),
    ({"gravity": [0.0]}, "gravity"),
    ({"nu": -1.0}, "nu"),
    ({"domain": {"lower": [0, 0], "upper": [-1, 1]}}, "domain.upper"),
    ({"walls": {"top": {"type": "sticky"}}}, "walls.top.type"),
    ({"walls": {"front": {}}}, "walls.front"),
    ({"walls": {"top": {"velocity": [0.0, 1.0]}}}, "walls.top.velocity"),
    ({"walls": {"top": {"type": "free-slip", "velocity": [1.0, 0.0]}}}, "walls.top.velocity"),
    ({"surface_tension": {"sigma": 1.0}, "phase": [{"name": "a", "rho0": 1}, {"name": "b", "rho0": 2, "fill": {"circle": {
        "center": [0.3, 0.5], "radius": 0.1}}}, {"name": "c", "rho0": 3, "fill": {"circle": {"center": [0.7, 0.5], "radius": 0.1}}}]},
     "surface_tension"),
    ({"phase": [{"name": "a", "rho0": 1}, {"name": "a", "rho0": 2, "fill": {"circle": {"center": [0.5, 0.5], "radius": 0.1}}}]}, "phase[1].name"),
    ({"phase": [{"name": "a", "rho0": -1}]}, "phase[0].rho0"),
    ({"phase": [{"name": "a", "rho0": 1, "fill": {"circle": {"center": [5, 5], "radius": 0.1}}}]}, "phase[0].fill.circle.center"),
    ({"phase": [{"name": "a", "rho0": 1, "fill": "everywhere"}]}, "phase[0].fill"),
    ({"solver": {"ppe_maxiter": 0}}, "solver.ppe_maxiter"),
    ({"solver": {"visc": 0.75}}, "solver.visc"),  # above the explicit viscous stability limit 0.517
    ({"metrics": ["speed"]}, "metrics[0]"),
    ({"surface_tension": {"sigma": -1.0}}, "surface_tension"),
    ({"domain": {"periodic": [True, False], "upper": [0.2, 1.0]}}, "domain.periodic"),
    ({"output": {"png": True, "vtk": False}}, "output.png"),
    ({"solver": {"ppe_backend": "gpu"}}, "solver.ppe_backend"),
    ({"solver": {"h_factor": 3.0}}, "solver.h_factor"),
    ({"shifting": {"coefficient": -0.1}}, "shifting.coefficient"),
    ({"solver": {"dt_min": 0.1, "dt_max": 0.01}}, "solver.dt_min"),
    ({"domain": {"periodic": [True, False]}, "metrics": ["couette_linf"], "walls": {"top": {"velocity": [1.0, 0.0]}}}, "metrics"),
])
def test_bad_values_named(bad, key):
    """Out-of-range or mistyped values fail with the dotted key first."""
    msg = _err({**BASE, **bad})
    assert msg.startswith(key), msg


def test_overrides_typed(tmp_path):
    """--set style overrides are typed by the same loader, fractions included."""
    p = tmp_path / "c.toml"
    p.write_text('dx = 0.05\nt_end = 1.0\nnu = 0.01\n')
    c = load_case(p, ["dx=1/40", "solver.ppe_tol=1e-6", "output.vtk=false"])
    assert c.dx == 0.025 and c.solver.ppe_tol == 1e-6 and c.output.vtk is False
    with pytest.raises(CaseError, match="solver.nope"):
        load_case(p, ["solver.nope=1"])
    # a case without [[phase]] tables has one phase named "fluid", which --set reaches by that name
    assert load_case(p, ["phase.fluid.rho0=2"]).phases[0].rho0 == 2.0
    assert load_case(p, ["phase.fluid.rho0=1.0"]).phases == load_case(p).phases
    with pytest.raises(CaseError, match="no phase named 'water'"):
        load_case(p, ["phase.water.rho0=2"])


@pytest.mark.parametrize("text", ["", "   \n", "dx = = 1", "\x00\x01\xff\xfe", "[[phase]\nname='a'", "dx = 0.05\ndx = 0.1"])
def test_malformed_files(tmp_path, text):
    """Empty, binary and syntactically broken files give one-line CaseErrors naming the file."""
    p = tmp_path / "bad.toml"
    p.write_bytes(text.encode("latin-1"))
    with pytest.raises(CaseError) as e:
        load_case(p)
    assert str(p) in str(e.value) and "\n" not in str(e.value)


def test_dimensionless_form_matches_dimensional():
    """The dimensionless TC1 case resolves to Hysing's dimensional values and runs the same steps."""
    import numpy as np

    from warpsph.simulation import Simulation

    root = Path(__file__).resolve().parents[1] / "cases"
    a = load_case(root / "bubble_hysing_tc1.toml", ["dx=0.05"])
    b = load_case(root / "bubble_hysing_tc1_dimensionless.toml", ["dx=0.05"])
    assert b.phases[0].rho0 == 1000.0 and abs(b.phases[0].mu - 10.0) < 1e-12 and abs(b.phases[1].mu - 1.0) < 1e-12
    assert abs(b.surface_tension.sigma - 24.5) < 1e-12 and b.gravity == (0.0, -0.98)
    sa, sb = Simulation(a, "cpu"), Simulation(b, "cpu")
    sa.advance_to(0.01)
    sb.advance_to(0.01)
    assert sa.steps == sb.steps
    fa, fb = sa.fields(), sb.fields()
    assert np.allclose(fa["x"], fb["x"], atol=1e-6) and np.allclose(fa["v"], fb["v"], atol=1e-6)


def test_dimensionless_errors():
    """Missing or conflicting dimensionless keys name the key."""
    base = {"dx": 0.05, "t_end": 1.0, "domain": {"lower": [0, 0], "upper": [1, 2]},
            "phase": [{"name": "l", "fill": "remaining"}, {"name": "b", "fill": {"circle": {"center": [0.5, 0.5], "radius": 0.25}}}]}
    d = dict(base, dimensionless={"Re": 35, "rho_ratio": 10, "mu_ratio": 10, "length": 0.5, "g": 0.98, "heavy": "l"})
    assert _err(d).startswith("dimensionless.light")
    d = dict(base, dimensionless={"Re": 35, "rho_ratio": 10, "mu_ratio": 10, "length": 0.5, "g": 0.98, "heavy": "l", "light": "b", "Pe": 1})
    assert _err(d).startswith("dimensionless.Pe")
    ok = {"Re": 35, "rho_ratio": 10, "mu_ratio": 10, "length": 0.5, "g": 0.98, "heavy": "l", "light": "b"}
    assert _err(dict(base, dimensionless={**ok, "rho_ratio": 0.1})).startswith("dimensionless.rho_ratio")
    assert _err(dict(base, dimensionless={**ok, "light": "l"})).startswith("dimensionless.light")
    assert _err(dict(base, dimensionless={**ok, "Bo": "ten"})).startswith("dimensionless.Bo")
    third = dict(base, phase=base["phase"] + [{"name": "c", "fill": {"circle": {"center": [0.5, 1.5], "radius": 0.1}}}])
    assert _err(dict(third, dimensionless=ok)).startswith("phase: the dimensionless form describes two phases")


@pytest.mark.parametrize("key", sorted(RETIRED))
def test_a_retired_key_is_refused_naming_it(key):
    """A case file that sets a retired key (even at the value it had by default) fails with one line naming the key and
    saying that it was retired."""
    table, name = key.split(".")
    value = RETIRED[key]
    value = "auto" if callable(value) and table == "surface_tension" else ("full" if callable(value) else value)
    d = {**BASE, table: {name: value}, **({"surface_tension": {"sigma": 0.0, name: value}} if table == "surface_tension" else {})}
    msg = _err(d)
    assert msg.startswith(key) and "retired" in msg, msg


def test_resolved_toml_with_retired_keys_at_their_defaults_loads():
    """A resolved.toml written by an older version (a [provenance] table) holds retired keys at the values every run then
    had: it loads, and the same file with a retired variant does not."""
    old = {**BASE, "provenance": {"warpsph": "0.1.0"},
           "solver": {"reprojection": "rate", "eta2_factor": 1e-4, "hydrostatic": "split", "ppe_precond": "auto", "seed": 0},
           "shifting": {"form": "xu", "interface_factor": 1.0}}
    assert case_from_dict(old) == case_from_dict(BASE)
    two = {**BASE, "provenance": {}, "surface_tension": {"sigma": 0.5, "force": "balanced", "fringe": "drop"},
           "phase": [{"name": "a", "rho0": 1.0}, {"name": "b", "rho0": 2.0, "fill": {"circle": {"center": [0.5, 0.5], "radius": 0.2}}}],
           "solver": {"hydrostatic": "full"}}
    case_from_dict(two)
    with pytest.raises(CaseError, match="solver.reprojection: this key was retired"):
        case_from_dict({**old, "solver": {"reprojection": "step"}})
    with pytest.raises(CaseError, match="surface_tension.force"):
        case_from_dict({**two, "surface_tension": {"sigma": 0.5, "force": "mean"}})  # not what a ratio of 2 resolved to


def test_density_relaxation_default_follows_surface_tension():
    """solver.density_relaxation unset resolves when the case loads: 0.01 with a surface tension, 0 without
    (docs/limits.md); an explicit value is kept and one outside [0, 1] fails naming the key."""
    root = Path(__file__).resolve().parents[1] / "cases"
    assert load_case(root / "bubble_hysing_tc1.toml").solver.density_relaxation == 0.01
    assert case_to_dict(load_case(root / "bubble_hysing_tc1.toml"))["solver"]["density_relaxation"] == 0.01
    assert load_case(root / "rayleigh_taylor.toml").solver.density_relaxation == 0.0
    assert load_case(root / "couette.toml", ["solver.density_relaxation=0.02"]).solver.density_relaxation == 0.02
    with pytest.raises(CaseError, match="solver.density_relaxation"):
        case_from_dict({**BASE, "solver": {"density_relaxation": 1.5}})


def test_top_level_key_below_a_phase_is_explained(tmp_path):
    """TOML puts every key below a [[phase]] header into that phase: a case key written there is refused with a hint."""
    p = tmp_path / "c.toml"
    p.write_text('dx = 0.05\nt_end = 0.1\nnu = 0.01\n[[phase]]\nname = "a"\nrho0 = 1.0\ngravity = [0.0, -1.0]\n')
    with pytest.raises(CaseError, match=r"phase\[0\]\.gravity: unknown key \(a gravity for the case belongs above the first"):
        load_case(p)
