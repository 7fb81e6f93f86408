"""``MeasuredData``: a modal test as read from a file, before it meets a case.

Everything in SI and in the *test* frame: node coordinates [m], measured degrees of freedom (a node
and a unit direction), mode shapes as the response along each DOF [m, complex allowed], damped natural
frequencies [Hz] and viscous damping ratios.  :mod:`measured.uff` and :mod:`measured.csvio` build it,
:mod:`measured.source` maps it onto a case.

Example
-------
>>> import numpy as np
>>> d = MeasuredData("demo.csv", np.array([1, 2]), np.array([[0.0, 0, 0], [0.01, 0, 0]]),
...                  np.array([0, 1]), np.array([[0.0, 0, 1], [0.0, 0, 1]]), np.eye(2) * 1e-3,
...                  np.array([100.0, 200.0]), np.array([0.01, 0.02]))
>>> d.ndof, d.nmodes
(2, 2)
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from diskxval.errors import CaseError

#: direction words of CSV files and geometry TOMLs
AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}


@dataclass(frozen=True)
class MeasuredData:
    """A modal test in the test frame, SI units.

    Attributes
    ----------
    source : str
        File the data came from (named in every error message).
    node_ids : ndarray of int, shape (nnodes,)
    coords : ndarray, shape (nnodes, 3)
        Node coordinates [m] in the test frame.
    dof_node : ndarray of int, shape (ndof,)
        Row of ``node_ids`` each measured DOF belongs to.
    dof_dir : ndarray, shape (ndof, 3)
        Unit measurement direction of each DOF (test frame).
    shapes : ndarray of complex, shape (ndof, nmodes)
        Response along each DOF [m].
    frequency_hz : ndarray, shape (nmodes,)
        Damped natural frequencies [Hz].
    damping : ndarray, shape (nmodes,)
        Viscous damping ratios [-].
    mode_ids : ndarray of int
        Mode numbers as written in the file.
    info : dict
        Header (dataset 151), units, notes.
    """
    source: str
    node_ids: np.ndarray
    coords: np.ndarray
    dof_node: np.ndarray
    dof_dir: np.ndarray
    shapes: np.ndarray
    frequency_hz: np.ndarray
    damping: np.ndarray
    mode_ids: np.ndarray = None
    info: Mapping = field(default_factory=dict)

    def __post_init__(self):
        if self.mode_ids is None:
            object.__setattr__(self, "mode_ids", np.arange(1, len(self.frequency_hz) + 1))

    @property
    def ndof(self) -> int:
        return len(self.dof_node)

    @property
    def nmodes(self) -> int:
        return len(self.frequency_hz)

    def check(self) -> "MeasuredData":
        """Raise :class:`CaseError` for NaN shapes, bad frequencies or damping, duplicate nodes."""
        src = self.source
        if self.nmodes == 0:
            raise CaseError(f"{src}: no modes")
        if self.ndof == 0:
            raise CaseError(f"{src}: no measured degrees of freedom")
        ids, counts = np.unique(self.node_ids, return_counts=True)
        if np.any(counts > 1):
            raise CaseError(f"{src}: node ids defined twice: {id_list(ids[counts > 1])}")
        if not np.all(np.isfinite(self.coords)):
            bad = self.node_ids[~np.all(np.isfinite(self.coords), axis=1)]
            raise CaseError(f"{src}: node coordinates are NaN or infinite at nodes {id_list(bad)}")
        bad = ~np.isfinite(self.shapes)
        if bad.any():
            dof, mode = np.argwhere(bad)[0]
            raise CaseError(f"{src}: mode {int(self.mode_ids[mode])} has a NaN or infinite shape value at node "
                            f"{int(self.node_ids[self.dof_node[dof]])} ({int(bad.sum())} such values)")
        for name, arr, lo in (("frequency", self.frequency_hz, 0.0), ("damping", self.damping, None)):
            # damping down to -1e-6: a solver's round-off on an undamped eigenvalue, not a growing mode
            ok = np.isfinite(arr) & ((arr > lo) if lo is not None else (arr >= -1e-6) & (arr < 1))
            if not ok.all():
                k = int(np.flatnonzero(~ok)[0])
                rng = "> 0 Hz" if lo is not None else "0 <= damping < 1"
                raise CaseError(f"{src}: mode {int(self.mode_ids[k])} {name} = {arr[k]!r}: expected {rng}")
        if not np.any(np.abs(self.shapes) > 0, axis=0).all():
            k = int(np.flatnonzero(~np.any(np.abs(self.shapes) > 0, axis=0))[0])
            raise CaseError(f"{src}: mode {int(self.mode_ids[k])} has an all-zero shape")
        return self


def id_list(ids, limit: int = 12) -> str:
    """Node ids for a message: ``1, 2, 3`` or ``1, 2, ... (40 in all)``."""
    ids = [int(i) for i in ids]
    text = ", ".join(str(i) for i in ids[:limit])
    return text + (f", ... ({len(ids)} in all)" if len(ids) > limit else "")


def parse_direction(value, where: str) -> np.ndarray:
    """A unit direction from ``"+z"``, ``"-x"``, ``"z"``, ``"0 0 1"``, ``"0;0;-1"`` or a 3-list.

    Example
    -------
    >>> parse_direction("-z", "demo").tolist(), parse_direction("3 0 4", "demo").tolist()
    ([-0.0, -0.0, -1.0], [0.6, 0.0, 0.8])
    """
    if isinstance(value, str):
        text = value.strip().lower()
        sign = -1.0 if text.startswith("-") else 1.0
        axis = text.lstrip("+-")
        if axis in AXES:
            return sign * np.array(AXES[axis])
        parts = text.replace(";", " ").replace(",", " ").split()
    else:
        parts = list(value) if isinstance(value, (list, tuple, np.ndarray)) else [value]
    try:
        vec = np.array([float(p) for p in parts], float)
    except (TypeError, ValueError):
        vec = np.zeros(0)
    if vec.shape != (3,) or not np.all(np.isfinite(vec)) or np.linalg.norm(vec) == 0:
        raise CaseError(f"{where} = {value!r}: expected +x, -x, +y, -y, +z, -z or a non-zero vector 'dx dy dz'")
    return vec / np.linalg.norm(vec)
