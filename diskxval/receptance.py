"""Frequency response by direct solution, shared by both models (issue 24, part 1): where a force acts and a
response is read (:class:`Station`), the damping added (:class:`Damping`), and the solve at each frequency.

A model's equations of motion ``M q'' + (C + G) q' + K q = B_in^T f`` (``C`` its dampers, ``G`` gyroscopic, at
the spin speed, space-fixed frame) with added Rayleigh damping ``alpha M + beta K`` give, for ``f e^{i w t}``,

    ``H(w) = B_out [(1 + i w beta) K - w^2 M + i w (C + G + alpha M)]^-1 B_in^T``     (receptance, m/N)

(Inman, *Engineering Vibration*, ch. 4; Genta, *Dynamics of Rotating Systems*, ch. 4 for the gyroscopic
term).  ``B_out`` are the rows that read ``w`` at a point (the models' observers, the same rows their mode
shapes are read with); a point force enters by virtual work as the same row transposed, so a model is
reciprocal (``H_ij = H_ji``) at rest by construction and ``H(Omega) = H(-Omega)^T`` when spinning.
Mobility and accelerance are ``i w H`` and ``-w^2 H``.

Nothing here knows either model: :func:`direct_response` takes their matrices and a factorisation.

Example
-------
>>> import numpy as np
>>> M, K = np.eye(1), np.array([[4.0]])                       # one DOF: k = 4 N/m, m = 1 kg
>>> Z = np.zeros((1, 1))
>>> dense = lambda A: (lambda B: np.linalg.solve(A, B))
>>> H = direct_response(M, Z, Z, K, np.eye(1), np.eye(1), [0.0], Damping(), dense)
>>> float(H[0, 0, 0].real)                                     # static compliance 1 / k
0.25
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from diskxval.errors import CaseError

PARTS = ("disk", "base", "hub")
HUB_DOFS = ("z", "x", "y", "tx", "ty")     #: the spindle's DOFs (translations [m], tilts [rad]), observer order
KINDS = {"receptance": (0, "m/N"), "mobility": (1, "m/(N s)"), "accelerance": (2, "m/(N s^2)")}


@dataclass(frozen=True)
class Station:
    """A point where a force acts or a response is read.

    ``part`` is ``"disk"`` (``r`` [m], ``theta`` [rad], space-fixed: where a head or a gap sensor sits),
    ``"base"`` (``x``, ``y`` [m] on the baseplate) or ``"hub"`` (one spindle DOF: ``z``, ``x``, ``y``, ``tx``,
    ``ty``); the plate and disk read ``w`` (the ``z`` direction).
    """
    part: str
    at: tuple = ()
    dof: str = "z"

    @property
    def name(self) -> str:
        """The station as written on the command line, e.g. ``disk:0.022,0,z``."""
        if self.part == "hub":
            return f"hub:{self.dof}"
        return f"{self.part}:{','.join(f'{v:g}' for v in self.at)},{self.dof}"


def parse_station(text: str, field: str = "--input") -> Station:
    """``disk:r,theta[,z]``, ``base:x,y[,z]`` or ``hub:z|x|y|tx|ty`` (SI: m, rad).

    Raises
    ------
    CaseError
        One line naming ``field`` and the value.

    Example
    -------
    >>> parse_station("base:0.037,0.026,z")
    Station(part='base', at=(0.037, 0.026), dof='z')
    >>> parse_station("hub:tx").name
    'hub:tx'
    """
    part, _, rest = str(text).partition(":")
    bad = (f"{field} = {text!r}: expected disk:r,theta[,z] (m, rad), base:x,y[,z] (m) or hub:DOF with DOF one of "
           f"{', '.join(HUB_DOFS)}")
    if part not in PARTS or not rest:
        raise CaseError(bad)
    if part == "hub":
        if rest not in HUB_DOFS:
            raise CaseError(bad)
        return Station("hub", (), rest)
    items = rest.split(",")
    if items[-1] == "z":
        items = items[:-1]
    try:
        at = tuple(float(v) for v in items)
    except ValueError:
        raise CaseError(bad) from None
    if len(at) != 2 or not all(math.isfinite(v) for v in at):
        raise CaseError(bad)
    if part == "disk" and at[0] < 0:
        raise CaseError(f"{field} = {text!r}: the radius r = {at[0]:g} m must be >= 0")
    return Station(part, at, "z")


@dataclass(frozen=True)
class Damping:
    """Damping added to a model's own dampers: Rayleigh ``C_R = alpha M + beta K`` [1/s, s].

    A mode of frequency ``w_j`` gets the damping ratio ``zeta_j = alpha / (2 w_j) + beta w_j / 2``.
    """
    alpha: float = 0.0
    beta: float = 0.0

    @property
    def text(self) -> str:
        """How the output states it."""
        return f"rayleigh: alpha = {self.alpha:g} 1/s, beta = {self.beta:g} s (plus the model's bearing dampers)"


def parse_damping(text: str, field: str = "--damping") -> Damping:
    """``rayleigh:alpha,beta`` [1/s, s] or ``none``.

    Example
    -------
    >>> parse_damping("rayleigh:0,1e-6")
    Damping(alpha=0.0, beta=1e-06)
    """
    if text in ("none", "", None):
        return Damping()
    kind, _, rest = str(text).partition(":")
    try:
        alpha, beta = (float(v) for v in rest.split(","))
    except ValueError:
        alpha = beta = float("nan")
    if kind != "rayleigh" or not (alpha >= 0 and beta >= 0 and math.isfinite(alpha + beta)):
        raise CaseError(f"{field} = {text!r}: expected rayleigh:alpha,beta with alpha >= 0 [1/s] and beta >= 0 [s], "
                        "or none")
    return Damping(alpha, beta)


def station_rows(observer, stations, ndof: int):
    """The rows reading each station from a model's DOFs, shape (len(stations), ndof), dense.

    ``observer`` is a model's (``disk(r, theta)``, ``base(x, y)``, ``spindle()``), so the rows are the ones its mode
    shapes are read with.  A station on a part the system lacks is refused.
    """
    rows = np.zeros((len(stations), ndof))
    for k, s in enumerate(stations):
        if s.part == "disk":
            r, theta = s.at
            row = observer.disk(np.array([r]), np.array([theta]))
        elif s.part == "base":
            row = observer.base(np.array([s.at[0]]), np.array([s.at[1]]))
        else:
            sp = observer.spindle()
            row = None if sp is None else sp[HUB_DOFS.index(s.dof):HUB_DOFS.index(s.dof) + 1]
        if row is None:
            raise CaseError(f"station {s.name}: the system has no {s.part} (systems: disk, base, rotor, full)")
        rows[k] = row.toarray()[0] if hasattr(row, "toarray") else np.asarray(row)[0]
    return rows


def direct_response(M, C, G, K, B_in, B_out, omegas, damping: Damping, factor) -> np.ndarray:
    """Receptance ``H[out, in, k]`` at the circular frequencies ``omegas`` [rad/s] by direct solution.

    Parameters
    ----------
    M, C, G, K : ndarray or scipy.sparse matrix
        The model's matrices at its spin speed.
    B_in, B_out : ndarray, shape (n_in, ndof), (n_out, ndof)
        Station rows (:func:`station_rows`).
    omegas : sequence of float
    damping : Damping
    factor : callable
        ``A -> solve`` where ``solve(B)`` returns ``A^-1 B`` (dense or a sparse LU's).

    Returns
    -------
    ndarray of complex, shape (n_out, n_in, len(omegas))
    """
    H = np.zeros((B_out.shape[0], B_in.shape[0], len(omegas)), complex)
    D = C + G + damping.alpha * M
    F = np.ascontiguousarray(B_in.T, dtype=complex)
    for k, w in enumerate(omegas):
        A = (1 + 1j * w * damping.beta) * K - w**2 * M + 1j * w * D
        solve = factor(A)
        H[:, :, k] = B_out @ solve(F)
    return H


def as_kind(H: np.ndarray, omegas, kind: str) -> np.ndarray:
    """Receptance to ``kind`` (``receptance``, ``mobility``, ``accelerance``): times ``(i w)^p``."""
    if kind not in KINDS:
        raise CaseError(f"kind = {kind!r}: expected one of {', '.join(KINDS)}")
    return H * (1j * np.asarray(omegas, float)) ** KINDS[kind][0]
