"""Errors against MooNMD's series at common output times, for partial 1/160 runs beside their 1/40 and 1/80 runs."""
import sys
from pathlib import Path

import numpy as np
ROOT = Path(__file__).resolve().parents[3]
sys.path.insert(0, str(ROOT))
from warpsph.plot import read_metrics  # noqa: E402
from warpsph.reference import hysing_series  # noqa: E402
S = hysing_series(1)
A = ROOT / "benchmarks/results/runs_2026-12-17b"
C = Path(sys.argv[1]).resolve() if len(sys.argv) > 1 else Path(__file__).resolve().parent  # where the 1/160 runs are
R = ROOT / "benchmarks/results"
sets = {"ca0": [f"{A}/ca0_40", f"{A}/ca0_80", f"{C}/ens160_ca0/m0"],
        "pos": [f"{A}/pos_40", f"{A}/pos_80", f"{C}/ens160_pos/m0"],
        "default": [R / "runs_2026-12-14/tc1_40", R / "runs_2026-12-14/tc1_80", R / "gpu_2026-12-13e/tc1_1-160_relax0.01"]}
tr = S["t"]
for tag, runs in sets.items():
    ms = [read_metrics(Path(r)) for r in runs]
    tmax = min(m["t"][-1] for m in ms)
    for q in ("y_c", "v_c", "circularity"):
        line = []
        for tt in (0.2, 0.4, 0.6, 0.8, 0.9, 1.0, 1.2, 1.4, 1.6, 1.8, 2.0, 2.5, 3.0):
            if tt > tmax + 1e-9:
                break
            r = np.interp(tt, tr, S[q])
            e = [100 * (np.interp(tt, m["t"], m[q]) / r - 1) for m in ms]
            line.append(f"t={tt}: " + "/".join(f"{x:+.2f}" for x in e))
        print(tag, q, " | ".join(line))
