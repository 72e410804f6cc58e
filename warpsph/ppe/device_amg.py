"""AMG-preconditioned CG that runs where the matrix lives (CUDA or CPU), in float64.

The hierarchy (Ruge-Stuben prolongators P_k, R_k = P_k^T and Galerkin operators A_k) is built by
pyamg on the host from one step's matrix and uploaded once; later steps keep P, R and the coarse
operators and only swap in the new fine matrix (the same reuse rule as solve.py: rebuild when the
iterations grow). The V-cycle runs on the device: damped-Jacobi smoothing (parallel, unlike
Gauss-Seidel), restriction and prolongation as CSR products, and the coarsest level by a dense
pseudo-inverse (the Neumann null space lives there). CG itself runs on the device too; its dot
products come back to the host as scalars (two per iteration).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import pyamg
import scipy.sparse as sp
import warp as wp


@wp.kernel
def csr_axpby(indptr: wp.array(dtype=wp.int32), indices: wp.array(dtype=wp.int32), data: wp.array(dtype=wp.float64),
              x: wp.array(dtype=wp.float64), alpha: wp.float64, y: wp.array(dtype=wp.float64), beta: wp.float64,
              out: wp.array(dtype=wp.float64)):
    """out = alpha A x + beta y."""
    i = wp.tid()
    acc = wp.float64(0.0)
    for k in range(indptr[i], indptr[i + 1]):
        acc += data[k] * x[indices[k]]
    out[i] = alpha * acc + beta * y[i]


@wp.kernel
def jacobi_sweep(indptr: wp.array(dtype=wp.int32), indices: wp.array(dtype=wp.int32), data: wp.array(dtype=wp.float64),
                 inv_diag: wp.array(dtype=wp.float64), b: wp.array(dtype=wp.float64), x: wp.array(dtype=wp.float64),
                 omega: wp.float64, x_new: wp.array(dtype=wp.float64)):
    i = wp.tid()
    acc = wp.float64(0.0)
    for k in range(indptr[i], indptr[i + 1]):
        acc += data[k] * x[indices[k]]
    x_new[i] = x[i] + omega * inv_diag[i] * (b[i] - acc)


@wp.kernel
def dense_matvec(m: wp.array2d(dtype=wp.float64), x: wp.array(dtype=wp.float64), out: wp.array(dtype=wp.float64)):
    i = wp.tid()
    acc = wp.float64(0.0)
    for j in range(m.shape[1]):
        acc += m[i, j] * x[j]
    out[i] = acc


@wp.kernel
def axpy(alpha: wp.float64, x: wp.array(dtype=wp.float64), y: wp.array(dtype=wp.float64)):
    i = wp.tid()
    y[i] = y[i] + alpha * x[i]


@wp.kernel
def xpby(x: wp.array(dtype=wp.float64), beta: wp.float64, y: wp.array(dtype=wp.float64)):
    """y = x + beta y."""
    i = wp.tid()
    y[i] = x[i] + beta * y[i]


@wp.kernel
def inv_diagonal(indptr: wp.array(dtype=wp.int32), indices: wp.array(dtype=wp.int32), data: wp.array(dtype=wp.float64),
                 out: wp.array(dtype=wp.float64)):
    i = wp.tid()
    d = wp.float64(0.0)
    for k in range(indptr[i], indptr[i + 1]):
        if indices[k] == i:
            d += data[k]
    out[i] = wp.float64(1.0) / d


@dataclass
class DeviceCSR:
    indptr: wp.array
    indices: wp.array
    data: wp.array
    n: int

    @staticmethod
    def from_scipy(M: sp.csr_matrix, device) -> "DeviceCSR":
        M = sp.csr_matrix(M)
        return DeviceCSR(wp.array(M.indptr.astype(np.int32), dtype=wp.int32, device=device),
                         wp.array(M.indices.astype(np.int32), dtype=wp.int32, device=device),
                         wp.array(M.data.astype(np.float64), dtype=wp.float64, device=device), M.shape[0])

    def matvec(self, x, out, alpha=1.0, beta=0.0, y=None):
        wp.launch(csr_axpby, dim=self.n, inputs=[self.indptr, self.indices, self.data, x, wp.float64(alpha),
                                                 y if y is not None else out, wp.float64(beta)], outputs=[out], device=x.device)


class DeviceAMG:
    """V-cycle on the device from a pyamg hierarchy built on the host."""

    def __init__(self, A_host: sp.csr_matrix, device, omega: float = 0.6, sweeps: int = 2, max_coarse: int = 200):
        self.device = device
        ml = pyamg.ruge_stuben_solver(A_host, max_coarse=max_coarse)
        self.levels = []
        for k, lv in enumerate(ml.levels):
            entry = {"A": DeviceCSR.from_scipy(lv.A, device), "n": lv.A.shape[0]}
            if k < len(ml.levels) - 1:
                entry["P"] = DeviceCSR.from_scipy(lv.P, device)
                entry["R"] = DeviceCSR.from_scipy(lv.P.T.tocsr(), device)
            self.levels.append(entry)
        coarse = ml.levels[-1].A.toarray()
        self.coarse_pinv = wp.array(np.linalg.pinv(coarse), dtype=wp.float64, device=device)
        self.omega = omega
        self.sweeps = sweeps
        for lv in self.levels:
            n = lv["n"]
            lv["b"] = wp.zeros(n, dtype=wp.float64, device=device)
            lv["x"] = wp.zeros(n, dtype=wp.float64, device=device)
            lv["t"] = wp.zeros(n, dtype=wp.float64, device=device)
            lv["r"] = wp.zeros(n, dtype=wp.float64, device=device)
            lv["dinv"] = wp.zeros(n, dtype=wp.float64, device=device)
            self._diag(lv)
        self.grid_complexity = sum(lv["n"] for lv in self.levels) / self.levels[0]["n"]
        self.ones = wp.array(np.ones(self.levels[0]["n"]), dtype=wp.float64, device=device)

    def _diag(self, lv):
        A = lv["A"]
        wp.launch(inv_diagonal, dim=lv["n"], inputs=[A.indptr, A.indices, A.data], outputs=[lv["dinv"]], device=self.device)

    def set_fine(self, A: DeviceCSR) -> None:
        self.levels[0]["A"] = A
        self._diag(self.levels[0])

    def _smooth(self, lv):
        A = lv["A"]
        for _ in range(self.sweeps):
            wp.launch(jacobi_sweep, dim=lv["n"], inputs=[A.indptr, A.indices, A.data, lv["dinv"], lv["b"], lv["x"], wp.float64(self.omega)],
                      outputs=[lv["t"]], device=self.device)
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


def _precondition(M: "DeviceAMG", r: wp.array, z: wp.array, ones: wp.array, n: int) -> None:
    """z = M r with its constant (null-space) part removed, so CG stays in the range of the singular A."""
    M.vcycle(r, z)
    mean = wp.utils.array_inner(z, ones) / n
    wp.launch(add_scalar, dim=n, inputs=[z, wp.float64(-mean)], device=z.device)


def device_pcg(A: DeviceCSR, b: wp.array, x: wp.array, M: DeviceAMG, tol: float, maxiter: int) -> tuple[int, float, bool]:
    """Preconditioned CG on the device; x holds the warm start and the result. Returns (iterations, rel. residual, ok)."""
    dev = b.device
    n = A.n
    ones = M.ones
    r = wp.zeros(n, dtype=wp.float64, device=dev)
    z = wp.zeros(n, dtype=wp.float64, device=dev)
    p = wp.zeros(n, dtype=wp.float64, device=dev)
    q = wp.zeros(n, dtype=wp.float64, device=dev)
    A.matvec(x, r, alpha=-1.0, beta=1.0, y=b)  # r = b - A x
    bnorm = float(np.sqrt(wp.utils.array_inner(b, b)))
    if bnorm == 0.0:
        x.zero_()
        return 0, 0.0, True
    _precondition(M, r, z, ones, n)
    wp.copy(p, z)
    rz = wp.utils.array_inner(r, z)
    it = 0
    res = float(np.sqrt(wp.utils.array_inner(r, r))) / bnorm
    while res > tol and it < maxiter:
        A.matvec(p, q)
        pq = wp.utils.array_inner(p, q)
        if pq <= 0.0:
            break
        alpha = rz / pq
        wp.launch(axpy, dim=n, inputs=[wp.float64(alpha), p, x], device=dev)
        wp.launch(axpy, dim=n, inputs=[wp.float64(-alpha), q, r], device=dev)
        it += 1
        res = float(np.sqrt(wp.utils.array_inner(r, r))) / bnorm
        if res <= tol:
            break
        _precondition(M, r, z, ones, n)
        rz_new = wp.utils.array_inner(r, z)
        wp.launch(xpby, dim=n, inputs=[z, wp.float64(rz_new / rz), p], device=dev)
        rz = rz_new
    # the true residual, not the recursively updated one
    A.matvec(x, r, alpha=-1.0, beta=1.0, y=b)
    true_res = float(np.sqrt(wp.utils.array_inner(r, r))) / bnorm
    return it, true_res, bool(np.isfinite(true_res) and true_res <= tol * 10)


@wp.kernel
def subtract_mean_to_f32(x: wp.array(dtype=wp.float64), shift: wp.float64, out: wp.array(dtype=float)):
    i = wp.tid()
    x[i] = x[i] - shift
    out[i] = float(x[i])


@wp.kernel
def volumes_f64(theta: wp.array(dtype=float), out: wp.array(dtype=wp.float64)):
    i = wp.tid()
    out[i] = wp.float64(1.0) / wp.float64(theta[i])


@wp.kernel
def add_scalar(x: wp.array(dtype=wp.float64), s: wp.float64):
    i = wp.tid()
    x[i] = x[i] + s


class DevicePressureSolver:
    """The PPE solved on the matrix's device (used for CUDA runs): device AMG-PCG, hierarchy reuse."""

    def __init__(self, n: int, device, tol: float, maxiter: int, rebuild_factor: float, rebuild_every: int):
        self.device = device
        self.tol = tol
        self.maxiter = maxiter
        self.rebuild_factor = rebuild_factor
        self.rebuild_every = rebuild_every
        self.rebuild_slack = 5
        self.amg = None
        self.fresh = None
        self.last = 0
        self.steps_since_build = 0
        self.p = wp.zeros(n, dtype=wp.float64, device=device)
        self.vol = wp.zeros(n, dtype=wp.float64, device=device)
        self.ones = wp.array(np.ones(n), dtype=wp.float64, device=device)
        self.kind = "device-amg"

    def reset(self) -> None:
        self.amg = None
        self.fresh = None

    def _needs_rebuild(self) -> bool:
        if self.amg is None or self.steps_since_build >= self.rebuild_every:
            return True
        if self.fresh is None:
            return False
        return self.last > max(self.rebuild_factor * self.fresh, self.fresh + self.rebuild_slack)

    def solve(self, system, theta: wp.array, p_out: wp.array):
        from .solve import SolveReport, csr_from_system

        t0 = time.perf_counter()
        n = system.n
        A = DeviceCSR(system.indptr, system.indices, system.data, n)
        b = system.b
        # project b onto the range of the singular operator: subtract its mean
        mean_b = wp.utils.array_inner(b, self.ones) / n
        wp.launch(add_scalar, dim=n, inputs=[b, wp.float64(-mean_b)], device=self.device)
        rebuilt = self._needs_rebuild()
        if rebuilt:
            A_host, _ = csr_from_system(system)
            self.amg = DeviceAMG(sp.csr_matrix(A_host, copy=True), self.device)
            self.steps_since_build = 0
            self.fresh = None
        else:
            self.amg.set_fine(A)
        t1 = time.perf_counter()
        it, res, ok = device_pcg(A, b, self.p, self.amg, self.tol, self.maxiter)
        if not ok and not rebuilt:
            A_host, _ = csr_from_system(system)
            self.amg = DeviceAMG(sp.csr_matrix(A_host, copy=True), self.device)
            self.steps_since_build = 0
            self.fresh = None
            rebuilt = True
            more, res, ok = device_pcg(A, b, self.p, self.amg, self.tol, self.maxiter)
            it += more
        if not ok:
            # last resort for this step: pyamg's Gauss-Seidel V-cycle on the host (reported as a rebuild)
            from .solve import PressureSolver

            A_host, b_host = csr_from_system(system)
            host = PressureSolver(self.tol, 200, precond="amg")
            p_host, rep = host.solve(sp.csr_matrix(A_host, copy=True), b_host.copy(), self.p.numpy(), np.ones(n))
            self.p.assign(p_host)
            it, res, ok = it + rep.iterations, rep.residual, rep.converged
        wp.launch(volumes_f64, dim=n, inputs=[theta], outputs=[self.vol], device=self.device)
        shift = wp.utils.array_inner(self.vol, self.p) / wp.utils.array_inner(self.vol, self.ones)
        wp.launch(subtract_mean_to_f32, dim=n, inputs=[self.p, wp.float64(shift)], outputs=[p_out], device=self.device)
        self.steps_since_build += 1
        self.last = it
        if self.fresh is None:
            self.fresh = it
        wp.synchronize_device(self.device)
        return SolveReport(it, res, ok, rebuilt, t1 - t0, time.perf_counter() - t1)
