"""A run's frames read back for pictures and plots: the particles of one output (``Frame``) and what the pictures need to
know of the scene (``Scene``, from the run's resolved.toml or a case)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import RenderError
from ..output.vtk import read_pvd
from ..reference.scenes import scene_reference


@dataclass
class Frame:
    """The particles of one output, fluid first, walls after (tag != 0)."""

    t: float  # [s]
    x: np.ndarray  # (N, 2) [m]
    v: np.ndarray  # (N, 2) [m/s]
    p: np.ndarray  # [Pa]
    rho: np.ndarray  # [kg/m^3]
    phase: np.ndarray  # row of the phase table (walls: -1)
    tag: np.ndarray  # 0 fluid, 1 no-slip wall, 2 free-slip wall

    @property
    def fluid(self) -> np.ndarray:
        return self.tag == 0

    @staticmethod
    def from_fields(f: dict, t: float) -> "Frame":
        """From a frame's or final.npz's arrays (Simulation.fields(), frame_fields())."""
        return Frame(float(t), np.asarray(f["x"])[:, :2], np.asarray(f["v"])[:, :2], np.asarray(f["p"]), np.asarray(f["rho"]),
                     np.asarray(f["phase"]), np.asarray(f["tag"]))


@dataclass
class Scene:
    """What the pictures need of a case (read from its resolved.toml, or case_to_dict of a Case)."""

    name: str
    phase_names: list[str]
    rho0: list[float]
    lower: tuple[float, float]
    upper: tuple[float, float]
    dx: float
    h: float
    reference: str | None  # scene_reference: "hysing1", "hysing2", "rayleigh_taylor" or None
    periodic: tuple[bool, bool] = (False, False)
    free_surface: bool = False  # no phase fills "remaining": the rest of the box is empty

    @staticmethod
    def from_resolved(resolved: dict) -> "Scene":
        phases = resolved.get("phase") or [{"name": "fluid", "rho0": 1.0}]
        dom = resolved.get("domain", {})
        dx = float(resolved.get("dx", 0.02))
        h = dx * float((resolved.get("solver") or {}).get("h_factor", 1.0))
        return Scene(str(resolved.get("name", "case")), [str(ph.get("name", "fluid")) for ph in phases],
                     [float(ph.get("rho0", 1.0)) for ph in phases], tuple(dom.get("lower", (0.0, 0.0))),
                     tuple(dom.get("upper", (1.0, 1.0))), dx, h, scene_reference(resolved),
                     tuple(bool(p) for p in dom.get("periodic", (False, False))),
                     not any(ph.get("fill", "remaining") == "remaining" for ph in phases))

    def with_images(self, x: np.ndarray, *values: np.ndarray, reach: float) -> tuple[np.ndarray, ...]:
        """The points x (and their values) with the periodic images of those within reach of a periodic side, so that a
        kernel average near the seam sees its neighbours across it."""
        for axis in (0, 1):
            if not self.periodic[axis]:
                continue
            length = self.upper[axis] - self.lower[axis]
            near_lo = x[:, axis] < self.lower[axis] + reach
            near_hi = x[:, axis] > self.upper[axis] - reach
            shift = np.zeros(2)
            shift[axis] = length
            x = np.concatenate([x, x[near_lo] + shift, x[near_hi] - shift])
            values = tuple(np.concatenate([v, v[near_lo], v[near_hi]]) for v in values)
        return (x, *values)


def run_frames(run_dir: Path) -> list[tuple[float, Path]]:
    """(t, path of the .vtp) of every frame a run folder lists in its run.pvd."""
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise RenderError(f"{run_dir}: no such run folder")
    pvd = run_dir / "run.pvd"
    if not pvd.is_file():
        raise RenderError(f"{run_dir}: no run.pvd (was the run made with --no-vtk?)")
    items = read_pvd(pvd)
    if not items:
        raise RenderError(f"{pvd}: lists no frames")
    return [(t, run_dir / name) for t, name in items]


def read_frame(path: Path, t: float) -> Frame:
    """One .vtp frame (pyvista)."""
    try:
        import pyvista as pv
    except Exception as e:  # pragma: no cover - depends on the machine
        raise RenderError(f"pyvista is not available ({e}); install warpsph with its dependencies") from None
    mesh = pv.read(str(path))
    d = mesh.point_data
    return Frame(float(t), np.asarray(mesh.points)[:, :2], np.asarray(d["v"])[:, :2], np.asarray(d["p"]), np.asarray(d["rho"]),
                 np.asarray(d["phase"]), np.asarray(d["tag"]))


def last_frame(run_dir: Path) -> Frame | None:
    """The run's last state: its last VTK frame, else its final.npz; None when it has neither."""
    run_dir = Path(run_dir)
    if (run_dir / "run.pvd").is_file():
        t, path = run_frames(run_dir)[-1]
        return read_frame(path, t)
    f = run_dir / "final.npz"
    if f.is_file():
        with np.load(f) as d:
            return Frame.from_fields({k: d[k] for k in ("x", "v", "p", "rho", "phase", "tag")}, float(d["t"]))
    return None
