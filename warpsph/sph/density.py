"""Number density and density by summation, seed Eq. 26: Theta_a = sum_b W_ab = rho_a / m_a.

Wall particles count in Theta (they complete the kernel support at a wall). The same loop records each fluid
particle's squared distance to its closest fluid neighbour, for the per-step clustering check (TimeStepper.check).
"""

import warp as wp

from .kernel import w_quintic
from .neighbors import pair_vector
from .state import SphParams


@wp.kernel
def compute_density(
    x: wp.array(dtype=wp.vec2),
    m: wp.array(dtype=float),
    start: wp.array(dtype=wp.int32),
    nbr: wp.array(dtype=wp.int32),
    prm: SphParams,
    theta: wp.array(dtype=float),
    rho: wp.array(dtype=float),
    r2_closest: wp.array(dtype=float),
):
    i = wp.tid()
    acc = w_quintic(0.0, prm.h)
    r2min = prm.radius * prm.radius  # nobody within the support: the support's radius
    for k in range(start[i], start[i + 1]):
        j = nbr[k]
        r = pair_vector(x[i], x[j], prm)
        acc += w_quintic(wp.length(r), prm.h)
        if j < prm.fluid_count:
            r2min = wp.min(r2min, wp.dot(r, r))
    theta[i] = acc  # [1/m^2]; the particle's volume is 1/Theta
    rho[i] = m[i] * acc
    r2_closest[i] = r2min  # [m^2]
