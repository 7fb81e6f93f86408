"""Build either model by name: the one place that imports both ``reduced`` and ``fem``."""
from __future__ import annotations

import time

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
    if model == "reduced":
        from diskxval import reduced
        return reduced.build(fe_modal_baseplate(case, system, progress), system, speeds_rpm)
    if model == "fem":
        from diskxval import fem
        return fem.build(case, system, progress=progress)
    raise CaseError(f"model = {model!r}: expected one of {', '.join(MODELS)}")


#: modes of the FE's modal baseplate file written for a general plate without ``reduced.plate_file``
AUTO_MODAL_MODES = 60
_MODAL_FILES = {}   #: (baseplate, joint, fem settings) -> path, in a folder of this process removed at exit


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
    if key not in _MODAL_FILES:
        import atexit
        import shutil
        import tempfile
        from diskxval.fem.modal_export import write_baseplate_modal
        folder = tempfile.mkdtemp(prefix="diskxval-modal-")
        atexit.register(shutil.rmtree, folder, True)
        path = f"{folder}/baseplate.nc"
        with progress.step(f"fem: the baseplate's {AUTO_MODAL_MODES} modes for the reduced model's modal baseplate"):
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
