import sys, numpy as np
sys.path.insert(0, "tests")
from helpers import box_case
from warpsph.simulation import Simulation
from warpsph.integrator import update_density
import warp as wp
PER = len(sys.argv) > 1
wp.config.quiet = True
def run(visc, old, alpha=0.1, T=0.5, amp=0.2):
    case = box_case(t_end=T, solver={"density_relaxation": alpha, "visc": visc}, shifting={"enabled": False}, domain={"lower": [0.0, 0.0], "upper": [1.0, 1.0], "periodic": [True, True]} if PER else {"lower": [0.0, 0.0], "upper": [1.0, 1.0]})
    sim = Simulation(case, "cpu")
    nf = sim.state.fluid_count
    rng = np.random.default_rng(11)
    x = sim.state.x.numpy().copy(); x[:nf] += rng.uniform(-amp, amp, (nf, 2)) * case.dx; sim.state.x.assign(x)
    if old:
        f = sim.assembler.end_step
        def end():
            f(); sim.assembler.relax_div.zero_()
        sim.assembler.end_step = end
    out = []
    for t in np.linspace(T/5, T, 5):
        sim.advance_to(t)
        sim.refresh_diagnostics()
        th = sim.theta.numpy()[:nf] * sim.params.wall_volume
        xx = sim.state.x.numpy()[:nf]
        inner = np.ones(nf, bool) if PER else ((xx[:,0]>0.15)&(xx[:,0]<0.85)&(xx[:,1]>0.15)&(xx[:,1]<0.85))
        out.append(np.sqrt(np.mean((th[inner]-th[inner].mean())**2)))
    return sim.steps, out
for old in (False, True):
    for visc in (0.125, 0.0625, 0.03125):
        n, e = run(visc, old)
        print("old" if old else "new", visc, n, " ".join(f"{v:.5f}" for v in e))
print("alpha=0:")
for visc in (0.125, 0.0625, 0.03125):
    n, e = run(visc, False, alpha=0.0)
    print("a0", visc, n, " ".join(f"{v:.5f}" for v in e))
