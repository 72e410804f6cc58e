"""The pressure Poisson equation, seed Eqs. 14-15, assembled on the device straight into CSR.

Cummins & Rudman's Laplacian (Eq. 15), with the particle volume V_b = m_b / rho_b = 1 / Theta_b:

    div(grad p / rho)_a = sum_b V_b * 4 / (rho_a + rho_b) * (p_a - p_b) F_ab,
    F_ab = r_ab . grad_a W_ab / (|r_ab|^2 + eta^2)  (<= 0).

Row a is multiplied by -V_a, so the matrix is the symmetric, positive semi-definite graph
Laplacian A = D - W with w_ab = -V_a V_b 4 / (rho_a + rho_b) F_ab and D_aa = sum_b w_ab, and
A p = b_a = -V_a (div u*_a / dt - L^wall_a). div u* is the difference form
sum_b V_b (u*_b - u*_a) . grad_a W_ab over fluid neighbours; L^wall_a holds the wall pairs, whose
ghost pressure is known (boundaries.py), so wall particles are not unknowns.

Density invariance (``solver.density_relaxation`` = alpha, by default 0.01 with surface tension, else 0; Asai et al. 2012, J. Appl. Math.
2012:139583, their stabilised PPE): the right-hand side gains alpha_dt (rho0 - rho*_a) / (rho0 Delta t^2), with
rho*_a / rho0 = Theta_a * cell at the predicted positions and alpha_dt = alpha gamma^2 (alpha gamma with solver.reprojection
= "step"), gamma = min(1, Delta t / Delta t_ref) (the ``alpha`` argument, from ``Simulation.ppe_shares``): a fraction alpha
of the number-density error is removed per step of the size the default time-step coefficients give, and proportionally
less per shorter step, so the rate does not depend on solver.cfl / visc / capillary / dt_max (the second gamma: the
velocity the term sets off stays in u^n, of which a step under "rate" removes only the share gamma). Why it is needed in closed boxes: the difference-form divergence does not sum to a
boundary flux (sum_a V_a div_a u = -2 sum_a V_a u_a . G_a, G_a = sum_b V_b grad_a W_ab over the fluid
neighbours, the kernel-sum gradient of the particle arrangement), so b has a non-zero sum, and removing it uniformly (below) makes a uniform
volume sink that drives a large-scale flow; through the arrangement's G it feeds itself (docs/stability.md
section 7). Relaxing the density damps the large-scale number-density gradients that close that loop (the drift is
slowed, 5x at dx = 1/40 over 1 s, not removed).

Projection at a rate (``solver.reprojection = "rate"``, the default): u* = u^n + dt a carries the previous
velocity u^n, whose divergence at the new positions is not zero (the particles moved, and this approximate
projection is not idempotent: its Laplacian is not the product of its divergence and gradient, so even a second
projection at the same positions changes the field). The seed's PPE removes all of u^n's divergence, and all of its
velocity normal to the walls (boundaries.py), in every step, so the number of steps per second sets how often that
filter acts: with the steps halved at fixed dx the rising bubble's start-up slowed by 0.2-0.7 % per
halving without converging (docs/validation.md section 2.6). Here a step of a fraction gamma = dt / dt_ref of the
default coefficients' step (Simulation.step_fraction) removes only gamma of it: the source uses
u* - keep u^n, keep = 1 - gamma, in the divergence and in the wall jump. The increment dt a is projected whole.
u^n's share of the fluid pairs is measured at its own positions r^n (``x_old``): its divergence there is the constraint
error being relaxed, and its change from r^n to r* (the flow's own pressure source, -grad u : grad u^T for a velocity
frozen on moving particles) is projected whole. "rate_at_predicted" measures it at r* (sessions 8-21), which leaves a
divergence of (dt_ref - dt) times that source in the flow (docs/method.md). The wall jump's share is at r* in both.
At the default coefficients gamma = 1 and this is the seed's projection exactly; "step" keeps it at every step size.

Renormalised divergence (``solver.divergence = "renormalised"``, default "difference"): the kernel gradient of the
divergence (not of the Laplacian, the gradient or the walls) is multiplied by the particle's Bonet & Lok (1999) correction
matrix (``compute_gradient_correction``), so the source is exact for linear velocity fields on any arrangement; it
lowered the net volume flux of Hysing TC1's closed box (docs/validation.md section 2.7).

Null space: with walls and periodic sides only (no free surface) A has the constant vector as its
null space. ``solve.py`` projects b onto the range (subtracts its mean) and fixes the gauge by
setting the volume-weighted mean fluid pressure to zero.

Assembly: ``count_ppe_rows`` (1 + fluid neighbours) -> ``wp.utils.array_scan`` -> ``fill_ppe_rows``
(diagonal first, then the fluid neighbours in neighbour-list order) writes indptr, indices, data and
b in float64. On the CPU the arrays are handed to scipy.sparse without a copy.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import warp as wp

from ..boundaries import wall_pressure_jump
from ..kernels import grad_w_quintic
from ..neighbors import pair_vector
from ..state import TAG_FLUID, SphParams


@wp.kernel
def count_ppe_rows(
    tag: wp.array(dtype=wp.int32), start: wp.array(dtype=wp.int32), nbr: wp.array(dtype=wp.int32), counts: wp.array(dtype=wp.int32),
    meta: wp.array(dtype=wp.int32),
):
    i = wp.tid()
    c = int(1)
    for k in range(start[i], start[i + 1]):
        if tag[nbr[k]] == TAG_FLUID:
            c += 1
    counts[i] = c
    wp.atomic_max(meta, 1, c)  # the widest row (the device solver's ELL width)


@wp.kernel
def copy_nnz(indptr: wp.array(dtype=wp.int32), n: int, meta: wp.array(dtype=wp.int32)):
    meta[0] = indptr[n]


@wp.kernel
def fill_ppe_rows(
    x: wp.array(dtype=wp.vec2),
    v_star: wp.array(dtype=wp.vec2),
    v_old: wp.array(dtype=wp.vec2),
    theta: wp.array(dtype=float),
    rho: wp.array(dtype=float),
    tag: wp.array(dtype=wp.int32),
    n_wall: wp.array(dtype=wp.vec2),
    corner: wp.array(dtype=wp.int32),
    v_wall: wp.array(dtype=wp.vec2),
    start: wp.array(dtype=wp.int32),
    nbr: wp.array(dtype=wp.int32),
    indptr: wp.array(dtype=wp.int32),
    prm: SphParams,
    dt: wp.array(dtype=float),
    alpha: float,
    alpha_pos: float,
    keep: float,
    corr: wp.array(dtype=wp.mat22),
    x_old: wp.array(dtype=wp.vec2),
    keep_at_old: int,
    indices: wp.array(dtype=wp.int32),
    data: wp.array(dtype=wp.float64),
    b: wp.array(dtype=wp.float64),
    div: wp.array(dtype=float),
    b_relax: wp.array(dtype=wp.float64),
):
    i = wp.tid()
    xi = x[i]
    ui = v_star[i]
    u0i = v_old[i]
    rho_i = rho[i]
    vol_i = wp.float64(1.0 / theta[i])
    h = dt[0]
    row = indptr[i]
    indices[row] = i
    k_out = row + 1
    diag = wp.float64(0.0)
    div_i = float(0.0)
    lap_wall = float(0.0)
    ki = corr[i % corr.shape[0]]  # one identity matrix for all rows unless solver.divergence = "renormalised"
    for k in range(start[i], start[i + 1]):
        j = nbr[k]
        r = pair_vector(xi, x[j], prm)
        rr = wp.length(r)
        gw = wp.vec2(0.0, 0.0)
        if rr > 0.0:
            gw = grad_w_quintic(r, rr, prm.h)
        f = wp.dot(r, gw) / (rr * rr + prm.eta2)
        if tag[j] == TAG_FLUID:
            vol_j = 1.0 / theta[j]
            if keep_at_old != 0 and keep > 0.0:
                # solver.reprojection = "rate": u^n's share at its own positions r^n, where its divergence is the old
                # constraint error; the change from r^n to r* (the flow's own pressure source) stays in the source whole
                r0 = pair_vector(x_old[i], x_old[j], prm)
                rr0 = wp.length(r0)
                gw0 = wp.vec2(0.0, 0.0)
                if rr0 > 0.0:
                    gw0 = grad_w_quintic(r0, rr0, prm.h)
                div_i += vol_j * (wp.dot(v_star[j] - ui, ki * gw) - keep * wp.dot(v_old[j] - u0i, ki * gw0))
            else:
                div_i += vol_j * wp.dot((v_star[j] - ui) - keep * (v_old[j] - u0i), ki * gw)
            w = -(vol_i * wp.float64(vol_j)) * wp.float64(4.0 / (rho_i + rho[j])) * wp.float64(f)
            indices[k_out] = j
            data[k_out] = -w
            diag += w
            k_out += 1
        else:
            jump = wall_pressure_jump(r, n_wall[j], corner[j], rho_i, ui, u0i, keep, v_wall[j], prm.gravity, h)  # p_B - p_a
            lap_wall += prm.wall_volume * (2.0 / rho_i) * (-jump) * f
    data[row] = diag
    div[i] = div_i
    # the density-invariance term (Asai et al. 2012), alpha = this step's alpha_dt: rho_a / rho0_a = Theta_a * cell (m_a = rho0_a * cell)
    error = (1.0 - theta[i] * prm.wall_volume) / (h * h)
    b[i] = -vol_i * wp.float64(div_i / h - lap_wall + alpha * error)
    # solver.density_relaxation_form = "position": the term's right-hand side of its own solve (zero otherwise)
    b_relax[i] = -vol_i * wp.float64(alpha_pos * error)


@wp.kernel
def compute_gradient_correction(
    x: wp.array(dtype=wp.vec2), theta: wp.array(dtype=float), tag: wp.array(dtype=wp.int32), start: wp.array(dtype=wp.int32),
    nbr: wp.array(dtype=wp.int32), prm: SphParams, corr: wp.array(dtype=wp.mat22),
):
    """K_a = (sum_b V_b grad_a W_ab (x) r_ba)^-1 over fluid neighbours (Bonet & Lok 1999): with grad W replaced by
    K_a grad W the difference-form divergence is exact for linear velocity fields (solver.divergence = "renormalised").
    On a full lattice K_a = I; a particle whose matrix is near singular (det < 0.1: few neighbours on one side) keeps I."""
    i = wp.tid()
    m = wp.mat22(0.0, 0.0, 0.0, 0.0)
    for k in range(start[i], start[i + 1]):
        j = nbr[k]
        if tag[j] == TAG_FLUID:
            r = pair_vector(x[i], x[j], prm)
            rr = wp.length(r)
            if rr > 0.0:
                m += (1.0 / theta[j]) * wp.outer(grad_w_quintic(r, rr, prm.h), -r)
    c = wp.identity(n=2, dtype=float)
    d = wp.determinant(m)
    if d > 0.1:
        c = wp.inverse(m)
    corr[i] = c


@wp.kernel
def kernel_gradient_sum(
    x: wp.array(dtype=wp.vec2), theta: wp.array(dtype=float), tag: wp.array(dtype=wp.int32), start: wp.array(dtype=wp.int32),
    nbr: wp.array(dtype=wp.int32), prm: SphParams, out: wp.array(dtype=wp.vec2),
):
    """V_a G_a, G_a = sum_b V_b grad_a W_ab over every neighbour, the walls' ghosts included (volume prm.wall_volume):
    the part of the fluid pairs' sum sum_b A_ab (A_ab = V_a V_b grad_a W_ab) that no wall explains (solver.divergence =
    "compatible")."""
    i = wp.tid()
    g = wp.vec2(0.0, 0.0)
    for k in range(start[i], start[i + 1]):
        j = nbr[k]
        r = pair_vector(x[i], x[j], prm)
        rr = wp.length(r)
        if rr > 0.0:
            vol_j = prm.wall_volume
            if tag[j] == TAG_FLUID:
                vol_j = 1.0 / theta[j]
            g += vol_j * grad_w_quintic(r, rr, prm.h)
    out[i] = g / theta[i]


@wp.kernel
def compatible_divergence_change(
    x: wp.array(dtype=wp.vec2), v_star: wp.array(dtype=wp.vec2), v_old: wp.array(dtype=wp.vec2), theta: wp.array(dtype=float),
    tag: wp.array(dtype=wp.int32), psi: wp.array(dtype=wp.vec2), start: wp.array(dtype=wp.int32), nbr: wp.array(dtype=wp.int32),
    prm: SphParams, dt: wp.array(dtype=float), keep: float, b: wp.array(dtype=wp.float64), div: wp.array(dtype=float),
):
    """The divergence with the corrected pair vectors A~_ab = A_ab - w_ab (psi_a - psi_b), w_ab = -2 V_a V_b F_ab:
    adds its change, sum_b V_b 2 F_ab (psi_a - psi_b) . (u_b - u_a) [1/s], to div and -V_a / dt times it to b."""
    i = wp.tid()
    d = float(0.0)
    for k in range(start[i], start[i + 1]):
        j = nbr[k]
        if tag[j] == TAG_FLUID:
            r = pair_vector(x[i], x[j], prm)
            rr = wp.length(r)
            if rr > 0.0:
                f = wp.dot(r, grad_w_quintic(r, rr, prm.h)) / (rr * rr + prm.eta2)
                du = (v_star[j] - v_star[i]) - keep * (v_old[j] - v_old[i])
                d += (1.0 / theta[j]) * 2.0 * f * wp.dot(du, psi[i] - psi[j])
    div[i] = div[i] + d
    b[i] = b[i] - wp.float64(d / (theta[i] * dt[0]))


@wp.kernel
def graph_laplacian_rows(indptr: wp.array(dtype=wp.int32), indices: wp.array(dtype=wp.int32), data: wp.array(dtype=wp.float64),
                         rho: wp.array(dtype=float), out: wp.array(dtype=wp.float64)):
    """The density-free graph Laplacian of the PPE's pattern (solver.divergence = "compatible"): the PPE's off-diagonals
    -w^PPE_ab times (rho_a + rho_b) / 2 are -w_ab; each row's diagonal (its first entry, fill_ppe_rows) is sum_b w_ab."""
    i = wp.tid()
    first = indptr[i]
    diag = wp.float64(0.0)
    for k in range(first + 1, indptr[i + 1]):
        w = data[k] * wp.float64(0.5 * (rho[i] + rho[indices[k]]))
        out[k] = w
        diag -= w
    out[first] = diag


@wp.kernel
def split_vec2(v: wp.array(dtype=wp.vec2), x: wp.array(dtype=wp.float64), y: wp.array(dtype=wp.float64)):
    i = wp.tid()
    x[i] = wp.float64(v[i][0])
    y[i] = wp.float64(v[i][1])


@wp.kernel
def join_vec2(x: wp.array(dtype=float), y: wp.array(dtype=float), v: wp.array(dtype=wp.vec2)):
    i = wp.tid()
    v[i] = wp.vec2(x[i], y[i])


@dataclass
class PPESystem:
    """Device CSR arrays of A and b (float64); valid until the next assembly."""

    indptr: wp.array
    indices: wp.array
    data: wp.array
    b: wp.array
    n: int
    nnz: int
    max_row: int  # entries in the widest row


class PPEAssembler:
    """Owns the CSR buffers (grown as needed, reused between steps)."""

    def __init__(self, fluid_count: int, device, renormalised: bool = False, compatible: bool = False,
                 psi_backend: str = "host", graph: bool = False):
        self.n = fluid_count
        self.device = device
        self.counts = wp.zeros(fluid_count + 1, dtype=wp.int32, device=device)
        self.indptr = wp.zeros(fluid_count + 1, dtype=wp.int32, device=device)
        self.indices = wp.zeros(1, dtype=wp.int32, device=device)
        self.data = wp.zeros(1, dtype=wp.float64, device=device)
        self.b = wp.zeros(fluid_count, dtype=wp.float64, device=device)
        self.div = wp.zeros(fluid_count, dtype=float, device=device)
        self.meta = wp.zeros(2, dtype=wp.int32, device=device)  # nnz, widest row: one read-back per assembly
        self.b_relax = wp.zeros(fluid_count, dtype=wp.float64, device=device)  # the density term's own solve ("position")
        # the divergence's kernel-gradient correction (solver.divergence): one matrix per particle, or one identity for all
        self.renormalised = renormalised
        self.corr = wp.array(np.tile(np.eye(2, dtype=np.float32), (fluid_count if renormalised else 1, 1, 1)), dtype=wp.mat22,
                             device=device)
        # solver.divergence = "compatible": the pair-vector correction psi, a graph-Laplacian solve on the host (pyamg)
        # or, with psi_backend = "device" (the PPE's own backend), one device AMG-PCG per component
        self.compatible = compatible
        self.psi_backend = psi_backend
        if compatible:
            self.vg = wp.zeros(fluid_count, dtype=wp.vec2, device=device)
            self.psi = wp.zeros(fluid_count, dtype=wp.vec2, device=device)
            self.lap_data = wp.zeros(1, dtype=wp.float64, device=device)  # L's values on the PPE's pattern
            # psi only needs the sum of A~_ab to 1e-6 of |V G|
            if psi_backend == "device":
                from .device_amg import DevicePressureSolver

                self.psi_solvers = [DevicePressureSolver(fluid_count, device, 1e-6, 400, 1.5, 100, graph=graph) for _ in range(2)]
                self.psi_rhs = [wp.zeros(fluid_count, dtype=wp.float64, device=device) for _ in range(2)]
                self.psi_part = [wp.zeros(fluid_count, dtype=float, device=device) for _ in range(2)]
            else:
                from .solve import PressureSolver

                self.psi_host = np.zeros((fluid_count, 2))
                self.psi_solver = PressureSolver(1e-6, 400)
            # the last step's check of the solve: the larger of the two components' true relative residuals
            # ||L psi - V G|| / ||V G|| (V G without its mean), as the solver measured them
            self.psi_residual = 0.0

    def reset_solvers(self) -> None:
        """Forget the psi solves' hierarchies and warm starts (at a checkpoint, and at a resume from one, so that a resumed run
        repeats the uninterrupted one)."""
        if not self.compatible:
            return
        if self.psi_backend == "device":
            for solver in self.psi_solvers:
                solver.reset()
                solver.p.zero_()
        else:
            self.psi_solver.reset()
            self.psi_host[:] = 0.0

    def assemble(self, sim_state, theta, v_star, nl, prm, dt, alpha: float, keep: float = 0.0, alpha_pos: float = 0.0,
                 x_old=None) -> PPESystem:
        """alpha: this step's density-invariance coefficient in b (Simulation.ppe_shares); keep: the share of
        u^n (sim_state.v) taken out of the source, 1 - gamma with solver.reprojection = "rate" (module docstring);
        alpha_pos: the coefficient of the term's own right-hand side b_relax (solver.density_relaxation_form = "position");
        x_old: r^n, where u^n's share of the fluid pairs is measured (solver.reprojection = "rate"); None: at r*."""
        s = sim_state
        n = self.n
        self.meta.zero_()
        wp.launch(count_ppe_rows, dim=n, inputs=[s.tag, nl.start, nl.nbr, self.counts, self.meta], device=self.device)
        wp.utils.array_scan(self.counts, self.indptr, inclusive=False)
        wp.launch(copy_nnz, dim=1, inputs=[self.indptr, n, self.meta], device=self.device)
        nnz, max_row = (int(v) for v in self.meta.numpy())
        if nnz > len(self.indices):
            cap = int(nnz * 1.25) + 16
            self.indices = wp.zeros(cap, dtype=wp.int32, device=self.device)
            self.data = wp.zeros(cap, dtype=wp.float64, device=self.device)
        if self.renormalised:
            wp.launch(compute_gradient_correction, dim=n, inputs=[s.x, theta, s.tag, nl.start, nl.nbr, prm], outputs=[self.corr], device=self.device)
        wp.launch(
            fill_ppe_rows,
            dim=n,
            inputs=[s.x, v_star, s.v, theta, s.rho, s.tag, s.n_wall, s.corner, s.v_wall, nl.start, nl.nbr, self.indptr, prm, dt,
                    float(alpha), float(alpha_pos), float(keep), self.corr, s.x if x_old is None else x_old, int(x_old is not None)],
            outputs=[self.indices, self.data, self.b, self.div, self.b_relax],
            device=self.device,
        )
        if self.compatible:
            self._compatible_divergence(s, theta, v_star, nl, prm, dt, keep, nnz, max_row)
        return PPESystem(self.indptr, self.indices, self.data, self.b, n, nnz, max_row)

    def _compatible_divergence(self, s, theta, v_star, nl, prm, dt, keep, nnz, max_row) -> None:
        """Correct the fluid pair vectors so that their sum at each particle is the walls' share only (docs/method.md,
        "Compatible divergence"): solve L psi = V G (both components), L the density-free graph Laplacian of the PPE's
        pattern (w_ab = -2 V_a V_b F_ab, the PPE's weights times (rho_a + rho_b) / 2), then add the change to div and b.
        With it the volume sum of the divergence is a wall term, so b's sum nearly vanishes and the solver removes
        (almost) nothing uniformly; the divergence of a uniform velocity stays zero (difference form)."""
        n = self.n
        wp.launch(kernel_gradient_sum, dim=n, inputs=[s.x, theta, s.tag, nl.start, nl.nbr, prm], outputs=[self.vg], device=self.device)
        if self.lap_data.shape[0] < self.data.shape[0]:
            self.lap_data = wp.zeros(self.data.shape[0], dtype=wp.float64, device=self.device)
        wp.launch(graph_laplacian_rows, dim=n, inputs=[self.indptr, self.indices, self.data, s.rho], outputs=[self.lap_data],
                  device=self.device)
        if self.psi_backend == "device":
            self._psi_on_device(theta, nnz, max_row)
        else:
            self._psi_on_host(theta, nnz)
        wp.launch(compatible_divergence_change, dim=n,
                  inputs=[s.x, v_star, s.v, theta, s.tag, self.psi, nl.start, nl.nbr, prm, dt, float(keep)],
                  outputs=[self.b, self.div], device=self.device)

    def _psi_failed(self, rep) -> None:
        from .solve import PPEError

        raise PPEError(f"solver.divergence = \"compatible\": the correction's graph-Laplacian solve did not converge "
                       f"(relative residual {rep.residual:.1e} after {rep.iterations} iterations)")

    def _psi_on_device(self, theta, nnz, max_row) -> None:
        n = self.n
        wp.launch(split_vec2, dim=n, inputs=[self.vg], outputs=self.psi_rhs, device=self.device)
        worst = 0.0
        for c in range(2):
            system = PPESystem(self.indptr, self.indices, self.lap_data, self.psi_rhs[c], n, nnz, max_row)
            rep = self.psi_solvers[c].solve(system, theta, self.psi_part[c])
            if not rep.converged:
                self._psi_failed(rep)
            worst = max(worst, rep.residual)
        self.psi_residual = worst
        wp.launch(join_vec2, dim=n, inputs=self.psi_part, outputs=[self.psi], device=self.device)

    def _psi_on_host(self, theta, nnz) -> None:
        import scipy.sparse as sp

        n = self.n
        L = sp.csr_matrix((self.lap_data.numpy()[:nnz].copy(), self.indices.numpy()[:nnz], self.indptr.numpy()[: n + 1]), shape=(n, n))
        rhs = self.vg.numpy()[:n].astype(np.float64)
        vol = 1.0 / theta.numpy()[:n].astype(np.float64)
        psi = np.empty((n, 2))
        worst = 0.0
        for c in range(2):
            psi[:, c], rep = self.psi_solver.solve(L, rhs[:, c].copy(), self.psi_host[:, c], vol)
            if not rep.converged:
                self._psi_failed(rep)
            worst = max(worst, rep.residual)
        self.psi_host = psi
        self.psi_residual = worst
        self.psi.assign(psi.astype(np.float32))
