"""``MeasuredFRF``: a hammer (or shaker) test's FRFs as read from a file, before identification.

One fixed DOF and many roving DOFs, SI units, test frame: a roving-accelerometer test has the force fixed
(``roving = "response"``: the points are the responses), a roving-hammer test the accelerometer fixed
(``roving = "reference"``: the points are where the hammer hit; by reciprocity ``H_pq = H_qp`` they are
the points of the same mode shapes).  :mod:`measured.frf_uff` and :mod:`measured.frf_csv` build it,
:mod:`measured.frf_ident` identifies its modes.

Directions follow UFF dataset 58 (records 6's direction codes): ``1, 2, 3`` = ``+X, +Y, +Z``, negative
codes the opposite sense, ``4..6`` rotations (not measured by a sensor's translation: dropped, with a note),
``0`` a scalar (the measurement direction of the geometry TOML, else ``+Z``, as for dataset 55).

Example
-------
>>> import numpy as np
>>> f = np.arange(0.0, 100.0, 1.0)
>>> d = MeasuredFRF("demo", f, np.ones((2, 100)) * (1 + 1j), np.array([1, 2]), np.zeros((2, 3)),
...                 np.array([0, 1]), np.tile([0.0, 0, 1], (2, 1)), np.array([3, 3]), 0, np.array([0.0, 0, 1]), 3)
>>> d.check().npoints, d.driving_point, d.point_names
(2, 0, ['1:3', '2:3'])
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Mapping

import numpy as np

from diskxval.errors import CaseError

KINDS = ("receptance", "mobility", "accelerance")
#: fewest frequency lines a test must hold (LSCF fits polynomials on them)
MIN_LINES = 16
#: an axis whose lines sit within this share of a line of an equal spacing is equally spaced (the ASCII
#: form of dataset 58 writes uneven abscissae as E13.5: 6 digits, 0.02 Hz at 4 kHz)
SPACING_SHARE = 0.05


def uff_direction(code: int, scalar=None):
    """Unit vector of a UFF direction code, or None for a rotation (codes +-4..6).

    Example
    -------
    >>> uff_direction(-3).tolist(), uff_direction(5), uff_direction(0).tolist()
    ([-0.0, -0.0, -1.0], None, [0.0, 0.0, 1.0])
    """
    code = int(code)
    if code == 0:
        return np.array([0.0, 0.0, 1.0]) if scalar is None else np.asarray(scalar, float)
    if abs(code) > 3:
        return None
    return np.sign(code) * np.eye(3)[abs(code) - 1]


@dataclass(frozen=True)
class MeasuredFRF:
    """FRFs of one fixed DOF against roving points, test frame, SI units.

    Attributes
    ----------
    source : str
        File (named in every error message).
    freq_hz : ndarray (nf,)
        Equally spaced frequency lines [Hz] (:meth:`check` makes them so).
    H : ndarray of complex (npoints, nf)
        FRF of each point: ``kind`` in m/N, m/(N s) or m/(N s^2).
    node_ids : ndarray of int (nnodes,)
    coords : ndarray (nnodes, 3)
        Node coordinates [m], test frame.
    point_node : ndarray of int (npoints,)
        Row of ``node_ids`` of each point.
    point_dir : ndarray (npoints, 3)
        Unit direction of each point's DOF.
    point_code : ndarray of int (npoints,)
        The file's direction code of each point (names).
    fixed_node : int
        Row of ``node_ids`` of the fixed DOF.
    fixed_dir : ndarray (3,) or None
        Its unit direction (None: a rotation, which no model station reads).
    fixed_code : int
    roving : str
        ``"response"`` (the force is fixed) or ``"reference"`` (the response is fixed: a roving hammer).
    kind : str
        ``receptance``, ``mobility`` or ``accelerance``.
    info : dict
        ``format``, ``units``, ``notes``, ``header``.
    """
    source: str
    freq_hz: np.ndarray = field(repr=False)
    H: np.ndarray = field(repr=False)
    node_ids: np.ndarray = field(repr=False)
    coords: np.ndarray = field(repr=False)
    point_node: np.ndarray = field(repr=False)
    point_dir: np.ndarray = field(repr=False)
    point_code: np.ndarray = field(repr=False)
    fixed_node: int = 0
    fixed_dir: np.ndarray | None = field(default=None, repr=False)
    fixed_code: int = 3
    roving: str = "response"
    kind: str = "receptance"
    info: Mapping = field(default_factory=dict)

    @property
    def npoints(self) -> int:
        return len(self.point_node)

    @property
    def point_names(self) -> list:
        """``node:direction`` of each point, as the UFF numbers them."""
        return [f"{int(self.node_ids[n])}:{int(c)}" for n, c in zip(self.point_node, self.point_code)]

    @property
    def fixed_name(self) -> str:
        return f"{int(self.node_ids[self.fixed_node])}:{int(self.fixed_code)}"

    @property
    def driving_point(self):
        """Index of the point that is the fixed DOF itself (the driving point), or None."""
        same = self.point_node == self.fixed_node
        if self.fixed_dir is None:
            return None
        same &= np.all(np.abs(self.point_dir - self.fixed_dir) < 1e-9, axis=1)   # a CSV's directions have no code
        hit = np.flatnonzero(same)
        return int(hit[0]) if len(hit) else None

    def check(self) -> "MeasuredFRF":
        """Refuse what cannot be identified (one line naming the file, the field, the value and the allowed range);
        return the FRFs on an exactly equal spacing."""
        src, f = self.source, np.asarray(self.freq_hz, float)
        if self.kind not in KINDS:
            raise CaseError(f"{src}: FRF kind {self.kind!r}: expected one of {', '.join(KINDS)}")
        if self.npoints == 0:
            raise CaseError(f"{src}: no FRF at a translational DOF (rotational DOFs, codes 4-6, are not measured "
                            "by the models' stations)")
        if f.size < MIN_LINES:
            raise CaseError(f"{src}: {f.size} frequency lines: expected >= {MIN_LINES}")
        if self.H.shape != (self.npoints, f.size):
            raise CaseError(f"{src}: FRF values of shape {self.H.shape}, expected ({self.npoints}, {f.size})")
        if not np.all(np.isfinite(f)) or f[0] < 0 or np.any(np.diff(f) <= 0):
            raise CaseError(f"{src}: frequency lines from {f[0]!r} Hz: expected finite, increasing lines >= 0 Hz")
        df = (f[-1] - f[0]) / (f.size - 1)
        even = f[0] + df * np.arange(f.size)
        worst = float(np.max(np.abs(f - even)) / df)
        if worst > SPACING_SHARE:
            raise CaseError(f"{src}: frequency lines not equally spaced (a line {worst:.3g} lines off an even "
                            f"spacing of {df:g} Hz; allowed {SPACING_SHARE:g}): LSCF needs equal spacing")
        bad = ~np.all(np.isfinite(self.H), axis=1)
        if bad.any():
            raise CaseError(f"{src}: FRF of point {self.point_names[int(np.flatnonzero(bad)[0])]} holds NaN or "
                            f"infinite values ({int(bad.sum())} such FRFs)")
        dead = ~np.any(np.abs(self.H) > 0, axis=1)
        if dead.any():
            raise CaseError(f"{src}: FRF of point {self.point_names[int(np.flatnonzero(dead)[0])]} is all zero")
        return replace(self, freq_hz=even)


def one_fixed_dof(source: str, rsp: list, ref: list) -> tuple:
    """Which side of the (response, reference) pairs is fixed: ``("response" | "reference", fixed key)``.

    Parameters
    ----------
    source : str
    rsp, ref : list of (node, code)
        Per FRF, the response and reference DOF.

    Raises
    ------
    CaseError
        Neither side is one DOF (a multi-reference test: identify it per reference).
    """
    refs, rsps = sorted(set(ref)), sorted(set(rsp))
    if len(refs) == 1:
        return "response", refs[0]
    if len(rsps) == 1:
        return "reference", rsps[0]
    raise CaseError(f"{source}: FRFs of {len(refs)} references (nodes {', '.join(f'{n}:{d}' for n, d in refs[:6])}"
                    f"{', ...' if len(refs) > 6 else ''}) and {len(rsps)} responses: expected one reference (roving "
                    "sensor) or one response (roving hammer)")
