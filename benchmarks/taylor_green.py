"""Taylor-Green vortex (cases/taylor_green.toml): velocity error against the exact decaying field, with wall times.

Each resolution runs the case to t_end with VTK off (its run folder keeps metrics.csv) and is scored at t_end
(warpsph.reference.decay_scores) by the columns of the velocity_error metric relative to the exact field's largest
speed U(t) = exact_speed_max: L1 = mean |u - u_exact| / U, Linf = max |u - u_exact| / U; the kinetic energy against
the exact decay, KE(t) / (KE(0) U(t)^2 / U(0)^2) - 1; and the decay rate of KE fitted over [t_end / 10, t_end] against
that of U^2.
A finished run folder is read, not rerun; one with checkpoints resumes.

Usage: python benchmarks/taylor_green.py --out out/tg [--across 25,50,100] [--device cpu] [--set KEY=VALUE ...]
                                         [--plot out.png]
"""

from __future__ import annotations

import argparse
import csv
import datetime
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from warpsph.errors import CaseError  # noqa: E402
from warpsph.case.load import load_case  # noqa: E402
from warpsph.errors import OutputError  # noqa: E402
from helpers import run_member  # noqa: E402
from warpsph.errors import PlotError  # noqa: E402
from warpsph.output.read import read_metrics  # noqa: E402
from warpsph.reference.scores import decay_scores  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default=str(ROOT / "cases/taylor_green.toml"))
    ap.add_argument("--across", default="25,50,100", help="resolutions as particles across the box")
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--out", required=True)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--plot", default=None, metavar="PNG", help="also draw L1(t) per resolution and L1(t_end) against wall time")
    args = ap.parse_args()
    out = Path(args.out)
    rows, curves = [], []
    for n in [int(k) for k in args.across.split(",")]:
        base = load_case(args.case, args.set)
        width = base.domain.upper[0] - base.domain.lower[0]
        case = load_case(args.case, [f"dx={width / n!r}", "output.vtk=false", *args.set])
        folder = out / f"n{n}"
        line = run_member(case, folder, args.device)
        m = read_metrics(folder)
        r = {"across": n, "dx": case.dx, **decay_scores(m), "run": line, "date": datetime.date.today().isoformat()}
        rows.append(r)
        curves.append((n, m["t"], m["velocity_l1"] / m["exact_speed_max"], r))
        print(f"{n:4d} across  t = {r['t']:g} s  L1 = {100 * r['l1']:.3f} %  Linf = {100 * r['linf']:.3f} %  "
              f"(largest L1 {100 * r['l1_max']:.3f} %)  KE {100 * r['ke_err']:+.3f} %  decay rate {r['decay_rate']:.4f} 1/s "
              f"({100 * r['decay_err']:+.3f} %)  [{line}]", flush=True)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "taylor_green.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    if args.plot:
        plot(curves, Path(args.plot))
    return 0


def plot(curves, path: Path) -> None:
    """Left: L1(t) / U(t) per resolution; right: L1 at t_end against the run's wall time (matplotlib)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
    for n, t, e, r in curves:
        a.semilogy(t[1:], 100 * e[1:], lw=1.3, label=f"{n} across")
        wall = float(re.search(r"([0-9.]+) s on", r["run"]).group(1))
        b.loglog(wall, 100 * r["l1"], "o")
        b.annotate(f" {n} across", (wall, 100 * r["l1"]), fontsize=8)
    a.set_xlabel("t [s]")
    a.set_ylabel("L1 |u - u_exact| / U(t) [%]")
    a.legend(fontsize=8)
    a.grid(alpha=0.3, which="both")
    b.set_xlabel("wall time [s]")
    b.set_ylabel(f"L1 at t = {curves[0][3]['t']:g} s [%]")
    b.grid(alpha=0.3, which="both")
    fig.suptitle("Taylor-Green vortex, Re = 100")
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    print(f"plot: {path}")


if __name__ == "__main__":
    try:
        sys.exit(main())
    except (CaseError, OutputError, PlotError, ValueError) as err:  # a bad case or run folder: one line, no traceback
        print(f"taylor_green: error: {err}", file=sys.stderr)
        sys.exit(2)
