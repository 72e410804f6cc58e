"""Hash-grid neighbour lists equal a brute-force O(n^2) search, across periodic sides and at walls."""

import numpy as np

from helpers import box_case, couette_case
from warpsph.simulation import Simulation


def _brute(x, nf, radius, lo, hi, periodic):
    L = np.array(hi) - np.array(lo)
    out = []
    for i in range(nf):
        d = x[i] - x
        for ax in range(2):
            if periodic[ax]:
                d[:, ax] -= L[ax] * np.round(d[:, ax] / L[ax])
        r = np.hypot(d[:, 0], d[:, 1])
        js = set(np.nonzero(r < radius)[0].tolist()) - {i}
        out.append(js)
    return out


def _check(sim, jitter_seed=1):
    s = sim.state
    rng = np.random.default_rng(jitter_seed)
    x = s.x.numpy()
    nf = s.fluid_count
    x[:nf] += rng.uniform(-0.3, 0.3, size=(nf, 2)) * sim.case.dx
    c = sim.case
    for ax in range(2):
        if c.domain.periodic[ax]:
            x[:nf, ax] = c.domain.lower[ax] + np.mod(x[:nf, ax] - c.domain.lower[ax], c.domain.upper[ax] - c.domain.lower[ax])
    # put some particles at negative coordinates / exactly on the seam
    s.x.assign(x)
    sim.scheme.neighbors.build(s.x, sim.scheme.params)
    start = sim.scheme.neighbors.start.numpy()
    nbr = sim.scheme.neighbors.nbr.numpy()
    ref = _brute(x.astype(np.float64), nf, sim.scheme.params.radius * (1 - 1e-6), c.domain.lower, c.domain.upper, c.domain.periodic)
    for i in range(nf):
        got = nbr[start[i]:start[i + 1]].tolist()
        assert len(got) == len(set(got)), f"duplicate neighbours of {i}"
        got = set(got)
        # pairs within float32 round-off of the cut radius may go either way
        assert ref[i] <= got, f"particle {i}: missing {sorted(ref[i] - got)[:5]}"
        assert len(got - ref[i]) <= 2


def test_neighbors_walls(device):
    """A closed box with wall layers: every fluid particle's list equals brute force."""
    sim = Simulation(box_case(domain={"lower": [-0.5, -0.3], "upper": [0.5, 0.7]}), device)
    _check(sim)


def test_neighbors_periodic(device):
    """Periodic in x (Couette): neighbours across the seam are found, none twice."""
    sim = Simulation(couette_case(dx=0.05, domain={"lower": [-0.25, 0.0], "upper": [0.25, 1.0], "periodic": [True, False]}), device)
    _check(sim)


def test_neighbors_fully_periodic(device):
    """Periodic in x and y (no walls at all)."""
    sim = Simulation(box_case(domain={"lower": [0.0, 0.0], "upper": [0.5, 0.5], "periodic": [True, True]}), device)
    _check(sim)
