"""Case files: the schema (schema.py), loading and overrides (load.py), checks (checks.py), the initial particles
(particles.py) and the expressions a case may give for its fields (expression.py)."""

from ..errors import CaseError
from .load import apply_overrides, case_from_dict, case_to_dict, load_case, parse_override, read_case_dict
from .schema import Case

__all__ = ["Case", "CaseError", "apply_overrides", "case_from_dict", "case_to_dict", "load_case", "parse_override",
           "read_case_dict"]
