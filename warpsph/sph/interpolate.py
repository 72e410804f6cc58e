"""Particle values on a regular grid: the Shepard-normalised kernel average f(q) = sum_b f_b W(q - x_b) / sum_b W(q - x_b)
(Eq. 25 at a point) with the quintic kernel at a given h. For the metrics' interface contour and the pictures' fields."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import warp as wp

from .kernel import w_quintic


@wp.kernel
def shepard_on_grid(grid: wp.uint64, x3: wp.array(dtype=wp.vec3), values: wp.array(dtype=float), origin: wp.vec2,
                    step: float, nx: int, h: float, out: wp.array(dtype=float)):
    """The kernel average of the values at grid node tid; -1 where no particle lies within 3h (see grid_average)."""
    tid = wp.tid()
    q = wp.vec3(origin[0] + float(tid % nx) * step, origin[1] + float(tid // nx) * step, 0.0)
    num = float(0.0)
    den = float(0.0)
    for j in wp.hash_grid_query(grid, q, 3.0 * h):
        r = wp.length(q - x3[j])
        w = w_quintic(r, h)
        num += values[j] * w
        den += w
    v = float(-1.0)
    if den > 0.0:
        v = num / den
    out[tid] = v


@wp.kernel
def kernel_weight_on_grid(grid: wp.uint64, x3: wp.array(dtype=wp.vec3), origin: wp.vec2, step: float, nx: int, h: float,
                          out: wp.array(dtype=float)):
    """sum_b W(q - x_b) at grid node tid [1/m^2]: the particles' number density there (0 far from every particle)."""
    tid = wp.tid()
    q = wp.vec3(origin[0] + float(tid % nx) * step, origin[1] + float(tid // nx) * step, 0.0)
    den = float(0.0)
    for j in wp.hash_grid_query(grid, q, 3.0 * h):
        den += w_quintic(wp.length(q - x3[j]), h)
    out[tid] = den


@dataclass
class Grid:
    """A regular grid of nodes lo + step * (i, j), i < nx, j < ny."""

    lo: tuple[float, float]
    step: float
    nx: int
    ny: int

    @staticmethod
    def covering(lo, hi, step: float) -> "Grid":
        n = np.ceil((np.asarray(hi, float) - np.asarray(lo, float)) / step).astype(int) + 1
        return Grid((float(lo[0]), float(lo[1])), float(step), int(n[0]), int(n[1]))

    def axes(self) -> tuple[np.ndarray, np.ndarray]:
        return self.lo[0] + self.step * np.arange(self.nx), self.lo[1] + self.step * np.arange(self.ny)


class GridSampler:
    """The particles x (N, 2) in a hash grid, ready to average any of their fields onto a grid at smoothing length h."""

    def __init__(self, x: np.ndarray, h: float, device="cpu"):
        x = np.asarray(x, dtype=np.float64)
        self.h = float(h)
        self.device = device
        with wp.ScopedDevice(device):
            self.x3 = wp.array(np.c_[x, np.zeros(len(x))].astype(np.float32), dtype=wp.vec3)
            cells = np.clip(np.ceil((x.max(axis=0) - x.min(axis=0)) / (3.0 * h)).astype(int) + 1, 1, 2048)
            self.hash = wp.HashGrid(int(cells[0]), int(cells[1]), 1)
            self.hash.build(self.x3, 3.0 * h)

    def average(self, values: np.ndarray, grid: Grid) -> np.ndarray:
        """(ny, nx) kernel averages of the values on the grid; -1 where no particle lies within 3h."""
        with wp.ScopedDevice(self.device):
            vals = wp.array(np.asarray(values, dtype=np.float32), dtype=float)
            out = wp.zeros(grid.nx * grid.ny, dtype=float)
            wp.launch(shepard_on_grid, dim=out.shape[0], inputs=[self.hash.id, self.x3, vals, wp.vec2(*grid.lo), grid.step,
                                                                 grid.nx, self.h], outputs=[out])
            return out.numpy().astype(np.float64).reshape(grid.ny, grid.nx)

    def density(self, grid: Grid) -> np.ndarray:
        """(ny, nx) sums of the kernel at the nodes [1/m^2]."""
        with wp.ScopedDevice(self.device):
            out = wp.zeros(grid.nx * grid.ny, dtype=float)
            wp.launch(kernel_weight_on_grid, dim=out.shape[0], inputs=[self.hash.id, self.x3, wp.vec2(*grid.lo), grid.step,
                                                                       grid.nx, self.h], outputs=[out])
            return out.numpy().astype(np.float64).reshape(grid.ny, grid.nx)
