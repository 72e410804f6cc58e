"""AMG-preconditioned CG that runs where the matrix lives (CUDA or CPU), in float64, optionally as one graph.

The hierarchy (Ruge-Stuben prolongators P_k, R_k = P_k^T and Galerkin operators A_k) is built by
pyamg on the host from one step's matrix and uploaded once; later steps keep P, R and the coarse
operators and only swap in the new fine matrix, until the iterations grow (system.needs_rebuild without host.py's
every-100-steps rule: a rebuild costs hundreds of device solves); a checkpoint carries the hierarchy
(checkpoint_state). The V-cycle runs on the device: damped-Jacobi smoothing (parallel, unlike
Gauss-Seidel), restriction and prolongation as sparse products, and the coarsest level by a dense
pseudo-inverse (the Neumann null space lives there).

Storage: the fine matrix arrives as CSR (the assembler writes CSR) and is copied every step into a
column-major ELLPACK array owned by the solver (entry k of row i at k * n + i, rows padded to a
common width), so neighbouring threads read neighbouring addresses; a coarse operator or transfer
matrix is stored that way too when the padding costs less than ELL_MAX_PADDING, else kept as CSR.

CG keeps its scalars (dot products, alpha, beta, the iteration count, the stop flag) in device
arrays, and its loop is a ``wp.capture_while`` on a device flag, so the whole solve (mean removal,
ELL copy, diagonal, CG with the V-cycle, the true residual, the pressure gauge) can be captured
once per hierarchy into a CUDA graph and replayed every step: per step one graph launch and one small
read of four statistics after it (the assembler reads back nnz and the widest row) instead of ~80 kernel launches per iteration
and a host read of the loop flags (two per iteration when run eagerly). The graph is
recaptured when the hierarchy is rebuilt or any array it uses is reallocated. On the CPU (``graph = False``) the same
code runs eagerly (the loop condition is then read on the host every iteration); a failed capture on CUDA falls back to
that with a warning.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass

import numpy as np
import pyamg
import scipy.sparse as sp
import warp as wp

from ..replay import capture
from .host import HostPressureSolver
from .system import SolveReport, csr_from_system, needs_rebuild

log = logging.getLogger("warpsph")

ELL_MAX_PADDING = 1.5  # store a level matrix as ELL when n * width <= this x nnz (else CSR)
DOT_BLOCK = 256  # threads per block of the dot-product kernels (CUDA; the CPU runs blocks of one)
DOT_BLOCKS = 512  # blocks of the first stage: ~131k threads, enough to keep an H100's memory busy


# ---- sparse kernels: out = alpha A x + beta y, damped Jacobi, inverse diagonal (CSR and column-major ELL) ----
@wp.kernel
def csr_axpby(indptr: wp.array(dtype=wp.int32), indices: wp.array(dtype=wp.int32), data: wp.array(dtype=wp.float64),
              x: wp.array(dtype=wp.float64), alpha: wp.float64, y: wp.array(dtype=wp.float64), beta: wp.float64,
              out: wp.array(dtype=wp.float64)):
    i = wp.tid()
    acc = wp.float64(0.0)
    for k in range(indptr[i], indptr[i + 1]):
        acc += data[k] * x[indices[k]]
    r = alpha * acc
    if beta != wp.float64(0.0):  # with beta = 0, y (often out itself) is not read: a NaN left in it must not survive
        r += beta * y[i]
    out[i] = r


@wp.kernel
def ell_axpby(width: int, cols: wp.array(dtype=wp.int32), vals: wp.array(dtype=wp.float64),
              x: wp.array(dtype=wp.float64), alpha: wp.float64, y: wp.array(dtype=wp.float64), beta: wp.float64,
              out: wp.array(dtype=wp.float64)):
    i = wp.tid()
    n = out.shape[0]
    acc = wp.float64(0.0)
    for k in range(width):
        acc += vals[k * n + i] * x[cols[k * n + i]]
    r = alpha * acc
    if beta != wp.float64(0.0):  # with beta = 0, y (often out itself) is not read: a NaN left in it must not survive
        r += beta * y[i]
    out[i] = r


@wp.kernel
def csr_jacobi(indptr: wp.array(dtype=wp.int32), indices: wp.array(dtype=wp.int32), data: wp.array(dtype=wp.float64),
               inv_diag: wp.array(dtype=wp.float64), b: wp.array(dtype=wp.float64), x: wp.array(dtype=wp.float64),
               omega: wp.float64, x_new: wp.array(dtype=wp.float64)):
    i = wp.tid()
    acc = wp.float64(0.0)
    for k in range(indptr[i], indptr[i + 1]):
        acc += data[k] * x[indices[k]]
    x_new[i] = x[i] + omega * inv_diag[i] * (b[i] - acc)


@wp.kernel
def ell_jacobi(width: int, cols: wp.array(dtype=wp.int32), vals: wp.array(dtype=wp.float64),
               inv_diag: wp.array(dtype=wp.float64), b: wp.array(dtype=wp.float64), x: wp.array(dtype=wp.float64),
               omega: wp.float64, x_new: wp.array(dtype=wp.float64)):
    i = wp.tid()
    n = x_new.shape[0]
    acc = wp.float64(0.0)
    for k in range(width):
        acc += vals[k * n + i] * x[cols[k * n + i]]
    x_new[i] = x[i] + omega * inv_diag[i] * (b[i] - acc)


@wp.kernel
def csr_inv_diagonal(indptr: wp.array(dtype=wp.int32), indices: wp.array(dtype=wp.int32), data: wp.array(dtype=wp.float64),
                     out: wp.array(dtype=wp.float64)):
    i = wp.tid()
    d = wp.float64(0.0)
    for k in range(indptr[i], indptr[i + 1]):
        if indices[k] == i:
            d += data[k]
    out[i] = wp.float64(1.0) / d


@wp.kernel
def ell_inv_diagonal(width: int, cols: wp.array(dtype=wp.int32), vals: wp.array(dtype=wp.float64), out: wp.array(dtype=wp.float64)):
    i = wp.tid()
    n = out.shape[0]
    d = wp.float64(0.0)
    for k in range(width):
        if cols[k * n + i] == i:
            d += vals[k * n + i]
    out[i] = wp.float64(1.0) / d


@wp.kernel
def ell_from_csr(indptr: wp.array(dtype=wp.int32), indices: wp.array(dtype=wp.int32), data: wp.array(dtype=wp.float64),
                 width: int, n: int, cols: wp.array(dtype=wp.int32), vals: wp.array(dtype=wp.float64)):
    """Row i of the CSR matrix into column-major ELL; padding points at the diagonal with value 0."""
    i = wp.tid()
    start = indptr[i]
    length = indptr[i + 1] - start
    for k in range(width):
        if k < length:
            cols[k * n + i] = indices[start + k]
            vals[k * n + i] = data[start + k]
        else:
            cols[k * n + i] = i
            vals[k * n + i] = wp.float64(0.0)


@wp.kernel
def dense_matvec(m: wp.array2d(dtype=wp.float64), x: wp.array(dtype=wp.float64), out: wp.array(dtype=wp.float64)):
    i = wp.tid()
    acc = wp.float64(0.0)
    for j in range(m.shape[1]):
        acc += m[i, j] * x[j]
    out[i] = acc


# ---- CG with its scalars on the device ----
@wp.kernel
def dot_blocks(a: wp.array(dtype=wp.float64), b: wp.array(dtype=wp.float64), partial: wp.array(dtype=wp.float64)):
    """partial[block] = this block's share of a . b (grid-stride loop, then a block-wide tile sum)."""
    blk, lane = wp.tid()
    bd = wp.block_dim()
    stride = partial.shape[0] * bd
    acc = wp.float64(0.0)
    i = blk * bd + lane
    while i < a.shape[0]:
        acc += a[i] * b[i]
        i += stride
    wp.tile_store(partial, wp.tile_sum(wp.tile(acc)), offset=blk)


@wp.kernel
def sum_blocks(partial: wp.array(dtype=wp.float64), out: wp.array(dtype=wp.float64)):
    """out[0] = sum of the partial sums (one block)."""
    blk, lane = wp.tid()
    bd = wp.block_dim()
    acc = wp.float64(0.0)
    i = lane
    while i < partial.shape[0]:
        acc += partial[i]
        i += bd
    wp.tile_store(out, wp.tile_sum(wp.tile(acc)), offset=0)


@wp.kernel
def subtract_scaled(x: wp.array(dtype=wp.float64), s: wp.array(dtype=wp.float64), scale: wp.float64):
    """x -= scale * s[0] (the mean removal of b and of the preconditioned residual)."""
    i = wp.tid()
    x[i] = x[i] - scale * s[0]


@wp.kernel
def cg_start(bb: wp.array(dtype=wp.float64), rr: wp.array(dtype=wp.float64), tol2: wp.float64, maxiter: int,
             it: wp.array(dtype=wp.int32), broke: wp.array(dtype=wp.int32), go: wp.array(dtype=wp.int32)):
    it[0] = 0
    broke[0] = 0
    go[0] = 0
    if bb[0] > wp.float64(0.0) and rr[0] > tol2 * bb[0] and maxiter > 0:
        go[0] = 1


@wp.kernel
def cg_alpha(rz: wp.array(dtype=wp.float64), pq: wp.array(dtype=wp.float64), alpha: wp.array(dtype=wp.float64),
             broke: wp.array(dtype=wp.int32)):
    if pq[0] > wp.float64(0.0) and rz[0] > wp.float64(0.0):
        alpha[0] = rz[0] / pq[0]
    else:  # breakdown, or an indefinite (stale) preconditioner: stop without moving x, so the caller rebuilds
        alpha[0] = wp.float64(0.0)
        broke[0] = 1


@wp.kernel
def cg_update(alpha: wp.array(dtype=wp.float64), p: wp.array(dtype=wp.float64), q: wp.array(dtype=wp.float64),
              x: wp.array(dtype=wp.float64), r: wp.array(dtype=wp.float64)):
    i = wp.tid()
    a = alpha[0]
    x[i] = x[i] + a * p[i]
    r[i] = r[i] - a * q[i]


@wp.kernel
def cg_check(rr: wp.array(dtype=wp.float64), bb: wp.array(dtype=wp.float64), tol2: wp.float64, maxiter: int,
             it: wp.array(dtype=wp.int32), broke: wp.array(dtype=wp.int32), go: wp.array(dtype=wp.int32)):
    if broke[0] == 0:
        it[0] = it[0] + 1
    go[0] = 0
    if broke[0] == 0 and rr[0] > tol2 * bb[0] and it[0] < maxiter:
        go[0] = 1


@wp.kernel
def cg_beta(rz_new: wp.array(dtype=wp.float64), rz: wp.array(dtype=wp.float64), beta: wp.array(dtype=wp.float64)):
    if rz[0] != wp.float64(0.0):
        beta[0] = rz_new[0] / rz[0]
    else:
        beta[0] = wp.float64(0.0)
    rz[0] = rz_new[0]


@wp.kernel
def cg_direction(z: wp.array(dtype=wp.float64), beta: wp.array(dtype=wp.float64), p: wp.array(dtype=wp.float64)):
    i = wp.tid()
    p[i] = z[i] + beta[0] * p[i]


@wp.kernel
def volumes_f64(theta: wp.array(dtype=float), out: wp.array(dtype=wp.float64)):
    i = wp.tid()
    out[i] = wp.float64(1.0) / wp.float64(theta[i])


@wp.kernel
def gauge_to_f32(x: wp.array(dtype=wp.float64), num: wp.array(dtype=wp.float64), den: wp.array(dtype=wp.float64),
                 out: wp.array(dtype=float)):
    """x -= num / den (the volume-weighted mean), and the float32 pressure for the particles."""
    i = wp.tid()
    x[i] = x[i] - num[0] / den[0]
    out[i] = float(x[i])


@wp.kernel
def pack_stats(it: wp.array(dtype=wp.int32), rr: wp.array(dtype=wp.float64), bb: wp.array(dtype=wp.float64),
               broke: wp.array(dtype=wp.int32), out: wp.array(dtype=wp.float64)):
    out[0] = wp.float64(it[0])
    out[1] = rr[0]
    out[2] = bb[0]
    out[3] = wp.float64(broke[0])


@dataclass
class DeviceMatrix:
    """A sparse matrix on the device, as CSR (indptr, indices, data) or column-major ELL (cols, vals, width)."""

    n: int
    width: int = 0  # ELL row width; 0 for CSR
    cols: wp.array | None = None
    vals: wp.array | None = None
    indptr: wp.array | None = None
    indices: wp.array | None = None
    data: wp.array | None = None

    @staticmethod
    def from_scipy(M: sp.csr_matrix, device) -> "DeviceMatrix":
        M = sp.csr_matrix(M)
        n = M.shape[0]
        lengths = np.diff(M.indptr)
        width = int(lengths.max()) if n else 0
        if width > 0 and n * width <= ELL_MAX_PADDING * M.nnz:
            cols = np.repeat(np.arange(n, dtype=np.int32)[None, :], width, axis=0)  # padding: the diagonal, value 0
            vals = np.zeros((width, n))
            rows = np.repeat(np.arange(n), lengths)
            slot = np.arange(M.nnz) - np.repeat(M.indptr[:-1], lengths)
            cols[slot, rows] = M.indices
            vals[slot, rows] = M.data
            return DeviceMatrix(n, width, wp.array(cols.ravel(), dtype=wp.int32, device=device),
                                wp.array(vals.ravel(), dtype=wp.float64, device=device))
        return DeviceMatrix(n, 0, indptr=wp.array(M.indptr.astype(np.int32), dtype=wp.int32, device=device),
                            indices=wp.array(M.indices.astype(np.int32), dtype=wp.int32, device=device),
                            data=wp.array(M.data.astype(np.float64), dtype=wp.float64, device=device))

    def matvec(self, x, out, alpha=1.0, beta=0.0, y=None):
        """out = alpha A x + beta y."""
        y = y if y is not None else out
        if self.width:
            wp.launch(ell_axpby, dim=self.n, inputs=[self.width, self.cols, self.vals, x, wp.float64(alpha), y, wp.float64(beta)],
                      outputs=[out], device=x.device)
        else:
            wp.launch(csr_axpby, dim=self.n, inputs=[self.indptr, self.indices, self.data, x, wp.float64(alpha), y, wp.float64(beta)],
                      outputs=[out], device=x.device)

    def jacobi(self, inv_diag, b, x, omega, x_new):
        if self.width:
            wp.launch(ell_jacobi, dim=self.n, inputs=[self.width, self.cols, self.vals, inv_diag, b, x, wp.float64(omega)],
                      outputs=[x_new], device=x.device)
        else:
            wp.launch(csr_jacobi, dim=self.n, inputs=[self.indptr, self.indices, self.data, inv_diag, b, x, wp.float64(omega)],
                      outputs=[x_new], device=x.device)

    def inv_diagonal(self, out):
        if self.width:
            wp.launch(ell_inv_diagonal, dim=self.n, inputs=[self.width, self.cols, self.vals], outputs=[out], device=out.device)
        else:
            wp.launch(csr_inv_diagonal, dim=self.n, inputs=[self.indptr, self.indices, self.data], outputs=[out], device=out.device)


class DeviceAMG:
    """V-cycle on the device from a pyamg hierarchy built on the host; level 0's matrix is set by the caller.

    ``coarse`` holds the host's copies of what the hierarchy is made of (the prolongators P_k and the operators A_k of the
    levels below the fine one), so that a checkpoint can carry it and a resumed run continue with the same one."""

    def __init__(self, A_host: sp.csr_matrix | None, device, fine: DeviceMatrix, omega: float = 0.6, sweeps: int = 2,
                 max_coarse: int = 200, coarse: dict | None = None):
        self.device = device
        if coarse is None:
            ml = pyamg.ruge_stuben_solver(A_host, max_coarse=max_coarse)
            # A: the coarse levels' operators (the fine one itself where it is the only level: the pseudo-inverse's)
            coarse = {"n": np.array([lv.A.shape[0] for lv in ml.levels]),
                      "A": [sp.csr_matrix(lv.A) for lv in ml.levels[1:]] or [sp.csr_matrix(A_host)],
                      "P": [sp.csr_matrix(lv.P) for lv in ml.levels[:-1]]}
        self.coarse = coarse
        sizes = [int(n) for n in coarse["n"]]
        self.levels = []
        for k, n in enumerate(sizes):
            entry = {"A": fine if k == 0 else DeviceMatrix.from_scipy(coarse["A"][k - 1], device), "n": n}
            if k < len(sizes) - 1:
                entry["P"] = DeviceMatrix.from_scipy(coarse["P"][k], device)
                entry["R"] = DeviceMatrix.from_scipy(coarse["P"][k].T.tocsr(), device)
            self.levels.append(entry)
        if "pinv" not in coarse:  # computed once and kept, so a resume does not depend on LAPACK's threads
            coarse["pinv"] = np.linalg.pinv(coarse["A"][-1].toarray())
        self.coarse_pinv = wp.array(coarse["pinv"], dtype=wp.float64, device=device)
        self.omega = omega
        self.sweeps = sweeps
        for k, lv in enumerate(self.levels):
            n = lv["n"]
            for key in ("b", "x", "t", "r", "dinv"):
                lv[key] = wp.zeros(n, dtype=wp.float64, device=device)
            if k > 0:
                lv["A"].inv_diagonal(lv["dinv"])
        self.grid_complexity = sum(lv["n"] for lv in self.levels) / self.levels[0]["n"]

    def arrays(self) -> dict[str, np.ndarray]:
        """The hierarchy as flat arrays (a checkpoint's entries ppe_*); coarse_from_arrays reads them back."""
        out = {"ppe_n": np.asarray(self.coarse["n"], dtype=np.int64), "ppe_pinv": self.coarse["pinv"]}
        for kind in ("A", "P"):
            for k, M in enumerate(self.coarse[kind]):
                out.update({f"ppe_{kind}{k}_indptr": M.indptr, f"ppe_{kind}{k}_indices": M.indices,
                            f"ppe_{kind}{k}_data": M.data, f"ppe_{kind}{k}_shape": np.asarray(M.shape, dtype=np.int64)})
        return out

    @staticmethod
    def coarse_from_arrays(data) -> dict:
        n = np.asarray(data["ppe_n"])

        def matrix(kind, k):
            return sp.csr_matrix((data[f"ppe_{kind}{k}_data"], data[f"ppe_{kind}{k}_indices"], data[f"ppe_{kind}{k}_indptr"]),
                                 shape=tuple(int(v) for v in data[f"ppe_{kind}{k}_shape"]))

        return {"n": n, "A": [matrix("A", k) for k in range(max(1, len(n) - 1))], "P": [matrix("P", k) for k in range(len(n) - 1)],
                "pinv": np.asarray(data["ppe_pinv"])}

    def fine_diagonal(self) -> None:
        """Refresh level 0's smoother after the caller changed the fine matrix's values."""
        self.levels[0]["A"].inv_diagonal(self.levels[0]["dinv"])

    def _smooth(self, lv):
        for _ in range(self.sweeps):
            lv["A"].jacobi(lv["dinv"], lv["b"], lv["x"], self.omega, lv["t"])
            lv["x"], lv["t"] = lv["t"], lv["x"]

    def vcycle(self, b: wp.array, out: wp.array) -> None:
        """out = M^{-1} b (one V-cycle from a zero guess); symmetric, so usable in CG."""
        L = len(self.levels)
        wp.copy(self.levels[0]["b"], b)
        for k in range(L - 1):
            lv = self.levels[k]
            lv["x"].zero_()
            self._smooth(lv)
            lv["A"].matvec(lv["x"], lv["r"], alpha=-1.0, beta=1.0, y=lv["b"])  # r = b - A x
            lv["R"].matvec(lv["r"], self.levels[k + 1]["b"])
        last = self.levels[-1]
        wp.launch(dense_matvec, dim=last["n"], inputs=[self.coarse_pinv, last["b"]], outputs=[last["x"]], device=self.device)
        for k in range(L - 2, -1, -1):
            lv = self.levels[k]
            lv["P"].matvec(self.levels[k + 1]["x"], lv["x"], alpha=1.0, beta=1.0, y=lv["x"])  # x += P x_c
            self._smooth(lv)
        wp.copy(out, self.levels[0]["x"])


class DevicePressureSolver:
    """The PPE solved on the matrix's device (used for CUDA runs): AMG-PCG, hierarchy reuse, optionally one graph."""

    def __init__(self, n: int, device, tol: float, maxiter: int, graph: bool = True, singular: bool = True):
        self.device = device
        self.n = n
        self.singular = singular  # the constants are A's null space (no free surface): b's and z's constant parts removed
        self.tol = tol
        self.maxiter = maxiter
        self.use_graph = graph
        self.graph = None
        self.graph_key = None
        self.amg = None
        self.fresh = None
        self.last = 0
        self.steps_since_build = 0
        self.kind = "device-amg" + ("+graph" if graph else "")
        zeros = lambda dtype=wp.float64: wp.zeros(n, dtype=dtype, device=device)  # noqa: E731
        self.p, self.vol, self.r, self.z, self.d, self.q = (zeros() for _ in range(6))
        self.ones = wp.array(np.ones(n), dtype=wp.float64, device=device)
        scalar = lambda dtype=wp.float64: wp.zeros(1, dtype=dtype, device=device)  # noqa: E731
        self.bb, self.rr, self.rz, self.rz_new, self.pq, self.alpha, self.beta, self.sum, self.den = (scalar() for _ in range(9))
        self.it, self.broke, self.go = (scalar(wp.int32) for _ in range(3))
        self.stats = wp.zeros(4, dtype=wp.float64, device=device)
        self.partial = wp.zeros(DOT_BLOCKS if wp.get_device(device).is_cuda else 16, dtype=wp.float64, device=device)
        self.fine = DeviceMatrix(n, 0)  # ELL copy of the assembled CSR matrix (grown as needed)

    def reset(self) -> None:
        """Drop the hierarchy (and its graph); the warm start stays."""
        self.amg = None
        self.fresh = None
        self.graph = None

    def checkpoint_state(self) -> dict[str, np.ndarray]:
        """What a resumed run needs to solve as this one goes on: the warm start, the hierarchy and the rebuild rule's
        counters (a checkpoint keeps them, so it costs no rebuild and the resumed run repeats this one's steps)."""
        out = {"p_host": self.p.numpy(), "ppe_counters": np.array([self.steps_since_build, -1 if self.fresh is None else
                                                                   self.fresh, self.last], dtype=np.int64)}
        return {**out, **self.amg.arrays()} if self.amg is not None else out

    def at_checkpoint(self) -> None:
        """Nothing: the checkpoint carries the hierarchy (checkpoint_state)."""

    def restore_state(self, data) -> None:
        self.set_warm_start(np.array(data["p_host"], dtype=np.float64))
        self.reset()
        if "ppe_counters" in data and "ppe_n" in data:
            self.steps_since_build, fresh, self.last = (int(v) for v in data["ppe_counters"])
            self.fresh = None if fresh < 0 else fresh
            self.amg = DeviceAMG(None, self.device, self.fine, coarse=DeviceAMG.coarse_from_arrays(data))

    def warm_start(self) -> np.ndarray:
        return self.p.numpy()

    def set_warm_start(self, p: np.ndarray) -> None:
        self.p.assign(np.asarray(p, dtype=np.float64))

    def _fit_fine(self, system) -> None:
        """Make the ELL buffer wide enough for this step's rows (the assembler read back the widest row)."""
        width = system.max_row
        if width > self.fine.width:
            width += 4  # room for a few more neighbours before the next reallocation
            self.fine = DeviceMatrix(self.n, width, wp.zeros(width * self.n, dtype=wp.int32, device=self.device),
                                     wp.zeros(width * self.n, dtype=wp.float64, device=self.device))
            if self.amg is not None:
                self.amg.levels[0]["A"] = self.fine
            self.graph = None

    def _build(self, system) -> None:
        A_host, _ = csr_from_system(system)
        self.amg = DeviceAMG(sp.csr_matrix(A_host, copy=True), self.device, self.fine)
        self.steps_since_build = 0
        self.fresh = None
        self.graph = None

    # --- the solve, written once: run eagerly or captured into a graph ---
    def _dot(self, a, b, out):
        """out[0] = a . b on the device, deterministic, without allocating (wp.utils.array_inner allocates scratch
        memory, which a conditional body graph may not contain: CUDA capture failed with it on an H100)."""
        wp.launch_tiled(dot_blocks, dim=[self.partial.shape[0]], inputs=[a, b, self.partial], block_dim=DOT_BLOCK, device=self.device)
        wp.launch_tiled(sum_blocks, dim=[1], inputs=[self.partial], outputs=[out], block_dim=DOT_BLOCK, device=self.device)

    def _precondition(self):
        """z = M r (with its constant part removed where A is singular); rz_new = r . z."""
        self.amg.vcycle(self.r, self.z)
        if self.singular:
            self._dot(self.z, self.ones, self.sum)
            wp.launch(subtract_scaled, dim=self.n, inputs=[self.z, self.sum, wp.float64(1.0 / self.n)], device=self.device)
        self._dot(self.r, self.z, self.rz_new)

    def _iteration(self):
        dev, n, tol2 = self.device, self.n, wp.float64(self.tol**2)
        self.fine.matvec(self.d, self.q)
        self._dot(self.d, self.q, self.pq)
        wp.launch(cg_alpha, dim=1, inputs=[self.rz, self.pq, self.alpha, self.broke], device=dev)
        wp.launch(cg_update, dim=n, inputs=[self.alpha, self.d, self.q, self.p, self.r], device=dev)
        self._dot(self.r, self.r, self.rr)
        wp.launch(cg_check, dim=1, inputs=[self.rr, self.bb, tol2, self.maxiter, self.it, self.broke, self.go], device=dev)
        wp.capture_if(self.go, on_true=self._next_direction)

    def _next_direction(self):
        self._precondition()
        wp.launch(cg_beta, dim=1, inputs=[self.rz_new, self.rz, self.beta], device=self.device)
        wp.launch(cg_direction, dim=self.n, inputs=[self.z, self.beta, self.d], device=self.device)

    def _pcg(self, b):
        """CG on A p = b from the warm start in self.p, then the true residual; stats = (it, ||r||^2, ||b||^2, breakdown)."""
        dev, n = self.device, self.n
        self.fine.matvec(self.p, self.r, alpha=-1.0, beta=1.0, y=b)  # r = b - A p
        self._dot(b, b, self.bb)
        self._dot(self.r, self.r, self.rr)
        self._precondition()
        wp.copy(self.rz, self.rz_new)
        wp.copy(self.d, self.z)
        wp.launch(cg_start, dim=1, inputs=[self.bb, self.rr, wp.float64(self.tol**2), self.maxiter, self.it, self.broke, self.go], device=dev)
        wp.capture_while(self.go, self._iteration)
        self.fine.matvec(self.p, self.r, alpha=-1.0, beta=1.0, y=b)  # the true residual, not the recursive one
        self._dot(self.r, self.r, self.rr)
        wp.launch(pack_stats, dim=1, inputs=[self.it, self.rr, self.bb, self.broke], outputs=[self.stats], device=dev)

    def _gauge(self, theta, p_out):
        """Shift p to zero volume-weighted mean where A is singular (host.py's gauge), and write the float32 pressure."""
        if self.singular:
            wp.launch(volumes_f64, dim=self.n, inputs=[theta], outputs=[self.vol], device=self.device)
            self._dot(self.vol, self.p, self.sum)
            self._dot(self.vol, self.ones, self.den)
        else:
            self.sum.zero_()
            self.den.fill_(1.0)
        wp.launch(gauge_to_f32, dim=self.n, inputs=[self.p, self.sum, self.den], outputs=[p_out], device=self.device)

    def _whole_solve(self, system, theta, p_out):
        n, b = self.n, system.b
        if self.singular:  # project b onto the range of the singular operator
            self._dot(b, self.ones, self.sum)
            wp.launch(subtract_scaled, dim=n, inputs=[b, self.sum, wp.float64(1.0 / n)], device=self.device)
        wp.launch(ell_from_csr, dim=n, inputs=[system.indptr, system.indices, system.data, self.fine.width, n],
                  outputs=[self.fine.cols, self.fine.vals], device=self.device)
        self.amg.fine_diagonal()
        self._pcg(b)
        self._gauge(theta, p_out)

    def _drop_graph(self, what: str, err: Exception) -> None:
        log.warning("PPE: graph %s failed (%s); solving without a graph from now on", what, err)
        self.use_graph, self.graph, self.kind = False, None, "device-amg"

    def _run(self, system, theta, p_out) -> tuple[int, float, bool]:
        if self.use_graph:
            key = (id(self.amg), self.tol, self.maxiter, system.indptr.ptr, system.indices.ptr, system.data.ptr, system.b.ptr,
                   theta.ptr, p_out.ptr)  # everything the graph bakes in (the ELL width and hierarchy reset it)
            if self.graph is None or key != self.graph_key:
                self.graph = None
                try:
                    self.graph, self.graph_key = capture(lambda: self._whole_solve(system, theta, p_out), self.device), key
                except Exception as err:  # a driver without conditional graph nodes, say: same solve, eagerly
                    self._drop_graph("capture", err)
            if self.graph is not None:
                try:
                    wp.capture_launch(self.graph)
                except Exception as err:
                    self._drop_graph("launch", err)
                    self._whole_solve(system, theta, p_out)
            else:
                self._whole_solve(system, theta, p_out)
        else:
            self._whole_solve(system, theta, p_out)
        it, rr, bb, _ = self.stats.numpy()
        if bb == 0.0:  # b = 0 (after its mean is removed): p = 0, as on the host
            self.p.zero_()
            p_out.zero_()
            return 0, 0.0, True
        res = float(np.sqrt(rr / bb))
        if not np.isfinite(res):
            self.p.zero_()  # a retry must not warm-start from NaN
        return int(it), res, bool(np.isfinite(res) and res <= self.tol * 10)

    def solve(self, system, theta: wp.array, p_out: wp.array) -> SolveReport:
        """Solve the assembled system where it lies; the fluid pressure (float32) into p_out."""
        t0 = time.perf_counter()
        self._fit_fine(system)
        rebuilt = needs_rebuild(self.amg is not None, self.steps_since_build, self.fresh, self.last, every=None)
        if rebuilt:
            self._build(system)
        t1 = time.perf_counter()
        it, res, ok = self._run(system, theta, p_out)
        fresh_it = it if rebuilt else None
        if not ok and not rebuilt:
            self._build(system)
            rebuilt = True
            more, res, ok = self._run(system, theta, p_out)
            it += more
            fresh_it = more  # the rebuild rule compares with what the fresh hierarchy needed
        if not ok:
            # last resort for this step: pyamg's Gauss-Seidel V-cycle on the host (reported as a rebuild)
            log.warning("PPE: device AMG-CG did not reach %.1e (residual %.3g); solving this step on the host", self.tol, res)
            A_host, b_host = csr_from_system(system)
            host = HostPressureSolver(self.n, self.tol, 200, kind="amg", singular=self.singular)
            x0 = self.p.numpy()
            host.set_warm_start(x0 if np.all(np.isfinite(x0)) else np.zeros(self.n))
            p_host, rep = host.solve_csr(sp.csr_matrix(A_host, copy=True), b_host.copy(), np.ones(self.n))
            self.p.assign(p_host)
            self._gauge(theta, p_out)
            it, res, ok = it + rep.iterations, rep.residual, rep.converged
            self.reset()  # the next step builds a fresh hierarchy (as host.py does after its fallback)
            fresh_it = None
        self.steps_since_build += 1
        self.last = it
        if fresh_it is not None:
            self.fresh = fresh_it
        wp.synchronize_device(self.device)
        return SolveReport(it, res, ok, rebuilt, t1 - t0, time.perf_counter() - t1)
