"""The reference data shipped in warpsph/reference/data (copied from the project's reference folder; data/README.md
names each file's source), read into arrays."""

from __future__ import annotations

from importlib import resources

import numpy as np


def data_path(name: str):
    return resources.files("warpsph.reference.data").joinpath(name)


def load_csv(name: str) -> tuple[list[str], np.ndarray]:
    with data_path(name).open() as f:
        lines = [ln for ln in f if not ln.startswith("#")]
    header = lines[0].strip().split(",")
    return header, np.loadtxt(lines[1:], delimiter=",", ndmin=2)


def hysing_series(case: int = 1) -> dict[str, np.ndarray]:
    _, d = load_csv(f"hysing_case{case}_MooNMD_c{case}g3l4_timeseries.csv")
    return {"t": d[:, 0], "circularity": d[:, 1], "y_c": d[:, 2], "v_c": d[:, 3]}


def hysing_shape(case: int = 1) -> np.ndarray:
    _, d = load_csv(f"hysing_case{case}_MooNMD_c{case}g3l4s_shape_t3.csv")
    return d


def layzer_tip() -> dict[str, np.ndarray]:
    _, d = load_csv("rti_layzer_model_tip_height.csv")
    return {"t": d[:, 0], "y_tip": d[:, 1]}


def dam_break_front() -> dict[str, dict[str, np.ndarray]]:
    """The dam-break fronts z/L against T = t sqrt(2 g / L), by source (martin_moyce_a2.25, martin_moyce_a1.125,
    koshizuka_oka_exp, koshizuka_oka_mps: the last a computation, water only)."""
    with data_path("dam_break_front.csv").open() as f:
        rows = [ln.strip().split(",") for ln in f if not ln.startswith("#")][1:]
    out: dict[str, dict[str, np.ndarray]] = {}
    for src in dict.fromkeys(r[0] for r in rows):
        d = np.array([[float(r[1]), float(r[2])] for r in rows if r[0] == src])
        out[src] = {"T": d[:, 0], "z": d[:, 1]}
    return out
