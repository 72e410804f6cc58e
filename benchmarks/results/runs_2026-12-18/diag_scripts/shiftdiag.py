"""Diagnostic: what the particle shift does at the Hysing TC1 interface, per unit time, at one dx.
Per step: mean radial shift velocity (dr.e_r/dt) of interface particles by phase, the shift's direct
contribution to the bubble's mean y (sum dr_y / N_b / dt) and to its mean v_y (sum dv_y / N_b / dt), rms |dr|/dt."""
import sys, time, numpy as np
from pathlib import Path
ROOT = Path(__file__).resolve().parents[4]
sys.path.insert(0, str(ROOT))
from warpsph.config import load_case
from warpsph.simulation import Simulation
dx = eval(sys.argv[1]); t_end = float(sys.argv[2]); sets = sys.argv[3:]
case = load_case(ROOT / "cases" / "bubble_hysing_tc1.toml", [f"dx={dx}", f"t_end={t_end}"] + sets)
sim = Simulation(case, device="cpu")
sh = sim.shifting; orig = sh.apply
rows = []
def apply(s, dt):
    orig(s, dt)
    st = s.state; nf = st.fluid_count
    x = st.x.numpy()[:nf]; v = st.v.numpy()[:nf]; ph = st.phase.numpy()[:nf]
    dr = sh.dr.numpy()[:nf]; dv = sh.dv.numpy()[:nf]; un = s.interface.unit.numpy()[:nf]
    b = ph == 1
    c = x[b].mean(0)
    er = x - c; er /= np.linalg.norm(er, axis=1)[:, None] + 1e-30
    itf = (un ** 2).sum(1) > 0
    wr = (dr * er).sum(1) / dt
    rows.append((s.t + dt, dt, wr[itf & b].mean(), wr[itf & ~b].mean(), dr[b, 1].mean() / dt, dv[b, 1].mean() / dt,
                 np.sqrt(((dr / dt) ** 2).sum(1).mean()), np.sqrt(((dr[itf] / dt) ** 2).sum(1).mean()), v[b, 1].mean()))
sh.apply = apply
t0 = time.time(); sim.run(); print("wall", time.time() - t0, "steps", sim.steps)
a = np.array(rows)
np.save(f"shiftdiag_{sys.argv[1].replace('/','-')}{'_'.join(sets).replace('=','').replace('.','')}.npy", a)
print(" t_end   wr_b[mm/s] wr_l  dy_b/dt  dv_b/dt[mm/s2]  rms|dr|/dt all, itf  int(dy_b) [mm]  int(dv_b) [mm/s]")
edges = np.arange(0, t_end + 1e-9, 0.1)
for lo, hi in zip(edges[:-1], edges[1:]):
    m = (a[:, 0] > lo) & (a[:, 0] <= hi)
    w = a[m, 1]
    f = lambda k: (a[m, k] * w).sum() / w.sum()
    I = lambda k: (a[a[:, 0] <= hi, k] * a[a[:, 0] <= hi, 1]).sum()
    print(f"{hi:5.2f} {1e3*f(2):9.3f} {1e3*f(3):8.3f} {1e3*f(4):8.3f} {1e3*f(5):10.3f} {1e3*f(6):9.3f} {1e3*f(7):8.3f} {1e3*I(4):9.4f} {1e3*I(5):9.4f}")
