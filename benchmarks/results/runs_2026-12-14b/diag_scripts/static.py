import sys, time, os
from pathlib import Path
import numpy as np
ROOT = Path('/work/main'); sys.path.insert(0, str(ROOT))
from warpsph.config import load_case
from warpsph.simulation import Simulation
if os.environ.get("FLUXFIX"): sys.path.insert(0, "/work/main/out/s9"); import fluxfix
dx, T, dT = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
sets=[s for s in sys.argv[4].split(',') if s]
case = load_case(ROOT/"cases/bubble_hysing_tc1.toml", [f"dx={dx}", f"t_end={T}", "gravity=[0.0, 0.0]", *sets])
sim = Simulation(case, "cpu"); t0=time.time(); mx=[]; rms=[]
nf = sim.state.fluid_count
for t in np.arange(dT, T+1e-9, dT):
    sim.advance_to(t); v = sim.fields()["v"][:nf]; s = np.linalg.norm(v, axis=1)
    mx.append(s.max()); rms.append(np.sqrt((s**2).mean()))
print(f"{dx} {','.join(sets):40s} steps {sim.steps:5d} {time.time()-t0:.0f}s")
print("   max", " ".join(f"{v:.2e}" for v in mx))
print("   rms", " ".join(f"{v:.2e}" for v in rms), flush=True)
