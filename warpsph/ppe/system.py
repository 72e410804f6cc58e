"""What the PPE's assembly hands its solvers (PPESystem) and what a solve reports (SolveReport)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import warp as wp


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


@dataclass
class SolveReport:
    iterations: int
    residual: float  # ||b - A p|| / ||b|| after the solve
    converged: bool
    rebuilt: bool  # the AMG hierarchy was rebuilt this step
    setup_s: float  # hierarchy setup / coarse-operator refresh [s]
    solve_s: float  # CG [s]


def csr_from_system(system: PPESystem) -> tuple[sp.csr_matrix, np.ndarray]:
    """scipy CSR view of the device arrays (no copy on the CPU, one transfer each on CUDA)."""
    n, nnz = system.n, system.nnz
    indptr = system.indptr.numpy()[: n + 1]
    indices = system.indices.numpy()[:nnz]
    data = system.data.numpy()[:nnz]
    return sp.csr_matrix((data, indices, indptr), shape=(n, n)), system.b.numpy()[:n]


# when the hierarchy is rebuilt (both solvers): when CG takes more than REBUILD_FACTOR times, and REBUILD_SLACK more than,
# the iterations right after the last rebuild, or every REBUILD_EVERY steps. With the factor alone a fresh count of 3-4
# iterations made 198 of 469 Couette steps rebuild, and the set-up then cost more than the solves.
REBUILD_FACTOR = 1.5
REBUILD_SLACK = 5
REBUILD_EVERY = 100


def needs_rebuild(have: bool, steps_since_build: int, fresh: int | None, last: int, every: int | None = REBUILD_EVERY) -> bool:
    """Whether a reused hierarchy should be rebuilt before this step's solve; ``every``: also every that many steps (the
    host's rule; the device's is None: its rebuild costs hundreds of its solves, the iterations' growth alone decides)."""
    if not have or (every is not None and steps_since_build >= every):
        return True
    if fresh is None:
        return False
    return last > max(REBUILD_FACTOR * fresh, fresh + REBUILD_SLACK)
