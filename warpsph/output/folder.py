"""The run folder: resolved.toml, metrics.csv, frames/*.vtp + run.pvd, checkpoints/, final.npz, run.log.

Every file is written atomically (temporary file, then rename), so a killed run leaves the last
good frame, metrics and checkpoint intact.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import logging
import os
import platform
from datetime import datetime, timezone
import subprocess
import time
import zipfile
import tomllib
from pathlib import Path

import numpy as np
import tomli_w

from ..case.load import case_from_dict, case_to_dict, retired_values
from ..case.schema import Case
from ..errors import CaseError, OutputError
from ..version import __version__
from .files import atomic_save_npz, atomic_write_text
from .vtk import have_pyvista, read_pvd, write_frame, write_pvd

log = logging.getLogger("warpsph")


def git_commit() -> str | None:
    here = Path(__file__).resolve().parent
    try:
        out = subprocess.run(["git", "-C", str(here), "rev-parse", "HEAD"], capture_output=True, text=True, timeout=5)
    except (OSError, subprocess.TimeoutExpired):
        return None
    return out.stdout.strip() or None if out.returncode == 0 else None


def git_dirty(here: Path | None = None) -> bool:
    """True when tracked files of the checkout (of this package, or of `here`) differ from its commit."""
    here = here or Path(__file__).resolve().parent
    try:
        out = subprocess.run(["git", "-C", str(here), "status", "--porcelain", "--untracked-files=no"], capture_output=True,
                             text=True, timeout=10)
    except (OSError, subprocess.TimeoutExpired):
        return False
    return out.returncode == 0 and bool(out.stdout.strip())


def provenance(device: str) -> dict:
    import pyamg
    import warp as wp

    info = {
        "warpsph": __version__,
        "warp": wp.__version__,
        "pyamg": pyamg.__version__,
        "numpy": np.__version__,
        "python": platform.python_version(),
        "device": device,
        "host": platform.node(),
        "started": datetime.now(timezone.utc).isoformat(timespec="seconds"),
    }
    commit = git_commit()
    if commit:
        info["git_commit"] = commit
        if git_dirty():
            info["git_dirty"] = True  # uncommitted changes to tracked files: the code that ran is not git_commit's
    if device.startswith("cuda"):
        try:
            info["device_name"] = wp.get_device(device).name
        except Exception:
            pass
    return info


def resolved_toml(case: Case, device: str) -> str:
    d = case_to_dict(case)
    d["provenance"] = provenance(device)
    header = "# Every value this run used (defaults included). Load it back with: warpsph run resolved.toml\n"
    return header + tomli_w.dumps(d)


def _scene(case: Case) -> dict:
    """What a run computes, as {dotted key: value} (None included, so nu given or not is seen): every field of the case,
    the walls as Case.wall gives them on the four sides (a default wall listed or not is the same wall), and each phase's
    viscosity as the run uses it (``mu`` or ``nu * rho0``)."""
    d = dataclasses.asdict(case)
    d.pop("source", None)
    d["walls"] = {side: (dataclasses.asdict(w) if (w := case.wall(side)) is not None else None)
                  for side in ("bottom", "top", "left", "right")}
    d["phase_mu"] = [case.phase_mu(ph) for ph in case.phases]
    d["phase"] = d.pop("phases")
    return _flat(d)


def _flat(d: dict, prefix: str = "") -> dict:
    """{dotted key: value}; tables in lists by position (phase[k].key)."""
    out = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict) and v:
            out.update(_flat(v, key + "."))
        elif isinstance(v, (list, tuple)) and v and all(isinstance(x, dict) for x in v):
            for i, x in enumerate(v):
                out.update(_flat(x, f"{key}[{i}]."))
        else:
            out[key] = v
    return out


def _resume_may_change(key: str) -> bool:
    """Keys a resume may change: they decide when the run stops, what it writes and measures and how the PPE is solved, not
    what it solves."""
    return key in ("name", "t_end", "solver.dt_min", "metrics", "metrics_phase") or key.startswith(("output.", "solver.ppe_"))


_ABSENT = object()


def _show(v) -> str:
    """A value as the case file writes it (lists, not tuples; "unset" for None)."""
    if v is None:
        return "unset"
    return repr(list(v) if isinstance(v, tuple) else v)


def output_time(t: float) -> float:
    """The time written for an output (metrics.csv's t, the frames' times in run.pvd): the simulation's time to 12
    significant digits, so an output landed on k * every reads 0.6, not 0.6000000000000001 (the run's own clock, its
    checkpoints and final.npz keep the unrounded value)."""
    return float(f"{t:.12g}")


class RunWriter:
    def __init__(self, out: str | Path, case: Case, device: str, resume: bool = False, overwrite: bool = False,
                 vtk: bool | None = None, log_file: bool = True):
        self.out = Path(out)
        self.case = case
        self.device = device
        self.resume = resume
        self.overwrite = overwrite
        self.vtk = case.output.vtk if vtk is None else vtk
        self.rows: list[dict] = []
        self.frames: list[tuple[float, str]] = []
        self.last_checkpoint_t = -np.inf
        self._handler = None
        self._log_file = log_file
        self._level_before = None

    # ------------------------------------------------------------------------------------------------
    def check_folder(self) -> None:
        """Refuse a non-empty folder unless resuming or overwriting (nothing is written here)."""
        if self.out.exists() and not self.out.is_dir():
            raise OutputError(f"--out {self.out}: exists and is not a folder")
        if self.resume and self.overwrite:
            raise OutputError("--resume and --overwrite: give one (an overwrite would delete the checkpoint to resume from)")
        if self.resume:
            if not self.latest_checkpoint():
                raise OutputError(f"--resume: no checkpoint in {self.out / 'checkpoints'}")
            self._check_same_start()
            return
        if self.out.is_dir() and any(self.out.iterdir()) and not self.overwrite:
            raise OutputError(f"--out {self.out}: folder is not empty; pass --resume to continue or --overwrite to replace")

    def _check_same_start(self) -> None:
        """A resume restores the checkpoint's particles and rewrites resolved.toml, so a changed scene or scheme would be
        recorded as if the whole run had used it: refuse any change but the end time, the outputs, the metrics, how the PPE
        is solved (``solver.ppe_*``) and the step guard ``solver.dt_min``, naming the key; refuse the run of a scheme
        variant this version retired. The old file is read as a case (keys it lacks, written before they existed, take
        today's defaults, as its run did then where the default has not changed)."""
        old_file = self.out / "resolved.toml"
        if not old_file.is_file():
            return
        try:
            data = tomllib.loads(old_file.read_text())
            retired = retired_values(data)
            if retired:
                key, value = retired[0]
                raise OutputError(f"--resume: the run used {key} = {_show(value)} (resolved.toml), a scheme variant this "
                                  "version retired (CHANGELOG.md); finish it with the version that started it")
            old_case = case_from_dict(data, source=str(old_file))
        except (tomllib.TOMLDecodeError, UnicodeDecodeError, CaseError) as err:
            log.warning("--resume: the run's resolved.toml cannot be read as a case by this version (%s); the resumed "
                        "case is not checked against it", str(err).splitlines()[0])
            return
        old, new = _scene(old_case), _scene(self.case)
        for key in sorted(set(old) | set(new)):
            if _resume_may_change(key):
                continue
            a, b = old.get(key, _ABSENT), new.get(key, _ABSENT)
            if a is _ABSENT or b is _ABSENT:
                table = key.rpartition(".")[0] or key
                where = "the run has no" if a is _ABSENT else "this case has no"
                raise OutputError(f"--resume: {where} {table} (resolved.toml); a resumed run cannot change its scene or scheme")
            if a != b:
                raise OutputError(f"--resume: {key} = {_show(b)} differs from the run's {_show(a)} (resolved.toml); a "
                                  "resumed run cannot change its scene or scheme (only t_end, output.*, metrics, metrics_phase, "
                                  "solver.ppe_*, solver.dt_min)")

    def start(self, sim) -> None:
        self.check_folder()
        if self.overwrite and self.out.is_dir():
            for sub in ("frames", "checkpoints", "png", "plots"):
                d = self.out / sub
                if d.is_dir():
                    for f in d.iterdir():
                        if f.is_file():
                            f.unlink()
            for name in ("metrics.csv", "final.npz", "run.pvd", "run.log", "resolved.toml"):
                (self.out / name).unlink(missing_ok=True)
        self.out.mkdir(parents=True, exist_ok=True)
        (self.out / "checkpoints").mkdir(exist_ok=True)
        if self.vtk and not have_pyvista():
            log.warning("pyvista is not importable: no VTK frames will be written")
            self.vtk = False
        if self.vtk:
            (self.out / "frames").mkdir(exist_ok=True)
        if self._log_file:
            self._handler_since = time.time()  # records from here on reach run.log directly (replay skips them)
            self._handler = logging.FileHandler(self.out / "run.log", mode="a" if self.resume else "w")
            self._handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(message)s"))
            lg = logging.getLogger("warpsph")
            lg.addHandler(self._handler)
            if lg.getEffectiveLevel() > logging.INFO and not logging.getLogger().handlers:
                # a caller of the Python API that set up no logging: run.log still gets the run's info lines, as with the
                # command line (the console keeps logging's last-resort handler, warnings only)
                self._level_before = lg.level
                lg.setLevel(logging.INFO)
        if self.resume:  # restored (and checked) before resolved.toml is rewritten, so a refused resume changes nothing
            self._restore(sim)
        atomic_write_text(self.out / "resolved.toml", resolved_toml(self.case, self.device))

    def replay(self, records) -> None:
        """Write log records said before run.log existed (the case's and the set-up's warnings) into it."""
        if self._handler is not None:
            for rec in records:
                if rec.created < self._handler_since:
                    self._handler.handle(rec)

    def close(self) -> None:
        if self._handler is not None:
            lg = logging.getLogger("warpsph")
            lg.removeHandler(self._handler)
            if self._level_before is not None:
                lg.setLevel(self._level_before)
                self._level_before = None
            self._handler.close()
            self._handler = None

    # ------------------------------------------------------------------------------------------------
    def output(self, sim) -> dict:
        """One output: a metrics row, a frame (with VTK on), a checkpoint when due. Returns the frame fields (made once,
        at the current positions) for the checks that follow it."""
        f = sim.frame_fields()
        t = output_time(sim.t)
        row = {"t": t, "step": sim.steps}
        row.update(sim.metrics(f))
        self.rows.append(row)
        self._write_metrics()
        if self.vtk:
            k = len(self.frames)
            name = f"frames/frame_{k:05d}.vtp"
            write_frame(self.out / name, f)
            self.frames.append((t, name))
            write_pvd(self.out / "run.pvd", self.frames)
        every = self.case.output.checkpoint_every
        if every is None or sim.t >= self.last_checkpoint_t + every - 1e-12 or sim.t >= self.case.t_end - 1e-12:
            self.checkpoint(sim)
        log.info("output t = %.6g s (step %d): %s", sim.t, sim.steps,
                 ", ".join(f"{k} = {v:.6g}" for k, v in row.items() if k not in ("t", "step")))
        return f

    def _write_metrics(self) -> None:
        keys: list[str] = []
        for r in self.rows:
            for k in r:
                if k not in keys:
                    keys.append(k)
        buf = io.StringIO()
        w = csv.DictWriter(buf, fieldnames=keys, lineterminator="\n")
        w.writeheader()
        for r in self.rows:
            w.writerow({k: (repr(v) if isinstance(v, float) else v) for k, v in r.items()})
        atomic_write_text(self.out / "metrics.csv", buf.getvalue())

    def checkpoint(self, sim) -> None:
        path = self.out / "checkpoints" / f"ckpt_{sim.steps:09d}.npz"
        atomic_save_npz(path, **sim.checkpoint_arrays(), n_frames=len(self.frames), n_rows=len(self.rows))
        self.last_checkpoint_t = sim.t
        sim.after_checkpoint()  # the resumed run starts from what the checkpoint holds: the same numbers follow
        old = sorted((self.out / "checkpoints").glob("ckpt_*.npz"))[:-2]
        for f in old:
            f.unlink()

    def latest_checkpoint(self) -> Path | None:
        d = self.out / "checkpoints"
        if not d.is_dir():
            return None
        files = sorted(d.glob("ckpt_*.npz"))
        return files[-1] if files else None

    def _restore(self, sim) -> None:
        """Restore the newest readable checkpoint (an unreadable one, a damaged file, is skipped with a warning for the one
        kept before it; checkpoints are written atomically). Refused, naming the reason: a checkpoint of another scene (particle count),
        or a t_end before the checkpoint's time."""
        files = sorted((self.out / "checkpoints").glob("ckpt_*.npz"))[::-1]
        data = path = None
        for path in files:
            try:
                with np.load(path) as z:
                    data = {k: z[k] for k in z.files}
                missing = [k for k in ("t", "x", "fluid_count", "n_rows", "n_frames") if k not in data]
                if missing:
                    raise KeyError(f"no {missing[0]!r}: not a checkpoint")
                break
            except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as err:
                log.warning("--resume: %s cannot be read (%s); trying the one before it", path.name, err)
                data = None
        if data is None:
            raise OutputError(f"--resume: no readable checkpoint in {self.out / 'checkpoints'}")
        t_ckpt = float(data["t"])
        if self.case.t_end < t_ckpt - 1e-12:
            raise OutputError(f"--resume: t_end = {self.case.t_end:g} s is before the checkpoint's t = {t_ckpt:g} s ({path.name}); "
                              "give a later t_end")
        try:
            sim.restore_checkpoint(data)
        except (ValueError, KeyError) as err:
            raise OutputError(f"--resume: {path.name}: {err}") from None
        n_rows, n_frames = int(data["n_rows"]), int(data["n_frames"])
        if (self.out / "metrics.csv").exists():
            with open(self.out / "metrics.csv") as f:
                rows = list(csv.DictReader(f))
            self.rows = [{k: _num(v) for k, v in r.items()} for r in rows[:n_rows]]
        if (self.out / "run.pvd").exists():
            self.frames = read_pvd(self.out / "run.pvd")[:n_frames]
        self.last_checkpoint_t = sim.t
        log.info("resumed from %s at t = %.6g s, step %d", path.name, sim.t, sim.steps)

    def finish(self, sim) -> None:
        f = sim.fields()
        atomic_save_npz(self.out / "final.npz", **f, t=np.float64(sim.t), steps=np.int64(sim.steps))


def _num(v: str):
    try:
        iv = int(v)
        return iv
    except ValueError:
        pass
    try:
        return float(v)
    except ValueError:
        return v
