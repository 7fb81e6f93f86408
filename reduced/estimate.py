"""How big the reduced model of a case will be, known before anything is assembled.

Generalised coordinates: ``radial`` functions for ``n = 0`` and twice as many
(cos and sin) for each ``n = 1..diameters``, five spindle DOFs, ``plate_modes``
baseplate functions.  The largest cost is the dense state-space eigenproblem of
size ``2 ndof`` (complex, ``numpy.linalg.eig`` keeps several copies): counted as
eight complex ``(2 ndof)^2`` arrays, treating the system as one coupled group
(an upper bound: the assembly splits it into decoupled groups).

Example
-------
>>> from diskxval import load_case
>>> case = load_case("paper", ["reduced.diameters=4", "reduced.radial=8", "reduced.plate_modes=60"])
>>> estimate(case, "full")["dofs"]     # 8 x 9 disk + 5 spindle + 60 plate
137
"""
from __future__ import annotations

import dataclasses

from diskxval.limits import refuse_if_too_big

ARRAYS, BYTES_COMPLEX, BYTES_BASE = 8, 16, 100e6


def estimate(case, system: str) -> dict:
    """Estimated DOFs and peak memory of the reduced model of ``system``.

    Parameters
    ----------
    case : diskxval.Case
        ``"auto"`` sizes are chosen first (:func:`diskxval.reduced.sizing.choose_sizes`, cached).
    system : str

    Returns
    -------
    dict
        ``dofs`` (exact count) and ``memory`` [bytes] (upper estimate).
    """
    from .sizing import choose_sizes
    raw = case.reduced
    modal_later = system in ("base", "full") and case.baseplate.shape != "rectangle" and not raw.plate_file
    if modal_later:
        # a general plate whose modal file the application layer writes after this check: the disk sized now,
        # the plate bounded by its count (or the file size limit, 900): a modal plate is small
        disk = choose_sizes(case, "rotor" if system == "full" else "disk").apply(case).reduced
        P = raw.plate_modes if isinstance(raw.plate_modes, int) else 900
        st = dataclasses.replace(disk, plate_modes=P)
    else:
        st = choose_sizes(case, system).apply(case).reduced   # "auto" sizes: chosen (and cached) first
    dofs = 0
    if system in ("disk", "rotor", "full"):
        dofs += st.radial * (2 * st.diameters + 1)
    if system in ("rotor", "full"):
        dofs += 5
    if system in ("base", "full"):
        dofs += st.plate_modes
    return {"dofs": dofs, "memory": BYTES_BASE + ARRAYS * BYTES_COMPLEX * (2 * dofs) ** 2}


def check_size(case, system: str) -> dict:
    """Refuse (``CaseError``, exit 2) a reduced model too large for the limit, before assembly.

    Parameters
    ----------
    case : diskxval.Case
    system : str

    Returns
    -------
    dict
        The estimate (:func:`estimate`).
    """
    est = estimate(case, system)
    st = case.reduced
    what = (f"reduced.diameters = {st.diameters}, reduced.radial = {st.radial}, "
            f"reduced.plate_modes = {st.plate_modes} (system {system})")
    refuse_if_too_big("reduced", "reduced.max_dofs", est["dofs"], est["memory"], st.max_dofs, what)
    return est
