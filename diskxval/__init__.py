"""diskxval: the shared contract of the reduced and FE models, and the commands as Python functions.

``Case`` (what the drive is), ``Modes`` (what a model returns) and the exact
reference solutions both models are checked against.  ``reduced`` and ``fem``
import this package and never each other; ``compare`` imports all three.

The commands of the ``diskxval`` command line are functions of the same names and defaults
(:mod:`diskxval.workflows.api`, docs/api.md): ``dx.modes``, ``dx.compare``, ``dx.campbell``, ``dx.converge``,
``dx.sweep``, ``dx.correlate``, ``dx.fit``, ``dx.validate``, ``dx.frf``, ``dx.unbalance``, ``dx.shock``.
Everything here is loaded on first use (a module ``__getattr__``): ``import diskxval`` imports neither
NumPy nor the application layer, so the command line starts (and answers Ctrl-C) at once, and the
core never imports ``diskxval.workflows`` when it is imported.

Example
-------
>>> import diskxval as dx
>>> dx.load_case("paper").name, callable(dx.campbell), dx.__version__ == dx.version()
('paper', True, True)
"""
import importlib as _importlib
import importlib.util as _importlib_util
import importlib.machinery as _machinery
import sys as _sys
import types as _types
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

#: the core's names -> the module that defines them (imported on first use)
_CORE = {"Case": "case", "load_case": "case", "embedded_cases": "case", "SYSTEMS": "case",
         "CaseError": "errors", "NumericalError": "errors",
         "Modes": "modes", "ModeLabel": "modes", "make_modes": "modes", "make_modes_many": "modes", "PARTS": "modes"}
#: the commands (diskxval.workflows.api); three share their name with a module of ours (see _Command)
COMMANDS = ("modes", "compare", "campbell", "converge", "sweep", "correlate", "fit", "validate", "frf", "unbalance",
            "shock")

__all__ = ["Case", "CaseError", "NumericalError", "load_case", "embedded_cases", "SYSTEMS", "Modes", "ModeLabel",
           "make_modes", "make_modes_many", "PARTS", *COMMANDS, "version"]


def version() -> str:
    """The installed distribution's version (package metadata); ``0+unknown`` for a checkout never installed."""
    from importlib import metadata
    try:
        return metadata.version("diskxval")
    except metadata.PackageNotFoundError:
        return "0+unknown"


def _api(name):
    # a string, not an import statement: the core has no import edge into diskxval.workflows (docs/packages.md);
    # this runs only when a user asks for a command
    return getattr(_importlib.import_module(f"{__name__}.workflows.api"), name)


class _Command:
    """``dx.modes``, ``dx.compare``, ``dx.shock``: the command when called, the module of the same name otherwise.

    ``diskxval.modes``, ``diskxval.compare`` and ``diskxval.shock`` are also modules of ours; attribute access
    (``diskxval.compare.models``, ``from diskxval import compare; compare.critical``) still reaches the module.
    Made without importing either (an import of ``diskxval.compare.x as y`` comes through here).
    """

    def __init__(self, name: str):
        self._name = name
        self.__name__ = name
        self.__module__ = f"{__name__}.workflows.api"   # whose docstring examples these are (doctest)

    @property
    def __wrapped__(self):
        return _api(self._name)

    @property
    def __doc__(self):
        return self.__wrapped__.__doc__

    def __call__(self, *args, **kwargs):
        return self.__wrapped__(*args, **kwargs)

    def __getattr__(self, attr):
        if attr == "_name":
            raise AttributeError(attr)
        return getattr(_importlib.import_module(f"{__name__}.{self._name}"), attr)

    def __repr__(self) -> str:
        return f"<diskxval command {self._name} (and module diskxval.{self._name})>"


_SHARED = ("modes", "compare", "shock")   #: commands named like a module of ours


class _Package(_types.ModuleType):
    """The package object: importing ``diskxval.modes`` (the module) leaves ``diskxval.modes`` the command."""

    def __setattr__(self, name, value):
        if name in _SHARED and isinstance(value, _types.ModuleType):
            return   # the import system binding the sub-module: it stays reachable through sys.modules and _Command
        super().__setattr__(name, value)


def __getattr__(name):
    if name in _CORE:
        value = getattr(_importlib.import_module(f".{_CORE[name]}", __name__), name)
    elif name in _SHARED:
        value = _Command(name)
    elif name in COMMANDS:
        value = _api(name)
    elif name == "__version__":
        value = version()
    elif not name.startswith("_") and _importlib_util.find_spec(f"{__name__}.{name}") is not None:
        return _importlib.import_module(f"{__name__}.{name}")   # a sub-module, as the eager imports once bound
    else:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    globals()[name] = value   # once: later look-ups are plain attributes
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__) | {"__version__"})


_sys.modules[__name__].__class__ = _Package
# a module of ours that shares a command's name and was imported before this line bound itself here already
for _name in _SHARED:
    if isinstance(globals().get(_name), _types.ModuleType):
        del globals()[_name]
del _name
