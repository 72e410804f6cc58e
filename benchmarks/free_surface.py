"""The dam break modelled two ways at the same dx, measured side by side on one device: water alone under a free surface
(cases/dam_break.toml) and water + air (cases/dam_break_air.toml), both to T = 3 (the impact on the far wall, where the
air model's run ends). Each is a one-point ``warpsph sweep`` (its wall time, fluid particles, steps and the front's
errors against Koshizuka & Oka's MPS run and experiment at T = 1, 2, 3: warpsph.reference.scores.dam_break_scores).

    python benchmarks/free_surface.py                       # L/dx = 25 on the CPU (about 15 minutes on one core)
    python benchmarks/free_surface.py --device cuda --dx 0.00292

writes docs/data/dam_break_models/models.csv (one row per model and resolution and device, replaced when re-measured),
fronts.csv (the fronts z/L against T the figure draws) and docs/img/dam_break/models.png: the fronts over the data, and
the error against the experiment against wall time (the speed-accuracy chart of "model no more than a scene needs").
"""

from __future__ import annotations

import argparse
import csv
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from warpsph.output.read import read_metrics  # noqa: E402

L, G = 0.146, 9.81
T3 = 3.0 * np.sqrt(L / (2.0 * G))  # t at T = 3 [s], 0.2587941
MODELS = {"water alone": "cases/dam_break.toml", "water + air": "cases/dam_break_air.toml"}
KEYS = ("model", "L_dx", "dx", "device", "device_name", "date", "particles", "steps", "wall_s", "front_T1", "front_T2",
        "front_T3", "err_front_T1", "err_front_T2", "err_front_T3", "err_exp_T1", "err_exp_T2", "err_exp_T3")


def run_model(name: str, case: str, dx: float, device: str, work: Path) -> tuple[dict, dict]:
    """One model's point: (its sweep.csv row with the model's name, its metrics series)."""
    out = work / name.replace(" ", "").replace("+", "_")
    cmd = [sys.executable, "-m", "warpsph", "sweep", case, "--out", str(out), "--grid", f"dx={dx:g}", "--set",
           f"t_end={np.ceil(T3 * 1e7) / 1e7:.7f}", "--device", device, "--workers", "1"]
    subprocess.run(cmd, cwd=ROOT, check=True)
    with open(out / "sweep.csv") as f:
        row = [r for r in csv.DictReader(f) if r["status"] == "ok"][-1]
    point = next(p for p in out.iterdir() if p.is_dir() and (p / "metrics.csv").is_file())
    return row | {"model": name, "L_dx": f"{L / dx:.0f}"}, read_metrics(point)


def merge(path: Path, rows: list[dict], key=("model", "L_dx", "device")) -> list[dict]:
    """The CSV's rows with those of the same model, resolution and device replaced by the new ones."""
    old = list(csv.DictReader(open(path))) if path.is_file() else []
    new_keys = {tuple(r[k] for k in key) for r in rows}
    kept = [r for r in old if tuple(r[k] for k in key) not in new_keys]
    out = kept + [{k: r.get(k, "") for k in KEYS} for r in rows]
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, KEYS)
        w.writeheader()
        w.writerows(out)
    return out


def figure(rows: list[dict], fronts: list[dict], out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from warpsph.post.plot import DATA_LABELS
    from warpsph.reference.tables import dam_break_front

    fig, (a, b) = plt.subplots(1, 2, figsize=(11.5, 4.3), constrained_layout=True)
    for src, d in dam_break_front().items():
        label, style = DATA_LABELS.get(src, (src, "x"))
        keep = d["T"] <= 3.3
        if style == "-":
            a.plot(d["T"][keep], d["z"][keep], "k--", lw=1.2, label=label)
        else:
            a.plot(d["T"][keep], d["z"][keep], style, mfc="none", color="0.35", ms=5, label=label)
    for k, (model, ldx, dev) in enumerate(sorted({(r["model"], r["L_dx"], r["device"]) for r in fronts})):
        sel = [r for r in fronts if (r["model"], r["L_dx"], r["device"]) == (model, ldx, dev)]
        a.plot([float(r["T"]) for r in sel], [float(r["z"]) for r in sel], "-", color=f"C{k}", lw=1.6,
               label=f"warpsph, {model}, L/dx = {ldx} ({dev})")
    a.set_xlabel("T = t √(2g/L)")
    a.set_ylabel("front z / L")
    a.grid(alpha=0.3)
    a.legend(fontsize=7)
    a.set_title("the front against the data")
    for k, (model, dev) in enumerate(sorted({(r["model"], r["device"]) for r in rows})):
        sel = sorted((r for r in rows if (r["model"], r["device"]) == (model, dev)), key=lambda r: float(r["wall_s"]))
        for tq, marker in (("T2", "o"), ("T1", "s")):
            b.loglog([float(r["wall_s"]) for r in sel], [abs(float(r[f"err_exp_{tq}"])) for r in sel], marker + "-",
                     color=f"C{k}", label=f"{model} ({dev}), front at T = {tq[1]}")
        for r in sel:
            b.annotate(f"{int(r['particles']):,} particles", (float(r["wall_s"]), abs(float(r["err_exp_T2"]))),
                       fontsize=7, xytext=(4, 4 + 8 * (dev != "cpu")), textcoords="offset points")
    b.set_xlabel("wall time to T = 3 [s]")
    b.set_ylabel("|front - K&O experiment| / experiment")
    b.grid(alpha=0.3, which="both")
    b.legend(fontsize=7)
    b.set_title(f"speed against accuracy (L/dx = {rows[0]['L_dx']})")
    fig.suptitle("dam break (Koshizuka & Oka 1996): water alone under a free surface, and water + air")
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=130)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dx", type=float, default=0.00584, help="particle spacing [m] (L/dx = 25)")
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--work", type=Path, default=ROOT / "out" / "dam_break_models", help="the sweeps' folders")
    ap.add_argument("--data", type=Path, default=ROOT / "docs" / "data" / "dam_break_models")
    ap.add_argument("--figure", type=Path, default=ROOT / "docs" / "img" / "dam_break" / "models.png")
    args = ap.parse_args(argv)
    rows, fronts = [], []
    for name, case in MODELS.items():
        row, m = run_model(name, case, args.dx, args.device, args.work)
        rows.append(row)
        T = m["t"] * np.sqrt(2.0 * G / L)
        fronts += [{"model": name, "L_dx": row["L_dx"], "device": row["device"], "T": f"{t:.4f}", "z": f"{z:.4f}"}
                   for t, z in zip(T, m["front_x"] / L)]
    all_rows = merge(args.data / "models.csv", rows)
    old = list(csv.DictReader(open(args.data / "fronts.csv"))) if (args.data / "fronts.csv").is_file() else []
    done = {(r["model"], r["L_dx"], r["device"]) for r in fronts}
    fronts = [r for r in old if (r["model"], r["L_dx"], r["device"]) not in done] + fronts
    with open(args.data / "fronts.csv", "w", newline="") as f:
        w = csv.DictWriter(f, ("model", "L_dx", "device", "T", "z"))
        w.writeheader()
        w.writerows(fronts)
    figure(all_rows, fronts, args.figure)
    for r in rows:
        print(f"{r['model']:12s} L/dx {r['L_dx']}: {int(r['particles']):6d} particles, {r['steps']} steps, {float(r['wall_s']):.1f} s; "
              f"front vs MPS {float(r['err_front_T1']):+.2%} {float(r['err_front_T2']):+.2%}, vs experiment "
              f"{float(r['err_exp_T1']):+.2%} {float(r['err_exp_T2']):+.2%}")
    water, air = rows
    print(f"water alone is {float(air['wall_s']) / float(water['wall_s']):.1f}x faster than water + air")
    return 0


if __name__ == "__main__":
    sys.exit(main())
