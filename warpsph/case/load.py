"""Case files: TOML -> the frozen dataclasses of schema.py, every key typed and checked.

Unknown keys are errors that name their dotted path (``output.evry``). Command-line overrides
(``--set solver.ppe_tol=1e-8``) go through the same typed loader. A retired key (RETIRED) in a case file is an
error saying so; in a resolved.toml that a run wrote (it has a [provenance] table) a retired key at the value every
run had then is dropped, so older run folders still load and resume.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
import types
import typing
from dataclasses import fields
from pathlib import Path
from typing import Any

from ..errors import CaseError
from .checks import validate
from .schema import Case, Fill, Phase

_KEY_ALIASES = {"phase": "phases"}  # TOML's [[phase]] fills Case.phases
DIMENSIONLESS_KEYS = {"Re", "Eo", "Bo", "rho_ratio", "mu_ratio", "length", "g", "rho_heavy", "heavy", "light"}


def _fail(path: str, reason: str) -> typing.NoReturn:
    raise CaseError(f"{path}: {reason}")


# ------------------------------------------------------------------------------------------------
# retired keys: scheme variants and tuning constants that no scene needs (the scheme is settled once, docs/method.md)
# ------------------------------------------------------------------------------------------------
def _one_fluid(split: str, full: str):
    return lambda raw: split if len(raw.get("phase") or [{}]) == 1 else full


def _csf_force(raw: dict) -> set[str]:
    rho = [ph.get("rho0", 1.0) for ph in raw.get("phase") or [] if isinstance(ph, dict)] or [1.0]
    return {"auto", "balanced" if max(rho) / min(rho) <= 100.0 else "mean"}


# dotted key -> the value every run had when it left the key out (a function of the raw case where that depended on the
# scene); what replaced each is in CHANGELOG.md
RETIRED: dict[str, Any] = {
    "solver.eta2_factor": 1e-4, "solver.void_stop": 0.4, "solver.beta_max": 10.0, "solver.viscous": "morris",
    "solver.viscosity_mean": "harmonic", "solver.viscous_transpose": True, "solver.viscous_transpose_density": "pair",
    "solver.density_relaxation_form": "velocity", "solver.reprojection": "rate", "solver.divergence": "difference",
    "solver.compensated": False, "solver.laplacian_correction": False, "solver.hydrostatic": _one_fluid("split", "full"),
    "solver.ppe_precond": "auto", "solver.ppe_auto_threshold": 8000, "solver.ppe_amg": "rs",
    "solver.ppe_rebuild_factor": 1.5, "solver.ppe_rebuild_every": 100, "solver.ppe_graph": True,
    "solver.pressure_gauge": "mean", "solver.seed": 0,
    "shifting.form": "xu", "shifting.diffusion": 2.0, "shifting.speed_floor": 0.0, "shifting.interface_factor": 1.0,
    "shifting.conserve_centroid": False,
    "surface_tension.eps_normal": 0.01, "surface_tension.force": _csf_force, "surface_tension.curvature": "particle",
    "surface_tension.fringe": "drop",
}


def _retired_uses(data: dict) -> tuple[list[tuple[str, Any]], list[str]]:
    """(refused, dropped): the retired keys of a raw case that are an error (any in a case file; in a run's resolved.toml
    one holding a value other than every run's then) and those a resolved.toml holds at that value."""
    written_by_a_run = isinstance(data.get("provenance"), dict)
    refused, dropped = [], []
    for dotted, former in RETIRED.items():
        table, key = dotted.split(".")
        node = data.get(table)
        if not isinstance(node, dict) or key not in node:
            continue
        allowed = former(data) if callable(former) else former
        allowed = allowed if isinstance(allowed, set) else {allowed}
        if written_by_a_run and node[key] in allowed:
            dropped.append(dotted)
        else:
            refused.append((dotted, node[key]))
    return refused, dropped


def retired_values(data: dict) -> list[tuple[str, Any]]:
    """The retired keys a raw case sets, with their values, that make it a scheme this version no longer has."""
    return _retired_uses(data)[0]


def _drop_retired(data: dict) -> None:
    """Remove retired keys from a raw case: silently from a run's resolved.toml where they hold the value every run then
    had; any other use is a CaseError naming the key."""
    refused, dropped = _retired_uses(data)
    if refused:
        _fail(refused[0][0], "this key was retired: the scheme it chose is settled (CHANGELOG.md says what replaced it); "
                             "remove it from the case")
    for dotted in dropped:
        table, key = dotted.split(".")
        del data[table][key]


# ------------------------------------------------------------------------------------------------
# typed conversion
# ------------------------------------------------------------------------------------------------
def _convert(tp: Any, value: Any, path: str) -> Any:
    origin = typing.get_origin(tp)
    args = typing.get_args(tp)
    if origin in (typing.Union, types.UnionType):
        if value is None:
            return None
        return _convert(next(a for a in args if a is not type(None)), value, path)
    if tp is bool:
        if not isinstance(value, bool):
            _fail(path, f"expected true or false, got {value!r}")
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            _fail(path, f"expected an integer, got {value!r}")
        return value
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            _fail(path, f"expected a number, got {value!r}")
        if math.isnan(float(value)):
            _fail(path, "expected a number, got nan")
        return float(value)
    if tp is str:
        if not isinstance(value, str):
            _fail(path, f"expected a string, got {value!r}")
        return value
    if origin is tuple:
        if not isinstance(value, (list, tuple)):
            _fail(path, f"expected a list, got {value!r}")
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_convert(args[0], v, f"{path}[{k}]") for k, v in enumerate(value))
        if len(value) != len(args):
            _fail(path, f"expected a list of {len(args)} values, got {len(value)}")
        return tuple(_convert(a, v, f"{path}[{k}]") for k, (a, v) in enumerate(zip(args, value)))
    if origin is dict:
        if not isinstance(value, dict):
            _fail(path, f"expected a table, got {value!r}")
        return {str(k): _convert(args[1], v, f"{path}.{k}") for k, v in value.items()}
    if dataclasses.is_dataclass(tp):
        return _build(tp, value, path)
    raise TypeError(f"unsupported annotation {tp} at {path}")  # a programming error, not user input


def _unknown_key(cls: type, key: str, dotted: str) -> typing.NoReturn:
    top = {f.name for f in fields(Case)} | set(_KEY_ALIASES)
    if cls is Phase and key in top:  # TOML puts every key after [[phase]] into that phase's table
        _fail(dotted, f"unknown key (a {key} for the case belongs above the first [[phase]]: TOML puts every key below a "
                      "[[phase]] header into that phase)")
    _fail(dotted, "unknown key")


def _build(cls: type, data: Any, path: str) -> Any:
    if isinstance(data, cls):
        return data
    if not isinstance(data, dict):
        _fail(path or "case", f"expected a table, got {data!r}")
    hints = typing.get_type_hints(cls)
    names = {f.name for f in fields(cls)} - {"source"}
    kwargs = {}
    for key, value in data.items():
        name = _KEY_ALIASES.get(key, key) if cls is Case else key
        dotted = f"{path}.{key}" if path else key
        if cls is Fill and key == "union":
            dotted = path  # a list of fills: its parts are fill[k], as the case file writes them
        if cls is Case and key == "provenance" and isinstance(value, dict):
            continue  # written by warpsph into resolved.toml; informational
        if name not in names:
            _unknown_key(cls, key, dotted)
        kwargs[name] = _convert(hints[name], value, dotted)
    missing = [f.name for f in fields(cls) if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
               and f.name not in kwargs]
    if missing:
        _fail(f"{path}.{missing[0]}" if path else missing[0], "required key is missing")
    return cls(**kwargs)


# ------------------------------------------------------------------------------------------------
# the raw forms a case file may use
# ------------------------------------------------------------------------------------------------
def _velocity_from_raw(raw: Any) -> Any:
    """A velocity's components may be numbers or expression strings; both are kept as strings."""
    if isinstance(raw, (list, tuple)):
        return [str(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else v for v in raw]
    return raw


def _fill_from_raw(raw: Any, path: str) -> Any:
    """Accept the string "remaining" as a shorthand for { remaining = true }, a list of shapes as { union = [...] }."""
    if raw == "remaining":
        return {"remaining": True}
    if isinstance(raw, str):
        _fail(path, f'unknown fill {raw!r}; use "remaining", a table (circle, ellipse, box, sine) or a list of tables')
    if isinstance(raw, dict) and "union" in raw:
        _fail(f"{path}.union", "unknown key; give a union of shapes as a list: fill = [{ circle = ... }, ...]")
    if isinstance(raw, list):
        if not raw:
            _fail(path, "an empty list of fills covers nothing")
        for k, part in enumerate(raw):
            if not isinstance(part, dict):
                _fail(f"{path}[{k}]", f"expected a shape table (circle, ellipse, box, sine), got {part!r}")
        return {"union": raw}
    return raw


def _phases_from_raw(raw_phases: Any) -> tuple[Phase, ...]:
    if not isinstance(raw_phases, list):
        _fail("phase", "expected [[phase]] tables")
    out = []
    for k, ph in enumerate(raw_phases):
        if not isinstance(ph, dict):
            _fail(f"phase[{k}]", "expected a table")
        ph = dict(ph)
        if "fill" in ph:
            ph["fill"] = _fill_from_raw(ph["fill"], f"phase[{k}].fill")
        if "velocity" in ph:
            ph["velocity"] = _velocity_from_raw(ph["velocity"])
        out.append(_build(Phase, ph, f"phase[{k}]"))
    return tuple(out)


def _positive(path: str, v: float) -> None:
    if not (v > 0 and math.isfinite(v)):
        _fail(path, f"must be a positive finite number, got {v!r}")


def resolve_dimensionless(data: dict) -> dict:
    """Turn a ``[dimensionless]`` table (seed Eqs. 8-9) into dimensional phase values, sigma and gravity.

    Re = rho_H sqrt(g) L^(3/2) / mu_H and Eo (= Bo) = rho_H g L^2 / sigma, with L = ``length`` (the bubble diameter in
    the seed), rho_L = rho_H / rho_ratio and mu_L = mu_H / mu_ratio. ``heavy`` and ``light`` name the two [[phase]]
    tables, which then give only name and fill.
    """
    dim = data.pop("dimensionless")
    if not isinstance(dim, dict):
        _fail("dimensionless", "expected a table")
    for k in dim:
        if k not in DIMENSIONLESS_KEYS:
            _fail(f"dimensionless.{k}", "unknown key")
    for k in ("Re", "rho_ratio", "mu_ratio", "length", "g", "heavy", "light"):
        if k not in dim:
            _fail(f"dimensionless.{k}", "required key is missing")
    if "Eo" in dim and "Bo" in dim:
        _fail("dimensionless.Bo", "give Eo or Bo, not both (they are the same group)")
    num = {k: _convert(float, dim[k], f"dimensionless.{k}") for k in ("Re", "rho_ratio", "mu_ratio", "length", "g")}
    for k, v in num.items():
        _positive(f"dimensionless.{k}", v)
    if num["rho_ratio"] < 1.0:
        _fail("dimensionless.rho_ratio", f"is rho_heavy / rho_light, so at least 1, got {num['rho_ratio']:g}: swap heavy and light")
    rho_h = _convert(float, dim.get("rho_heavy", 1.0), "dimensionless.rho_heavy")
    _positive("dimensionless.rho_heavy", rho_h)
    length, g = num["length"], num["g"]
    mu_h = rho_h * math.sqrt(g) * length**1.5 / num["Re"]
    phases = data.get("phase")
    if not isinstance(phases, list):
        _fail("phase", "the dimensionless form needs the two [[phase]] tables named by heavy and light")
    names = {ph.get("name") for ph in phases if isinstance(ph, dict)}
    for role in ("heavy", "light"):
        if dim[role] not in names:
            _fail(f"dimensionless.{role}", f"no [[phase]] named {dim[role]!r}")
    if dim["heavy"] == dim["light"]:
        _fail("dimensionless.light", f"names the same phase as dimensionless.heavy ({dim['heavy']!r}); the form is for two phases")
    if len(phases) != 2:
        _fail("phase", f"the dimensionless form describes two phases (heavy and light), got {len(phases)}; give a third phase "
                       "in the dimensional form")
    for ph in phases:
        for key in ("rho0", "mu"):
            if key in ph:
                _fail(f"phase.{ph.get('name')}.{key}", "comes from [dimensionless]; leave it out")
        if ph.get("name") == dim["heavy"]:
            ph["rho0"], ph["mu"] = rho_h, mu_h
        elif ph.get("name") == dim["light"]:
            ph["rho0"], ph["mu"] = rho_h / num["rho_ratio"], mu_h / num["mu_ratio"]
    if "gravity" in data:
        _fail("gravity", "comes from dimensionless.g; leave it out")
    data["gravity"] = [0.0, -g]
    eo_key = "Eo" if "Eo" in dim else "Bo"
    if dim.get(eo_key) is not None:
        eo = _convert(float, dim[eo_key], f"dimensionless.{eo_key}")
        _positive(f"dimensionless.{eo_key}", eo)
        st = dict(data.get("surface_tension") or {})
        if "sigma" in st:
            _fail("surface_tension.sigma", "comes from dimensionless.Eo; leave it out")
        st["sigma"] = rho_h * g * length**2 / eo
        data["surface_tension"] = st
    return data


# ------------------------------------------------------------------------------------------------
# public entry points
# ------------------------------------------------------------------------------------------------
def case_from_dict(data: dict, source: str = "") -> Case:
    """Build and validate a Case from a plain dict (the parsed TOML)."""
    data = _deepcopy(data)
    _drop_retired(data)
    if "dimensionless" in data:
        data = resolve_dimensionless(data)
    if "phase" in data and "phases" in data:
        _fail("phase", "give the phases as [[phase]] tables only")
    raw_phases = data.pop("phase", data.pop("phases", None))
    if raw_phases is not None:
        data["phases"] = _phases_from_raw(raw_phases)
    if "exact_velocity" in data:
        data["exact_velocity"] = _velocity_from_raw(data["exact_velocity"])
    case = dataclasses.replace(_build(Case, data, ""), source=source)
    return validate(case)


def parse_override(text: str) -> tuple[list[str], Any]:
    """Parse ``key.sub=value`` (value in TOML syntax, bare words taken as strings, fractions such as 1/80 as numbers)."""
    if "=" not in text:
        raise CaseError(f"--set {text}: expected key=value")
    key, _, value = text.partition("=")
    key = key.strip()
    if not key:
        raise CaseError(f"--set {text}: empty key")
    try:
        parsed = tomllib.loads(f"v = {value.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        parsed = value.strip()
    if isinstance(parsed, str) and "/" in parsed:
        num, _, den = parsed.partition("/")
        try:
            parsed = float(num) / float(den)
        except (ValueError, ZeroDivisionError):
            pass
    return key.split("."), parsed


def _phase_node(node: dict, parts: list[str], k: int) -> dict:
    """The [[phase]] table that ``phase.<name>`` (parts[k], parts[k + 1]) of an override names."""
    name = parts[k + 1] if k + 1 < len(parts) else ""
    if name == "fluid" and "phase" not in node and "phases" not in node:
        node["phase"] = [{"name": "fluid"}]  # a case without [[phase]] tables: its one phase, Phase()'s defaults
    for ph in node.get("phase", []):
        if ph.get("name", "fluid") == name:
            return ph
    raise CaseError(f"{'.'.join(parts)}: no phase named {name!r}")


def _set_in_phase(ph: dict, parts: list[str], rest: list[str], k: int, value: Any) -> None:
    node = ph
    for depth, sub in enumerate(rest[:-1]):
        node = node.setdefault(sub, {})
        if not isinstance(node, dict):
            where = ".".join(parts[: k + 3 + depth])
            raise CaseError(f"{'.'.join(parts)}: {where} is {node!r}, not a table; override it whole (--set {where}=...)")
    node[rest[-1]] = value


def _apply_one(data: dict, parts: list[str], value: Any) -> None:
    node = data
    for k, part in enumerate(parts[:-1]):
        if part in ("phase", "phases") and k + 1 < len(parts) and parts[k + 1].isdigit():
            raise CaseError(f"{'.'.join(parts)}: override phases with phase.NAME.key")
        if part == "phase":
            _set_in_phase(_phase_node(node, parts, k), parts, parts[k + 2:], k, value)
            return
        nxt = node.setdefault(part, {})
        if not isinstance(nxt, dict):
            raise CaseError(f"{'.'.join(parts)}: {part} is not a table")
        node = nxt
    node[parts[-1]] = value


def apply_overrides(data: dict, overrides: dict[str, Any] | list[str] | None) -> dict:
    """A copy of ``data`` with dotted-key overrides applied (strings ``k=v`` or a mapping)."""
    data = _deepcopy(data)
    if not overrides:
        return data
    if isinstance(overrides, dict):
        items = [(k.split("."), v) for k, v in overrides.items()]
    else:
        items = [parse_override(o) for o in overrides]
    for parts, value in items:
        _apply_one(data, parts, value)
    return data


def _deepcopy(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {k: _deepcopy(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_deepcopy(v) for v in obj]
    return obj


def read_case_dict(path: str | Path) -> dict:
    """Parse a TOML case file into a dict; any read or syntax problem is a one-line CaseError."""
    p = Path(path)
    try:
        raw = p.read_bytes()
    except FileNotFoundError:
        raise CaseError(f"{p}: no such file") from None
    except IsADirectoryError:
        raise CaseError(f"{p}: is a directory, expected a TOML case file") from None
    except OSError as e:
        raise CaseError(f"{p}: cannot read ({e.strerror})") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise CaseError(f"{p}: not a text file (invalid UTF-8)") from None
    if not text.strip():
        raise CaseError(f"{p}: the file is empty")
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise CaseError(f"{p}: TOML syntax error: {str(e).splitlines()[0]}") from None


def load_case(path: str | Path, overrides: dict[str, Any] | list[str] | None = None) -> Case:
    """Read, override, type and validate a case file; errors name the file and the dotted key."""
    data = apply_overrides(read_case_dict(path), overrides)
    try:
        return case_from_dict(data, source=str(path))
    except CaseError as e:
        raise CaseError(f"{path}: {e}") from None


def case_to_dict(case: Case) -> dict:
    """Every value of the case (defaults included) as a TOML-ready dict; inverse of case_from_dict."""

    def conv(v: Any) -> Any:
        if dataclasses.is_dataclass(v):
            out = {}
            for f in fields(v):
                val = getattr(v, f.name)
                if f.name == "source" or val is None:
                    continue  # TOML has no null: an absent key means the default None
                if isinstance(v, Fill) and (val is False or val == ()):
                    continue
                out[f.name] = conv(val)
            return out
        if isinstance(v, tuple):
            return [conv(x) for x in v]
        if isinstance(v, dict):
            return {k: conv(x) for k, x in v.items()}
        return v

    d = conv(case)
    d["phase"] = d.pop("phases")
    for ph in d["phase"]:  # a union is written as the case file gives it: a list of shape tables
        if "union" in ph.get("fill", {}):
            ph["fill"] = ph["fill"]["union"]
    return d


