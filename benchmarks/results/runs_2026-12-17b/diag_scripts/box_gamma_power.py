import sys, numpy as np
sys.path.insert(0, "tests")
from helpers import box_case
from warpsph.simulation import Simulation
from warpsph.integrator import step
import warp as wp
wp.config.quiet = True
def run(gamma, power, T=0.5, alpha=0.1, periodic=True):
    dom = {"lower": [0.0, 0.0], "upper": [1.0, 1.0], "periodic": [True, True]} if periodic else {"lower": [0.0, 0.0], "upper": [1.0, 1.0]}
    case = box_case(t_end=0.5, solver={"density_relaxation": alpha}, shifting={"enabled": False}, domain=dom)
    sim = Simulation(case, "cpu")
    sim.ppe_shares = lambda g: (alpha * g**power, 1.0 - g)
    nf = sim.state.fluid_count
    x = sim.state.x.numpy().copy(); x[:nf] += np.random.default_rng(11).uniform(-0.2, 0.2, (nf, 2)) * case.dx; sim.state.x.assign(x)
    dt = gamma * sim.stepper.reference_dt(0.0)
    n = int(round(T / dt)); out = []
    for k in range(n):
        step(sim, dt, "", gamma)
        if (k + 1) % (n // 4) == 0:
            sim.refresh_diagnostics()
            th = sim.theta.numpy()[:nf] * sim.params.wall_volume
            xx = sim.state.x.numpy()[:nf]
            inner = np.ones(nf, bool) if periodic else ((xx[:,0]>0.15)&(xx[:,0]<0.85)&(xx[:,1]>0.15)&(xx[:,1]<0.85))
            out.append(np.sqrt(np.mean((th[inner] - th[inner].mean())**2)))
    return n, out
for per in (True, False):
  for power in (1, 2):
    for g in (1.0, 0.5, 0.25, 0.125):
        n, e = run(g, power, periodic=per)
        print("periodic" if per else "walls", "alpha*gamma^%d" % power, g, n, " ".join(f"{v:.5f}" for v in e))
