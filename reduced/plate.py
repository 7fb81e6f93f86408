"""The baseplate basis a case asks for (``case.reduced.plate_basis``): beam-function or Legendre products.

Its own module so that the two bases (:mod:`diskxval.reduced.baseplate`, :mod:`diskxval.reduced.plate_ritz`,
which builds on the first's product ranking) do not import each other.
"""
from __future__ import annotations

from .baseplate import build_beam_plate
from .plate_ritz import build_legendre_plate


def build_plate(plate, count: int, basis: str = "beam", joint=None):
    """The baseplate basis of ``case.reduced.plate_basis`` with its ``M_B`` (eq. 9) and ``K_B`` (eq. 2).

    Parameters
    ----------
    plate : diskxval.case.Baseplate
    count : int
        ``case.reduced.plate_modes`` (plate DOFs).
    basis : str
        ``"beam"``: beam-function products (:mod:`diskxval.reduced.baseplate`, the paper's eqs. 17-18);
        ``"legendre"``: Legendre products and static foot shapes (:mod:`diskxval.reduced.plate_ritz`).
    joint : diskxval.case.Joint, optional
        The foot (needed by ``"legendre"``).

    Returns
    -------
    PlateBasis or diskxval.reduced.plate_ritz.LegendrePlateBasis
        Both give ``size``, ``names``, ``M``, ``K``, ``evaluate`` and ``patch_average``.
    """
    if basis == "legendre":
        return build_legendre_plate(plate, count, joint)
    if basis != "beam":
        raise ValueError(f"plate_basis = {basis!r}: expected 'beam' or 'legendre'")
    return build_beam_plate(plate, count)
