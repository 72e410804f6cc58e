"""Nothing moves: short runs of every shipped case (tests/regression_scenes.py) give the final.npz they gave when their
reference arrays were made, bit for bit (the CPU's arithmetic is deterministic; a change meant to move the numbers
regenerates the arrays and says so)."""

import numpy as np
import pytest

from regression_scenes import DATA, FIELDS, SCENES, run_scene


@pytest.mark.parametrize("name", sorted(SCENES))
def test_scene_gives_its_reference_arrays(name, tmp_path):
    """The scene's final.npz equals its stored reference, field by field and bit for bit."""
    with np.load(DATA / f"{name}.npz") as z:
        ref = {k: z[k] for k in FIELDS}
    got = run_scene(name, tmp_path / name)
    assert int(got["steps"]) == int(ref["steps"])
    for k in FIELDS:
        assert got[k].shape == ref[k].shape, k
        diff = np.max(np.abs(got[k].astype(float) - ref[k].astype(float))) if got[k].size else 0.0
        assert np.array_equal(got[k], ref[k]), f"{k}: largest difference {diff:.3g}"
