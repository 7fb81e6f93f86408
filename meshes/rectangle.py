"""Triangle meshes of the baseplate rectangle with the foot patch resolved.

A tensor grid whose lines include the edges of the square foot patch (side
``foot`` centred at ``(xi, zeta)``) -- or the foot point itself when
``foot = 0`` -- so the patch is an exact union of triangles; each grid cell
is split along alternating diagonals.

Example
-------
>>> from diskxval.meshes.rectangle import rectangle
>>> p, t = rectangle(74e-3, 53e-3, 4e-3, foot=(26.5e-3, 26.5e-3, 4e-3))
>>> p.shape[0], t.shape[0]
(2, 3)
"""
from __future__ import annotations

import math

import numpy as np


def _axis(length: float, centre: float, side: float, h: float) -> np.ndarray:
    breaks = [0.0, centre - side / 2, centre + side / 2, length] if side > 0 else [0.0, centre, length]
    pieces = []
    for lo, hi in zip(breaks[:-1], breaks[1:]):
        n = max(1, int(math.ceil((hi - lo) / h - 1e-9)))
        pieces.append(lo + (hi - lo) * np.arange(n) / n)
    pieces.append([length])
    return np.concatenate(pieces)


def rectangle(La: float, Lb: float, h: float, foot: tuple[float, float, float] | None = None
              ) -> tuple[np.ndarray, np.ndarray]:
    """Mesh [0, La] x [0, Lb] with elements of size about h.

    Parameters
    ----------
    La, Lb : float
        Side lengths along x and y [m].
    h : float
        Target element size [m].
    foot : (xi, zeta, side), optional
        Foot patch to resolve (side 0: put a node at (xi, zeta)).

    Returns
    -------
    p : ndarray, shape (2, npoints)
    t : ndarray of int, shape (3, ncells)

    Example
    -------
    >>> p, t = rectangle(2.0, 1.0, 0.5)
    >>> t.shape[1]
    16
    """
    if not (La > 0 and Lb > 0 and h > 0):
        raise ValueError(f"rectangle: expected La, Lb, h > 0, got {La}, {Lb}, {h}")
    xi, zeta, side = foot if foot is not None else (La / 2, Lb / 2, 0.0)
    x = _axis(La, xi, side, h) if foot is not None else _axis(La, La / 2, 0.0, h)
    y = _axis(Lb, zeta, side, h) if foot is not None else _axis(Lb, Lb / 2, 0.0, h)
    nx, ny = len(x), len(y)
    X, Y = np.meshgrid(x, y, indexing="ij")
    p = np.vstack([X.ravel(), Y.ravel()])
    idx = np.arange(nx * ny).reshape(nx, ny)
    i, j = np.meshgrid(np.arange(nx - 1), np.arange(ny - 1), indexing="ij")
    i, j = i.ravel(), j.ravel()
    a, b, c, d = idx[i, j], idx[i + 1, j], idx[i + 1, j + 1], idx[i, j + 1]
    alt = (i + j) % 2 == 1  # alternate the diagonal: no preferred direction
    t1 = np.where(alt, [a, b, d], [a, b, c])
    t2 = np.where(alt, [b, c, d], [a, c, d])
    t = np.hstack([t1, t2]).astype(np.int64)
    return p, t


def foot_cells(p: np.ndarray, t: np.ndarray, xi: float, zeta: float, side: float) -> np.ndarray:
    """Indices of the triangles inside the square foot patch (by centroid).

    Example
    -------
    >>> p, t = rectangle(2.0, 2.0, 0.5, foot=(1.0, 1.0, 1.0))
    >>> len(foot_cells(p, t, 1.0, 1.0, 1.0))
    8
    """
    c = p[:, t].mean(axis=1)
    return np.flatnonzero((np.abs(c[0] - xi) < side / 2) & (np.abs(c[1] - zeta) < side / 2))
