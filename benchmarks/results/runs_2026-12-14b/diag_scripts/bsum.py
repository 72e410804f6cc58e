import sys, time
from pathlib import Path
import numpy as np
ROOT = Path('/work/main'); sys.path.insert(0, str(ROOT))
from warpsph.config import load_case
from warpsph.simulation import Simulation
dx, T, dT = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
sets=[s for s in sys.argv[4].split(',') if s] if len(sys.argv)>4 else []
case = load_case(ROOT/"cases/bubble_hysing_tc1.toml", [f"dx={dx}", f"t_end={T}", *sets])
sim = Simulation(case, "cpu"); t0=time.time()
nf = sim.state.fluid_count
ph = sim.state.phase.numpy()[:nf]
acc = []
def on_step(sim, rep):
    a = sim.assembler
    b = a.b.numpy()[:nf]; div = a.div.numpy()[:nf].astype(np.float64)
    V = 1/sim.theta.numpy()[:nf].astype(np.float64)
    dt = float(sim.dt_array.numpy()[0])
    x = sim.state.x.numpy()[:nf]
    cs = sim.interface.color_s.numpy()[:nf]
    h = 3*sim.case.dx
    wall = (x[:,1] < h) | (x[:,1] > 2-h) | (x[:,0] < h) | (x[:,0] > 1-h)
    itf = (~wall) & (cs > 0.001) & (cs < 0.999)
    bulk = (~wall) & (~itf)
    d = -(V*div)/dt
    acc.append((sim.t, b.sum(), d.sum(), b.sum()*0, (b*(x[:,1]-1.0)).sum(), np.abs(b).sum(), d[wall].sum(), d[itf].sum(), d[bulk].sum(), b[wall].sum()-d[wall].sum(), b[~wall].sum()-d[~wall].sum()))
rows=[]
for t in np.arange(dT, T+1e-9, dT):
    acc.clear()
    sim.advance_to(t, on_step=on_step)
    A = np.array(acc)
    f = sim.fields(); v = f["v"][:nf]; V = 1/sim.theta.numpy()[:nf]
    print(f"t {t:.2f} v_c {sim.metrics()['v_c']:.5f} mean v_y {(V*v[:,1]).sum()/V.sum():+.2e} | per step mean: sum b {A[:,1].mean():+.3e} (div part {A[:,2].mean():+.3e}) sum|b| {A[:,5].mean():.3e} | div: wall {A[:,6].mean():+.2e} itf {A[:,7].mean():+.2e} bulk {A[:,8].mean():+.2e} | other: wall rows {A[:,9].mean():+.2e} rest {A[:,10].mean():+.2e}", flush=True)
