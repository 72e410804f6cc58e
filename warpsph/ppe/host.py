"""The PPE solved on the host: CG preconditioned by an algebraic multigrid V-cycle (pyamg), or by a reused sparse LU.

Below LU_THRESHOLD unknowns the preconditioner is an exact LU factorisation of one step's matrix (pyamg's per-level
overhead dominates there), reused while it preconditions well; above it, a Ruge-Stuben hierarchy. Either is built
once and reused: particles keep their index, so the factors, prolongators and coarse operators of an earlier step still
precondition the new fine matrix well. Every step only the fine-level matrix (and its smoother) is replaced; the whole
hierarchy is rebuilt by system.needs_rebuild's rule. Measured on start-up Couette at 40 across: this reuse took 8.9
iterations per step and 8.0 s, recomputing the Galerkin operators every step 10.7 iterations and 9.6 s, a fresh
hierarchy every step 6.2 iterations and 9.4 s. The solve warm-starts from the previous pressure. A solve that does not
reach its tolerance is reported (``converged = False``) and the run stops on it.

Null space: in a closed or periodic box A is singular with the constants as null space: b is projected onto the range
(its mean removed) before the solve, and the solution is shifted so that its volume-weighted mean is zero. With a free
surface (Dirichlet rows) A is non-singular and neither is done.
"""

from __future__ import annotations

import logging
import time

import numpy as np
import pyamg
import scipy.sparse as sp
import scipy.sparse.linalg as sla
from pyamg.relaxation.smoothing import rebuild_smoother

from ..errors import PPEError
from .system import PPESystem, SolveReport, csr_from_system, needs_rebuild

log = logging.getLogger("warpsph")

LU_THRESHOLD = 8000  # unknowns below which the preconditioner is the reused LU, above which it is AMG
FALLBACK_FACTOR = 5  # iterations of the last-try solve, in units of solver.ppe_maxiter
MAX_COARSE = 50  # unknowns of pyamg's coarsest level


def raise_if_split(A: sp.csr_matrix, detail: str) -> None:
    """Raise PPEError if the fluid particles form more than one group out of each other's reach.

    Each such group adds a constant to A's null space, so the PPE has no solution for a general b; the LU path then fails
    outright and CG cannot converge. Seen once a run had diverged. Called only after a failed solve.
    """
    from scipy.sparse.csgraph import connected_components

    groups = connected_components(A, directed=False)[0]
    if groups > 1:
        raise PPEError(f"the PPE matrix is singular ({detail}): the fluid particles form {groups} groups out of each "
                       "other's reach (mid-run: they have scattered, the run diverged before this step; separate "
                       "fluid bodies in one scene are not supported)")


class HostPressureSolver:
    """AMG- or LU-preconditioned CG with scipy, hierarchy reuse and a warm start (``p``, float64)."""

    def __init__(self, n: int, tol: float, maxiter: int, kind: str | None = None, singular: bool = True):
        self.tol = tol
        self.maxiter = maxiter
        self.kind = kind or ("lu" if n < LU_THRESHOLD else "amg")  # "lu" or "amg"
        self.singular = singular  # the constants are A's null space (no free surface): b's mean removed, p gauged
        self.p = np.zeros(n)
        self.ml = None
        self.fresh_iterations = None
        self.steps_since_build = 0
        self.last_iterations = 0

    def reset(self) -> None:
        """Drop the hierarchy; the next solve builds a fresh one (done at every checkpoint)."""
        self.ml = None
        self.fresh_iterations = None

    def warm_start(self) -> np.ndarray:
        return self.p

    def checkpoint_state(self) -> dict[str, np.ndarray]:
        """What a resumed run needs: the warm start (the hierarchy is rebuilt at each checkpoint: at_checkpoint)."""
        return {"p_host": self.p}

    def at_checkpoint(self) -> None:
        """Start a fresh hierarchy, as a run resumed from this checkpoint will (the same steps follow)."""
        self.reset()

    def restore_state(self, data) -> None:
        self.set_warm_start(data["p_host"])
        self.reset()

    def set_warm_start(self, p: np.ndarray) -> None:
        self.p = np.array(p, dtype=np.float64)

    # -- hierarchy -------------------------------------------------------------------------------
    def _build(self, A: sp.csr_matrix) -> None:
        if self.kind == "lu":
            # exact factorisation of A (+ e0 e0^T where the constants are its null space: pinned at row 0, SPD)
            Areg = A.tocsc(copy=True)
            if self.singular:
                Areg[0, 0] += A[0, 0]
            try:
                lu = sla.splu(Areg, permc_spec="COLAMD")
            except RuntimeError as e:  # SuperLU: "Factor is exactly singular"
                raise_if_split(A, f"LU: {e}")
                raise PPEError(f"the PPE matrix cannot be factorised ({e})") from None
            self.ml = sla.LinearOperator(A.shape, matvec=lu.solve, dtype=np.float64)
        else:
            self.ml = pyamg.ruge_stuben_solver(A, max_coarse=MAX_COARSE)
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

    # -- solve -----------------------------------------------------------------------------------
    def solve(self, system: PPESystem, theta, p_out) -> SolveReport:
        """Solve the assembled system; the fluid pressure (float32) into p_out, whose wall entries are set to 0."""
        A, b = csr_from_system(system)
        vol = 1.0 / theta.numpy()[: system.n].astype(np.float64)
        p, rep = self.solve_csr(A, b, vol)
        out = np.zeros(p_out.shape[0], np.float32)
        out[: system.n] = p
        p_out.assign(out)
        return rep

    def solve_csr(self, A: sp.csr_matrix, b: np.ndarray, vol: np.ndarray) -> tuple[np.ndarray, SolveReport]:
        """p with A p = b (b - mean(b), and p of zero volume-weighted mean, where A is singular), from the warm start (kept
        for the next solve)."""
        t0 = time.perf_counter()
        if self.singular:
            b = b - b.mean()
        rebuilt = needs_rebuild(self.ml is not None, self.steps_since_build, self.fresh_iterations, self.last_iterations)
        if rebuilt:
            self._build(A)
        else:
            self._refresh(A)
        t1 = time.perf_counter()
        p, iterations, res, ok = self._cg(A, b, self.p)
        if not ok and not rebuilt:
            # a stale hierarchy can stall CG (seen as a breakdown a few iterations in): rebuild, retry once
            log.debug("PPE: CG stalled with the reused hierarchy (residual %.3g); rebuilding", res)
            t_r = time.perf_counter()
            self._build(A)
            t1 += time.perf_counter() - t_r
            rebuilt = True
            p, more, res, ok = self._cg(A, b, self.p)
            iterations += more
        if not ok and self.kind == "amg":
            p, more, res, ok = self._fallback(A, b, p, res)
            iterations += more
            self.reset()  # the next step starts from a fresh hierarchy of the primary kind
        if not ok:
            raise_if_split(A, f"CG residual {res:.3g}")
        t2 = time.perf_counter()
        if self.singular:
            p = p - np.dot(vol, p) / vol.sum()
        self.p = p
        self.steps_since_build += 1
        self.last_iterations = iterations
        if self.fresh_iterations is None:
            self.fresh_iterations = iterations
        return p, SolveReport(iterations, res, ok, rebuilt, t1 - t0, t2 - t1)

    def _fallback(self, A, b, p, res):
        """Last try for this step: a fresh smoothed-aggregation hierarchy and FALLBACK_FACTOR x the iterations, from where
        CG stopped. Seen once (Hysing TC2 at dx = 1/80): a fresh Ruge-Stuben hierarchy left CG at 1.7e-4 after 200
        iterations; the same step passed from a restart, so it is a rare bad hierarchy, not an unsolvable system."""
        log.warning("PPE: AMG-CG did not reach %.1e in %d iterations (residual %.3g); retrying this step with a fresh "
                    "smoothed-aggregation hierarchy and %d iterations", self.tol, self.maxiter, res, FALLBACK_FACTOR * self.maxiter)
        M = pyamg.smoothed_aggregation_solver(A, max_coarse=MAX_COARSE).aspreconditioner(cycle="V")
        out = self._krylov(A, b, p, M, FALLBACK_FACTOR * self.maxiter)
        log.warning("PPE: the retry %s: residual %.3g after %d iterations", "converged" if out[3] else "failed too", out[2], out[1])
        return out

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
        M = self.ml if self.kind == "lu" else self.ml.aspreconditioner(cycle="V")
        return self._krylov(A, b, x0, M, self.maxiter)
