"""Score PySPH's dam break and warpsph's side by side (benchmarks/pysph_dam_break.sh runs both): the wall time and the
front z/L at T = 1, 2, 3 against Koshizuka & Oka's MPS run and their experiment (warpsph.reference.scores).

    python benchmarks/pysph_front.py out/pysph 25

PySPH's example writes results.npz (T and the largest fluid x over L = 1 m); its front is taken, as warpsph's `front`
metric takes it, half a spacing beyond the furthest particle. Its wall time is the one it reports ("Run took"), the
time loop's, as warpsph's is.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from warpsph.output.read import read_metrics  # noqa: E402
from warpsph.reference.scores import dam_break_scores  # noqa: E402

G = 9.81


def pysph_row(out: Path, res: int, scheme: str) -> dict:
    run = out / f"pysph_{scheme}_{res}"
    d = np.load(run / "results.npz")
    dx = 1.0 / res
    t = d["t"] / np.sqrt(2.0 * G / 1.0)
    row = dam_break_scores(t, d["x_max"] + 0.5 * dx, 1.0, G)
    log = (out / f"pysph_{scheme}_{res}.log").read_text()
    took = re.findall(r"Run took:\s*([0-9.]+)", log)
    row["wall_s"] = float(took[-1]) if took else float((out / f"pysph_{scheme}_{res}.time").read_text())
    return row | {"code": f"PySPH 1.0b2, {scheme.upper()} (examples/dam_break_2d.py)"}


def warpsph_row(out: Path, res: int) -> dict:
    run = out / f"warpsph_{res}"
    m = read_metrics(run)
    row = dam_break_scores(m["t"], m["front_x"], 0.146, G)
    done = re.findall(r"in ([0-9.]+) s on", (run / "run.log").read_text())
    return row | {"wall_s": float(done[-1]), "code": "warpsph, ISPH (cases/dam_break.toml)"}


def main(argv: list[str]) -> int:
    out, res = Path(argv[0]), int(argv[1])
    print(f"dam break at L/dx = {res}, one CPU core each")
    print("| code | wall time to T = 3 | front at T = 1, 2, 3 against K&O's MPS | against their experiment |")
    print("|---|---|---|---|")
    rows = [warpsph_row(out, res)] + [pysph_row(out, res, s) for s in ("wcsph", "iisph")
                                      if (out / f"pysph_{s}_{res}" / "results.npz").is_file()]
    for row in rows:
        mps = ", ".join(f"{100 * row[f'err_front_T{k}']:+.1f} %" for k in (1, 2, 3) if f"err_front_T{k}" in row)
        exp = ", ".join(f"{100 * row[f'err_exp_T{k}']:+.1f} %" for k in (1, 2, 3) if f"err_exp_T{k}" in row)
        print(f"| {row['code']} | {row['wall_s']:.1f} s | {mps} | {exp} |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
