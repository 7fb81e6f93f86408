"""diskxval: the shared contract of the reduced and FE models.

``Case`` (what the drive is), ``Modes`` (what a model returns) and the exact
reference solutions both models are checked against.  ``reduced`` and ``fem``
import this package and never each other; ``compare`` imports all three.
"""
from .case import Case, load_case, embedded_cases, SYSTEMS
from .errors import CaseError, NumericalError
from .modes import Modes, ModeLabel, make_modes, make_modes_many, PARTS

__all__ = ["Case", "CaseError", "NumericalError", "load_case", "embedded_cases", "SYSTEMS", "Modes", "ModeLabel",
           "make_modes", "make_modes_many", "PARTS"]
__version__ = "0.1.0"
