"""Number density and density by summation, seed Eq. 26: Theta_a = sum_b W_ab = rho_a / m_a.

Wall particles count in Theta (they complete the kernel support at a wall).
"""

import warp as wp

from .kernels import w_quintic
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
):
    i = wp.tid()
    acc = w_quintic(0.0, prm.h)
    for k in range(start[i], start[i + 1]):
        j = nbr[k]
        acc += w_quintic(wp.length(pair_vector(x[i], x[j], prm)), prm.h)
    theta[i] = acc  # [1/m^2]; the particle's volume is 1/Theta
    rho[i] = m[i] * acc
