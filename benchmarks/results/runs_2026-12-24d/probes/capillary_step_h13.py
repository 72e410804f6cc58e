import sys, numpy as np
from warpsph.config import load_case
from warpsph.simulation import Simulation
from warpsph.reference import hysing_series
for visc in (0.433, 0.38):
    case = load_case("cases/bubble_hysing_tc1.toml", ["dx=1/40", "t_end=1", f"solver.visc={visc}", "solver.cfl=1", "solver.capillary=3"])
    sim = Simulation(case, "cpu")
    try:
        sim.advance_to(1.0)
        ref = hysing_series(1); y_ref = float(np.interp(1.0, ref["t"], ref["y_c"]))
        print(visc, sim.steps, "voids", sim.check_voids(), "order", sim.check_order(), "y_c err", sim.metrics()["y_c"]/y_ref-1)
    except Exception as e:
        print(visc, "failed:", e)
