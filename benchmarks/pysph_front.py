"""Score PySPH's dam break and warpsph's side by side (benchmarks/pysph_dam_break.sh runs both): the wall time and the
front z/L at T = 1, 2, 3 against Koshizuka & Oka's MPS run and their experiment (warpsph.reference.scores).

    python benchmarks/pysph_front.py out/pysph 25

PySPH's front (front.csv, extracted by the shell script from its outputs: t and the largest fluid x, L = 1 m) is taken,
as warpsph's `front` metric takes it, half a spacing beyond the furthest particle. Its wall time is the one it reports
("Run took", the time loop's, as warpsph's is), or for a run stopped early its process time less its set-up.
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
    d = np.genfromtxt(run / "front.csv", delimiter=",", names=True)
    dx = 1.0 / res
    out_of_tank = d["x_max"] > 4.0 + dx  # PySPH's tank is 4 m long: a particle beyond it has been thrown out
    row = {} if out_of_tank.any() else dam_break_scores(d["t"], d["x_max"] + 0.5 * dx, 1.0, G)
    log = (out / f"pysph_{scheme}_{res}.log").read_text()
    took = re.findall(r"Run took:\s*([0-9.]+)", log)
    setup = re.findall(r"Setup took:\s*([0-9.]+)", log)
    total = float((out / f"pysph_{scheme}_{res}.time").read_text())
    row["wall_s"] = float(took[-1]) if took else total - (float(setup[-1]) if setup else 0.0)
    notes = []
    if out_of_tank.any():
        k = int(np.argmax(out_of_tank))
        notes.append(f"fluid thrown out of the tank (x = {d['x_max'][k]:.2f} m) by T = {d['t'][k] * np.sqrt(2.0 * G):.2f}")
    if not took:
        last_dt = float(re.findall(r"dt = ([0-9.e+-]+)", (run / "dam_break_2d.log").read_text())[-1])
        notes.append(f"stopped at T = {d['t'][-1] * np.sqrt(2.0 * G):.2f}, its step {last_dt:.1e} s")
    row["note"] = "; ".join(notes)
    return row | {"code": f"PySPH 1.0b2, {scheme.upper()} (examples/dam_break_2d.py)"}


def warpsph_row(out: Path, res: int) -> dict:
    run = out / f"warpsph_{res}"
    m = read_metrics(run)
    row = dam_break_scores(m["t"], m["front_x"], 0.146, G)
    done = re.findall(r"in ([0-9.]+) s on", (run / "run.log").read_text())
    return row | {"wall_s": float(done[-1]), "note": "", "code": "warpsph, ISPH (cases/dam_break.toml)"}


def main(argv: list[str]) -> int:
    out, res = Path(argv[0]), int(argv[1])
    print(f"dam break at L/dx = {res}, one CPU core each")
    print("| code | wall time | front at T = 1, 2, 3 against K&O's MPS | against their experiment | |")
    print("|---|---|---|---|---|")
    rows = [warpsph_row(out, res)] + [pysph_row(out, res, s) for s in ("wcsph", "iisph")
                                      if (out / f"pysph_{s}_{res}" / "front.csv").is_file()]
    for row in rows:
        mps = ", ".join(f"{100 * row[f'err_front_T{k}']:+.1f} %" for k in (1, 2, 3) if f"err_front_T{k}" in row) or "–"
        exp = ", ".join(f"{100 * row[f'err_exp_T{k}']:+.1f} %" for k in (1, 2, 3) if f"err_exp_T{k}" in row) or "–"
        print(f"| {row['code']} | {row['wall_s']:.1f} s | {mps} | {exp} | {row['note']} |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
