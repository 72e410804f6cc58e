"""Particle state: one Warp array per field (a struct of arrays), with units.

Fluid particles come first (indices ``0 .. fluid_count-1``), wall particles after them; the PPE
unknowns are the fluid particles, so a particle's index is its row in the pressure matrix.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

import numpy as np
import warp as wp


class Tag(IntEnum):
    """What a particle is (``final.npz`` field ``tag``)."""

    FLUID = 0
    NOSLIP_WALL = 1
    FREESLIP_WALL = 2


TAG_FLUID = wp.constant(int(Tag.FLUID))
TAG_NOSLIP = wp.constant(int(Tag.NOSLIP_WALL))
TAG_FREESLIP = wp.constant(int(Tag.FREESLIP_WALL))


@wp.struct
class SphParams:
    """Scalars shared by many kernels."""

    h: float  # smoothing length [m]
    dx: float  # initial particle spacing [m]
    radius: float  # kernel support 3h [m]
    eta2: float  # eta^2 of Eqs. 13 and 15 [m^2]
    gravity: wp.vec2  # body acceleration [m/s^2]: the case's gravity, less its part across walls under the hydrostatic split
    lower: wp.vec2  # fluid box lower corner [m]
    upper: wp.vec2  # fluid box upper corner [m]
    periodic_x: int  # 1 when periodic in x
    periodic_y: int  # 1 when periodic in y
    wall_volume: float  # volume of a wall particle, dx^2 [m^2]
    beta_max: float  # cap on the Morris ghost-velocity factor 1 + d_B / d_A (walls.BETA_MAX)
    fluid_count: int  # number of fluid particles (they come first)
    gravity_split: wp.vec2  # the gravity the hydrostatic split took off the particles, g_w (0 without the split) [m/s^2]


@wp.func
def walled(prm: SphParams, k: int) -> bool:
    """Whether the box's sides along axis k (0: x, 1: y) are walls (not periodic)."""
    periodic = prm.periodic_x
    if k == 1:
        periodic = prm.periodic_y
    return periodic == 0


@dataclass
class ParticleState:
    """Particle fields; every array has length ``particle_count``."""

    x: wp.array  # positions [m], vec2
    v: wp.array  # velocities [m/s], vec2
    p: wp.array  # pressure [Pa], float (walls: 0, their pressure is pairwise, see boundaries.py)
    rho: wp.array  # density by number density, m * Theta (seed Eq. 26) [kg/m^3]
    m: wp.array  # mass [kg] (walls: 0)
    phase: wp.array  # row in the phase table, int32 (walls: -1)
    tag: wp.array  # Tag, int32
    n_wall: wp.array  # wall particles: unit normal into the fluid, vec2 (fluid: 0)
    d_wall: wp.array  # wall particles: distance behind the wall surface [m] (fluid: 0)
    corner: wp.array  # wall particles: 1 where two walls meet, int32
    v_wall: wp.array  # wall particles: wall velocity [m/s], vec2
    fluid_count: int
    wall_count: int

    @property
    def particle_count(self) -> int:
        return self.fluid_count + self.wall_count

    @property
    def device(self):
        return self.x.device

    def numpy(self) -> dict[str, np.ndarray]:
        """The fields users read (final.npz layout)."""
        return {
            "x": self.x.numpy().astype(np.float64),
            "v": self.v.numpy().astype(np.float64),
            "p": self.p.numpy().astype(np.float64),
            "rho": self.rho.numpy().astype(np.float64),
            "phase": self.phase.numpy(),
            "tag": self.tag.numpy(),
        }


def make_state(arrays: dict[str, np.ndarray], fluid_count: int, device) -> ParticleState:
    """Move host arrays (from case.particles.build_particles) onto ``device``."""
    n = len(arrays["x"])

    def vec(name):
        return wp.array(arrays[name].astype(np.float32), dtype=wp.vec2, device=device)

    def flt(name):
        return wp.array(arrays[name].astype(np.float32), dtype=float, device=device)

    def i32(name):
        return wp.array(arrays[name].astype(np.int32), dtype=wp.int32, device=device)

    return ParticleState(
        x=vec("x"),
        v=vec("v"),
        p=flt("p"),
        rho=flt("rho"),
        m=flt("m"),
        phase=i32("phase"),
        tag=i32("tag"),
        n_wall=vec("n_wall"),
        d_wall=flt("d_wall"),
        corner=i32("corner"),
        v_wall=vec("v_wall"),
        fluid_count=fluid_count,
        wall_count=n - fluid_count,
    )
