"""Size guards shared by both models: how much memory this machine offers a model.

Each model estimates its own DOFs and memory from the case (``reduced/estimate.py``,
``fem/estimate.py``) before building anything; this module only says where the limit is
and words the refusal.  The automatic limit is half of this machine's physical memory
(the other half for the operating system, the other model and the comparison); a case
sets its own with ``reduced.max_dofs`` / ``fem.max_dofs`` (the CLI's ``--max-dofs``).

Example
-------
>>> machine_memory() > 0
True
"""
from __future__ import annotations

import os

from .errors import CaseError

MEMORY_SHARE = 0.5   # of physical memory, for one model


def machine_memory() -> int:
    """Physical memory of this machine [bytes] (8 GiB assumed where it cannot be read).

    Returns
    -------
    int
    """
    try:
        return int(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):  # pragma: no cover - non-POSIX
        return 8 << 30


def refuse_if_too_big(model: str, field: str, dofs: float, memory: float, max_dofs: int, what: str) -> None:
    """Raise :class:`CaseError` when an estimated model exceeds the limit.

    Parameters
    ----------
    model : str
        ``"fem"`` or ``"reduced"`` (for the message).
    field : str
        The case field of the explicit limit, e.g. ``"fem.max_dofs"``.
    dofs, memory : float
        The model's own estimate of its DOFs and peak memory [bytes].
    max_dofs : int
        The case's limit; 0 = automatic (memory share of this machine).
    what : str
        The settings that decide the size (named in the message so the user knows what to change).

    Raises
    ------
    CaseError
        One line: the estimate, the limit and what to change.

    Example
    -------
    >>> refuse_if_too_big("fem", "fem.max_dofs", 1e4, 1e8, 0, "fem.mesh_size = 0.002")
    """
    budget = MEMORY_SHARE * machine_memory()
    if max_dofs:
        if dofs <= max_dofs:
            return
        limit = f"{field} = {max_dofs} (--max-dofs)"
    elif memory <= budget:
        return
    else:
        limit = (f"{budget / 2**30:.1f} GiB, half of this machine's memory (set {field} or --max-dofs "
                 "to choose another limit)")
    raise CaseError(f"{model} model too large: {what} gives about {dofs:.3g} DOFs and {memory / 2**30:.3g} GiB; "
                    f"the limit is {limit}")
