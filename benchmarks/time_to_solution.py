"""Where a whole run's time goes: ``warpsph run`` under cProfile, summarised by what the time-to-solution work needs
(the step's kernels, the PPE hierarchy's rebuilds, host reads of device arrays, kernel launches from Python, outputs and
metrics, the start-up before the first step).

Usage: python benchmarks/time_to_solution.py CASE [--device cuda] [--set key=value ...] [--csv F] [--label NAME]
                                              [--patch warpsph.module.NAME=value ...]
The run goes to a temporary folder (no VTK); a second run without the profiler gives the wall time a user sees.
``--patch`` sets a module constant for a trial of the scheme's fixed choices (the PPE's rebuild rule, say) without a
case key: python benchmarks/time_to_solution.py cases/bubble_hysing_tc1.toml --patch warpsph.ppe.system.REBUILD_EVERY=400
"""

from __future__ import annotations

import argparse
import ast
import cProfile
import importlib
import csv
import pstats
import tempfile
import time
from pathlib import Path

from warpsph.cli import main as warpsph

# (label, file fragment, function name): cumulative time of these functions in the profile
PARTS = [
    ("step", "scheme.py", "step"),
    ("ppe_solve", "ppe/device.py", "solve"),
    ("ppe_rebuild", "ppe/device.py", "_build"),
    ("ppe_solve_host", "ppe/host.py", "solve"),
    ("ppe_rebuild_host", "ppe/host.py", "_build"),
    ("time_loop", "simulation.py", "run"),
    ("graph_capture", "warpsph/replay.py", "capture"),
    ("choose_dt_and_checks", "sph/timestep.py", "read"),
    ("health_after_step", "health.py", "after_step"),
    ("metrics", "metrics.py", "evaluate"),
]


def _cum(stats: pstats.Stats, frag: str, name: str) -> tuple[float, int]:
    t, n = 0.0, 0
    for (file, _line, func), (cc, nc, _tt, ct, _callers) in stats.stats.items():
        if func == name and frag in file.replace("\\", "/"):
            t, n = t + ct, n + nc
    return t, n


def _calls(stats: pstats.Stats, name: str, frag: str = "/warp/") -> int:
    return sum(nc for (file, _l, func), (_cc, nc, *_r) in stats.stats.items() if func == name and frag in file)


def run_case(case: str, device: str, sets: list[str], out: Path) -> int:
    args = ["run", case, "--out", str(out), "--overwrite", "--device", device, "--no-vtk"]
    for s in sets:
        args += ["--set", s]
    return warpsph(args)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("case")
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--set", action="append", default=[], dest="sets")
    ap.add_argument("--csv", default=None, help="append one row to this CSV")
    ap.add_argument("--label", default="")
    ap.add_argument("--no-plain", action="store_true", help="skip the run without the profiler")
    ap.add_argument("--patch", action="append", default=[], help="module.NAME=value: a module constant for this run")
    a = ap.parse_args()
    for item in a.patch:
        target, value = item.split("=", 1)
        module, name = target.rsplit(".", 1)
        setattr(importlib.import_module(module), name, ast.literal_eval(value))
    with tempfile.TemporaryDirectory() as tmp:
        prof = cProfile.Profile()
        t0 = time.perf_counter()
        prof.enable()
        rc = run_case(a.case, a.device, a.sets, Path(tmp) / "run")
        prof.disable()
        wall_prof = time.perf_counter() - t0
        metrics = (Path(tmp) / "run" / "run.log").read_text().splitlines()
        steps = next((ln for ln in reversed(metrics) if "done:" in ln), "")
        plain = float("nan")
        if not a.no_plain:
            t0 = time.perf_counter()
            run_case(a.case, a.device, a.sets, Path(tmp) / "plain")
            plain = time.perf_counter() - t0
    st = pstats.Stats(prof)
    row = {"label": a.label, "case": Path(a.case).stem, "device": a.device, "sets": " ".join(a.sets + a.patch), "exit": rc,
           "wall_profiled_s": round(wall_prof, 2), "wall_plain_s": round(plain, 2)}
    for label, frag, name in PARTS:
        t, n = _cum(st, frag, name)
        row[f"{label}_s"], row[f"{label}_calls"] = round(t, 2), n
    row["kernel_launches"] = _calls(st, "launch")
    row["device_to_host_reads"] = _calls(st, "numpy")
    row["done"] = steps.split("done:", 1)[-1].strip()
    for k, v in row.items():
        print(f"{k:>24}: {v}")
    if a.csv:
        new = not Path(a.csv).exists()
        with open(a.csv, "a", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(row))
            if new:
                w.writeheader()
            w.writerow(row)


if __name__ == "__main__":
    main()
