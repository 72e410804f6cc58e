"""The PPE (seed Eqs. 14-15): symmetry, row sums, a manufactured Laplacian, the solve and the projection."""

import numpy as np
import pytest
import scipy.sparse as sp

import warp as wp

from helpers import box_case, dw_quintic_np
from warpsph.ppe.host import HostPressureSolver
from warpsph.ppe.system import csr_from_system
from warpsph.simulation import Simulation
from warpsph.sph.viscosity import compute_velocity_gradient


def _setup(device, dx=0.025, **over):
    sim = Simulation(box_case(dx=dx, **over), device)
    sim.scheme.dt.fill_(1e-3)
    sim.scheme.neighbors.build(sim.state.x, sim.scheme.params)
    sim.scheme.update_density()
    return sim


def _disorder(sim, rng, amplitude=0.2):
    """Shift the fluid particles by up to amplitude * dx and bring neighbours and densities up to date."""
    nf = sim.state.fluid_count
    x = sim.state.x.numpy().copy()
    x[:nf] += rng.uniform(-amplitude, amplitude, (nf, 2)) * sim.case.dx
    sim.state.x.assign(x)
    sim.scheme.neighbors.build(sim.state.x, sim.scheme.params)
    sim.scheme.update_density()


def assemble_ppe(sim, alpha: float = 0.0, keep: float = 0.0):
    """The scheme's PPE at its current state as host copies (A, b), its system kept in sim.last_system for solve_ppe."""
    s = sim.scheme
    sim.last_system = s.assembler.assemble(s.state, s.theta, s.v_star, s.x_old, s.surface, s.near, s.p_dirichlet, s.neighbors, s.params, s.dt, alpha, keep)
    A, b = csr_from_system(sim.last_system)
    return sp.csr_matrix(A, copy=True), b.copy()


def solve_ppe(sim):
    """Solve the system assemble_ppe left, with the scheme's own solver (the pressure into the particles' p)."""
    s = sim.scheme
    return s.pressure.solve(sim.last_system, s.theta, s.state.p)


def divergence(sim, v) -> np.ndarray:
    """The difference-form divergence of the fluid particles' field v (the PPE source's) at the current neighbours."""
    s = sim.scheme
    nf = s.state.fluid_count
    grad = wp.zeros(nf, dtype=wp.mat22, device=sim.device)
    wp.launch(compute_velocity_gradient, dim=nf, inputs=[s.state.x, v, s.theta, s.state.tag, s.neighbors.start,
                                                         s.neighbors.nbr, s.params], outputs=[grad], device=sim.device)
    g = grad.numpy().astype(np.float64)
    return g[:, 0, 0] + g[:, 1, 1]


def _interior(x, margin, lo=(0, 0), hi=(1, 1)):
    return (x[:, 0] > lo[0] + margin) & (x[:, 0] < hi[0] - margin) & (x[:, 1] > lo[1] + margin) & (x[:, 1] < hi[1] - margin)


def test_matrix_symmetric_rows_sum_zero(device):
    """A = D - W is symmetric to round-off and every row sums to zero (the Neumann null space)."""
    sim = _setup(device)
    _disorder(sim, np.random.default_rng(0))
    A, b = assemble_ppe(sim)
    A = sp.csr_matrix(A, copy=True)
    assert abs(A - A.T).max() <= 1e-12 * abs(A).max()
    assert np.abs(np.asarray(A.sum(axis=1)).ravel()).max() <= 1e-10 * abs(A).max()
    assert np.all(A.diagonal() > 0)


def test_manufactured_laplacian(device):
    """p = x^2 + y^2 (rho = 1) gives div(grad p / rho) = 4 within 2 % on interior particles."""
    sim = _setup(device, dx=0.02)
    A, _ = assemble_ppe(sim)
    nf = sim.state.fluid_count
    x = sim.state.x.numpy()[:nf].astype(np.float64)
    p = (x**2).sum(1)
    vol = 1.0 / sim.scheme.theta.numpy()[:nf]
    lap = -(A @ p) / vol
    inner = _interior(x, 3.5 * sim.case.h)
    assert np.all(np.abs(lap[inner] - 4.0) < 0.08)


def test_solve_reaches_tolerance_and_projects(device):
    """For u* = grad(cos(pi x) cos(pi y)) the solve reaches ppe_tol and the correction removes >= 95 % of div u*."""
    sim = _setup(device, dx=0.02)
    nf = sim.state.fluid_count
    x = sim.state.x.numpy()[:nf].astype(np.float64)
    u = np.zeros((sim.state.particle_count, 2), np.float32)
    u[:nf, 0] = -np.pi * np.sin(np.pi * x[:, 0]) * np.cos(np.pi * x[:, 1])
    u[:nf, 1] = -np.pi * np.cos(np.pi * x[:, 0]) * np.sin(np.pi * x[:, 1])
    sim.scheme.v_star.assign(u)
    assemble_ppe(sim)
    div0 = divergence(sim, sim.scheme.v_star)
    rep = solve_ppe(sim)
    assert rep.converged and rep.residual <= sim.case.solver.ppe_tol
    sim.scheme.keep.fill_(0.0)
    sim.scheme.correct_velocities()
    div1 = divergence(sim, sim.scheme.v_new)
    inner = _interior(x, 3.5 * sim.case.h)
    r0 = np.sqrt(np.mean(div0[inner] ** 2))
    r1 = np.sqrt(np.mean(div1[inner] ** 2))
    assert r1 < 0.05 * r0, (r0, r1)


def test_warm_start_takes_fewer_iterations(device):
    """Solving the same system again from its solution takes fewer CG iterations than from zero."""
    sim = _setup(device, dx=0.02)
    nf = sim.state.fluid_count
    rng = np.random.default_rng(3)
    u = np.zeros((sim.state.particle_count, 2), np.float32)
    u[:nf] = rng.normal(size=(nf, 2))
    sim.scheme.v_star.assign(u)
    assemble_ppe(sim)
    rep0 = solve_ppe(sim)
    rep1 = solve_ppe(sim)
    assert rep1.iterations < rep0.iterations


def test_hydrostatic_tank(device):
    """A closed tank at rest with the gravity on the particles (two phases of one density: the form of every two-phase
    scene): one step gives p = rho g (y_mean - y) within 0.1 % of rho g H, and |u| <= 2e-3 g dt. 2e-3 is the lattice's
    gradient-consistency error (test_kernels): the correction removes g dt up to it. (One fluid takes the hydrostatic
    split, and the PPE then carries no hydrostatic pressure at all: tests/test_stability.py::test_tank_at_rest_stays_at_rest.)
    """
    water = [{"name": "water", "rho0": 1000.0}, {"name": "tracer", "rho0": 1000.0,
                                                 "fill": {"box": {"lower": [0.4, 0.4], "upper": [0.6, 0.6]}}}]
    sim = Simulation(box_case(dx=0.025, gravity=[0.0, -9.81], nu=1e-3, phase=water), device)
    sim.scheme.step(1e-3, 1.0, 0.0)
    f = sim.fields()
    fl = f["tag"] == 0
    y = f["x"][fl, 1]
    p = f["p"][fl]
    expect = 1000 * 9.81 * (y.mean() - y)
    scale = 1000 * 9.81 * 1.0
    assert np.max(np.abs(p - expect)) < 1e-3 * scale
    assert np.max(np.abs(f["v"][fl])) < 2e-3 * 9.81 * 1e-3


def test_amg_failure_falls_back_to_the_other_hierarchy(caplog):
    """When AMG-CG misses the tolerance even after a rebuild, the step is retried with a fresh hierarchy of the other
    kind and 5x the iterations (with a warning) instead of stopping the run; a system that needs more still fails."""
    import logging

    n = 60
    lap = sp.diags([-np.ones(n - 1), 2 * np.ones(n), -np.ones(n - 1)], [-1, 0, 1]).tolil()
    lap[0, 0] = lap[n - 1, n - 1] = 1.0  # Neumann: singular, constants as null space
    A = sp.csr_matrix(sp.kronsum(lap, lap))
    rng = np.random.default_rng(0)
    b = rng.standard_normal(A.shape[0])
    vol = np.ones_like(b)
    with caplog.at_level(logging.WARNING, logger="warpsph"):
        _, rep = HostPressureSolver(len(b), tol=1e-8, maxiter=3, kind="amg").solve_csr(A, b, vol)
    assert rep.converged and rep.residual <= 1e-8 and rep.iterations > 3
    assert any("retrying this step" in r.message for r in caplog.records)
    _, rep = HostPressureSolver(len(b), tol=1e-8, maxiter=1, kind="amg").solve_csr(A, b, vol)
    assert not rep.converged


def test_split_fluid_stops_with_a_diagnostic():
    """A fluid particle out of every other's reach makes the PPE singular beyond its constant null vector.
    Both the direct (LU) path used for small systems and the AMG path raise PPEError, which the simulation reports as a
    one-line stop naming the number of groups (not SuperLU's traceback, "Factor is exactly singular")."""
    from warpsph.errors import PPEError

    n = 10
    lap = sp.diags([-np.ones(n - 1), 2 * np.ones(n), -np.ones(n - 1)], [-1, 0, 1]).tolil()
    lap[0, 0] = lap[n - 1, n - 1] = 1.0
    one = sp.kronsum(lap, lap)
    # a particle with no neighbour left: its row (diagonal = minus the sum of the off-diagonals) is zero
    A = sp.csr_matrix(sp.block_diag([one, sp.csr_matrix((1, 1))]))
    b = np.random.default_rng(1).standard_normal(A.shape[0])
    for kind in ("lu", "amg"):  # the direct path fails outright, AMG-CG cannot converge: the same diagnosis
        with pytest.raises(PPEError, match="form 2 groups"):
            HostPressureSolver(len(b), 1e-8, 20, kind=kind).solve_csr(A, b, np.ones_like(b))
    _, rep = HostPressureSolver(n * n, 1e-8, 200, kind="lu").solve_csr(sp.csr_matrix(one), b[: n * n], np.ones(n * n))
    assert rep.converged  # one connected box: solved


@pytest.mark.parametrize("graph", [False, True])
def test_device_solver_matches_host(device, graph):
    """The device AMG-PCG (ELL storage, scalars on the device; eager or replayed as one captured graph) reaches the
    tolerance on a disordered two-step sequence and gives the host solver's pressure; the replay of a graph captured
    on the first matrix solves the second one (same arrays, new values). On CUDA this is the CUDA-graph path."""
    from warpsph.ppe.device import DevicePressureSolver

    dev = device
    sim = _setup(dev, dx=0.02)
    nf = sim.state.fluid_count
    rng = np.random.default_rng(1)
    x0 = sim.state.x.numpy()
    solver = DevicePressureSolver(nf, dev, 1e-8, 200, graph=graph)
    p_out = wp.zeros(nf, dtype=float, device=dev)
    for k in range(2):
        x = x0.copy()
        x[:nf] += rng.uniform(-0.15, 0.15, (nf, 2)) * sim.case.dx
        sim.state.x.assign(x)
        sim.scheme.neighbors.build(sim.state.x, sim.scheme.params)
        sim.scheme.update_density()
        u = np.zeros((sim.state.particle_count, 2), np.float32)
        u[:nf, 0] = np.sin(np.pi * x[:nf, 0]) * np.cos(3 * x[:nf, 1] + k)
        u[:nf, 1] = np.cos(2 * x[:nf, 0] - k)
        sim.scheme.v_star.assign(u)
        A, b = assemble_ppe(sim)
        system = sim.last_system
        b = b - b.mean()
        vol = 1.0 / sim.scheme.theta.numpy()[:nf].astype(np.float64)
        p_host, _ = HostPressureSolver(nf, 1e-10, 200, kind="amg").solve_csr(A, b.copy(), vol)
        rep = solver.solve(system, sim.scheme.theta, p_out)
        p = solver.p.numpy()
        assert rep.converged and rep.iterations > 0 and rep.rebuilt == (k == 0)
        assert np.linalg.norm(b - A @ p) <= 1e-7 * np.linalg.norm(b)  # the solver's check: 10 x ppe_tol
        assert np.abs(p - p_host).max() <= 1e-6 * np.abs(p_host).max()
        assert abs(np.dot(vol, p)) <= 1e-9 * np.abs(p).max() * vol.sum()  # gauge: volume-weighted mean zero
        assert np.allclose(p_out.numpy(), p, rtol=1e-6, atol=1e-6 * np.abs(p).max())
        solver.q.fill_(float("nan"))  # scratch left non-finite by a bad step must not poison the next solve
    assert (solver.graph is not None) == graph


def test_device_matrix_layouts_match_scipy(device):
    """DeviceMatrix stores an evenly filled matrix as column-major ELL and one with a long row as CSR; both give
    scipy's alpha A x + beta y, the damped-Jacobi sweep and the inverse diagonal."""
    from warpsph.ppe.device import DeviceMatrix

    rng = np.random.default_rng(3)
    m = 17
    lap = sp.diags([-np.ones(m - 1), 2.5 * np.ones(m), -np.ones(m - 1)], [-1, 0, 1])
    even = sp.csr_matrix(sp.kronsum(lap, lap))  # five entries in most rows
    n = m * m
    long_row = sp.lil_matrix(even)
    long_row[7, :] = rng.uniform(0.1, 1.0, n)
    long_row[7, 7] = 50.0
    for M, width_expected in ((sp.csr_matrix(even), True), (sp.csr_matrix(long_row), False)):
        D = DeviceMatrix.from_scipy(M, device)
        assert (D.width > 0) == width_expected
        x, y = rng.standard_normal(n), rng.standard_normal(n)
        xd, yd = wp.array(x, dtype=wp.float64, device=device), wp.array(y, dtype=wp.float64, device=device)
        out = wp.zeros(n, dtype=wp.float64, device=device)
        D.matvec(xd, out, alpha=-0.5, beta=2.0, y=yd)
        assert np.allclose(out.numpy(), -0.5 * (M @ x) + 2.0 * y, rtol=1e-12, atol=1e-12)
        dinv = wp.zeros(n, dtype=wp.float64, device=device)
        D.inv_diagonal(dinv)
        assert np.allclose(dinv.numpy(), 1.0 / M.diagonal())
        D.jacobi(dinv, yd, xd, 0.6, out)
        assert np.allclose(out.numpy(), x + 0.6 * (y - M @ x) / M.diagonal(), rtol=1e-12, atol=1e-12)


def test_density_relaxation_term_of_the_right_hand_side():
    """With u* = 0, no gravity and fixed walls the only right-hand side is the density-invariance term:
    b_a = -V_a alpha_dt (1 - Theta_a cell) / dt^2 (Asai et al. 2012), so a compressed particle (Theta cell > 1) gets a
    positive b, i.e. a pressure above its neighbours' (A is positive semi-definite). alpha = 0 gives b = 0.
    alpha_dt = alpha gamma^2, gamma = min(1, dt / dt_ref): a step shorter than the default coefficients' step dt_ref removes
    proportionally less (Scheme.ppe_shares)."""
    rng = np.random.default_rng(3)
    for alpha in (0.0, 0.1):
        sim = Simulation(box_case(solver={"density_relaxation": alpha}), "cpu")
        nf = sim.state.fluid_count
        _disorder(sim, rng)
        sim.scheme.v_star.zero_()
        dt_ref = sim.limits.reference_dt(0.0)
        assert dt_ref == pytest.approx(0.125 * 0.05**2 / 0.01)  # the viscous bound with the default solver.visc
        for dt, share in ((2 * dt_ref, 1.0), (dt_ref, 1.0), (dt_ref / 4, 0.25**2)):
            sim.scheme.dt.fill_(dt)
            shares = sim.scheme.ppe_shares(sim.step_fraction(dt))
            assert shares[0] == pytest.approx(alpha * share)
            _, b = assemble_ppe(sim, *shares)
            theta = sim.scheme.theta.numpy()[:nf].astype(np.float64)
            expect = -(1.0 / theta) * alpha * share * (1.0 - theta * sim.scheme.params.wall_volume) / dt**2
            assert np.allclose(b, expect, rtol=1e-4, atol=1e-9 * max(1.0, np.abs(expect).max()))
            if alpha > 0:  # compressed rows (Theta cell > 1) get b > 0, expanded ones b < 0
                assert np.abs(b).max() > 0 and np.all(b * (theta * sim.scheme.params.wall_volume - 1.0) >= 0)


def test_density_relaxation_rate_does_not_follow_the_step_coefficients():
    """Halving solver.visc (the limit that rules this box) halves the steps but not the reference step, so the
    density-invariance coefficient per step falls to alpha gamma^2 with gamma = 1/2: the term's velocity builds up over
    1 / gamma steps, so alpha_dt / (gamma dt) stays the same. At the default coefficients the step is the reference step,
    landed on the output time the same way: gamma is exactly 1."""
    rates = []
    for visc in (0.125, 0.0625):
        sim = Simulation(box_case(t_end=1.0, solver={"density_relaxation": 0.02, "visc": visc}), "cpu")
        dt, limit = sim.choose_dt(sim.case.t_end)
        assert limit == "viscous" and dt < 0.13 * 0.05**2 / 0.01
        gamma = sim.step_fraction(dt, landed=True)
        assert gamma == (1.0 if visc == 0.125 else pytest.approx(0.5, rel=0.01))
        rates.append(sim.scheme.ppe_shares(gamma)[0] / (gamma * dt))
        assert sim.scheme.ppe_shares(sim.step_fraction(dt))[0] <= 0.02
        assert sim.limits.reference_dt(0.0) == pytest.approx(0.125 * 0.05**2 / 0.01)
    assert rates[1] == pytest.approx(rates[0], rel=1e-12)


def test_step_share_holds_up_to_every_output_time():
    """At half the default step every step of a run is half the reference step, the last ones before each output time
    too (gamma = 0.5 within what landing the steps on the output times changes; a reference step landed on the time left
    would give the last step before every output gamma = 1, a full projection of u^n just before the metrics are
    sampled); the default coefficients keep gamma = 1 exactly."""
    for visc, share in ((0.125, 1.0), (0.0625, 0.5)):
        sim = Simulation(box_case(t_end=0.2, solver={"visc": visc}), "cpu")  # dt_ref = 0.03125 s (viscous)
        gammas = []
        orig = sim.step_fraction
        sim.step_fraction = lambda dt, landed=False: gammas.append(orig(dt, landed)) or gammas[-1]
        sim.advance_to(0.1)  # 4 landed steps at the default coefficient, 7 at half of it
        sim.advance_to(0.2)
        assert len(gammas) == (8 if share == 1.0 else 14)
        if share == 1.0:
            assert all(g == 1.0 for g in gammas)
        else:
            assert max(gammas) <= share * 1.0 + 1e-12 and min(gammas) >= share * 0.9, gammas


def test_density_relaxation_converges_in_the_step_with_the_projection_at_a_rate():
    """A disordered periodic box at rest, alpha = 0.1, no shifting: only the density-invariance term moves the particles.
    The rms number-density error after 0.5 s in steps of gamma = 1, 1/2, 1/4 of the reference step. With alpha_dt = alpha
    gamma^2 it converges as the step shrinks (measured 0.03243, 0.03229, 0.03223; with alpha gamma the term's velocity,
    of which each step keeps 1 - gamma, built up and relaxed the box 2.4x further at gamma = 1/4). Bound: 2 % between
    gamma = 1 and 1/4, and changes that shrink."""

    def error_after(gamma):
        case = box_case(t_end=0.5, shifting={"enabled": False}, domain={"lower": [0.0, 0.0], "upper": [1.0, 1.0], "periodic": [True, True]},
                        solver={"density_relaxation": 0.1})
        sim = Simulation(case, "cpu")
        nf = sim.state.fluid_count
        x = sim.state.x.numpy().copy()
        x[:nf] += np.random.default_rng(11).uniform(-0.2, 0.2, (nf, 2)) * case.dx
        sim.state.x.assign(x)
        dt = gamma * sim.limits.reference_dt(0.0)
        for _ in range(round(0.5 / dt)):
            sim.scheme.step(dt, gamma, 0.0)
        sim.scheme.refresh()
        th = sim.scheme.theta.numpy()[:nf] * sim.scheme.params.wall_volume
        return float(np.sqrt(np.mean((th - th.mean()) ** 2)))

    e = [error_after(g) for g in (1.0, 0.5, 0.25)]
    assert e[0] > 0.02  # an error left to compare (0.067 at the start)
    assert abs(e[2] / e[0] - 1) < 0.02 and abs(e[2] - e[1]) <= abs(e[1] - e[0]), e


def test_reprojection_takes_gamma_of_the_old_velocity():
    """The projection at a rate: the source is that of u* - (1 - gamma) u^n, in the divergence and in the walls' Neumann
    jump, so with no gravity and fixed walls b is linear: b(u^n, u*) = b_seed(u* - u^n) + gamma b_seed(u^n) (here
    r^n = r*; where they differ: the next test). At gamma = 1 it is the seed's projection."""
    rng = np.random.default_rng(5)
    sim = Simulation(box_case(), "cpu")
    nf = sim.state.fluid_count
    _disorder(sim, rng)
    sim.scheme.x_old.assign(sim.state.x.numpy()[:nf])
    n = sim.state.particle_count
    u_old = np.zeros((n, 2), np.float32)
    u_old[:nf] = rng.uniform(-1.0, 1.0, (nf, 2))
    inc = np.zeros((n, 2), np.float32)
    inc[:nf] = rng.uniform(-0.1, 0.1, (nf, 2))
    dt_ref = sim.limits.reference_dt(0.0)

    def rhs(v_old, v_star, dt):
        sim.state.v.assign(v_old)
        sim.scheme.v_star.assign(v_star)
        sim.scheme.dt.fill_(dt)
        return assemble_ppe(sim, *sim.scheme.ppe_shares(sim.step_fraction(dt)))[1]

    for share in (1.0, 0.25):
        dt = share * dt_ref
        gamma = share
        assert sim.scheme.ppe_shares(sim.step_fraction(dt))[1] == pytest.approx(1.0 - gamma)
        b = rhs(u_old, u_old + inc, dt)
        zero = np.zeros_like(u_old)
        expect = rhs(zero, inc, dt) + gamma * rhs(zero, u_old, dt)
        assert np.abs(rhs(zero, u_old, dt)).max() > 0  # u^n has a divergence and wall-normal velocity here
        assert np.allclose(b, expect, rtol=1e-4, atol=1e-5 * np.abs(expect).max())


def test_rate_reprojection_takes_the_old_velocity_where_it_was():
    """The share of u^n left out of the source is u^n's divergence at its own positions r^n, so the change of that
    divergence as the particles move to r* (the flow's own pressure source: -grad u : grad u^T in the continuum) is
    projected whole at every step size: b = b_seed(u* at r*) - keep b_seed(u^n at r^n), with this step's volumes (measured
    at r*, a persistent divergence of about (1 - gamma) dt_ref times that source would be left in the flow). A periodic
    box, no walls; the share's divergence is also checked against a numpy sum over every pair at the positions named."""
    rng = np.random.default_rng(11)
    case = dict(domain={"lower": [0.0, 0.0], "upper": [1.0, 1.0], "periodic": [True, True]})
    sim = Simulation(box_case(**case), "cpu")
    nf = sim.state.fluid_count
    _disorder(sim, rng)
    x_star = sim.state.x.numpy().copy()
    x = x_star[:nf].astype(np.float64)
    u_old = np.stack([np.sin(2 * np.pi * x[:, 0]) * np.cos(2 * np.pi * x[:, 1]),
                      -np.cos(2 * np.pi * x[:, 0]) * np.sin(2 * np.pi * x[:, 1])], axis=1).astype(np.float32)
    inc = rng.uniform(-0.05, 0.05, (nf, 2)).astype(np.float32)
    dt = 0.2 * sim.case.dx  # a move of 0.2 dx at |u| = 1
    x_old = x_star.copy()
    x_old[:nf] = np.mod(x_star[:nf] - dt * u_old, 1.0)
    sim.scheme.x_old.assign(x_old[:nf])
    sim.scheme.dt.fill_(dt)
    keep = 0.75

    def rhs(pos, v_old, v_star, k):
        sim.state.x.assign(pos)
        sim.state.v.assign(v_old)
        sim.scheme.v_star.assign(v_star)
        out = assemble_ppe(sim, 0.0, k)[1]
        sim.state.x.assign(x_star)
        return out

    zero = np.zeros_like(u_old)
    b = rhs(x_star, u_old, u_old + inc, keep)
    at = x_old
    expect = rhs(x_star, zero, u_old + inc, 0.0) - keep * rhs(at, zero, u_old, 0.0)
    moved = keep * (rhs(x_old, zero, u_old, 0.0) - rhs(x_star, zero, u_old, 0.0))
    assert np.abs(moved).max() > 0.05 * np.abs(expect).max()  # the move changes u^n's divergence here
    assert np.allclose(b, expect, rtol=1e-4, atol=1e-5 * np.abs(expect).max())
    # independently, in numpy: the share's divergence is sum_b V_b (u_b - u_a) . grad_a W at the positions named
    vol = 1.0 / sim.scheme.theta.numpy()[:nf].astype(np.float64)
    div = (b - rhs(x_star, zero, u_old + inc, 0.0)) * dt / (vol * keep)  # b = -V (div u* - keep div u^n) / dt
    assert np.allclose(div, _numpy_divergence(at[:nf], u_old, vol, sim.scheme.params.h), rtol=1e-3,
                       atol=1e-3 * np.abs(div).max())


def _numpy_divergence(x, u, vol, h):
    """sum_b V_b (u_b - u_a) . grad_a W_ab (quintic spline, support 3h) over every pair in the periodic unit box."""
    x, u = x.astype(np.float64), u.astype(np.float64)
    r = x[:, None, :] - x[None, :, :]
    r -= np.round(r)  # the nearest image
    d = np.linalg.norm(r, axis=2)
    dw = dw_quintic_np(d, h)
    with np.errstate(invalid="ignore", divide="ignore"):
        g = np.where((d > 0)[..., None], r * (dw / d)[..., None], 0.0)
    du = u[None, :, :] - u[:, None, :]
    return np.einsum("b,abk,abk->a", vol, du, g)


def test_density_relaxation_without_any_step_bound_keeps_alpha():
    """A fluid at rest with no viscosity, gravity or surface tension has no reference step: alpha applies per step."""
    sim = Simulation(box_case(nu=0.0, solver={"density_relaxation": 0.02}), "cpu")
    assert sim.limits.reference_dt(0.0) == float("inf")
    assert sim.scheme.ppe_shares(sim.step_fraction(1e-3)) == (0.02, 0.0)


def test_reprojection_correction_takes_gamma_with_moving_walls():
    """The correction uses the same share: with u* = u^n (no increment), no gravity and a lid moving along the top
    (corner particles carry the whole relative velocity u^n - v_w), the PPE's source, its pressure and the velocity
    change are gamma times those of the seed's projection: u^{n+1} - u^n = gamma (u^{n+1}_step - u^n)."""
    rng = np.random.default_rng(7)
    sim = Simulation(box_case(walls={"top": {"velocity": [1.0, 0.0]}}, solver={"ppe_tol": 1e-12}), "cpu")
    nf = sim.state.fluid_count
    _disorder(sim, rng)
    sim.scheme.x_old.assign(sim.state.x.numpy()[:nf])  # r^n = r*: u^n's share is measured where u* is
    u = np.zeros((sim.state.particle_count, 2), np.float32)
    u[:nf] = rng.uniform(-1.0, 1.0, (nf, 2))
    sim.scheme.dt.fill_(1e-3)
    change = {}
    for keep in (0.0, 0.75):
        sim.state.v.assign(u)
        sim.scheme.v_star.assign(u)
        assemble_ppe(sim, 0.0, keep)
        solve_ppe(sim)
        sim.scheme.keep.fill_(keep)
        sim.scheme.correct_velocities()
        change[keep] = sim.scheme.v_new.numpy()[:nf] - u[:nf]
    assert np.abs(change[0.0]).max() > 0.1  # the seed's projection changes this field
    assert np.allclose(change[0.75], 0.25 * change[0.0], rtol=1e-3, atol=1e-4 * np.abs(change[0.0]).max())


def test_reprojection_rate_is_the_seed_projection_at_the_default_steps():
    """At the default coefficients every step has gamma = 1, landing on the output times included, so the projection at a
    rate keeps none of u^n (keep = 0, the seed's projection): Couette with its moving walls, a two-phase bubble with surface
    tension and the density-invariance term."""
    from pathlib import Path
    from helpers import couette_case
    from warpsph.case.load import load_case

    tc1 = Path(__file__).resolve().parents[1] / "cases" / "bubble_hysing_tc1.toml"
    for case, t in ((couette_case(t_end=0.1), 0.1), (load_case(tc1, ["dx=1/20", "t_end=0.05", "output.every=0.02"]), 0.05)):
        sim = Simulation(case, "cpu")
        gammas = []
        step = sim.scheme.step
        sim.scheme.step = lambda dt, gamma, u_max, limit="": gammas.append(gamma) or step(dt, gamma, u_max, limit)
        sim.run()
        assert len(gammas) > 3 and all(g == 1.0 for g in gammas), gammas
