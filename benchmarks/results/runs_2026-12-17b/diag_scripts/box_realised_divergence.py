import sys, numpy as np
sys.path.insert(0, "tests")
from helpers import box_case
from warpsph.simulation import Simulation
from warpsph.integrator import assemble_ppe
import warp as wp
wp.config.quiet = True
case = box_case(t_end=0.5, solver={"density_relaxation": 0.1, "visc": 0.03125}, shifting={"enabled": False},
                domain={"lower": [0.0, 0.0], "upper": [1.0, 1.0], "periodic": [True, True]})
sim = Simulation(case, "cpu")
nf = sim.state.fluid_count
x = sim.state.x.numpy().copy(); x[:nf] += np.random.default_rng(11).uniform(-0.2, 0.2, (nf, 2)) * case.dx; sim.state.x.assign(x)
sim.advance_to(0.2)
rp = sim.assembler.relax_div.numpy().copy()
sim.refresh_diagnostics()
sim.v_star.zero_()
assemble_ppe(sim, 0.0, 1.0)
divn = -sim.assembler.div.numpy()[:nf]
c = np.dot(divn, -rp) / np.dot(rp, rp)
print("steps", sim.steps, "rms relax_prev", np.sqrt(np.mean(rp**2)), "rms div u^n", np.sqrt(np.mean(divn**2)), "fit c", c, "corr", np.corrcoef(divn, -rp)[0,1])
