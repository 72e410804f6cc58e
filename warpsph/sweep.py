"""Parameter sweeps and convergence studies: ``warpsph sweep CASE --out DIR --grid key=v1,v2 ...``.

Every point of the Cartesian product of the ``--grid`` values is an ordinary run (``warpsph run``
in its own process, so it is validated, resumable and writes the usual run folder) in
``DIR/<key>=<value>_...``. Points run on this machine several at once (``--workers``; by default one per
core for CPU points, and for CUDA points as many per GPU as share it well: ``local_workers``), or on the
Dask ``distributed`` cluster at ``--scheduler ADDRESS``. A finished point (its ``final.npz`` exists)
is skipped; a failed point is recorded with its error and does not stop the others, and the sweep then exits 3 naming
the failed points. A point whose sweep dies (killed) stops as after Ctrl-C and resumes in the next sweep
(``cli._exit_with_parent``). Points run off
the CPU get ``_device=<device>`` in their folder name, and rows already in ``DIR/sweep.csv`` for points
not in this invocation are kept: running the same grid with ``--device cpu`` and then ``--device cuda``
into one folder gives one table and one chart with both devices.
``DIR/sweep.csv`` gets one row per point with its parameters, device, particle count, steps, wall
time and the case's headline errors against its reference.
"""

from __future__ import annotations

import csv
import itertools
import logging
import math
import os
import queue
import re
import signal
import subprocess
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .case.load import case_from_dict, load_case, parse_override
from .errors import CaseError, SweepError
from .output.read import read_metrics, read_resolved
from .reference.scenes import dam_break_width, scene_reference, standing_wave_mode
from .reference.scores import dam_break_scores, decay_scores, drop_parameters, drop_scores, hysing_scores, wave_scores
from .reference.tables import layzer_tip

log = logging.getLogger("warpsph")


EXIT_WITH_PARENT = "WARPSPH_EXIT_WITH_PARENT"  # set for a point's `warpsph run`: it stops when its worker is gone (cli)


def _split_values(text: str) -> list[str]:
    """v1,v2,... split at the commas outside brackets and quotes, so a list value stays whole: gravity=[0,-1],[0,-2]."""
    parts, depth, quote, cur = [], 0, "", ""
    for ch in text:
        if quote:
            quote = "" if ch == quote else quote
        elif ch in "\"'":
            quote = ch
        elif ch in "[{":
            depth += 1
        elif ch in "]}":
            depth -= 1
        elif ch == "," and depth == 0:
            parts.append(cur)
            cur = ""
            continue
        cur += ch
    return parts + [cur]


def parse_grid(items: list[str], flag: str = "--grid", taken: tuple[str, ...] = ()) -> list[tuple[str, list]]:
    """KEY=v1,v2,... items as (key, values); a key given twice (or one of ``taken``, the --set keys), a value given twice
    (both would run one folder twice) or an unreadable item is a SweepError naming it."""
    grid = []
    for item in items:
        if "=" not in item:
            raise SweepError(f"{flag} {item}: expected key=v1,v2,...")
        key, _, vals = item.partition("=")
        key = key.strip()
        try:
            values = [parse_override(f"{key}={v.strip()}")[1] for v in _split_values(vals) if v.strip()]
        except CaseError as e:
            raise SweepError(f"{flag} {item}: {str(e).split(': ', 1)[-1]}") from None  # the reason, without parse_override's "--set K"
        if not values:
            raise SweepError(f"{flag} {item}: no values")
        if key in taken:
            raise SweepError(f"--set and --grid both give {key}")
        if key in [k for k, _ in grid]:
            raise SweepError(f"{flag} {item}: the key {key} is given twice")
        names = [point_name({key: v}) for v in values]
        if len(set(names)) < len(names):
            raise SweepError(f"{flag} {item}: a value is given twice")
        grid.append((key, values))
    return grid


def point_name(params: dict) -> str:
    def fmt(v):
        if isinstance(v, float):
            return f"{v:.6g}"
        return str(v)

    name = "_".join(f"{k}={fmt(v)}" for k, v in params.items())
    return re.sub(r"[^A-Za-z0-9_.=+-]", "-", name)


def point_folder(params: dict, device: str) -> str:
    """Folder of a point: its parameters, plus ``_device=cuda`` (etc.) for points run off the CPU, so
    one sweep folder can hold the same grid on several devices (the CPU-vs-GPU speed-accuracy chart)."""
    name = point_name(params)
    return name if device == "cpu" else point_name({**params, "device": device})


def run_point(case: str, params: dict, out: str, device: str) -> dict:
    """Run one point as `python -m warpsph run` (resuming a killed point); returns its record."""
    outp = Path(out)
    args = [sys.executable, "-m", "warpsph", "run", str(case), "--out", str(outp), "--device", device, "--quiet", "--no-vtk"]
    for k, v in params.items():
        args += ["--set", f"{k}={_toml(v)}"]
    if outp.is_dir() and any(outp.glob("checkpoints/ckpt_*.npz")):
        args.append("--resume")
    elif outp.is_dir() and any(outp.iterdir()):
        args.append("--overwrite")
    # the point stops (checkpoints kept) when the process that started it dies, e.g. when the sweep is killed
    # (cli._exit_with_parent), and after the sweep's Ctrl-C (stop_points); its own session keeps a terminal's Ctrl-C
    # from reaching it twice
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", **{EXIT_WITH_PARENT: "1"})
    t0 = time.perf_counter()
    with _RUNNING_LOCK:  # started and registered under the lock, so that stop_points sees every point that started
        if _STOPPING.is_set():
            return {"params": params, "out": str(outp), "device": device, "returncode": 130, "wall_s": 0.0,
                    "error": "not started: the sweep was interrupted"}
        proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
                                start_new_session=True)
        _RUNNING.add(proc)
    try:
        _, stderr = proc.communicate()
    finally:
        with _RUNNING_LOCK:
            _RUNNING.discard(proc)
    wall = time.perf_counter() - t0
    rec = {"params": params, "out": str(outp), "device": device, "returncode": proc.returncode, "wall_s": wall}
    if proc.returncode != 0:
        lines = [ln for ln in stderr.strip().splitlines() if "warning" not in ln.lower()]
        rec["error"] = lines[-1] if lines else f"exit {proc.returncode}"
    return rec


_RUNNING: set = set()  # the points' processes this process started that still run
_RUNNING_LOCK = threading.Lock()
_STOPPING = threading.Event()  # set by stop_points: no point starts after it


def stop_points() -> None:
    """After the sweep's Ctrl-C: no point starts any more, and each running point stops as a run does after Ctrl-C (its
    checkpoints kept: the next sweep resumes it)."""
    with _RUNNING_LOCK:
        _STOPPING.set()
        procs = list(_RUNNING)
    for proc in procs:
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)


def _toml(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v.replace('"', '\\"') + '"'
    return repr(v)


def headline_errors(run_dir: Path) -> dict[str, float]:
    """The case's headline errors against its reference, from its metrics.csv (signed; relative unless the name says)."""
    m = read_metrics(run_dir)
    res = read_resolved(run_dir)
    out: dict[str, float] = {}
    if "couette_linf" in m:
        out["couette_linf"] = float(m["couette_linf"][-1])
    if "velocity_linf" in m:  # a case with exact_velocity: the errors at t_end over the exact field's largest speed then
        u = float(m["exact_speed_max"][-1])
        if u > 0:
            out["velocity_linf_rel"] = float(m["velocity_linf"][-1]) / u
            out["velocity_l1_rel"] = float(m["velocity_l1"][-1]) / u
        if "kinetic_energy" in m and len(m["t"]) > 2:
            out["decay_err"] = decay_scores(m)["decay_err"]
    scene = scene_reference(res)
    if "y_c" in m and scene in ("hysing1", "hysing2"):
        s, scores = hysing_scores(m, int(scene[-1]), t_end=min(3.0, float(m["t"][-1])))
        out.update(scores)
        out.update(s)
    if "y_tip" in m and scene == "rayleigh_taylor":
        ref = layzer_tip()
        for tt in (1.0, 2.0, 3.0, 4.0, 5.0):
            if m["t"][-1] >= tt - 1e-9:
                out[f"y_tip_err_t{tt:g}"] = float(np.interp(tt, m["t"], m["y_tip"]) - np.interp(tt, ref["t"], ref["y_tip"]))
        out["y_tip_end"] = float(m["y_tip"][-1])
    if "p_bottom_err" in m:  # a tank at rest: the worst over the run (from the first step on: p is solved from it on)
        e = m["p_bottom_err"][m["t"] > 0.0]
        out["p_bottom_err"] = float(e[np.argmax(np.abs(e))]) if len(e) else float("nan")
        if "v_max" in m:
            out["v_max_run"] = float(np.max(m["v_max"]))
        if "surface_spread" in m:
            out["spread_max_dx"] = float(np.nanmax(m["surface_spread"])) / float(res["dx"])
    if "front_x" in m and scene == "dam_break":
        out.update(dam_break_scores(m["t"], m["front_x"], dam_break_width(res), -float(res["gravity"][1])))
    if "surface_left" in m and scene == "standing_wave" and len(m["t"]) > 5:
        k, depth = standing_wave_mode(res)
        ph = res["phase"][0]
        nu = ph["mu"] / ph["rho0"] if ph.get("mu") is not None else float(res.get("nu") or 0.0)
        scores = wave_scores(m["t"], m["surface_left"], m["surface_right"], -float(res["gravity"][1]), k, depth, nu)
        out.update({key: scores[key] for key in ("err_omega", "err_gamma", "omega_fit", "gamma_fit")})
    if "pressure_jump" in m:  # a drop at rest: the jump and the spurious currents over the second half of the run
        late = m["t"] >= 0.5 * m["t"][-1]
        out["err_jump"] = float(np.mean(m["pressure_jump"][late]) / np.mean(m["laplace_jump"][late]) - 1.0)
        if "v_max" in m:
            out["v_max_late"] = float(np.max(m["v_max"][late]))
    if "deformation" in m:
        res = {k: v for k, v in res.items() if k != "provenance"}
        try:
            params = drop_parameters(case_from_dict(res))
        except (ValueError, CaseError):
            params = None  # not a drop the theory describes
        if params is not None and len(m["t"]) > 5:
            scores = drop_scores(m["t"], m["deformation"], params)
            out.update({k: scores[k] for k in ("err_omega", "err_gamma", "omega_fit", "gamma_fit")})
    return out


def _final_info(run_dir: Path) -> dict:
    """The point's fluid particles and steps (final.npz), and the card and the day it ran on (resolved.toml)."""
    f = Path(run_dir) / "final.npz"
    if not f.is_file():
        return {}
    d = np.load(f)
    res = read_resolved(run_dir)
    prov = res.get("provenance", {})
    return {"case": res.get("name", ""), "particles": int((d["tag"] == 0).sum()), "steps": int(d["steps"]) if "steps" in d else -1,
            "device_name": prov.get("device_name", prov.get("device", "")), "date": str(prov.get("started", ""))[:10]}


# a GPU runs several points at once while they are small: a small 2D point is bound by its host's launches and reads,
# not by the card, so points share a card up to SHARE_PARTICLES particles in all (and one host core each). The card runs
# one process's kernels at a time, so what is gained is the interleaving of their host work: eight TC1 points at 1/40
# at once gave 1.8x the points per hour of one at a time on an H100 (benchmarks/RESULTS.md)
SHARE_PARTICLES = 400_000


def point_particles(case: str, params: dict) -> int:
    """About how many particles a point has (fluid and walls: its box over dx squared, three wall layers around)."""
    c = load_case(case, [f"{k}={_toml(v)}" for k, v in params.items()])
    (x0, y0), (x1, y1) = c.domain.lower, c.domain.upper
    pad = 0.0 if all(c.domain.periodic) else 6.0 * c.dx
    return max(1, round((x1 - x0 + pad) * (y1 - y0 + pad) / (c.dx * c.dx)))


def local_workers(case: str, points: list[dict], device: str, workers: int | None) -> int:
    """How many points run at once here: --workers, else one per core on the CPU, and on CUDA as many per GPU as fit in
    SHARE_PARTICLES (the largest point's count), at most the cores per GPU."""
    if workers:
        return workers
    cores = max(1, os.cpu_count() or 1)
    if not device.startswith("cuda"):
        return cores
    import warp as wp

    gpus = max(1, wp.get_cuda_device_count()) if device == "cuda" else 1
    largest = max((point_particles(case, p) for p in points), default=1)
    per_gpu = max(1, min(cores // gpus, SHARE_PARTICLES // largest))
    return gpus * per_gpu


def point_device(device: str, i: int) -> str:
    """The device of the i-th point: "cuda" spreads the points over the host's GPUs in turn (cuda:0, cuda:1, ...); any
    other name is used as given."""
    if device != "cuda":
        return device
    import warp as wp

    n = wp.get_cuda_device_count()
    return f"cuda:{i % n}" if n > 1 else device


@dataclass
class SweepResult:
    csv_path: Path  # sweep.csv
    failed: list[str]  # the folders of this invocation's points that did not finish, with their errors


def _points(case: str, grid_items: list[str], fixed_items: tuple[str, ...]) -> list[dict]:
    """The Cartesian product of the grid (the --set keys first, each a grid key of one value), every point checked as a
    case before anything runs."""
    fixed = parse_grid(list(fixed_items), "--set")
    for (key, values), item in zip(fixed, fixed_items):
        if len(values) > 1:
            raise SweepError(f"--set {item}: one value expected (a list is written [a, b]; several values are a --grid)")
    grid = fixed + parse_grid(grid_items, taken=tuple(k for k, _ in fixed))
    keys = [k for k, _ in grid]
    points = [dict(zip(keys, combo)) for combo in itertools.product(*[v for _, v in grid])]
    for p in points:
        try:
            load_case(case, [f"{k}={_toml(v)}" for k, v in p.items()])
        except CaseError as e:
            raise SweepError(f"point {point_name(p)}: {e}") from None
    return points


def _run_points(case: str, todo: list[tuple[dict, Path]], device: str, scheduler: str | None, workers: int | None) -> list[dict]:
    """Run the points here, several at once (local_workers), or on the Dask cluster at ``scheduler``; a point that fails
    is recorded and the others go on."""
    if scheduler:
        try:
            from dask.distributed import Client
        except ImportError:
            raise SweepError("--scheduler: needs dask (pip install 'warpsph[cluster]')") from None
        client = Client(scheduler)
        log.info("sweep: %d points on %s", len(todo), client)
        submit, done = (lambda i, p, d: client.submit(run_point, case, p, str(d), point_device(device, i), pure=False)), client.close
    else:
        n = min(len(todo), local_workers(case, [p for p, _ in todo], device, workers)) or 1
        log.info("sweep: %d points, %d at a time on %s", len(todo), n, device)
        pool = ThreadPoolExecutor(max_workers=n, thread_name_prefix="warpsph-point")  # each point is its own process
        slots = queue.Queue()  # the devices' free places: a point takes one (so "cuda" fills every GPU evenly)
        for i in range(n):
            slots.put(point_device(device, i))
        submit = lambda i, p, d: pool.submit(_run_in_slot, slots, case, p, str(d))  # noqa: E731
        done = pool.shutdown
    _STOPPING.clear()
    futs, records = [], []
    try:
        futs += [submit(i, p, d) for i, (p, d) in enumerate(todo)]
        for (p, d), fut in zip(todo, futs):
            try:
                records.append(fut.result())
            except Exception as e:  # a worker died: record it, go on
                records.append({"params": p, "out": str(d), "device": device, "returncode": -1, "wall_s": float("nan"),
                                "error": str(e)})
    except KeyboardInterrupt:  # no point starts after Ctrl-C, and the running ones stop
        for fut in futs:
            fut.cancel()
        stop_points()
        raise
    finally:
        done()
    return records


def _run_in_slot(slots: queue.Queue, case: str, params: dict, out: str) -> dict:
    """run_point on a device place taken from slots (and given back after)."""
    device = slots.get()
    try:
        return run_point(case, params, out, device)
    finally:
        slots.put(device)


def _row(rec: dict) -> dict:
    """A point's row of sweep.csv: its parameters, device, status, wall time, particles, steps and headline errors."""
    row = dict(rec["params"])
    d = Path(rec["out"])
    ok = rec["returncode"] == 0
    row.update({"point": d.name, "device": rec["device"], "status": "ok" if ok else "failed",
                "wall_s": _logged_wall(d) if ok else rec["wall_s"], "error": rec.get("error", "")})
    if ok:
        row.update(_final_info(d))
        try:
            row.update(headline_errors(d))
        except Exception as e:  # metrics without a reference
            row["error"] = f"no headline errors: {e}"
    return row


def _write_table(csv_path: Path, rows: list[dict]) -> None:
    """sweep.csv: these rows, and the rows of earlier sweeps into this folder (other grids or devices)."""
    done = {r["point"] for r in rows}
    if csv_path.is_file():
        with open(csv_path, newline="") as f:
            rows = rows + [r for r in csv.DictReader(f) if r.get("point") and r["point"] not in done]
    keys_all: list[str] = []
    for r in rows:
        keys_all += [k for k in r if k not in keys_all]
    tmp = csv_path.with_suffix(".csv.tmp")
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys_all, restval="")
        w.writeheader()
        w.writerows(rows)
    os.replace(tmp, csv_path)


def sweep(case: str, out: Path, grid_items: list[str], device: str = "cpu", scheduler: str | None = None,
          workers: int | None = None, fixed_items: tuple[str, ...] = ()) -> SweepResult:
    """Run every point of the grid not yet finished in ``out`` and write sweep.csv. fixed_items: KEY=VALUE
    (warpsph sweep --set), each a grid key of one value (it names the point folders and is a column of sweep.csv)."""
    points = _points(case, grid_items, fixed_items)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    todo, records = [], []
    for p in points:
        d = out / point_folder(p, device)
        if (d / "final.npz").is_file():
            log.info("sweep: %s is complete, skipped", d.name)
            records.append({"params": p, "out": str(d), "device": device, "returncode": 0, "wall_s": _logged_wall(d)})
        else:
            todo.append((p, d))
    if todo:
        records += _run_points(case, todo, device, scheduler, workers)
    rows = [_row(rec) for rec in records]
    _write_table(out / "sweep.csv", rows)
    failed = [f"{r['point']} ({r['error']})" for r in rows if r["status"] != "ok"]
    return SweepResult(out / "sweep.csv", failed)


def _logged_wall(run_dir: Path | None) -> float:
    """The simulation's own wall time from run.log's last 'done: ... in X s' line; for a resumed run, the total that line
    gives with the pieces before the resume (each piece's time up to the checkpoint the next one resumed from: work that a
    killed piece did after its last checkpoint was done again and is not counted twice)."""
    if run_dir is None or not (run_dir / "run.log").is_file():
        return float("nan")
    hits = re.findall(r"done: \d+ steps to t = \S+ s in ([\d.]+) s on \S+?(?: \(([\d.]+) s with the pieces before the resume\))?;",
                      (run_dir / "run.log").read_text())
    if not hits:
        return float("nan")
    piece, total = hits[-1]
    return float(total or piece)
