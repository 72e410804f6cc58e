import sys, numpy as np
def rd(f):
    a = np.genfromtxt(f, delimiter=",", names=True, skip_header=1 if "shared" in f else 0)
    return a
ref = rd("../shared/reference/hysing_case1_MooNMD_c1g3l4_timeseries.csv")
ts = tuple(np.round(np.arange(0.1, 3.01, 0.2), 2))
print("v_c rel err % / y_c err mm at", ts)
for f in sys.argv[1:]:
    m = rd(f + "/metrics.csv")
    e = [100*(np.interp(t, m["t"], m["v_c"])/np.interp(t, ref["t_s"], ref["vc_m_per_s"])-1) for t in ts]
    ey = [1000*(np.interp(t, m["t"], m["y_c"])-np.interp(t, ref["t_s"], ref["yc_m"])) for t in ts]
    print(f"{f[-30:]:>30s} v%: " + " ".join(f"{x:+.2f}" for x in e))
    print(f"{'':>30s} ymm:" + " ".join(f"{x:+.2f}" for x in ey))
