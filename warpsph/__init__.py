"""warpsph: 2D incompressible multiphase SPH (projection method) with Warp kernels on CPU and CUDA."""

__version__ = "0.1.0"

from .config import Case, CaseError  # noqa: E402
from .simulation import Simulation, SimulationError, load_case  # noqa: E402

__all__ = ["Case", "CaseError", "Simulation", "SimulationError", "load_case", "__version__"]
