import sys, numpy as np
from pathlib import Path
ROOT = Path(__file__).resolve().parents[4]
sys.path.insert(0, str(ROOT))
from warpsph.config import load_case
from warpsph.simulation import Simulation
dx = eval(sys.argv[1]); t_end = float(sys.argv[2]); sets = sys.argv[3:]
case = load_case(ROOT / "cases" / "bubble_hysing_tc1.toml", [f"dx={dx}", f"t_end={t_end}"] + sets)
sim = Simulation(case, device="cpu")
sh = sim.shifting; orig = sh.apply
acc = np.zeros(5)  # top, side, rear (interface), interior, total  -- sum dr_y / N_b
accn = np.zeros(3)  # normal-part contribution by sector
def apply(s, dt):
    orig(s, dt)
    st = s.state; nf = st.fluid_count
    x = st.x.numpy()[:nf]; ph = st.phase.numpy()[:nf]
    dr = sh.dr.numpy()[:nf]; un = s.interface.unit.numpy()[:nf]
    b = ph == 1; nb = b.sum(); c = x[b].mean(0); d = x - c
    ang = np.degrees(np.arctan2(d[:, 1], d[:, 0]))
    itf = (un**2).sum(1) > 0
    top = (ang > 45) & (ang < 135); rear = (ang < -45) & (ang > -135); side = ~top & ~rear
    dn = (dr * un).sum(1)[:, None] * un
    for k, m in enumerate((top, side, rear)):
        acc[k] += dr[b & itf & m, 1].sum() / nb
        accn[k] += dn[b & itf & m, 1].sum() / nb
    acc[3] += dr[b & ~itf, 1].sum() / nb
    acc[4] += dr[b, 1].sum() / nb
sh.apply = apply
sim.run()
print(sys.argv[1:], "sum dr_y/N_b [mm] top side rear (interface) interior total:", np.round(1e3*acc, 3), " normal part top side rear:", np.round(1e3*accn, 3))
