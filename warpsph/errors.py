"""Every error warpsph raises on purpose. Each message is one line: the key, file or place, and the reason.

The command line turns them into exit statuses (docs: README "Exit status"): CaseError, OutputError, PlotError,
RenderError and SweepError are bad input (2); SimulationError is a run that cannot go on (3).
"""


class CaseError(ValueError):
    """A case file or override is invalid; the message names the dotted key and the reason."""


class SimulationError(RuntimeError):
    """The run cannot go on (a blow-up, a solver failure, a time-step collapse); names the step, time, quantity and place."""


class PPEError(RuntimeError):
    """The pressure Poisson equation cannot be solved at all (not merely slowly); the run stops on it."""


class OutputError(RuntimeError):
    """The run folder cannot be used as asked (not empty, nothing to resume, a resume that changes the scene)."""


class PlotError(RuntimeError):
    """A run or sweep folder cannot be plotted."""


class RenderError(RuntimeError):
    """A run folder cannot be rendered."""


class SweepError(RuntimeError):
    """Bad sweep input."""
