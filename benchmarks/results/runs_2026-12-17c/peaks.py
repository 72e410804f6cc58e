"""v_c,max (plain and without the net flux) and c_min of the session-14 runs beside their 1/40 and 1/80 runs, read as
warpsph.reference.bubble_summary reads them (the parabola through the outputs around each extremum)."""
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[3]
sys.path.insert(0, str(ROOT))
from warpsph.plot import read_metrics  # noqa: E402
from warpsph.reference import HYSING_TC1, bubble_summary  # noqa: E402

B = ROOT / "benchmarks/results/runs_2026-12-17b"
C = Path(sys.argv[1]).resolve() if len(sys.argv) > 1 else Path(__file__).resolve().parent  # where the 1/160 runs are
for r in [B / "ca0_40", B / "ca0_80", B / "ens80_ca0_m1", C / "ens160_ca0/m0",
          B / "pos_40", B / "pos_80", B / "ens80_pos_m1", C / "ens160_pos/m0"]:
    m = read_metrics(r)
    t, y, v, c = m["t"], m["y_c"], m["v_c"], m["circularity"]
    s = bubble_summary(t, y, v, c)
    line = f"{r.name if r.name != 'm0' else r.parent.name:14s} to t = {t[-1]:.2f}: v_max {100 * (s['v_max'] / HYSING_TC1['v_max'] - 1):+.2f} % at {s['t_v_max']:.3f}"
    if "flux_y" in m:
        f = bubble_summary(t, y, v - m["flux_y"], c)
        line += f" (without the flux {100 * (f['v_max'] / HYSING_TC1['v_max'] - 1):+.2f} %, flux(0.9) {np.interp(0.9, t, m['flux_y']):+.1e})"
    if int(np.argmin(c)) < len(t) - 1:
        line += f"; c_min {100 * (s['c_min'] / HYSING_TC1['c_min'] - 1):+.2f} % at {s['t_c_min']:.3f}"
    else:
        line += f"; circularity still falling ({c[-1]:.4f})"
    print(line)
