"""drift(t) = y_c(t) - y_c(0) - int_0^t v_c dt from a metrics.csv (Simpson on the 0.05 s outputs where possible)."""
import sys, numpy as np, csv
from scipy.integrate import cumulative_simpson
for spec in sys.argv[1:]:
    name, path = spec.split("=")
    with open(path) as f:
        r = list(csv.DictReader(f))
    t = np.array([float(a["t"]) for a in r]); y = np.array([float(a["y_c"]) for a in r]); v = np.array([float(a["v_c"]) for a in r])
    fy = np.array([float(a.get("flux_y", "nan") or "nan") for a in r])
    I = cumulative_simpson(v, x=t, initial=0.0)
    d = y - y[0] - I
    out = []
    for tt in (0.5, 1.0, 2.0, 3.0):
        k = np.argmin(abs(t - tt))
        if abs(t[k] - tt) < 1e-6:
            out.append(f"{1e3*d[k]:+7.3f}")
        else:
            out.append("    -  ")
    y3 = y[np.argmin(abs(t-3))] if abs(t[-1]-3) < 1e-6 else float('nan')
    print(f"{name:28s} drift [mm] at 0.5/1/2/3 s: {' '.join(out)}   y_c(3) {y3:.5f} ({(y3/1.0813-1)*100:+.3f} %), (y_c(3)-drift) {((y3-d[-1])/1.0813-1)*100:+.3f} %")
