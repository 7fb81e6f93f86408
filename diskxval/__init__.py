"""diskxval: the shared contract of the reduced and FE models.

``Case`` (what the drive is), ``Modes`` (what a model returns) and the exact
reference solutions both models are checked against.  ``reduced`` and ``fem``
import this package and never each other; ``compare`` imports all three.
"""
from pathlib import Path as _Path

# In a source checkout the sub-packages live beside this folder (setup.py maps fem/ to diskxval.fem, ...).  When
# the checkout's folder is first on sys.path (``python -m ...`` run inside it) it shadows an installed copy, so
# its sub-packages must be found here too: the checkout's root joins this package's search path.  A wheel's
# copy has no setup.py beside it and is left alone (an editable install finds the same folders either way).
_CHECKOUT = _Path(__file__).resolve().parent.parent
if (_CHECKOUT / "setup.py").is_file() and (_CHECKOUT / "fem" / "__init__.py").is_file():
    __path__.append(str(_CHECKOUT))

from .case import Case, load_case, embedded_cases, SYSTEMS  # noqa: E402
from .errors import CaseError, NumericalError  # noqa: E402
from .modes import Modes, ModeLabel, make_modes, make_modes_many, PARTS  # noqa: E402

__all__ = ["Case", "CaseError", "NumericalError", "load_case", "embedded_cases", "SYSTEMS", "Modes", "ModeLabel",
           "make_modes", "make_modes_many", "PARTS"]
__version__ = "0.1.0"
