import sys, numpy as np
sys.path.insert(0, ".")
from warpsph.config import load_case
from warpsph.simulation import Simulation
case = load_case(sys.argv[1], ["t_end=2.0", *sys.argv[2:]])
sim = Simulation(case, "cpu")
nf = sim.state.fluid_count
dt, _ = sim.choose_dt(sim.t + 1.0)
sim.advance_to(sim.t + dt)
f = sim.fields(); v = f["v"][:nf]; x = f["x"][:nf]
print("dt", dt, "g dt", 9.81*dt)
for xc in (0.0125, 0.0375, 0.0625, 0.8125):
    sel = np.abs(x[:, 0] - xc) < 1e-3
    ys = x[sel, 1]; vy = v[sel, 1]; o = np.argsort(ys)
    print(f"column x={xc}: " + " ".join(f"{ys[k]:.4f}:{vy[k]:+.2e}" for k in o if 0.18 < ys[k] < 0.45))
