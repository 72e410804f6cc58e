"""Prototype: the density-invariance term as a position correction (its own solve; no velocity). Host backend only."""
import sys, numpy as np
import warp as wp
from warpsph.config import load_case
from warpsph.simulation import Simulation
import warpsph.integrator as I
from warpsph.integrator import predict_positions, update_density, predict_velocities, assemble_ppe, solve_ppe, correct_velocities, advance_positions, StepReport
from warpsph.kernels import grad_w_quintic
from warpsph.neighbors import pair_vector
from warpsph.state import TAG_FLUID, SphParams
from warpsph.ppe.solve import PressureSolver
wp.config.quiet = True

@wp.kernel
def disp_kernel(x: wp.array(dtype=wp.vec2), p: wp.array(dtype=float), theta: wp.array(dtype=float), rho: wp.array(dtype=float),
                tag: wp.array(dtype=wp.int32), start: wp.array(dtype=wp.int32), nbr: wp.array(dtype=wp.int32), prm: SphParams,
                dt2: float, dx_out: wp.array(dtype=wp.vec2)):
    i = wp.tid()
    g = wp.vec2(0.0, 0.0)
    for k in range(start[i], start[i + 1]):
        j = nbr[k]
        if tag[j] == TAG_FLUID:
            r = pair_vector(x[i], x[j], prm)
            rr = wp.length(r)
            if rr > 0.0:
                g += (1.0 / theta[j] * 2.0 / (rho[i] + rho[j]) * (p[j] - p[i])) * grad_w_quintic(r, rr, prm.h)
    dx_out[i] = -dt2 * g

@wp.kernel
def add_disp(x: wp.array(dtype=wp.vec2), d: wp.array(dtype=wp.vec2)):
    i = wp.tid()
    x[i] = x[i] + d[i]

def make_step(power):
    def step(sim, dt, dt_limit="", gamma=None):
        sim.dt_array.fill_(dt)
        predict_positions(sim); sim.neighbors.build(sim.state.x, sim.params); update_density(sim)
        if sim.interface is not None:
            sim.interface.compute(sim)
        predict_velocities(sim)
        if gamma is None:
            gamma = sim.step_fraction(dt)
        _, keep = sim.ppe_shares(gamma)
        alpha = sim.density_relax * gamma ** power
        A, b = assemble_ppe(sim, 0.0, keep)
        rep = solve_ppe(sim, A, b)
        correct_velocities(sim, keep)
        nf = sim.state.fluid_count
        # the density term's own solve, on the same matrix, applied to the positions only
        th = sim.theta.numpy()[:nf].astype(np.float64)
        A2 = A.copy()
        b_rel = -(1.0 / th) * alpha * (1.0 - th * sim.params.wall_volume) / dt**2
        if not hasattr(sim, "_rs"):
            sim._rs = PressureSolver(1e-8, 200); sim._prel = np.zeros(nf)
        sim._prel, r2 = sim._rs.solve(A2, b_rel, sim._prel, 1.0 / th)
        pa = wp.array(sim._prel.astype(np.float32), dtype=float, device=sim.device)
        d = wp.zeros(nf, dtype=wp.vec2, device=sim.device)
        wp.launch(disp_kernel, dim=nf, inputs=[sim.state.x, pa, sim.theta, sim.state.rho, sim.state.tag, sim.neighbors.start, sim.neighbors.nbr, sim.params, dt * dt], outputs=[d], device=sim.device)
        advance_positions(sim)
        wp.launch(add_disp, dim=nf, inputs=[sim.state.x, d], device=sim.device)
        if sim.shifting is not None:
            sim.shifting.apply(sim, dt)
        return StepReport(dt, dt_limit, rep.iterations, rep.residual, rep.converged, rep.rebuilt, {})
    return step

if __name__ == "__main__":
    dx, cap, T = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
    extra = sys.argv[4:]
    case = load_case("cases/bubble_hysing_tc1.toml", [f"dx={dx}", f"solver.capillary={cap}", f"t_end={T}"] + extra)
    import warpsph.simulation as S
    S.step = make_step(1)
    sim = Simulation(case, "cpu")
    import time; t0 = time.time()
    ts = np.round(np.arange(0.05, T + 1e-9, 0.05), 4)
    rows = []
    for t in ts:
        sim.advance_to(float(t))
        m = sim.metrics(); rows.append((t, m["y_c"], m["v_c"], m["circularity"]))
        if abs(t * 10 - round(t * 10)) < 1e-9:
            print(f"t={t:.2f} y_c={m['y_c']:.5f} v_c={m['v_c']:.5f} circ={m['circularity']:.5f} steps={sim.steps} wall={time.time()-t0:.0f}s", flush=True)
    np.savetxt(sys.stdout if False else f"/tmp/pf/pf_{dx.replace('/','-')}_{cap}_{T}.csv", np.array(rows), delimiter=",", header="t,y_c,v_c,circularity", comments="")
