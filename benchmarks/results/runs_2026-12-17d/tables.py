"""Print the tables of docs/validation.md section 2.13 from this folder's runs: the errors against TP2D of each run, and
v_c, y_c and circularity against MooNMD's series at fixed times (per cent). Run from anywhere: python tables.py"""

import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[2]))

from warpsph.plot import read_metrics  # noqa: E402
from warpsph.reference import HYSING_TC1, bubble_errors, bubble_summary, hysing_series  # noqa: E402

RUNS = ["arith_40", "arith_80", "arith_a0_40", "arith_pos_40", "arith_pos_80", "arith_pos_80_m1", "arith_pos_160",
        "pos_h12_40", "if0_40", "if0.5_40"]
TIMES = [0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]


def at_times(m: dict, ref: dict, key: str) -> list[str]:
    out = []
    for t in TIMES:
        i = int(np.argmin(np.abs(m["t"] - t)))
        ok = abs(m["t"][i] - t) < 1e-6
        out.append(f"{100 * (m[key][i] / np.interp(t, ref['t'], ref[key]) - 1):+.2f}" if ok else "—")
    return out


ref = hysing_series(1)
print("run: y_c(3), v_c,max (t), c_min (t) against TP2D [%]")
for r in RUNS:
    m = read_metrics(HERE / r)
    s = bubble_summary(m["t"], m["y_c"], m["v_c"], m["circularity"])
    # an extremum counts once a later output lies past it; y_c(3) needs t = 3 s
    final = {"y_c_3": m["t"][-1] >= 3.0 - 1e-9, "v_max": m["t"][-1] > s.get("t_v_max", np.inf) + 0.04,
             "c_min": m["t"][-1] > s.get("t_c_min", np.inf) + 0.04}
    err = bubble_errors(s, HYSING_TC1)
    e = {k: f"{100 * err['err_' + k]:+.2f}" if "err_" + k in err and final[k] else "—" for k in final}
    print(f"  {r}: {e['y_c_3']} · {e['v_max']} ({s.get('t_v_max', float('nan')):.3f}) · {e['c_min']} "
          f"({s.get('t_c_min', float('nan')):.3f}); t_last = {m['t'][-1]:.2f}")
for key in ("v_c", "y_c", "circularity"):
    print(f"\n{key} against MooNMD at t = {TIMES} [%]")
    for r in RUNS:
        print(f"  {r}: " + " ".join(at_times(read_metrics(HERE / r), ref, key)))
