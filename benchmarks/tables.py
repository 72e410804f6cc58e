"""The tables of docs/validation.md from the sweep.csv files in docs/data (written by `make sweeps` on the CPU and
benchmarks/gpu.sh sweeps on a GPU): one markdown row per point, its resolution, device, particles, steps, wall time and
the case's headline errors.

    python benchmarks/tables.py [docs/data/CASE/sweep.csv ...]     (default: every docs/data/*/sweep.csv)
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# case folder -> (resolution label, value of dx -> label), the columns (sweep.csv key, header, scale, format)
PCT = 100.0
COLUMNS = {
    "couette": [("couette_linf", "L∞ / V at t = 1.14 s", PCT, "{:.3f} %")],
    "poiseuille": [("velocity_linf_rel", "L∞ / U at τ = 0.225", PCT, "{:.3f} %")],
    "taylor_green": [("velocity_l1_rel", "L1 / U at t = 2 s", PCT, "{:.2f} %"), ("decay_err", "decay rate", PCT, "{:+.2f} %")],
    "tc1": [("err_y_c_3", "y_c(3)", PCT, "{:+.2f} %"), ("err_v_max", "v_c,max", PCT, "{:+.2f} %"),
            ("err_c_min", "c_min", PCT, "{:+.2f} %")],
    "tc2": [("err_y_c_3", "y_c(3)", PCT, "{:+.2f} %"), ("err_v_max1", "first v_c max", PCT, "{:+.2f} %"),
            ("err_v_max2", "second v_c max", PCT, "{:+.2f} %")],
    "rt": [("y_tip_end", "y_tip(t* = 5) [m]", 1.0, "{:.4f}"), ("y_tip_err_t5", "against the Layzer model [m]", 1.0, "{:+.4f}")],
    "drop": [("err_omega", "ω", PCT, "{:+.2f} %"), ("err_gamma", "γ", PCT, "{:+.1f} %")],
    "static_drop": [("err_jump", "Δp / (σ/R) − 1", PCT, "{:+.2f} %"), ("v_max_late", "largest speed, t ≥ 1 s [m/s]", 1.0, "{:.3f}")],
    "tank_at_rest": [("v_max_run", "largest speed over 2 s [m/s]", 1.0, "{:.1e}"),
                     ("p_bottom_err", "bottom pressure against ρg(H − y)", PCT, "{:+.3f} %"),
                     ("spread_max_dx", "surface spread / dx", 1.0, "{:.3f}")],
    "dam_break": [("err_front_T1", "front at T = 1", PCT, "{:+.2f} %"), ("err_front_T2", "T = 2", PCT, "{:+.2f} %"),
                  ("err_front_T3", "T = 3", PCT, "{:+.2f} %"), ("err_exp_T2", "T = 2 against the experiment", PCT, "{:+.1f} %")],
    "standing_wave": [("err_omega", "ω", PCT, "{:+.2f} %"), ("err_gamma", "γ", PCT, "{:+.0f} %")],
}
MODEL_COLUMNS = [("particles", "particles", "{:,.0f}"), ("steps", "steps", "{:,.0f}"), ("wall_s", "wall time to T = 3", "{:.1f} s"),
                 ("err_front_T1", "front at T = 1 against MPS", "{:+.2f} %"), ("err_front_T2", "T = 2", "{:+.2f} %"),
                 ("err_exp_T1", "T = 1 against the experiment", "{:+.1f} %"), ("err_exp_T2", "T = 2", "{:+.1f} %")]


def across(case: str, dx: float) -> str:
    """The resolution as the case's table names it."""
    if case in ("tc1", "tc2"):
        return f"1/{round(1 / dx)}"
    if case in ("drop", "static_drop"):
        return f"R/{round((0.2 if case == 'drop' else 0.25) / dx)}"
    if case in ("couette", "taylor_green"):
        return f"{round(1 / dx)} across"
    if case == "poiseuille":
        return f"{round(1e-3 / dx)} across"
    if case == "dam_break":
        return f"L/{round(0.146 / dx)}"
    return f"{dx:g}"


def rows(path: Path) -> list[str]:
    case = path.parent.name
    cols = COLUMNS[case]
    with open(path, newline="") as f:
        data = [r for r in csv.DictReader(f) if r.get("status") == "ok"]
    data.sort(key=lambda r: (-float(r["dx"]), r["device"]))
    out = ["| resolution | device, date | particles | steps | wall time | " + " | ".join(h for _, h, _, _ in cols) + " |",
           "|---" * (5 + len(cols)) + "|"]
    for r in data:
        vals = [fmt.format(scale * float(r[key])) if r.get(key) not in (None, "") else "–" for key, _, scale, fmt in cols]
        device = "CPU" if r["device"] == "cpu" else (r.get("device_name") or r["device"]).replace("NVIDIA ", "")
        out.append(f"| {across(case, float(r['dx']))} | {device}, {r.get('date', '')} | {int(r['particles']):,} | {int(r['steps']):,} | "
                   f"{float(r['wall_s']):.1f} s | " + " | ".join(vals) + " |")
    return out


def model_rows(path: Path) -> list[str]:
    """The dam break modelled two ways (benchmarks/free_surface.py's models.csv)."""
    with open(path, newline="") as f:
        data = list(csv.DictReader(f))
    out = ["| model | L/dx | device, date | " + " | ".join(h for _, h, _ in MODEL_COLUMNS) + " |", "|---" * (3 + len(MODEL_COLUMNS)) + "|"]
    for r in sorted(data, key=lambda r: (int(r["L_dx"]), r["device"], r["model"])):
        device = "CPU" if r["device"] == "cpu" else (r.get("device_name") or r["device"]).replace("NVIDIA ", "")
        vals = [fmt.format(float(r[k]) * (PCT if k.startswith("err") else 1.0)) for k, _, fmt in MODEL_COLUMNS]
        out.append(f"| {r['model']} | {r['L_dx']} | {device}, {r['date']} | " + " | ".join(vals) + " |")
    return out


def main(argv: list[str]) -> int:
    paths = [Path(a) for a in argv] or sorted((ROOT / "docs" / "data").glob("*/*.csv"))
    for p in paths:
        if p.name not in ("sweep.csv", "models.csv"):
            continue
        print(f"### {p.parent.name}\n")
        print("\n".join(rows(p) if p.name == "sweep.csv" else model_rows(p)) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
