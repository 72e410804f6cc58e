"""Small cases built in code for the unit tests."""

from warpsph.config import case_from_dict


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
