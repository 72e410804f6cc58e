import sys, numpy as np
from warpsph.config import load_case
from warpsph.simulation import Simulation
import warp as wp
wp.config.quiet = True
def run(cap, alpha, power=2, T=0.1):
    case = load_case("cases/bubble_hysing_tc1.toml", ["dx=1/40", f"solver.capillary={cap}", f"solver.density_relaxation={alpha}"])
    sim = Simulation(case, "cpu")
    if power != 2:
        f = sim.ppe_shares
        sim.ppe_shares = lambda g: (sim.density_relax * g**power, 1.0 - g)
    sim.advance_to(T)
    sim.refresh_diagnostics()
    nf = sim.state.fluid_count
    th = sim.theta.numpy()[:nf] * sim.params.wall_volume
    return sim.steps, sim.metrics()["v_c"], np.sqrt(np.mean((1 - th)**2)), np.mean(1-th)
for cap, alpha, power in []:
    n, v, rms, mean = run(cap, alpha, power)
    print(cap, alpha, power, n, f"v_c {v:.5f}  rms(1-theta) {rms:.2e} mean {mean:.2e}")
print("--")
for cap, alpha, power in [(0.0625, 1e-6, 2), (0.0625, 1e-4, 2), (0.0625, 0.001, 2), (0.25, 0.001, 2)]:
    n, v, rms, mean = run(cap, alpha, power)
    print(cap, alpha, power, n, f"v_c {v:.5f}  rms(1-theta) {rms:.2e} mean {mean:.2e}")
