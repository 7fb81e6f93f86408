"""Build either model by name: the one place that imports both ``reduced`` and ``fem``."""
from __future__ import annotations

from diskxval.case import Case, CaseError
from diskxval.progress import SILENT, Progress

MODELS = ("reduced", "fem")


def build_model(case: Case, system: str, model: str, progress: Progress = SILENT):
    """Return ``reduced.build(case, system)`` or ``fem.build(case, system)``.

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

    Returns
    -------
    object
        A model with ``solve(speed_rpm)`` returning :class:`diskxval.Modes`.
    """
    case.check_system(system)
    if model == "reduced":
        import reduced
        return reduced.build(case, system)
    if model == "fem":
        import fem
        return fem.build(case, system, progress=progress)
    raise CaseError(f"model = {model!r}: expected one of {', '.join(MODELS)}")


def sweep(model, speeds_rpm, progress: Progress = SILENT, label: str = "speed"):
    """Solve ``model`` at each speed; uses ``model.campbell`` when the model has a fast path."""
    if hasattr(model, "campbell"):
        with progress.step(f"{label}: {len(speeds_rpm)} speeds"):
            return list(model.campbell(list(speeds_rpm)))
    out = []
    for i, rpm in enumerate(speeds_rpm):
        out.append(model.solve(float(rpm)))
        progress.count(i, len(speeds_rpm), label)
    return out
