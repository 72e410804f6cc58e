import sys, numpy as np
sys.path.insert(0, "tests")
from helpers import box_case
from warpsph.simulation import Simulation
from warpsph.integrator import step
import warp as wp
wp.config.quiet = True
def run(gamma, split=True, T=0.5):
    case = box_case(t_end=0.5, solver={"density_relaxation": 0.1}, shifting={"enabled": False},
                    domain={"lower": [0.0, 0.0], "upper": [1.0, 1.0], "periodic": [True, True]})
    sim = Simulation(case, "cpu")
    if not split:
        sim.relax_split = lambda a, k: None
    nf = sim.state.fluid_count
    x = sim.state.x.numpy().copy(); x[:nf] += np.random.default_rng(11).uniform(-0.2, 0.2, (nf, 2)) * case.dx; sim.state.x.assign(x)
    dt_ref = sim.stepper.reference_dt(0.0)
    dt = gamma * dt_ref
    n = int(round(T / dt))
    for k in range(n):
        step(sim, dt, "", gamma)
        if k == n // 2:
            v = sim.state.v.numpy()[:nf]; dv = sim.dv_relax.numpy()
            r = (np.sqrt((v**2).sum(1).mean()), np.sqrt((dv**2).sum(1).mean()), np.sqrt(((v-dv)**2).sum(1).mean()))
    sim.refresh_diagnostics()
    th = sim.theta.numpy()[:nf] * sim.params.wall_volume
    return n, np.sqrt(np.mean((th - th.mean())**2)), r
for split in (True, False):
    for g in (1.0, 0.5, 0.25):
        n, e, r = run(g, split)
        print(split, g, n, f"{e:.5f}", "mid: rms v %.4g dv %.4g v-dv %.4g" % r)
