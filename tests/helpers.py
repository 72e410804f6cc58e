"""Small cases built in code for the unit tests, and a numpy copy of the kernel's derivative."""

import numpy as np

from warpsph.config import case_from_dict


def dw_quintic_np(r, h):
    """dW/dr of the quintic spline (support 3h, 2D), numpy copy of warpsph.kernels.dw_quintic [1/m^3]."""
    q = r / h
    d = np.where(q < 3, -5 * (3 - q) ** 4, 0.0) + np.where(q < 2, 30 * (2 - q) ** 4, 0.0) + np.where(q < 1, -75 * (1 - q) ** 4, 0.0)
    return 7.0 / (478.0 * np.pi * h**3) * d


def box_case(**over):
    d = {
        "name": "box",
        "dx": 0.05,
        "t_end": 0.01,
        "nu": 0.01,
        "domain": {"lower": [0.0, 0.0], "upper": [1.0, 1.0]},
    }
    d.update(over)
    return case_from_dict(d)


def couette_case(dx=0.05, **over):
    d = {
        "name": "couette",
        "dx": dx,
        "t_end": 1.14,
        "nu": 0.0321,
        "domain": {"lower": [0.0, 0.0], "upper": [0.5, 1.0], "periodic": [True, False]},
        "walls": {"bottom": {"velocity": [-1.0, 0.0]}, "top": {"velocity": [1.0, 0.0]}},
        "metrics": ["couette_linf"],
    }
    d.update(over)
    return case_from_dict(d)

