from warpsph.config import load_case
from warpsph.simulation import Simulation
import warp as wp, numpy as np, time
wp.config.quiet = True
for form, a in (("velocity", 0.01), ("position", 0.01), ("velocity", 0.0)):
    t0 = time.time()
    sim = Simulation(load_case("cases/bubble_hysing_tc1.toml", ["dx=0.025", "t_end=1.0", "gravity=[0.0, 0.0]", f"solver.density_relaxation={a}", f"solver.density_relaxation_form={form}"]), "cpu")
    out = []
    for t in (0.25, 0.5, 0.75, 1.0):
        sim.advance_to(t); m = sim.metrics(); out.append((m["y_c"] - 0.5) * 1e3)
    nf = sim.state.fluid_count; v = sim.state.v.numpy()[:nf]
    print(form, a, "y_c-0.5 [mm]", " ".join(f"{x:+.3f}" for x in out), "max|v|", np.abs(v).max(), f"{time.time()-t0:.0f}s")
