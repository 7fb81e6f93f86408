"""diskxval: the shared contract of the reduced and FE models.

``Case`` (what the drive is), ``Modes`` (what a model returns) and the exact
reference solutions both models are checked against.  ``reduced`` and ``fem``
import this package and never each other; ``compare`` imports all three.
"""
import importlib.machinery as _machinery
import sys as _sys
from pathlib import Path as _Path


class _CheckoutSubpackages:
    """Finds ``diskxval.fem``, ``diskxval.reduced``, ... in a source checkout, where they are folders beside this one.

    setup.py maps ``fem/`` to ``diskxval.fem`` (and so on) for a wheel and for an editable install.  When the
    checkout's own ``diskxval/`` is first on sys.path (``python -m ...`` run inside it, with or without an
    install), it shadows the installed copy, and its sub-packages are found by this finder, for these six
    names only.  (Not by adding the checkout to ``__path__``: that would make every folder of it, ``diskxval``
    itself included, a sub-package, and package walkers recurse.)
    """

    names = ("reduced", "fem", "compare", "meshes", "workflows", "measured")

    def __init__(self, root: _Path):
        self.root = root

    def find_spec(self, fullname, path=None, target=None):
        parent, _, child = fullname.rpartition(".")
        if parent != __name__ or child not in self.names:
            return None
        return _machinery.PathFinder.find_spec(fullname, [str(self.root)])


_CHECKOUT = _Path(__file__).resolve().parent.parent
if (_CHECKOUT / "setup.py").is_file() and (_CHECKOUT / "fem" / "__init__.py").is_file() and not any(
        isinstance(f, _CheckoutSubpackages) for f in _sys.meta_path):
    _sys.meta_path.append(_CheckoutSubpackages(_CHECKOUT))  # after the installed finders: they win where present

from .case import Case, load_case, embedded_cases, SYSTEMS  # noqa: E402
from .errors import CaseError, NumericalError  # noqa: E402
from .modes import Modes, ModeLabel, make_modes, make_modes_many, PARTS  # noqa: E402

__all__ = ["Case", "CaseError", "NumericalError", "load_case", "embedded_cases", "SYSTEMS", "Modes", "ModeLabel",
           "make_modes", "make_modes_many", "PARTS"]
__version__ = "0.1.0"
