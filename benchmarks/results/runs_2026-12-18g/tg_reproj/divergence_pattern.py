"""The Taylor-Green vortex at 50 across (seed 0): after runs to t = 0.1, 0.25, 0.5 s under each solver.reprojection form
and step, the rms of the PPE's difference-form divergence of u at the particles, and its component on the pattern of the
flow's pressure source, cos 4 pi x + cos 4 pi y, divided by (2 pi U(t))^2 [s] (docs/validation.md section 8.1; the rate
form at r* predicts (1 - gamma) dt_ref). Run from the repository root."""
import numpy as np, sys
from warpsph.config import load_case
from warpsph.simulation import Simulation
from warpsph.integrator import assemble_ppe, update_density
for mode, dtmax in [("step", "inf"), ("rate_at_predicted", "0.0025"), ("rate", "0.0025"), ("rate_at_predicted", "0.00125"), ("rate", "0.00125")]:
    case = load_case("cases/taylor_green.toml", ["dx=0.02", "seed=0", f"solver.dt_max={dtmax}", f"solver.reprojection={mode}", "t_end=0.5"])
    sim = Simulation(case, "cpu")
    out = []
    for t in (0.1, 0.25, 0.5):
        sim.advance_to(t)
        sim.neighbors.build(sim.state.x, sim.params); update_density(sim)
        sim.v_star.assign(sim.state.v.numpy())
        assemble_ppe(sim, 0.0, 0.0)
        d = sim.assembler.div.numpy()[:sim.state.fluid_count]
        U2 = np.exp(-16 * np.pi**2 * 0.01 * t)
        x = sim.state.x.numpy()[:sim.state.fluid_count].astype(float)
        P = np.cos(4*np.pi*x[:,0]) + np.cos(4*np.pi*x[:,1])
        c = (d @ P) / (P @ P)
        out.append((t, np.sqrt(np.mean(d**2)), c / (U2 * (2*np.pi)**2)))
    print(mode, dtmax, " ".join(f"t={t}: rms {r:.4f}, pattern {q*1e3:+.3f}e-3 s" for t, r, q in out), flush=True)
