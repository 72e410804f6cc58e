"""Initial and exact velocity fields given as expressions, and the jittered start (case keys phase.velocity,
exact_velocity, jitter, seed; metric velocity_error)."""

import math
import re

import numpy as np
import pytest

from warpsph.case.particles import build_particles
from warpsph.errors import CaseError
from warpsph.case.load import case_from_dict, case_to_dict
from warpsph.case.expression import Expression

TG = ["-cos(2*pi*x)*sin(2*pi*y)", "sin(2*pi*x)*cos(2*pi*y)"]


def periodic_case(**over):
    d = {"name": "tg", "dx": 0.05, "t_end": 0.05, "nu": 0.01,
         "domain": {"lower": [0.0, 0.0], "upper": [1.0, 1.0], "periodic": [True, True]},
         "phase": [{"name": "fluid", "rho0": 1.0, "velocity": TG}]}
    d.update(over)
    return case_from_dict(d)


def test_expression_values():
    """Arithmetic, constants, functions and where() evaluate elementwise like numpy."""
    x = np.linspace(-1.0, 1.0, 7)
    y = np.linspace(0.5, 2.0, 7)
    assert np.allclose(Expression("2*x**2 - y/4 + e", ("x", "y"))(x=x, y=y), 2 * x**2 - y / 4 + math.e)
    assert np.allclose(Expression("exp(-x)*cos(pi*y) + atan2(y, x)", ("x", "y"))(x=x, y=y),
                       np.exp(-x) * np.cos(np.pi * y) + np.arctan2(y, x))
    assert np.allclose(Expression("where(x < 0, -1, sqrt(abs(x)))", ("x",))(x=x), np.where(x < 0, -1, np.sqrt(abs(x))))
    assert Expression("3", ("x", "y"))(x=x, y=y).shape == x.shape  # a constant broadcasts to the points


@pytest.mark.parametrize("text, words", [
    ("__import__('os').system('true')", "unknown function"),
    ("x.real", "not allowed"),
    ("z + 1", "unknown name 'z'"),
    ("sin(x, y)", "sin takes 1 argument"),
    ("x[0]", "not allowed"),
    ("x if y else 1", "not allowed"),
    ("'a'", "not a number"),
    ("x % 2", "only + - * / **"),
    ("1 +", "cannot parse"),
    ("lambda: 1", "not allowed"),
])
def test_expression_refuses(text, words):
    """Anything but arithmetic of the allowed names is refused when parsed, with the reason."""
    with pytest.raises(ValueError) as e:
        Expression(text, ("x", "y"))
    assert words in str(e.value), str(e.value)


@pytest.mark.parametrize("over, key", [
    ({"phase": [{"name": "f", "rho0": 1.0, "velocity": ["x", "q"]}]}, "phase[0].velocity[1]"),
    ({"phase": [{"name": "f", "rho0": 1.0, "velocity": ["t", "0"]}]}, "phase[0].velocity[0]"),  # no t at the start
    ({"phase": [{"name": "f", "rho0": 1.0, "velocity": [1.0]}]}, "phase[0].velocity"),
    ({"exact_velocity": ["open('f')", "0"]}, "exact_velocity[0]"),
    ({"metrics": ["velocity_error"]}, "metrics"),  # needs exact_velocity
    ({"jitter": 0.5}, "jitter"),
    ({"jitter": -0.1}, "jitter"),
    ({"seed": -1}, "seed"),
])
def test_bad_fields_named(over, key):
    """A bad expression, a metric without its exact field and an out-of-range jitter fail with one line naming the key."""
    with pytest.raises(CaseError) as e:
        periodic_case(**over)
    msg = str(e.value)
    assert msg.startswith(key) and "\n" not in msg, msg


def test_initial_velocity_per_phase():
    """Each phase's velocity (numbers or expressions) is set at its particles; walls stay at rest."""
    case = case_from_dict({
        "name": "two", "dx": 0.05, "t_end": 0.1, "nu": 0.01, "domain": {"lower": [0, 0], "upper": [1, 1]},
        "phase": [{"name": "out", "rho0": 1.0, "fill": "remaining", "velocity": [0.5, 0]},
                  {"name": "in", "rho0": 1.0, "velocity": ["-(y - 0.5)", "x - 0.5"],
                   "fill": {"circle": {"center": [0.5, 0.5], "radius": 0.2}}}]})
    arr, nf = build_particles(case)
    x, v, ph = arr["x"][:nf], arr["v"][:nf], arr["phase"][:nf]
    assert np.allclose(v[ph == 0], [0.5, 0.0])
    assert np.allclose(v[ph == 1, 0], -(x[ph == 1, 1] - 0.5)) and np.allclose(v[ph == 1, 1], x[ph == 1, 0] - 0.5)
    assert np.all(arr["v"][nf:] == 0.0)


def test_non_finite_velocity_refused():
    """A field that is not finite at a particle is a CaseError naming the phase's component and the place."""
    case = periodic_case(phase=[{"name": "f", "rho0": 1.0, "velocity": ["1/(x - x)", "0"]}])
    with pytest.raises(CaseError, match=r"phase\[0\]\.velocity\[0\]: not finite at x = "):
        build_particles(case)


def test_jitter_reproducible_and_inside():
    """The jittered start moves each fluid particle by at most jitter * dx per axis, the same for the same seed, and keeps
    every phase on its lattice sites."""
    base, nf = build_particles(periodic_case())
    a, _ = build_particles(periodic_case(jitter=0.2, seed=3))
    b, _ = build_particles(periodic_case(jitter=0.2, seed=3))
    c, _ = build_particles(periodic_case(jitter=0.2, seed=4))
    assert np.array_equal(a["x"], b["x"]) and not np.array_equal(a["x"], c["x"])
    d = a["x"][:nf] - base["x"][:nf]
    assert np.abs(d).max() <= 0.2 * 0.05 + 1e-12 and np.abs(d).max() > 0.1 * 0.05
    assert np.array_equal(a["phase"], base["phase"]) and np.array_equal(a["m"], base["m"])
    # the initial velocity is the field at the jittered position, not at the lattice site
    assert np.allclose(a["v"][:nf, 0], -np.cos(2 * np.pi * a["x"][:nf, 0]) * np.sin(2 * np.pi * a["x"][:nf, 1]))


def test_round_trip_keeps_fields():
    """resolved.toml writes the fields back as strings that load to the same case."""
    case = periodic_case(exact_velocity=TG, metrics=["velocity_error"], jitter=0.05, seed=2,
                         phase=[{"name": "fluid", "rho0": 1.0, "velocity": [1, "2*y"]}])
    d = case_to_dict(case)
    assert d["phase"][0]["velocity"] == ["1", "2*y"] and d["jitter"] == 0.05
    assert case_from_dict(d) == case


def test_exact_field_not_finite_stops_the_run():
    """An exact_velocity that is not finite at a particle stops the run with a diagnostic instead of writing inf."""
    from warpsph.simulation import Simulation, SimulationError

    sim = Simulation(periodic_case(exact_velocity=["1/(t - t)", "0"], metrics=["velocity_error"]), "cpu")
    with pytest.raises(SimulationError, match=r"exact_velocity\[0\]: not finite at x = .* t = 0 s"):
        sim.metrics()


def test_taylor_green_decays_at_the_viscous_rate():
    """The Taylor-Green vortex at 25 across to t = 2 s (cases/taylor_green.toml): its kinetic energy's decay rate within 5 %
    of the exact 4 nu k^2 = 1.579 1/s and the velocity error L1 / U within 6 %: the convergence table's figures at this
    resolution (docs/validation.md, Taylor-Green: 3.8 % and 4.3 %) with a margin, bounds a more accurate scheme meets."""
    from warpsph.case.load import load_case
    from warpsph.reference.scores import decay_scores
    from warpsph.simulation import Simulation
    from pathlib import Path

    case = load_case(Path(__file__).resolve().parents[1] / "cases/taylor_green.toml", ["dx=0.04"])
    sim = Simulation(case, "cpu")
    rows = [sim.metrics() | {"t": 0.0}]
    for k in range(1, 21):
        sim.advance_to(0.1 * k)
        rows.append(sim.metrics() | {"t": sim.t})
    e = decay_scores({key: np.array([r[key] for r in rows]) for key in rows[0]})
    assert abs(e["decay_err"]) <= 0.05 and e["l1_max"] <= 0.06, e


def test_rate_reprojection_leaves_no_divergence_of_the_flow_behind():
    """The Taylor-Green vortex at 25 across to t = 0.25 s at half the default step (fixed by solver.dt_max). The motion of
    the particles from r^n to r* changes u^n's divergence at the rate S = -grad u : grad u^T, here
    (2 pi U)^2 (cos 4 pi x + cos 4 pi y) (the continuum pressure source); a projection that relaxed only the share gamma of
    that change per step would leave (dt_ref - dt) S behind. The projection at a rate measures u^n's share at r^n, so the
    change is projected whole: under 15 % of that amount is left (measured 5 %; measuring it at r* left 98 %)."""
    import warp as wp

    from warpsph.case.load import load_case
    from warpsph.simulation import Simulation
    from warpsph.sph.viscosity import compute_velocity_gradient
    from pathlib import Path

    path, t_end = Path(__file__).resolve().parents[1] / "cases/taylor_green.toml", 0.25
    dt = 0.5 * Simulation(load_case(path, ["dx=0.04"]), "cpu").limits.reference_dt(1.0)
    sim = Simulation(load_case(path, ["dx=0.04", f"solver.dt_max={dt}"]), "cpu")
    sim.advance_to(t_end)
    s = sim.scheme
    nf = s.state.fluid_count
    s.refresh()
    grad = wp.zeros(nf, dtype=wp.mat22)
    wp.launch(compute_velocity_gradient, dim=nf, inputs=[s.state.x, s.state.v, s.theta, s.state.tag, s.neighbors.start,
                                                         s.neighbors.nbr, s.params], outputs=[grad])
    g = grad.numpy().astype(np.float64)
    d = g[:, 0, 0] + g[:, 1, 1]  # the PPE source's difference-form divergence of u^n at r^n
    x = s.state.x.numpy()[:nf].astype(np.float64)
    pattern = (2 * np.pi) ** 2 * math.exp(-16 * np.pi ** 2 * sim.case.nu * t_end) * (np.cos(4 * np.pi * x[:, 0]) + np.cos(4 * np.pi * x[:, 1]))
    expected = sim.limits.reference_dt(sim.u_max) - dt  # (1 - gamma) dt_ref [s]
    share = (d @ pattern) / (pattern @ pattern) / expected
    assert abs(share) < 0.15, share


@pytest.mark.parametrize("text", ["-(x < 0.5)", "(x < 0.5) - (y < 0.5)", "where(x > 0.5, 1, 0) * 2"])
def test_comparisons_enter_arithmetic(text):
    """A comparison is 1.0 or 0.0, so it can be negated and added (numpy refuses - on booleans)."""
    x = np.array([0.25, 0.75])
    y = np.array([0.75, 0.25])
    v = Expression(text, ("x", "y"))(x=x, y=y)
    assert v.dtype == float and np.all(np.isfinite(v))


@pytest.mark.parametrize("text, words", [
    ("1" + "0" * 400, "out of the range of double precision"),
    ("-" * 1000 + "x", "nested too deeply"),
    ("x+" * 1200 + "x", "limited to 2000 characters"),
])
def test_expression_limits(text, words):
    """Huge literals, deep nesting and overlong text are one-line errors, not tracebacks."""
    with pytest.raises(CaseError) as e:
        periodic_case(phase=[{"name": "f", "rho0": 1.0, "velocity": [text, "0"]}])
    assert words in str(e.value)


def _resume_folder(tmp_path, case_or_dict):
    """A run folder with a (dummy) checkpoint and the given resolved case (a Case, or a dict written as TOML)."""
    import tomli_w

    from warpsph.output.folder import resolved_toml

    out = tmp_path / "run"
    (out / "checkpoints").mkdir(parents=True, exist_ok=True)
    (out / "checkpoints" / "ckpt_000001.npz").write_bytes(b"")
    text = case_or_dict if isinstance(case_or_dict, str) else (
        tomli_w.dumps(case_or_dict) if isinstance(case_or_dict, dict) else resolved_toml(case_or_dict, "cpu"))
    (out / "resolved.toml").write_text(text)
    return out


def test_resume_refuses_a_changed_start(tmp_path):
    """A resume restores the checkpoint's particles and rewrites resolved.toml, so resuming with another start (jitter, seed,
    initial velocity), another dx, physics or scheme is refused with one line naming the key (resolved.toml would otherwise
    record a run that never ran); the end time, the outputs and the PPE solver may change."""
    from warpsph.errors import OutputError
    from warpsph.output.folder import RunWriter

    out = _resume_folder(tmp_path, periodic_case(jitter=0.05, seed=1))
    for same in ({}, {"t_end": 9.0, "output": {"every": 0.3, "vtk": False}, "solver": {"ppe_tol": 1e-10, "ppe_maxiter": 50}},
                 {"metrics": ["v_max", "compressive"]}):
        RunWriter(out, periodic_case(jitter=0.05, seed=1, **same), "cpu", resume=True).check_folder()  # fine
    for over, key in (({"jitter": 0.1}, "jitter"), ({"seed": 2}, "seed"),
                      ({"phase": [{"name": "fluid", "rho0": 1.0, "velocity": ["1", "0"]}]}, "phase[0].velocity"),
                      ({"phase": [{"name": "fluid", "rho0": 2.0, "velocity": TG}]}, "phase[0].rho0"),
                      ({"dx": 0.025}, "dx"), ({"solver": {"cfl": 0.1}}, "solver.cfl"),
                      ({"shifting": {"enabled": False}}, "shifting.enabled"),
                      ({"nu": None, "phase": [{"name": "fluid", "rho0": 1.0, "mu": 0.05, "velocity": TG}]}, "nu")):
        with pytest.raises(OutputError, match=re.escape(f"--resume: {key} = ")):
            RunWriter(out, periodic_case(**{"jitter": 0.05, "seed": 1, **over}), "cpu", resume=True).check_folder()


def test_resume_compares_the_scene_not_the_text(tmp_path):
    """A default wall listed or left out is the same wall; a phase or wall the other side lacks is refused, naming it."""
    from warpsph.errors import OutputError
    from warpsph.output.folder import RunWriter

    box = {"domain": {"lower": [0.0, 0.0], "upper": [1.0, 1.0], "periodic": [True, False]}}
    out = _resume_folder(tmp_path, periodic_case(**box))
    RunWriter(out, periodic_case(**box, walls={"bottom": {}}), "cpu", resume=True).check_folder()  # the same scene
    with pytest.raises(OutputError, match=re.escape("--resume: walls.top.type = 'free-slip' differs")):
        RunWriter(out, periodic_case(**box, walls={"top": {"type": "free-slip"}}), "cpu", resume=True).check_folder()
    two = [{"name": "fluid", "rho0": 1.0, "velocity": TG}, {"name": "drop", "rho0": 1.0, "fill": {"circle": {
        "center": [0.5, 0.5], "radius": 0.2}}}]
    with pytest.raises(OutputError, match=re.escape("--resume: the run has no phase[1]")):
        RunWriter(out, periodic_case(**box, phase=two), "cpu", resume=True).check_folder()


def test_resume_of_an_older_run_fills_its_missing_keys(tmp_path):
    """A resolved.toml written before a key existed is read with today's defaults, as its run ran: a missing jitter reads as
    0 (so a resume with jitter = 0.05 is refused) and a missing density_relaxation in a scene without surface tension as 0."""
    import tomllib

    from warpsph.errors import OutputError
    from warpsph.output.folder import RunWriter, resolved_toml

    old = tomllib.loads(resolved_toml(periodic_case(), "cpu"))
    for k in ("jitter", "seed"):
        old.pop(k, None)
    old["solver"].pop("density_relaxation")
    out = _resume_folder(tmp_path, old)
    RunWriter(out, periodic_case(), "cpu", resume=True).check_folder()
    with pytest.raises(OutputError, match=re.escape("--resume: jitter = 0.05 differs from the run's 0.0")):
        RunWriter(out, periodic_case(jitter=0.05), "cpu", resume=True).check_folder()
    with pytest.raises(OutputError, match=re.escape("--resume: solver.density_relaxation = 0.01 differs from the run's 0.0")):
        RunWriter(out, periodic_case(solver={"density_relaxation": 0.01}), "cpu", resume=True).check_folder()


def test_resume_of_a_retired_scheme_variant_is_refused(tmp_path):
    """A run whose resolved.toml names a scheme variant this version retired is not resumed under today's scheme, which
    would record the run as one scheme: one line names the key; the same file with the variant at its old default resumes."""
    import tomllib

    from warpsph.errors import OutputError
    from warpsph.output.folder import RunWriter, resolved_toml

    old = tomllib.loads(resolved_toml(periodic_case(), "cpu"))
    old["solver"]["reprojection"] = "step"
    out = _resume_folder(tmp_path / "a", old)
    with pytest.raises(OutputError, match=re.escape("--resume: the run used solver.reprojection = 'step'")):
        RunWriter(out, periodic_case(), "cpu", resume=True).check_folder()
    old["solver"]["reprojection"] = "rate"
    RunWriter(_resume_folder(tmp_path / "b", old), periodic_case(), "cpu", resume=True).check_folder()


def test_metrics_do_not_depend_on_their_order():
    """After a step a one-phase scene's number density is the predicted positions' (the step's PPE needed it there): the
    metrics read it at the current positions whatever their order."""
    from pathlib import Path

    from warpsph import metrics
    from warpsph.case.load import load_case
    from warpsph.simulation import Simulation

    sim = Simulation(load_case(Path(__file__).resolve().parents[1] / "cases/taylor_green.toml", ["dx=0.04"]), "cpu")
    sim.advance_to(0.05)
    a = metrics.evaluate(sim, ["disorder", "compressive"])
    b = metrics.evaluate(sim, ["compressive", "disorder"])
    assert a == b
