"""Summarise Hysing bubble run folders against TP2D: y_c(3), v_c,max (time), c_min (time), errors, wall time.

Usage: python benchmarks/bubble_summary.py [--markdown] RUN_DIR [RUN_DIR ...]
"""

import math
import re
import sys
import tomllib
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from warpsph.post.plot import hysing_case_of  # noqa: E402
from warpsph.output.read import read_metrics  # noqa: E402
from warpsph.reference.scores import HYSING_TC1, HYSING_TC2, hysing_scores, label_drift  # noqa: E402


def wall_time(run: Path) -> str:
    log = (run / "run.log").read_text() if (run / "run.log").exists() else ""
    m = re.findall(r"done: (\d+) steps to t = \S+ s in ([\d.]+) s on (\S+);", log)
    return f"{m[-1][1]} s ({m[-1][0]} steps, {m[-1][2]})" if m else "unfinished"


def fmt(s: dict, e: dict, key: str, t_key: str | None = None) -> str:
    if key not in s or not math.isfinite(s[key]):  # y_c(3) of a run that stopped before t = 3 s is NaN
        return "—"
    txt = f"{s[key]:.4f}" + (f" ({100 * e['err_' + key]:+.2f} %)" if "err_" + key in e else "")
    return txt + (f" at {s[t_key]:.3f}" if t_key else "")


markdown = "--markdown" in sys.argv
for arg in [a for a in sys.argv[1:] if a != "--markdown"]:
    run = Path(arg)
    if not (run / "resolved.toml").is_file():
        sys.exit(f"bubble_summary: {arg}: not a run folder (no resolved.toml)")
    res = tomllib.loads((run / "resolved.toml").read_text())
    m = read_metrics(run)
    case = hysing_case_of(res)
    s, e = hysing_scores(m, case)
    prov = res.get("provenance", {})
    dev = prov.get("device_name") or prov.get("device", "?")
    n = round((res["domain"]["upper"][0] - res["domain"]["lower"][0]) / res["dx"])
    drift = label_drift(m["t"], m["y_c"], m["v_c"])
    ref_y = (HYSING_TC1 if case == 1 else HYSING_TC2)["y_c_3"]
    if markdown:
        peaks = [fmt(s, e, "v_max", "t_v_max")] if case == 1 else [fmt(s, e, "v_max1", "t_v_max1"), fmt(s, e, "v_max2", "t_v_max2")]
        print(f"| 1/{n} | {dev} | {fmt(s, e, 'y_c_3')} | " + " | ".join(peaks) + f" | {fmt(s, e, 'c_min', 't_c_min')} | {wall_time(run)} | {prov.get('started', '')[:10]} |")
    else:
        print(f"{run.name}: dx = {res['dx']:.5g}, t_last = {m['t'][-1]:.3f}: y_c(3) = {fmt(s, e, 'y_c_3')}, "
              + ", ".join(f"{k} = {s[k]:.4f} at {s['t_' + k]:.3f} ({100 * e.get('err_' + k, float('nan')):+.2f} %)"
                          for k in (("v_max",) if case == 1 else ("v_max1", "v_max2")) if k in s) + ", "
              f"c_min = {s['c_min']:.4f} at {s['t_c_min']:.3f} ({100 * e.get('err_c_min', float('nan')):+.2f} %), wall {wall_time(run)}; "
              "against MooNMD's series, rms " + ", ".join(f"{k[4:]} {v:.3g}" for k, v in e.items() if k.startswith("rms_"))
              + f"; label drift to t = 3 s {1e3 * drift:+.2f} mm"
              + (f" (kinematic centroid y_c(3) - drift = {s['y_c_3'] - drift:.4f}, {100 * ((s['y_c_3'] - drift) / ref_y - 1):+.3f} %)"
                 if math.isfinite(drift) else ""))
