"""Oscillating 2D drop (cases/oscillating_drop.toml): the n = 2 capillary frequency against linear theory, with wall times.

Each resolution runs the case to t_end with VTK off, writes its run folder (metrics.csv: the drop's deformation
D = (I_xx - I_yy) / (I_xx + I_yy)) and fits D(t) = c + A exp(-gamma t) cos(omega t + phi). The reference is the linear
viscous theory of warpsph.analytic (drop_response: eta(t) / eta(0) of a drop released at rest, both fluids viscous),
fitted with the same model at the same output times; R is the radius of the drop's area. Also printed: the inviscid
omega_2 = sqrt(6 sigma / ((rho_in + rho_out) R^3)), the normal mode (drop_mode), and the rms of D(t) / D(0) - eta(t) / eta(0).
A finished run folder is read, not rerun.

Usage: python benchmarks/oscillating_drop.py --out out/drop [--per-radius 10,20] [--device cpu] [--set KEY=VALUE ...]
                                            [--member K [--eps 1e-5]] [--plot out.png]
A run folder with checkpoints but no "done" resumes from its newest checkpoint (so a device call that ran out of time can
be continued by the next).
"""

from __future__ import annotations

import argparse
import csv
import datetime
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from warpsph.reference.analytic import drop_frequency, drop_mode, drop_response  # noqa: E402
from warpsph.errors import CaseError  # noqa: E402
from warpsph.case.load import load_case  # noqa: E402
from warpsph.errors import OutputError  # noqa: E402
from helpers import run_member  # noqa: E402
from warpsph.output.read import read_metrics  # noqa: E402
from warpsph.reference.scores import drop_parameters, drop_scores  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default=str(ROOT / "cases/oscillating_drop.toml"))
    ap.add_argument("--per-radius", default="10,20", help="resolutions as particles per drop radius, R / dx")
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--out", required=True)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--member", type=int, default=0, help="round-off ensemble member: k > 0 jitters the start by --eps dx "
                    "(run folders r<N>_m<k>)")
    ap.add_argument("--eps", type=float, default=1e-5)
    ap.add_argument("--plot", default=None, metavar="PNG", help="also draw D(t)/D(0) of every resolution over the theory")
    args = ap.parse_args()
    out = Path(args.out)
    rows, curves = [], []
    params = drop_parameters(load_case(args.case, args.set))
    sigma, radius, rho_in, _, rho_out, _ = params
    omega0 = drop_frequency(sigma, radius, rho_in, rho_out)
    s_mode = drop_mode(*params)
    print(f"R = {radius:g} m  inviscid omega_2 = {omega0:.4f} rad/s  viscous normal mode omega = {s_mode.imag:.4f}, "
          f"gamma = {-s_mode.real:.4f} 1/s", flush=True)
    for n in [int(k) for k in args.per_radius.split(",")]:
        case = load_case(args.case, [f"dx={radius / n!r}", "output.vtk=false", *args.set])
        folder = out / (f"r{n}" if args.member == 0 else f"r{n}_m{args.member}")
        line = run_member(case, folder, args.device, args.member, args.eps)
        m = read_metrics(folder)
        t, d = m["t"], m["deformation"]
        curves.append((n, t, d / d[0]))
        rows.append({"per_radius": n, "member": args.member, "dx": case.dx, **drop_scores(t, d, params), "run": line,
                     "date": datetime.date.today().isoformat()})
        r = rows[-1]
        print(f"R/dx = {n:3d}  omega = {r['omega_fit']:.4f} ({100 * r['err_omega']:+.2f} %)  gamma = {r['gamma_fit']:.3f} 1/s "
              f"({100 * r['err_gamma']:+.1f} %)  against the viscous theory's {r['omega_theory']:.4f}, {r['gamma_theory']:.3f}  "
              f"rms(D/D0 - eta) = {r['rms_shape']:.4f}  D(0) = {r['D0']:.4f}  [{line}]", flush=True)
    with open(out / ("oscillating_drop.csv" if args.member == 0 else f"oscillating_drop_m{args.member}.csv"), "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    if args.plot:
        plot_curves(curves, params, omega0, Path(args.plot))
    return 0


def plot_curves(curves, params, omega0: float, path: Path) -> None:
    """D(t)/D(0) of each resolution with the viscous theory's eta(t)/eta(0) and the inviscid cos(omega_2 t) (matplotlib)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t_end = max(c[1][-1] for c in curves)
    tt = np.linspace(0.0, t_end, 261)
    fig, ax = plt.subplots(figsize=(8, 4.5))
    ax.plot(tt, np.cos(omega0 * tt), color="0.7", lw=1, ls="--", label="inviscid theory")
    ax.plot(tt, drop_response(tt, *params), color="k", lw=2.2, label="viscous theory (warpsph.analytic)")
    for n, t, q in curves:
        ax.plot(t, q, lw=1.2, label=f"R/dx = {n}")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("D(t) / D(0)")
    ax.set_title(f"Oscillating drop, mode 2: Oh = {params[3] / np.sqrt(params[2] * params[0] * params[1]):.3f}")
    ax.legend(fontsize=8, ncol=2)
    ax.grid(alpha=0.3)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    print(f"plot: {path}")


if __name__ == "__main__":
    try:
        sys.exit(main())
    except (CaseError, OutputError, ValueError) as err:  # a bad case, run folder or drop: one line, no traceback
        print(f"oscillating_drop: error: {err}", file=sys.stderr)
        sys.exit(2)
