# prototype: remove the net volume flux through the uniform-pressure-gradient mode after the correction
import numpy as np, os
import warp as wp
from warpsph import integrator as I
_correct = I.correct_velocities
MODE = os.environ.get("FLUXFIX", "grad")
def correct_fixed(sim, *args):
    _correct(sim, *args)
    if MODE == "off":
        return
    nf = sim.state.fluid_count
    v = sim.v_new.numpy()
    V = 1.0 / sim.theta.numpy()[:nf].astype(np.float64)
    rho = sim.state.rho.numpy()[:nf].astype(np.float64)
    for d in range(2):
        per = sim.params.periodic_x if d == 0 else sim.params.periodic_y
        if per:
            continue
        F = (V * v[:nf, d]).sum()
        if MODE == "grad":
            lam = F / (V / rho).sum()
            v[:nf, d] -= (lam / rho).astype(np.float32)
        else:  # uniform
            v[:nf, d] -= np.float32(F / V.sum())
    sim.v_new.assign(v)
I.correct_velocities = correct_fixed
