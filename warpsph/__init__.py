"""warpsph: 2D incompressible multiphase SPH (projection method) with Warp kernels on CPU and CUDA."""

import os as _os

import warp as _wp

from .version import __version__

if not _os.environ.get("WARPSPH_WARP_VERBOSE"):
    _wp.config.log_level = _wp.LOG_WARNING  # Warp's banner and per-module compile lines; WARPSPH_WARP_VERBOSE=1 shows them

from .case.schema import Case  # noqa: E402
from .errors import CaseError, SimulationError  # noqa: E402
from .simulation import Simulation, load_case  # noqa: E402

__all__ = ["Case", "CaseError", "Simulation", "SimulationError", "load_case", "__version__"]
