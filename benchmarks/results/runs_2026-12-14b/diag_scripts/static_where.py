import sys, time
from pathlib import Path
import numpy as np
ROOT = Path('/work/main'); sys.path.insert(0, str(ROOT))
from warpsph.config import load_case
from warpsph.simulation import Simulation
dx, T = sys.argv[1], float(sys.argv[2])
sets=[s for s in sys.argv[3].split(',') if s]
case = load_case(ROOT/"cases/bubble_hysing_tc1.toml", [f"dx={dx}", f"t_end={T}", "gravity=[0.0, 0.0]", *sets])
sim = Simulation(case, "cpu")
nf = sim.state.fluid_count
for t in [0.2, 0.4, T]:
    sim.advance_to(t)
    f = sim.fields(); x = f["x"][:nf]; v = f["v"][:nf]; s = np.linalg.norm(v, axis=1)
    r = np.hypot(x[:,0]-0.5, x[:,1]-0.5); th = np.arctan2(x[:,1]-0.5, x[:,0]-0.5)
    ur = (v[:,0]*(x[:,0]-0.5)+v[:,1]*(x[:,1]-0.5))/np.maximum(r,1e-9)
    edges = np.arange(0, 0.6, 0.025)
    idx = np.digitize(r, edges)
    print(f"t={t}: rms|v| by r bin (m/s); ur rms; n")
    print("  r  ", " ".join(f"{e:.3f}" for e in edges[:-1]))
    print("  |v|", " ".join(f"{np.sqrt((s[idx==k]**2).mean()):.1e}" if (idx==k).any() else "   -   " for k in range(1,len(edges))))
    print("  ur ", " ".join(f"{np.sqrt((ur[idx==k]**2).mean()):.1e}" if (idx==k).any() else "   -   " for k in range(1,len(edges))))
    band = (r>0.2)&(r<0.3)
    # angular structure of u_r at interface: dominant mode
    for m in [2,3,4,6,8,10,12,16,20,24,32,40]:
        c = np.abs(np.mean(ur[band]*np.exp(1j*m*th[band])))
        print(f"    mode {m}: {c:.1e}", end="")
    print()
    st = sim.fields()
    print("  theta rel spread at interface band: ", float(np.std(st.get('rho', np.zeros(1))[:nf][band]) if 'rho' in st else -1))
