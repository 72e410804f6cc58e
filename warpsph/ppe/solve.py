"""PressureSolver: CG preconditioned by an algebraic multigrid V-cycle (pyamg), on the host.

The hierarchy (Ruge-Stuben by default, smoothed aggregation on request) is built once and reused:
particles keep their index, so the prolongators and coarse operators of an earlier step still make
a good preconditioner for the new fine matrix. Every step only the fine-level matrix (and its
smoother) is replaced; the whole hierarchy is rebuilt when the CG iterations exceed both
``rebuild_factor`` times and 5 more than the count right after the last rebuild, or every
``rebuild_every`` steps. (With the factor alone, a fresh count of 3-4 iterations made 198 of 469
Couette steps rebuild, and setup then cost more than the solves.)
Measured on start-up Couette at 40 across (2-core CPU, 2026-12-12): this "stale" reuse took 8.9
iterations per step on average and 8.0 s; recomputing the Galerkin operators R A P every step took
10.7 iterations and 9.6 s; a fresh hierarchy every step 6.2 iterations and 9.4 s. The solve warm-starts from
the previous pressure. A solve that does not reach its tolerance within ``maxiter`` is reported
in the SolveReport (``converged = False``); the integrator stops the run on it.

Null space: A is singular with the constants as null space (closed or periodic boxes). b is
projected onto the range (its mean removed) before the solve, and the solution is shifted so that
its volume-weighted mean is zero (gauge ``mean``).
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass

import numpy as np
import pyamg
import scipy.sparse as sp
import scipy.sparse.linalg as sla
from pyamg.relaxation.smoothing import rebuild_smoother

from .assemble import PPESystem

log = logging.getLogger("warpsph")

FALLBACK_FACTOR = 5  # iterations of the last-try solve, in units of solver.ppe_maxiter


class PPEError(RuntimeError):
    """The PPE cannot be solved at all (not merely slowly); the simulation turns it into a stop with a diagnostic."""


def raise_if_split(A: sp.csr_matrix, detail: str) -> None:
    """Raise PPEError if the fluid particles form more than one group out of each other's reach.

    Each such group adds a constant to A's null space, so the PPE has no solution for a general b; the LU path
    then fails outright and CG cannot converge. Seen once a run had diverged (a low-viscosity static bubble,
    docs/stability.md section 2.1), where it had ended in SciPy's traceback. Called only after a failed solve.
    """
    from scipy.sparse.csgraph import connected_components

    groups = connected_components(A, directed=False)[0]
    if groups > 1:
        raise PPEError(f"the PPE matrix is singular ({detail}): the fluid particles form {groups} groups out of each "
                       "other's reach (mid-run: they have scattered, the run diverged before this step; separate "
                       "fluid bodies in one scene are not supported)")


@dataclass
class SolveReport:
    iterations: int
    residual: float  # ||b - A p|| / ||b|| after the solve
    converged: bool
    rebuilt: bool  # the AMG hierarchy was rebuilt this step
    setup_s: float  # hierarchy setup / coarse-operator refresh [s]
    solve_s: float  # CG [s]


class PressureSolver:
    def __init__(self, tol: float = 1e-8, maxiter: int = 200, amg: str = "rs", rebuild_factor: float = 1.5, rebuild_every: int = 100,
                 precond: str = "auto", auto_threshold: int = 4000):
        self.tol = tol
        self.precond = precond
        self.auto_threshold = auto_threshold
        self.kind = "amg"
        self.maxiter = maxiter
        self.amg = amg
        self.rebuild_factor = rebuild_factor
        self.rebuild_every = rebuild_every
        self.rebuild_slack = 5  # ... and by at least this many iterations (a fresh count of 3 is noisy)
        self.ml = None
        self.fresh_iterations = None
        self.steps_since_build = 0
        self.last_iterations = 0

    # -- hierarchy -------------------------------------------------------------------------------
    def _build(self, A: sp.csr_matrix) -> None:
        if self.kind == "lu":
            # exact factorisation of A + e0 e0^T (SPD: the constant null vector is pinned at row 0)
            Areg = A.tocsc(copy=True)
            Areg[0, 0] += A[0, 0]
            try:
                self.lu = sla.splu(Areg, permc_spec="COLAMD")
            except RuntimeError as e:  # SuperLU: "Factor is exactly singular"
                raise_if_split(A, f"LU: {e}")
                raise PPEError(f"the PPE matrix cannot be factorised (solver.ppe_precond = \"lu\": {e})") from None
            self.lu_op = sla.LinearOperator(A.shape, matvec=self.lu.solve, dtype=np.float64)
            self.ml = self.lu_op
            self.steps_since_build = 0
            self.fresh_iterations = None
            return
        if self.amg == "rs":
            self.ml = pyamg.ruge_stuben_solver(A, max_coarse=50)
        else:
            self.ml = pyamg.smoothed_aggregation_solver(A, max_coarse=50)
        self.steps_since_build = 0
        self.fresh_iterations = None

    def _refresh(self, A: sp.csr_matrix) -> None:
        """Put the new fine matrix into the existing hierarchy (coarse levels kept)."""
        if self.kind == "lu":
            return  # the old factorisation preconditions the new matrix
        if len(self.ml.levels) == 1:  # a problem small enough for the coarse solver alone
            self._build(A)
            return
        self.ml.levels[0].A = A
        rebuild_smoother(self.ml.levels[0])

    def reset(self) -> None:
        """Drop the hierarchy; the next solve builds a fresh one (done at every checkpoint)."""
        self.ml = None
        self.fresh_iterations = None

    def needs_rebuild(self) -> bool:
        if self.ml is None or self.steps_since_build >= self.rebuild_every:
            return True
        if self.fresh_iterations is None:
            return False
        limit = max(self.rebuild_factor * self.fresh_iterations, self.fresh_iterations + self.rebuild_slack)
        return self.last_iterations > limit

    # -- solve -----------------------------------------------------------------------------------
    def solve(self, A: sp.csr_matrix, b: np.ndarray, x0: np.ndarray, vol: np.ndarray) -> tuple[np.ndarray, SolveReport]:
        t0 = time.perf_counter()
        b = b - b.mean()  # project onto the range of the singular Neumann operator
        if self.precond == "jacobi":
            return self._solve_jacobi(A, b, x0, vol, t0)
        kind = "lu" if self.precond == "lu" or (self.precond == "auto" and A.shape[0] < self.auto_threshold) else "amg"
        if kind != self.kind:
            self.kind = kind
            self.reset()
        rebuilt = self.needs_rebuild()
        if rebuilt:
            self._build(A)
        else:
            self._refresh(A)
        t1 = time.perf_counter()
        p, iterations, res, ok = self._cg(A, b, x0)
        if not ok and not rebuilt:
            # a stale hierarchy can stall CG (seen as a breakdown a few iterations in): rebuild, retry once
            log.debug("PPE: CG stalled with the reused hierarchy (residual %.3g); rebuilding", res)
            t_r = time.perf_counter()
            self._build(A)
            t1 += time.perf_counter() - t_r
            rebuilt = True
            p, more, res, ok = self._cg(A, b, x0)
            iterations += more
        if not ok and self.kind == "amg":
            p, more, res, ok = self._fallback(A, b, p, res)
            iterations += more
            self.reset()  # the next step starts from a fresh hierarchy of the primary kind
        if not ok:
            raise_if_split(A, f"CG residual {res:.3g}")
        t2 = time.perf_counter()
        p = p - np.dot(vol, p) / vol.sum()
        self.steps_since_build += 1
        self.last_iterations = iterations
        if self.fresh_iterations is None:
            self.fresh_iterations = iterations
        return p, SolveReport(iterations, res, ok, rebuilt, t1 - t0, t2 - t1)

    def _fallback(self, A, b, p, res):
        """Last try for this step: the other AMG kind, fresh, and FALLBACK_FACTOR x the iterations, from where CG stopped.

        Seen once (Hysing TC2, dx = 1/80, CPU, 2026-12-13, step 7,299): a fresh Ruge-Stuben hierarchy left CG at a
        residual of 1.7e-4 after 200 iterations and the run stopped; restarted from the checkpoint 201 steps
        earlier, the same run passed that step normally, so it is a rare bad hierarchy, not an unsolvable system.
        """
        other = "sa" if self.amg == "rs" else "rs"
        log.warning("PPE: AMG-CG did not reach %.1e in %d iterations (residual %.3g); retrying this step with a fresh %s "
                    "hierarchy and %d iterations", self.tol, self.maxiter, res, other, FALLBACK_FACTOR * self.maxiter)
        build = pyamg.smoothed_aggregation_solver if other == "sa" else pyamg.ruge_stuben_solver
        M = build(A, max_coarse=50).aspreconditioner(cycle="V")
        out = self._krylov(A, b, p, M, FALLBACK_FACTOR * self.maxiter)
        log.warning("PPE: the retry %s: residual %.3g after %d iterations", "converged" if out[3] else "failed too", out[2], out[1])
        return out

    def _solve_jacobi(self, A, b, x0, vol, t0):
        M = sp.diags(1.0 / A.diagonal())
        p, iterations, res, ok = self._krylov(A, b, x0, M, self.maxiter * 20)
        p = p - np.dot(vol, p) / vol.sum()
        self.last_iterations = iterations
        return p, SolveReport(iterations, res, ok, False, 0.0, time.perf_counter() - t0)

    def _krylov(self, A, b, x0, M, maxiter):
        """scipy's CG (less per-iteration overhead than pyamg.krylov.cg), with the true residual checked."""
        count = [0]

        def cb(_):
            count[0] += 1

        bnorm = float(np.linalg.norm(b))
        if bnorm == 0.0:
            return np.zeros_like(b), 0, 0.0, True
        p, info = sla.cg(A, b, x0=x0, rtol=self.tol, atol=0.0, maxiter=maxiter, M=M, callback=cb)
        res = float(np.linalg.norm(b - A @ p)) / bnorm
        ok = bool(np.isfinite(res) and (info == 0 or res <= self.tol))
        return p, count[0], res, ok

    def _cg(self, A, b, x0):
        M = self.lu_op if self.kind == "lu" else self.ml.aspreconditioner(cycle="V")
        return self._krylov(A, b, x0, M, self.maxiter)


def csr_from_system(system: PPESystem) -> tuple[sp.csr_matrix, np.ndarray]:
    """scipy CSR view of the device arrays (no copy on the CPU, one transfer each on CUDA)."""
    n, nnz = system.n, system.nnz
    indptr = system.indptr.numpy()[: n + 1]
    indices = system.indices.numpy()[:nnz]
    data = system.data.numpy()[:nnz]
    A = sp.csr_matrix((data, indices, indptr), shape=(n, n))
    return A, system.b.numpy()[:n]
