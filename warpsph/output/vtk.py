"""VTK PolyData frames (.vtp) and a ParaView collection (.pvd), via pyvista.

pyvista/VTK are imported lazily: the GPU machine may not have them, and a run there still writes
metrics and npz files.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from .files import atomic_write_text, atomic_writer_path


def have_pyvista() -> bool:
    try:
        import pyvista  # noqa: F401
    except Exception:
        return False
    return True


def write_frame(path: Path, fields: dict[str, np.ndarray]) -> None:
    """Write particles (fluid and walls) with point data x, v, p, rho, phase, tag (+ colour)."""
    import pyvista as pv

    x = fields["x"]
    pts = np.zeros((len(x), 3))
    pts[:, :2] = x
    cloud = pv.PolyData(pts)
    for key, val in fields.items():
        if key == "x":
            continue
        arr = np.asarray(val)
        if arr.ndim == 2 and arr.shape[1] == 2:
            arr = np.column_stack([arr, np.zeros(len(arr))])
        cloud.point_data[key] = arr
    tmp = atomic_writer_path(path)
    cloud.save(str(tmp), binary=True)
    os.replace(tmp, path)


def write_pvd(path: Path, frames: list[tuple[float, str]]) -> None:
    root = ET.Element("VTKFile", type="Collection", version="0.1", byte_order="LittleEndian")
    coll = ET.SubElement(root, "Collection")
    for t, name in frames:
        ET.SubElement(coll, "DataSet", timestep=repr(float(t)), group="", part="0", file=name)
    ET.indent(root)
    atomic_write_text(path, ET.tostring(root, encoding="unicode") + "\n")


def read_pvd(path: Path) -> list[tuple[float, str]]:
    root = ET.parse(path).getroot()
    return [(float(d.get("timestep")), d.get("file")) for d in root.iter("DataSet")]
