"""How far round-off alone moves Hysing TC1's metrics: an ensemble of runs whose start differs by a tiny jitter.

Member 0 is the case as it is (its metrics.csv equals the plain run's in every column the plain run has); member k >= 1 starts with every
fluid particle moved by eps * dx * U(-1, 1) in x and y (numpy's default_rng(k)), eps = 1e-5 by default, below what
the flow's own disorder reaches within a few steps. The spread of y_c(3), v_c,max and c_min over the members is the
resolution at which one run's error can be read (docs/validation.md section 2.8). Each member also records the
fluid's net volume flux (metric "net_flux"), which an incompressible flow in the closed box does not have, and the
summary gives the metrics with it taken out (v_c - flux_y, y_c - its time integral) beside the plain ones.

Usage:
    python benchmarks/tc1_ensemble.py --dx 1/80 --members 6 --out out/ens80 [--first K] [--device cuda] [--set KEY=VALUE ...]
A member whose folder holds a finished run is read, not rerun; one with checkpoints resumes (--deadline S stops
starting members after S seconds, so a device call can end cleanly and the next one go on).
    python benchmarks/tc1_ensemble.py --score RUN [RUN ...]
scores finished run folders (any with metrics.csv and resolved.toml, e.g. seeds run apart or archived), grouped by their dx,
with the standard error of each mean beside the spread.
"""

from __future__ import annotations

import argparse
import csv
import sys
import time
import tomllib
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from warpsph.config import CaseError, load_case  # noqa: E402
from warpsph.io.run import OutputError, run_member  # noqa: E402
from warpsph.plot import read_metrics  # noqa: E402
from warpsph.reference import HYSING_TC1, bubble_errors, bubble_summary, hysing_scores  # noqa: E402

KEYS = ("y_c_3", "v_max", "c_min")


def member_errors(run: Path) -> tuple[dict, dict]:
    """(errors against TP2D and the curves' rms against MooNMD, the errors without the net flux or {} if not recorded)."""
    m = read_metrics(run)
    t, y, v, c = m["t"], m["y_c"], m["v_c"], m["circularity"]
    e = hysing_scores(m, 1)[1]
    if "flux_y" not in m:
        return e, {}
    f = m["flux_y"]
    drift = np.concatenate([[0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(t))])
    return e, bubble_errors(bubble_summary(t, y - drift, v - f, c), HYSING_TC1)


def row_of(run: Path, member) -> dict:
    e, ef = member_errors(run)
    return {"member": member, **{f"err_{q}": 100 * e[f"err_{q}"] for q in KEYS},
            **{f"fluxfree_err_{q}": 100 * ef[f"err_{q}"] for q in KEYS if ef},
            **{q: x for q, x in e.items() if q.startswith("rms_")}}


def summarise(rows: list[dict], dx: str) -> None:
    """Mean ± sample standard deviation (and the mean's standard error) of each error over the rows of one dx."""
    for pre, label in (("err_", "errors"), ("fluxfree_err_", "errors without the net flux")):
        if not all(f"{pre}y_c_3" in r for r in rows):
            continue
        a = np.array([[r[f"{pre}{q}"] for q in KEYS] for r in rows])
        sd = a.std(axis=0, ddof=1) if len(a) > 1 else np.full(3, np.nan)
        print(f"dx = {dx}, {len(a)} members, {label}: "
              + "  ".join(f"{q} {a[:, i].mean():+.3f} ± {sd[i]:.3f} % (se {sd[i] / np.sqrt(len(a)):.3f}; range {a[:, i].min():+.3f} … "
                          f"{a[:, i].max():+.3f})" for i, q in enumerate(KEYS)))
    rms = [q for q in ("rms_y_c", "rms_v_c", "rms_circularity") if all(q in r for r in rows)]
    if rms:
        a = np.array([[r[q] for q in rms] for r in rows])
        sd = a.std(axis=0, ddof=1) if len(a) > 1 else np.full(len(rms), np.nan)
        print(f"dx = {dx}, {len(a)} members, whole curves against MooNMD's series (rms in time): "
              + "  ".join(f"{q[4:]} {a[:, i].mean():.3e} ± {sd[i]:.1e}" for i, q in enumerate(rms)))


def score(runs: list[str]) -> int:
    groups: dict[float, list[dict]] = {}
    for r in map(Path, runs):
        try:
            dx = float(tomllib.loads((r / "resolved.toml").read_text())["dx"])
            groups.setdefault(dx, []).append(row_of(r, r.name))
        except (OSError, KeyError, ValueError, tomllib.TOMLDecodeError) as err:
            print(f"tc1_ensemble: error: {r}: not a finished run ({err})", file=sys.stderr)
            return 2
    for dx in sorted(groups, reverse=True):
        summarise(groups[dx], f"1/{1 / dx:.0f}")
    return 0


def main() -> int:
    if len(sys.argv) > 1 and sys.argv[1] == "--score":
        return score(sys.argv[2:])
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default=str(ROOT / "cases/bubble_hysing_tc1.toml"))
    ap.add_argument("--dx", required=True)
    ap.add_argument("--members", type=int, default=4)
    ap.add_argument("--first", type=int, default=0, help="first member to run (another process may run the others)")
    ap.add_argument("--eps", type=float, default=1e-5, help="jitter amplitude / dx of members k >= 1")
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--out", required=True)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--deadline", type=float, default=float("inf"), help="start no member after this many seconds")
    args = ap.parse_args()
    overrides = [f"dx={args.dx}", "output.vtk=false", 'metrics=["bubble","net_flux"]', *args.set]
    out = Path(args.out)
    t0 = time.time()
    rows = []
    for k in range(args.first, args.members):
        run = out / f"m{k}"
        if time.time() - t0 > args.deadline and not (run / "done").exists():
            print(f"member {k}: not started (deadline)")
            continue
        tk = time.time()
        try:
            run_member(load_case(Path(args.case), overrides), run, args.device, k, args.eps)
        except (CaseError, OutputError) as err:
            print(f"tc1_ensemble: error: {err}", file=sys.stderr)
            return 2
        rows.append(row_of(run, k))
        print(f"member {k} ({(run / 'done').read_text().strip()}; this call {time.time() - tk:.0f} s): "
              + "  ".join(f"{q} {rows[-1][f'err_{q}']:+.3f} %" for q in KEYS), flush=True)
    if not rows:
        return 1
    with open(out / f"ensemble_{args.first}-{args.members - 1}.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    summarise(rows, args.dx)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
