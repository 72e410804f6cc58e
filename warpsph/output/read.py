"""Reading a run folder back: its metrics.csv and resolved.toml (for plots, sweeps and scores)."""

from __future__ import annotations

import csv
import tomllib
from pathlib import Path

import numpy as np

from ..errors import PlotError


def read_metrics(run_dir: Path) -> dict[str, np.ndarray]:
    path = Path(run_dir) / "metrics.csv"
    if not path.is_file():
        raise PlotError(f"{run_dir}: no metrics.csv")
    with open(path) as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise PlotError(f"{path}: has no rows")
    return {k: np.array([float(r[k]) if r[k] not in ("", None) else np.nan for r in rows]) for k in rows[0]}


def read_resolved(run_dir: Path) -> dict:
    try:
        return tomllib.loads((Path(run_dir) / "resolved.toml").read_text())
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise PlotError(f"{run_dir}: cannot read resolved.toml ({e})") from None
