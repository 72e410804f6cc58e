"""Neighbour lists from ``wp.HashGrid``, rebuilt once per step, with periodic directions.

The hash grid holds a vec3 copy of the positions (z = 0, ``dim_z = 1``). For every fluid particle
the candidates within the support 3h are gathered into a CSR list (count -> prefix sum -> fill),
which every kernel of the step then reads, so the hash-grid query runs once per step.

Periodicity is done with *wrapped queries*: a particle within 3h of a periodic side also queries
the grid at its image shifted by +-L, and pair vectors use the minimum image
(``pair_vector``). No ghost copies are made, so a particle has one index and one PPE row.
A periodic length must exceed 2 * 3h (checked when the case loads).
"""

from __future__ import annotations

import numpy as np
import warp as wp

from .state import SphParams


@wp.func
def pair_vector(xa: wp.vec2, xb: wp.vec2, prm: SphParams) -> wp.vec2:
    """x_a - x_b with the minimum-image convention in periodic directions [m]."""
    r = xa - xb
    if prm.periodic_x != 0:
        lx = prm.upper[0] - prm.lower[0]
        r = wp.vec2(r[0] - lx * wp.round(r[0] / lx), r[1])
    if prm.periodic_y != 0:
        ly = prm.upper[1] - prm.lower[1]
        r = wp.vec2(r[0], r[1] - ly * wp.round(r[1] / ly))
    return r


@wp.func
def image_shift(x: wp.vec2, sx: int, sy: int, prm: SphParams) -> wp.vec3:
    """Query point for periodic image (sx, sy), or a far-away sentinel z when not needed."""
    ok = True
    off = wp.vec2(0.0, 0.0)
    if sx != 0:
        lx = prm.upper[0] - prm.lower[0]
        if prm.periodic_x == 0:
            ok = False
        elif sx > 0 and x[0] - prm.lower[0] >= prm.radius:
            ok = False
        elif sx < 0 and prm.upper[0] - x[0] >= prm.radius:
            ok = False
        off = wp.vec2(float(sx) * lx, off[1])
    if sy != 0:
        ly = prm.upper[1] - prm.lower[1]
        if prm.periodic_y == 0:
            ok = False
        elif sy > 0 and x[1] - prm.lower[1] >= prm.radius:
            ok = False
        elif sy < 0 and prm.upper[1] - x[1] >= prm.radius:
            ok = False
        off = wp.vec2(off[0], float(sy) * ly)
    z = float(0.0)
    if not ok:
        z = 1.0  # flag: skip this image
    return wp.vec3(x[0] + off[0], x[1] + off[1], z)


@wp.kernel
def copy_to_vec3(x: wp.array(dtype=wp.vec2), x3: wp.array(dtype=wp.vec3)):
    i = wp.tid()
    x3[i] = wp.vec3(x[i][0], x[i][1], 0.0)


@wp.kernel
def count_neighbors(grid: wp.uint64, x3: wp.array(dtype=wp.vec3), prm: SphParams, counts: wp.array(dtype=wp.int32)):
    i = wp.tid()
    xi = wp.vec2(x3[i][0], x3[i][1])
    c = int(0)
    r2max = prm.radius * prm.radius
    for sx in range(-1, 2):
        for sy in range(-1, 2):
            q = image_shift(xi, sx, sy, prm)
            if q[2] == 0.0:
                for j in wp.hash_grid_query(grid, q, prm.radius):
                    if j != i or sx != 0 or sy != 0:
                        d = q - x3[j]
                        if wp.dot(d, d) < r2max:
                            c += 1
    counts[i] = c


@wp.kernel
def fill_neighbors(
    grid: wp.uint64,
    x3: wp.array(dtype=wp.vec3),
    prm: SphParams,
    start: wp.array(dtype=wp.int32),
    nbr: wp.array(dtype=wp.int32),
):
    i = wp.tid()
    xi = wp.vec2(x3[i][0], x3[i][1])
    k = start[i]
    r2max = prm.radius * prm.radius
    for sx in range(-1, 2):
        for sy in range(-1, 2):
            q = image_shift(xi, sx, sy, prm)
            if q[2] == 0.0:
                for j in wp.hash_grid_query(grid, q, prm.radius):
                    if j != i or sx != 0 or sy != 0:
                        d = q - x3[j]
                        if wp.dot(d, d) < r2max:
                            nbr[k] = j
                            k += 1


class NeighborList:
    """CSR neighbour list of the fluid particles: neighbours of i are ``nbr[start[i]:start[i+1]]``.

    Neighbours are fluid and wall particles within 3h (self excluded). Arrays grow as needed and
    are reused between steps; ``build`` reads one integer (the total count) back to the host.
    """

    def __init__(self, particle_count: int, fluid_count: int, prm: SphParams, device):
        self.device = device
        self.fluid_count = fluid_count
        extent = np.array([prm.upper[0] - prm.lower[0], prm.upper[1] - prm.lower[1]]) + 4 * prm.radius
        dims = np.clip(np.ceil(extent / prm.radius).astype(int) + 1, 1, 2048)
        self.grid = wp.HashGrid(int(dims[0]), int(dims[1]), 1, device=device)
        self.x3 = wp.zeros(particle_count, dtype=wp.vec3, device=device)
        self.counts = wp.zeros(fluid_count + 1, dtype=wp.int32, device=device)
        self.start = wp.zeros(fluid_count + 1, dtype=wp.int32, device=device)
        self.nbr = wp.zeros(max(1, fluid_count * 32), dtype=wp.int32, device=device)
        self.total = 0

    def build(self, x: wp.array, prm: SphParams) -> None:
        n = self.fluid_count
        wp.launch(copy_to_vec3, dim=len(x), inputs=[x, self.x3], device=self.device)
        self.grid.build(self.x3, prm.radius)
        wp.launch(count_neighbors, dim=n, inputs=[self.grid.id, self.x3, prm, self.counts], device=self.device)
        wp.utils.array_scan(self.counts, self.start, inclusive=False)
        self.total = int(self.start[n : n + 1].numpy()[0])
        if self.total > len(self.nbr):
            self.nbr = wp.zeros(int(self.total * 1.25) + 16, dtype=wp.int32, device=self.device)
        wp.launch(fill_neighbors, dim=n, inputs=[self.grid.id, self.x3, prm, self.start, self.nbr], device=self.device)
