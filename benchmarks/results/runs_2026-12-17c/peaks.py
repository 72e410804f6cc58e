"""Parabola-refined v_c,max (plain and without the net flux) and c_min of the session-14 runs beside their 1/40 and 1/80 runs."""
import sys
from pathlib import Path
import numpy as np
ROOT = Path(__file__).resolve().parents[3] if "benchmarks" in Path(__file__).parts else Path(".").resolve()
sys.path.insert(0, str(ROOT))
from warpsph.plot import read_metrics  # noqa: E402
from warpsph.reference import HYSING_TC1, _peak  # noqa: E402
B = ROOT / "benchmarks/results/runs_2026-12-17b"
C = Path(sys.argv[1]).resolve() if len(sys.argv) > 1 else ROOT / "benchmarks/results/runs_2026-12-17c"
V, CM = HYSING_TC1["v_max"], HYSING_TC1["c_min"]
for r in [B / "ca0_40", B / "ca0_80", B / "ens80_ca0_m1", C / "ens160_ca0/m0", B / "pos_40", B / "pos_80", B / "ens80_pos_m1",
          C / "ens160_pos/m0"]:
    m = read_metrics(r)
    t = m["t"]
    tv, v = _peak(t, m["v_c"])
    line = f"{r.relative_to(ROOT)!s:50s} to t = {t[-1]:.2f}: v_max {100 * (v / V - 1):+.2f} % at {tv:.3f}"
    if "flux_y" in m:
        line += f" (without the flux {100 * (_peak(t, m['v_c'] - m['flux_y'])[1] / V - 1):+.2f} %, flux(0.9) {np.interp(0.9, t, m['flux_y']):+.1e})"
    i = int(np.argmin(m["circularity"]))
    if i < len(t) - 1:
        tc, c = _peak(t, m["circularity"], np.argmin)
        line += f"; c_min {100 * (c / CM - 1):+.2f} % at {tc:.3f}"
    else:
        line += f"; circularity still falling ({m['circularity'][-1]:.4f})"
    print(line)
