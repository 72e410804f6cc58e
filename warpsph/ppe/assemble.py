"""The pressure Poisson equation, seed Eqs. 14-15, assembled on the device straight into CSR.

Cummins & Rudman's Laplacian (Eq. 15), with the particle volume V_b = m_b / rho_b = 1 / Theta_b:

    div(grad p / rho)_a = sum_b V_b * 4 / (rho_a + rho_b) * (p_a - p_b) F_ab,
    F_ab = r_ab . grad_a W_ab / (|r_ab|^2 + eta^2)  (<= 0).

Row a is multiplied by -V_a, so the matrix is the symmetric, positive semi-definite graph Laplacian A = D - W with
w_ab = -V_a V_b 4 / (rho_a + rho_b) F_ab and D_aa = sum_b w_ab, and A p = b_a = -V_a (div u*_a / dt - L^wall_a). div u*
is the difference form sum_b V_b (u*_b - u*_a) . grad_a W_ab over fluid neighbours; L^wall_a holds the wall pairs, whose
ghost pressure is known (walls.py), so wall particles are not unknowns.

Density invariance (``solver.density_relaxation`` = alpha; Asai et al. 2012, J. Appl. Math. 2012:139583, their
stabilised PPE): the right-hand side gains alpha_dt (rho0 - rho*_a) / (rho0 Delta t^2), rho*_a / rho0 = Theta_a * cell at
the predicted positions, alpha_dt = alpha gamma^2 (Simulation.ppe_shares): a fraction alpha of the number-density error is
removed per step of the size the default time-step coefficients give, and proportionally less per shorter step. In a
closed box the difference-form divergence does not sum to a boundary flux, so b has a non-zero sum whose uniform
removal (below) drives a large-scale flow; relaxing the density damps the number-density gradients that feed it
(docs/limits.md).

Projection at a rate: u* = u^n + dt a carries the previous velocity u^n, whose divergence at the new positions is not
zero, and this approximate projection is not idempotent. The seed's PPE removes all of u^n's divergence and all of its
velocity normal to the walls in every step, so the number of steps per second would set how often that filter acts
(with the steps halved at fixed dx Hysing's bubble slowed by 0.2-0.7 % per halving without converging). A step of a
fraction gamma = dt / dt_ref of the default coefficients' step (Simulation.step_fraction) removes only gamma of it: the
source uses u* - keep u^n, keep = 1 - gamma, in the divergence (u^n's share measured at its own positions r^n, x_old,
where its divergence is the constraint error being relaxed) and in the wall jump. At the default coefficients gamma = 1
and this is the seed's projection exactly.

Null space: with walls and periodic sides only A has the constant vector as its null space. The solvers project b onto
the range (subtract its mean) and fix the gauge by setting the volume-weighted mean fluid pressure to zero. A free
surface gives the PPE Dirichlet rows (sph/free_surface.py): A is then non-singular and the pressure absolute.

Assembly: ``count_ppe_rows`` (1 + fluid neighbours) -> ``wp.utils.array_scan`` -> ``fill_ppe_rows`` (diagonal first,
then the fluid neighbours in neighbour-list order; both kernels specialised once for a scene with a free surface) writes indptr, indices, data and b in float64. On the CPU the arrays
are handed to scipy.sparse without a copy.
"""

from __future__ import annotations

import warp as wp

from ..sph.kernel import grad_w_quintic
from ..sph.neighbors import pair_vector
from ..sph.state import TAG_FLUID, SphParams
from ..sph.walls import wall_pressure_jump
from .system import PPESystem


def count_rows_kernel(free_surface: bool):
    """Entries per row: 1 + the fluid neighbours; with a free surface a surface particle's row is its Dirichlet diagonal
    alone, and no row holds a surface particle's column (its pressure is known)."""

    @wp.kernel(module="unique")
    def count_ppe_rows(
        tag: wp.array(dtype=wp.int32), surface: wp.array(dtype=wp.int32), start: wp.array(dtype=wp.int32),
        nbr: wp.array(dtype=wp.int32), counts: wp.array(dtype=wp.int32), meta: wp.array(dtype=wp.int32),
    ):
        i = wp.tid()
        c = int(1)
        dirichlet = False
        if wp.static(free_surface):
            dirichlet = surface[i] != 0
        if not dirichlet:
            for k in range(start[i], start[i + 1]):
                j = nbr[k]
                if tag[j] == TAG_FLUID:
                    known = False
                    if wp.static(free_surface):
                        known = surface[j] != 0
                    if not known:
                        c += 1
        counts[i] = c
        wp.atomic_max(meta, 1, c)  # the widest row (the device solver's ELL width)

    return count_ppe_rows


@wp.kernel
def copy_nnz(indptr: wp.array(dtype=wp.int32), n: int, meta: wp.array(dtype=wp.int32)):
    meta[0] = indptr[n]


def fill_rows_kernel(free_surface: bool):
    """The kernel that writes row i of A and b (Eqs. 14-15), specialised once: with a free surface a surface particle's
    row is D_ii p_i = D_ii p_dir_i (its pressure the ambient one plus, with a surface tension, sigma kappa), and a row's
    surface neighbour j moves w_ij p_dir_j to the right-hand side instead of taking a column."""

    @wp.kernel(module="unique")
    def fill_ppe_rows(
        x: wp.array(dtype=wp.vec2),
        v_star: wp.array(dtype=wp.vec2),
        v_old: wp.array(dtype=wp.vec2),
        x_old: wp.array(dtype=wp.vec2),
        theta: wp.array(dtype=float),
        rho: wp.array(dtype=float),
        tag: wp.array(dtype=wp.int32),
        n_wall: wp.array(dtype=wp.vec2),
        corner: wp.array(dtype=wp.int32),
        v_wall: wp.array(dtype=wp.vec2),
        surface: wp.array(dtype=wp.int32),
        near: wp.array(dtype=wp.int32),
        p_dirichlet: wp.array(dtype=wp.float64),
        start: wp.array(dtype=wp.int32),
        nbr: wp.array(dtype=wp.int32),
        indptr: wp.array(dtype=wp.int32),
        prm: SphParams,
        dt: wp.array(dtype=float),
        alpha: float,
        keep: float,
        indices: wp.array(dtype=wp.int32),
        data: wp.array(dtype=wp.float64),
        b: wp.array(dtype=wp.float64),
    ):
        """alpha is this step's density-invariance coefficient, keep the share of u^n left out of the source (measured at
        x_old, the step's r^n)."""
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
        known = wp.float64(0.0)  # sum_j w_ij p_j over the neighbours whose pressure is given (free-surface ones)
        div_i = float(0.0)
        lap_wall = float(0.0)
        dirichlet = False
        if wp.static(free_surface):
            dirichlet = surface[i] != 0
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
                if keep > 0.0:
                    # u^n's share at its own positions r^n, where its divergence is the old constraint error; the change
                    # from r^n to r* (the flow's own pressure source) stays in the source whole
                    r0 = pair_vector(x_old[i], x_old[j], prm)
                    rr0 = wp.length(r0)
                    gw0 = wp.vec2(0.0, 0.0)
                    if rr0 > 0.0:
                        gw0 = grad_w_quintic(r0, rr0, prm.h)
                    div_i += vol_j * (wp.dot(v_star[j] - ui, gw) - keep * wp.dot(v_old[j] - u0i, gw0))
                else:
                    div_i += vol_j * wp.dot(v_star[j] - ui, gw)
                w = -(vol_i * wp.float64(vol_j)) * wp.float64(4.0 / (rho_i + rho[j])) * wp.float64(f)
                given = False
                if wp.static(free_surface):
                    given = surface[j] != 0
                if given:
                    known += w * p_dirichlet[j]
                elif not dirichlet:
                    indices[k_out] = j
                    data[k_out] = -w
                    k_out += 1
                diag += w
            else:
                jump = wall_pressure_jump(r, n_wall[j], corner[j], rho_i, ui, u0i, keep, v_wall[j], prm.gravity, h)  # p_B - p_a
                lap_wall += prm.wall_volume * (2.0 / rho_i) * (-jump) * f
        # the density-invariance term (Asai et al. 2012): rho_a / rho0_a = Theta_a * cell (m_a = rho0_a * cell)
        error = (1.0 - theta[i] * prm.wall_volume) / (h * h)
        if wp.static(free_surface):  # a support the free surface truncates: its number density is low without expansion
            error = wp.where(near[i] != 0, 0.0, error)
        rhs = -vol_i * wp.float64(div_i / h - lap_wall + alpha * error)
        if wp.static(free_surface):
            rhs += known
            if dirichlet:
                if diag <= wp.float64(0.0):
                    diag = wp.float64(1.0)  # an isolated particle: any positive scale
                rhs = diag * p_dirichlet[i]
        data[row] = diag
        b[i] = rhs

    return fill_ppe_rows


class PPEAssembler:
    """Owns the CSR buffers (grown as needed, reused between steps) and the assembly kernels of its scene."""

    def __init__(self, fluid_count: int, device, free_surface: bool = False):
        self.n = fluid_count
        self.device = device
        self.count_kernel = count_rows_kernel(free_surface)
        self.fill_kernel = fill_rows_kernel(free_surface)
        self.counts = wp.zeros(fluid_count + 1, dtype=wp.int32, device=device)
        self.indptr = wp.zeros(fluid_count + 1, dtype=wp.int32, device=device)
        self.indices = wp.zeros(1, dtype=wp.int32, device=device)
        self.data = wp.zeros(1, dtype=wp.float64, device=device)
        self.b = wp.zeros(fluid_count, dtype=wp.float64, device=device)
        self.meta = wp.zeros(2, dtype=wp.int32, device=device)  # nnz, widest row: one read-back per assembly

    def assemble(self, state, theta, v_star, x_old, surface, near, p_dirichlet, nl, prm, dt, alpha: float,
                 keep: float) -> PPESystem:
        """A and b at the current state; alpha and keep as in fill_ppe_rows (Scheme.ppe_shares); state.v is u^n; surface,
        near and p_dirichlet: the free-surface flags, the supports it truncates and the surface's pressures (read only with
        a free surface)."""
        s, n = state, self.n
        self.meta.zero_()
        wp.launch(self.count_kernel, dim=n, inputs=[s.tag, surface, nl.start, nl.nbr, self.counts, self.meta], device=self.device)
        wp.utils.array_scan(self.counts, self.indptr, inclusive=False)
        wp.launch(copy_nnz, dim=1, inputs=[self.indptr, n, self.meta], device=self.device)
        nnz, max_row = (int(v) for v in self.meta.numpy())
        if nnz > len(self.indices):
            cap = int(nnz * 1.25) + 16
            self.indices = wp.zeros(cap, dtype=wp.int32, device=self.device)
            self.data = wp.zeros(cap, dtype=wp.float64, device=self.device)
        wp.launch(self.fill_kernel, dim=n,
                  inputs=[s.x, v_star, s.v, x_old, theta, s.rho, s.tag, s.n_wall, s.corner, s.v_wall, surface, near, p_dirichlet,
                          nl.start, nl.nbr, self.indptr, prm, dt, float(alpha), float(keep)],
                  outputs=[self.indices, self.data, self.b], device=self.device)
        return PPESystem(self.indptr, self.indices, self.data, self.b, n, nnz, max_row)
