"""warpsph: 2D incompressible multiphase SPH (projection method) with Warp kernels on CPU and CUDA."""

__version__ = "0.1.0"

import os as _os

import warp as _wp

if not _os.environ.get("WARPSPH_WARP_VERBOSE"):
    _wp.config.log_level = _wp.LOG_WARNING  # Warp's banner and per-module compile lines; WARPSPH_WARP_VERBOSE=1 shows them

from .config import Case, CaseError  # noqa: E402
from .simulation import Simulation, SimulationError, load_case  # noqa: E402

__all__ = ["Case", "CaseError", "Simulation", "SimulationError", "load_case", "__version__"]
