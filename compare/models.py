"""Build either model by name: the one place that imports both ``reduced`` and ``fem``.

Inside a :func:`shared_models` block (``diskxval validate`` runs its steps in one), a model asked for twice -- the
same case, system, kind and, for the reduced model, sizing speed -- is built once, and its solves at the same
arguments are made once: the studies of one report (at rest, Campbell, forced response, pivot, animations) solve
one drive. Each solve's result depends on its arguments alone (the FE's rest basis is sized by the request and
the case, :meth:`diskxval.fem.model.FEModel.basis_size`), so sharing changes the time, not the numbers.
"""
from __future__ import annotations

import contextvars
import dataclasses
import threading
import time
from collections import OrderedDict
from contextlib import contextmanager

from diskxval.case import Case, CaseError
from diskxval.progress import SILENT, Progress

MODELS = ("reduced", "fem")


def build_model(case: Case, system: str, model: str, progress: Progress = SILENT, speeds_rpm=None):
    """Return ``reduced.build(case, system, speeds_rpm)`` or ``fem.build(case, system)``.

    Parameters
    ----------
    case : Case
        The validated case.
    system : str
        ``"disk"``, ``"base"``, ``"rotor"`` or ``"full"``.
    model : str
        ``"reduced"`` or ``"fem"``.
    progress : Progress
        Where long steps report.
    speeds_rpm : sequence of float, optional
        Speeds the model will be solved at: the reduced model's ``"auto"`` sizes cover them
        (:func:`diskxval.band.top_rpm`); the FE sizes itself per solve.

    Returns
    -------
    object
        A model with ``solve(speed_rpm)`` returning :class:`diskxval.Modes`.
    """
    case.check_system(system)
    if model not in MODELS:
        raise CaseError(f"model = {model!r}: expected one of {', '.join(MODELS)}")
    scope = _SCOPE.get()
    if scope is None:
        return _build(case, system, model, progress, speeds_rpm)
    from diskxval.band import top_rpm
    text = model_text(case, model)
    # the drive's own models are kept; a study's variants of it (a thickness, a foot, a mesh) only the last few
    drive = scope.case if model == "reduced" else scope.fe_case
    shared, size = (scope.models, SHARED_MODELS) if text == drive else (scope.variants, SHARED_VARIANTS)
    key = (text, system, model, top_rpm(case, speeds_rpm) if model == "reduced" else None)
    # one build at a time: tasks of a study on two threads (diskxval.solve_pool) asking for one model share it
    with scope.lock:
        if key in shared:
            shared.move_to_end(key)
            built = shared[key]
            built.rebind(progress)
            # an FE model serves every case of its model_text; a reduced one is keyed by the whole case (its model's
            # case may be the asking case with a modal baseplate file added, fe_modal_baseplate: kept as it is)
            return built.for_case(case) if model == "fem" else built
        built = shared[key] = SharedModel(_build(case, system, model, progress, speeds_rpm))
        while len(shared) > size:
            shared.popitem(last=False)
    return built


def model_text(case: Case, model: str) -> str:
    """What a model of ``case`` is built from, as text: the whole case for the reduced model, the case less its
    ``[reduced]`` settings for the FE (which never reads them: the thickness study's nominal plate, sized once for
    the sweep, is the drive's FE model).

    Example
    -------
    >>> from diskxval.case import load_case
    >>> a, b = load_case("paper"), load_case("paper", ["reduced.radial=4"])
    >>> model_text(a, "fem") == model_text(b, "fem"), model_text(a, "reduced") == model_text(b, "reduced")
    (True, False)
    """
    if model == "reduced":
        return case.to_toml()
    import tomli_w
    return tomli_w.dumps({k: v for k, v in case.to_dict().items() if k != "reduced"})


def _build(case, system, model, progress, speeds_rpm):
    if model == "reduced":
        from diskxval import reduced
        return reduced.build(fe_modal_baseplate(case, system, progress), system, speeds_rpm)
    from diskxval import fem
    return fem.build(case, system, progress=progress)


#: models kept by a shared_models block (least recently used dropped): the drive's four systems in both models, the
#: reduced ones sized for a few top speeds
SHARED_MODELS = 12
#: models of other cases kept (a study solving a variant again: the thickness study's thickest plate, for shapes)
SHARED_VARIANTS = 2
#: solves kept per shared model (their vectors are the memory: a few MB each for the paper drive's full system)
SHARED_SOLVES = 4
#: the open block's models, per context: a Dask worker's threads and a library caller's other threads build their own;
#: the tasks of :func:`diskxval.solve_pool.ordered_map` run in a copy of their caller's context, so share its block
_SCOPE: contextvars.ContextVar = contextvars.ContextVar("diskxval_shared_models", default=None)


class _Scope:
    """The models of one :func:`shared_models` block and the lock that guards them."""

    def __init__(self, case: Case):
        self.models, self.variants = OrderedDict(), OrderedDict()
        self.case, self.fe_case = model_text(case, "reduced"), model_text(case, "fem")
        self.lock = threading.RLock()


@contextmanager
def shared_models(case: Case):
    """Inside the block, :func:`build_model` gives the model already built for the same case, system, kind and
    sizing speed, and remembers its last few solves: every model of ``case``, the last :data:`SHARED_VARIANTS` of
    other cases (a study's variants of the drive).  On leaving, every kept model is let go.  A nested block shares
    the outer one's.

    Parameters
    ----------
    case : Case
        The drive whose models are shared (its every field: :meth:`Case.to_toml`).

    Example
    -------
    >>> from diskxval.case import load_case
    >>> case = load_case("paper")
    >>> with shared_models(case):
    ...     a = build_model(case, "disk", "reduced")
    ...     same = build_model(case, "disk", "reduced") is a and a.solve(0.0) is a.solve(0.0)
    ...     thin = case.with_overrides(["disk.h=0.0012"])
    ...     other = build_model(thin, "disk", "reduced") is a
    ...     again = build_model(thin, "disk", "reduced") is build_model(thin, "disk", "reduced")
    >>> same, other, again, build_model(case, "disk", "reduced") is a
    (True, False, True, False)
    """
    if _SCOPE.get() is not None:
        yield
        return
    token = _SCOPE.set(_Scope(case))
    try:
        yield
    finally:
        _SCOPE.reset(token)


def sharing() -> bool:
    """Whether this thread is inside a :func:`shared_models` block (a cache of its own would keep what it lets go)."""
    return _SCOPE.get() is not None


class SharedModel:
    """A built model whose solves are remembered (the last :data:`SHARED_SOLVES`); every other attribute is the
    model's own."""

    def __init__(self, model, case: Case | None = None, solves: OrderedDict | None = None, lock=None):
        self._model = model
        self._case = case   # the asking case, when it differs from the model's in fields the model never reads
        self._solves: OrderedDict = OrderedDict() if solves is None else solves
        self._lock = lock if lock is not None else threading.Lock()   # its remembered solves' (tasks on threads)

    def __getattr__(self, name):
        return getattr(self._model, name)

    @property
    def case(self) -> Case:
        """The case this model was asked for."""
        return self._case if self._case is not None else self._model.case

    def for_case(self, case: Case) -> "SharedModel":
        """This model, its solves shared, as the model of ``case`` (which :func:`model_text` makes the same model):
        its modes carry ``case``."""
        if case == self._model.case:
            return self if self._case is None else SharedModel(self._model, None, self._solves, self._lock)
        return SharedModel(self._model, case, self._solves, self._lock)

    def rebind(self, progress: Progress) -> None:
        """Report the model's long steps to ``progress`` (the study that asks for it now)."""
        if hasattr(self._model, "progress"):
            self._model.progress = progress

    def solve(self, speed_rpm: float = 0.0, *args, **kwargs):
        """The model's ``solve``, made once per distinct arguments."""
        key = (float(speed_rpm), args, tuple(sorted(kwargs.items())))
        with self._lock:
            modes = self._solves.get(key)
            if modes is not None:
                self._solves.move_to_end(key)
        if modes is None:  # solved outside the lock: two threads asking at once solve twice, to the same bits
            modes = self._model.solve(speed_rpm, *args, **kwargs)
            with self._lock:
                self._solves[key] = modes
                while len(self._solves) > SHARED_SOLVES:
                    self._solves.popitem(last=False)
        return modes if self._case is None else dataclasses.replace(modes, case=self._case)


#: modes of the FE's modal baseplate file written for a general plate without ``reduced.plate_file``
AUTO_MODAL_MODES = 60
_MODAL_FILES = {}   #: (baseplate, joint, fem settings) -> path, in a folder of this process removed at exit
_MODAL_LOCK = threading.Lock()


def fe_modal_baseplate(case: Case, system: str, progress: Progress = SILENT) -> Case:
    """The case the reduced model is built from: a general plate without ``reduced.plate_file`` gets a modal
    baseplate written from diskxval's own FE (the application layer's job: ``reduced/`` only reads files).

    The file is made once per baseplate, foot and FE settings in a temporary folder of this process (removed
    at exit); the reduced model's settings name its source, so the report says the plate's modes are the FE's.
    """
    p = case.baseplate
    if system not in ("base", "full") or p.shape == "rectangle" or case.reduced.plate_file:
        return case
    # the fingerprint: a mesh file's content too (the same path, edited, is another plate)
    from diskxval.plate_geometry import plate_fingerprint
    key = (p, case.joint, case.fem, plate_fingerprint(p))
    with _MODAL_LOCK:  # once, also when the base and full systems are built on two threads (diskxval.solve_pool)
        if key not in _MODAL_FILES:
            import atexit
            import shutil
            import tempfile
            from diskxval.fem.modal_export import write_baseplate_modal
            folder = tempfile.mkdtemp(prefix="diskxval-modal-")
            atexit.register(shutil.rmtree, folder, True)
            path = f"{folder}/baseplate.nc"
            with progress.step(f"fem: the baseplate's {AUTO_MODAL_MODES} modes for the reduced model's modal "
                               "baseplate"):
                write_baseplate_modal(case, path, AUTO_MODAL_MODES)
            _MODAL_FILES[key] = path
    return case.with_overrides(["reduced.plate=modal", f"reduced.plate_file={_MODAL_FILES[key]}"])


def compare_both(case: Case, system: str, speed_rpm: float = 0.0, progress: Progress = SILENT):
    """Solve ``system`` with both models at one speed and pair them.

    Returns
    -------
    comparison : compare.run.Comparison
        Reduced (``a``) vs FE (``b``).
    seconds : dict
        Build-and-solve wall time of each model.
    """
    from .run import compare_modes
    modes, seconds = [], {}
    for name in MODELS:
        t0 = time.perf_counter()
        with progress.step(f"{name} {system}: build and solve"):
            modes.append(build_model(case, system, name, progress, [speed_rpm]).solve(speed_rpm))
        seconds[name] = time.perf_counter() - t0
    return compare_modes(modes[0], modes[1], case), seconds
