import sys, time, os
from pathlib import Path
import numpy as np
ROOT = Path('/work/main'); sys.path.insert(0, str(ROOT))
from warpsph.config import load_case
from warpsph.simulation import Simulation
if os.environ.get("FLUXFIX"): sys.path.insert(0, "/work/main/out/s9"); import fluxfix
dx, T, dT = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
sets=[s for s in sys.argv[4].split(',') if s] if len(sys.argv)>4 else []
case = load_case(ROOT/"cases/bubble_hysing_tc1.toml", [f"dx={dx}", f"t_end={T}", *sets])
sim = Simulation(case, "cpu"); t0=time.time()
nf = sim.state.fluid_count
ph = sim.state.phase.numpy()[:nf]
rows=[]
for t in np.arange(dT, T+1e-9, dT):
    sim.advance_to(t); f = sim.fields(); v = f["v"][:nf]; th = sim.theta.numpy()[:nf]; V = 1/th
    mean_all = (V*v[:,1]).sum()/V.sum()
    b = ph==1
    vc = (V[b]*v[b,1]).sum()/V[b].sum()
    rows.append((t, vc, mean_all, V.sum()))
print(f"{dx} {','.join(sets)} steps {sim.steps} {time.time()-t0:.0f}s")
for r in rows: print(f"  t {r[0]:.2f} v_c {r[1]:.5f} mean v_y(all) {r[2]:+.2e} ({r[2]/r[1]*100 if r[1] else 0:+.2f} % of v_c) sumV {r[3]:.5f}")
