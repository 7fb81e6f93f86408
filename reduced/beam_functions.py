"""Beam characteristic functions for any pair of end supports (S, C, F).

Used as the 1-D factors of the baseplate's assumed modes ``X_i(x) Y_j(y)``.
Each elastic function is ``X(s) = A cos(l s) + B sin(l s) + C e^{-l s} + D e^{-l (1 - s)}``,
``s = x/L`` in ``[0, 1]``: the exponential form (instead of cosh/sinh) keeps every
entry of the 4x4 boundary matrix O(1), so high modes stay accurate.  The roots
``l`` of its determinant are bracketed on a fine grid and refined by Brent's method.
Free ends add rigid-body functions (``F-F``: 1 and ``2s - 1``; ``S-F``: ``s``; ``F-S``: ``1 - s``).
Every function is normalised to ``int_0^1 X^2 ds = 1``; its sign makes the first
non-zero of ``X(0), X'(0), X''(0)`` positive.  ``S-S`` gives exactly ``sqrt(2) sin(k pi s)``.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.optimize import brentq

# boundary conditions: which derivative orders vanish at a support
_BC = {"S": (0, 2), "C": (0, 1), "F": (2, 3)}


def _basis(lam: float, s: np.ndarray, order: int) -> np.ndarray:
    """``order``-th ``s``-derivative of the 4 functions, divided by ``lam^order``; shape (4, len(s))."""
    s = np.asarray(s, float)
    c, si = np.cos(lam * s), np.sin(lam * s)
    trig = [(c, si), (-si, c), (-c, -si), (si, -c)][order % 4]
    e1 = (-1.0) ** order * np.exp(-lam * s)
    e2 = np.exp(-lam * (1 - s))
    return np.vstack([trig[0], trig[1], e1, e2])


def _boundary_matrix(lam: float, left: str, right: str) -> np.ndarray:
    """4x4 rows of the vanishing derivatives at s = 0 (``left``) and s = 1 (``right``)."""
    rows = [_basis(lam, np.array([0.0]), o)[:, 0] for o in _BC[left]]
    rows += [_basis(lam, np.array([1.0]), o)[:, 0] for o in _BC[right]]
    return np.array(rows)


def _det(lam, left, right):
    """Frequency determinant; its roots are the beam wavenumbers ``lam``."""
    return np.linalg.det(_boundary_matrix(lam, left, right))


@dataclass
class BeamFunction:
    """One beam function on ``s in [0, 1]``: elastic (``lam > 0``) or rigid (``poly``)."""
    lam: float
    coef: np.ndarray | None = None
    poly: tuple | None = None  # rigid: coefficients (c0, c1) of c0 + c1 s
    scale: float = 1.0

    def __call__(self, s, order: int = 0) -> np.ndarray:
        """``d^order X / ds^order`` at ``s``."""
        s = np.asarray(s, float)
        if self.poly is not None:
            c0, c1 = self.poly
            val = {0: c0 + c1 * s, 1: c1 + 0 * s}.get(order, 0 * s)
            return self.scale * val
        return self.scale * self.lam**order * (self.coef @ _basis(self.lam, s, order))


@lru_cache(maxsize=64)
def beam_functions(left: str, right: str, count: int) -> tuple:
    """The first ``count`` beam functions for supports ``left`` (s = 0) and ``right`` (s = 1).

    Parameters
    ----------
    left, right : str
        ``"S"``, ``"C"`` or ``"F"``.
    count : int
        Number of functions (rigid ones first, then elastic by increasing ``lam``).

    Returns
    -------
    tuple of BeamFunction
        Cached: treat as read-only.
    """
    out = []
    pair = left + right
    rigid = {"FF": [(1.0, 0.0), (-1.0, 2.0)], "SF": [(0.0, 1.0)], "FS": [(1.0, -1.0)]}.get(pair, [])
    for poly in rigid[:count]:
        out.append(BeamFunction(0.0, poly=poly))
    step, lam = 0.05, 0.5
    f_prev = _det(lam, left, right)
    while len(out) < count:  # roots are spaced ~pi apart; step 0.05 cannot skip one
        lam_next = lam + step
        f_next = _det(lam_next, left, right)
        if f_prev == 0.0 or f_prev * f_next < 0:
            root = lam if f_prev == 0.0 else brentq(_det, lam, lam_next, args=(left, right), xtol=1e-15,
                                                    rtol=1e-15, maxiter=200)
            _, _, vt = np.linalg.svd(_boundary_matrix(root, left, right))
            out.append(BeamFunction(root, coef=vt[-1]))
        lam, f_prev = lam_next, f_next
    s, w = np.polynomial.legendre.leggauss(64)
    s, w = 0.5 * (s + 1), 0.5 * w
    for fn in out:  # normalise and fix the sign deterministically
        sgrid, wgrid = _composite(max(8, int(fn.lam / 3) + 4), s, w)
        fn.scale = 1.0 / np.sqrt(np.sum(wgrid * fn(sgrid) ** 2))
        lead = [float(fn(np.array([0.0]), o)[0]) for o in range(3)]
        big = max(abs(v) for v in lead)
        first = next(v for v in lead if abs(v) > 1e-8 * max(big, 1e-300))
        if first < 0:
            fn.scale = -fn.scale
    return tuple(out)


def _composite(panels: int, s, w):
    """Composite Gauss rule on [0, 1] with ``panels`` equal panels."""
    edges = np.arange(panels) / panels
    return (edges[:, None] + s[None] / panels).ravel(), np.tile(w / panels, panels)


def composite_rule(count_max_lam: float, npts: int = 24):
    """Composite Gauss-Legendre rule on [0, 1] fine enough for functions with wavenumber ``lam``.

    Returns
    -------
    s, w : ndarray
    """
    s, w = np.polynomial.legendre.leggauss(npts)
    return _composite(max(4, int(count_max_lam / 4) + 2), 0.5 * (s + 1), 0.5 * w)
