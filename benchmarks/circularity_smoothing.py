"""Hysing TC1's c_min read with the contour smoothed wider than the bubble metric's 2h, on the same run.

The circularity's own error has a part from the particles' roughness and a part from rounding the shape, O((s kappa)^2)
for smoothing s. On shapes cut out of particle arrangements (benchmarks/circularity_bias.py) the first is 0.15-0.2 % at 2h
at every dx; on the runs' own interfaces (--sweep below) it is below 0.005 points from 1.5h on at 1/160, and the second is
all there is (docs/validation.md section 2.20). This runs a TC1 member (benchmarks/tc1_ensemble.py's run_member: member 0
is the case as it is) with the bubble metric extended by columns circularity_3h and circularity_4h (the same measurement with the
kernel at 3h and 4h; the metric's own column is unchanged, so metrics.csv's other columns equal a plain run's), to t_end
(default 2.1 s, past TP2D's c_min time 1.9041 s), and prints c_min and its error against TP2D from each column, and from
the circularity extrapolated to zero smoothing (``zero_smoothing``: c(s) = c0 + a s^2 through the 2h and 4h readings,
with its miss of the 3h reading as the check that the smoothing's effect is the rounding alone).

    python benchmarks/circularity_smoothing.py --dx 1/80 --out DIR [--t-end 2.1] [--device cpu] [--member K] [--set KEY=VALUE ...]
    python benchmarks/circularity_smoothing.py --score [--window T0 T1] DIR [DIR ...]
    python benchmarks/circularity_smoothing.py --sweep DX=FRAME [DX=FRAME ...]

--window T0 T1 adds each error averaged over the outputs in [T0, T1] (the circularity at 2h and at zero smoothing against
MooNMD's series; v_c and y_c against it, relative to TP2D's v_c,max and y_c(3)): the whole curve's offset.

--sweep reads one frame (a run's final.npz or checkpoint; DX a number or fraction; h = dx as in the Hysing cases) at
smoothing 1h ... 6h and prints each reading's error against MooNMD's circularity series at the frame's time: where the
readings follow c0 + a s^2 the smoothing only rounds the shape; where they fall below it (small s) the roughness shows.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from warpsph import metrics  # noqa: E402
from warpsph.config import load_case  # noqa: E402
from warpsph.io.run import run_member  # noqa: E402
from warpsph.plot import PlotError, read_metrics  # noqa: E402
from warpsph.reference import HYSING_TC1, bubble_summary  # noqa: E402

FACTORS = (3.0, 4.0)
SWEEP = (1.0, 1.25, 1.5, 1.75, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0)


def bubble_with_wider_contours(sim, f) -> dict[str, float]:
    out = metrics.bubble(sim, f)
    for fac in FACTORS:
        out[f"circularity_{fac:g}h"] = metrics.bubble_circularity(sim, f, h_factor=fac)
    return out


def zero_smoothing(c2h, c3h, c4h):
    """The circularity extrapolated to zero smoothing, c(s) = c0 + a s^2 fitted to the 2h and 4h readings, and how far
    the fit misses the 3h reading (the check that rounding, not roughness, is what the smoothing adds)."""
    a = (c4h - c2h) / 12.0
    return c2h - 4.0 * a, c3h - (c2h + 5.0 * a)


def window_means(m: dict, t0: float, t1: float) -> str:
    """The circularity's error against MooNMD's series (2h and zero smoothing), and v_c's and y_c's (relative to TP2D's
    v_c,max and y_c(3)), each averaged over the outputs in [t0, t1]: the whole curve's offset, not one point of it."""
    import numpy as np

    from warpsph.reference import hysing_series

    ref = hysing_series(1)
    t = m["t"]
    w = (t >= t0 - 1e-9) & (t <= t1 + 1e-9)
    c0, _ = zero_smoothing(m["circularity"], m["circularity_3h"], m["circularity_4h"])
    c_ref = np.interp(t, ref["t"], ref["circularity"])
    cells = {"c(s->0)": 100 * (c0 / c_ref - 1), "c(2h)": 100 * (m["circularity"] / c_ref - 1),
             "v_c": 100 * (m["v_c"] - np.interp(t, ref["t"], ref["v_c"])) / HYSING_TC1["v_max"],
             "y_c": 100 * (m["y_c"] - np.interp(t, ref["t"], ref["y_c"])) / HYSING_TC1["y_c_3"]}
    return (f"mean error over t = {t0:g}-{min(t1, t[-1]):g} s ({int(w.sum())} outputs): "
            + ", ".join(f"{k} {v[w].mean():+.3f} %" for k, v in cells.items()))


def score(runs: list[str], window: tuple[float, float] | None = None) -> None:
    ref = HYSING_TC1["c_min"]
    for run in runs:
        m = read_metrics(Path(run))
        c0, miss = zero_smoothing(m["circularity"], m["circularity_3h"], m["circularity_4h"])
        late = m["t"] >= min(0.5, m["t"][-1])
        cols = {col: m[col] for col in ("circularity", *(f"circularity_{f:g}h" for f in FACTORS))}
        cols["s->0"] = c0
        cells = []
        for col, circ in cols.items():
            summary = bubble_summary(m["t"], m["y_c"], m["v_c"], circ)
            t, c = summary["t_c_min"], summary["c_min"]
            cells.append(f"{col} c_min {c:.5f} at {t:.3f} s ({100 * (c / ref - 1):+.3f} %)")
        print(f"{run}: " + "; ".join(cells) + f"; s->0 fit misses 3h by at most {100 * abs(miss[late]).max():.3f} points "
              "(t >= 0.5 s, or the last output)" + (f"; {window_means(m, *window)}" if window else ""), flush=True)


def sweep(specs: list[str]) -> None:
    import numpy as np
    from fractions import Fraction

    from warpsph.reference import hysing_series

    ref = hysing_series(1)
    for spec in specs:
        dx_text, path = spec.split("=", 1)
        dx = float(Fraction(dx_text))
        f = np.load(path)
        fluid = f["tag"] == 0
        x, rho, phase = f["x"][fluid].astype(np.float64), f["rho"][fluid], f["phase"][fluid]
        light = phase == phase[np.argmin(rho)]
        t = float(f["t"])
        c_ref = float(np.interp(t, ref["t"], ref["circularity"]))
        heavy = (~light).astype(np.float32)
        errors = [metrics.circularity_of(metrics.colour_contour(x, heavy, dx, fac * dx, select=light)) / c_ref - 1
                  for fac in SWEEP]
        cells = [f"{fac:g}h {100 * e:+.3f}" for fac, e in zip(SWEEP, errors)]
        print(f"{path} (dx = {dx_text}, t = {t:g} s, MooNMD {c_ref:.5f}), error %: " + ", ".join(cells), flush=True)


def main() -> int:
    if len(sys.argv) > 1 and sys.argv[1] == "--score":
        rest = sys.argv[2:]
        window = None
        if rest[:1] == ["--window"]:  # --score --window T0 T1 DIR ...
            try:
                window, rest = (float(rest[1]), float(rest[2])), rest[3:]
            except (IndexError, ValueError):
                sys.exit("circularity_smoothing: --window needs two times T0 T1 before the run folders")
        try:
            score(rest, window)
        except PlotError as e:  # a folder without metrics.csv: one line, no traceback
            sys.exit(f"circularity_smoothing: {e}")
        return 0
    if len(sys.argv) > 1 and sys.argv[1] == "--sweep":
        sweep(sys.argv[2:])
        return 0
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default=str(ROOT / "cases/bubble_hysing_tc1.toml"))
    ap.add_argument("--dx", required=True)
    ap.add_argument("--t-end", type=float, default=2.1)
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--member", type=int, default=0, help="round-off member (tc1_ensemble.py's: k > 0 starts moved by 1e-5 dx)")
    ap.add_argument("--out", required=True)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    args = ap.parse_args()
    metrics.REGISTRY["bubble"] = bubble_with_wider_contours
    case = load_case(Path(args.case), [f"dx={args.dx}", f"t_end={args.t_end}", "output.vtk=false", 'metrics=["bubble"]',
                                       *args.set])
    print(run_member(case, Path(args.out), args.device, args.member), flush=True)
    score([args.out])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
