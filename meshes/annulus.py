"""Triangle meshes of the annulus a <= r <= b with every boundary node on its circle.

Rings of nodes at equally spaced radii, about ``2 pi r / h`` nodes per ring,
joined strip by strip (each triangle has two nodes on one ring and one on
the next).  Nodes on r = a and r = b lie exactly on the circles, so the
polygonal boundary converges to the circle as the mesh is refined.

Example
-------
>>> from diskxval.meshes.annulus import annulus
>>> p, t = annulus(5.5e-3, 23e-3, 2e-3)
>>> p.shape[0], t.shape[0]
(2, 3)
"""
from __future__ import annotations

import math

import numpy as np


def _strip(ia: np.ndarray, aa: np.ndarray, ib: np.ndarray, ab: np.ndarray) -> list[tuple[int, int, int]]:
    """Triangulate the strip between two closed rings (node ids and angles, ascending)."""
    na, nb = len(ia), len(ib)
    ua = np.append(aa, aa[0] + 2 * np.pi)  # unwrapped angles, one extra to close the ring
    ub = np.append(ab, ab[0] + 2 * np.pi)
    tris = []
    i = j = 0
    while i < na or j < nb:
        # advance the ring whose next node comes first in angle (keeps triangles near-equilateral)
        if j >= nb or (i < na and ua[i + 1] <= ub[j + 1]):
            tris.append((ia[i], ia[(i + 1) % na], ib[j % nb]))
            i += 1
        else:
            tris.append((ia[i % na], ib[(j + 1) % nb], ib[j]))
            j += 1
    return tris


def ring_radii(a: float, b: float, h: float, h_in: float, h_out: float, growth: float) -> np.ndarray:
    """Ring radii with spacing h_in at r = a, h_out at r = b, growing by ``growth`` towards h.

    Example
    -------
    >>> ring_radii(1.0, 2.0, 0.5, 0.5, 0.5, 1.0).tolist()
    [1.0, 1.5, 2.0]
    """
    def size(r):
        return min(h, h_in + (r - a) * (growth - 1), h_out + (b - r) * (growth - 1))

    radii = [a]
    while radii[-1] < b:
        radii.append(radii[-1] + size(radii[-1]))
    # stretch to end exactly at b, keeping the local spacing ratios
    radii = np.array(radii)
    if len(radii) > 2 and radii[-1] - b > 0.5 * (radii[-1] - radii[-2]):
        radii = radii[:-1]
    return a + (radii - a) * (b - a) / (radii[-1] - a)


def annulus(a: float, b: float, h: float, min_nodes: int = 12, h_in: float | None = None,
            h_out: float | None = None, growth: float = 1.3) -> tuple[np.ndarray, np.ndarray]:
    """Mesh the annulus a <= r <= b (centre at the origin) with elements of size about h.

    Parameters
    ----------
    a, b : float
        Inner and outer radii [m], 0 < a < b.
    h : float
        Target element size [m] (radial spacing and circumferential spacing).
    min_nodes : int
        Fewest nodes on a ring.
    h_in, h_out : float, optional
        Element size at r = a and r = b (default h): finer rings there resolve the
        circles, whose polygonal approximation limits the accuracy.
    growth : float
        Largest ratio of neighbouring ring spacings in the graded zones.

    Returns
    -------
    p : ndarray, shape (2, npoints)
        Node coordinates [m].
    t : ndarray of int, shape (3, ncells)
        Counter-clockwise triangles.

    Example
    -------
    >>> p, t = annulus(1.0, 2.0, 0.5)
    >>> float(np.hypot(*p).min()), float(np.hypot(*p).max())
    (1.0, 2.0)
    """
    if not (0 < a < b) or not (0 < h < b - a + 1e-300):
        raise ValueError(f"annulus: expected 0 < a < b and 0 < h < b - a, got a={a}, b={b}, h={h}")
    h_in = h if h_in is None else min(h_in, h)
    h_out = h if h_out is None else min(h_out, h)
    if h_in == h and h_out == h:
        nr = max(1, int(math.ceil((b - a) / h)))
        radii = a + (b - a) * np.arange(nr + 1) / nr
    else:
        radii = ring_radii(a, b, h, h_in, h_out, growth)
    radii[-1] = b
    sizes = np.minimum(np.minimum(h, h_in + (radii - a) * (growth - 1)), h_out + (b - radii) * (growth - 1))
    counts = [max(min_nodes, int(math.ceil(2 * math.pi * r / s))) for r, s in zip(radii, sizes)]
    xs, ys, rings = [], [], []
    start = 0
    for k, (r, n) in enumerate(zip(radii, counts)):
        ang = 2 * np.pi * (np.arange(n) + 0.5 * (k % 2)) / n  # stagger alternate rings
        xs.append(r * np.cos(ang))
        ys.append(r * np.sin(ang))
        rings.append((np.arange(start, start + n), ang))
        start += n
    tris = []
    for (ia, aa), (ib, ab) in zip(rings[:-1], rings[1:]):
        tris += _strip(ia, aa, ib, ab)
    p = np.vstack([np.concatenate(xs), np.concatenate(ys)])
    t = np.array(tris, dtype=np.int64).T
    return p, orient(p, t)


def orient(p: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Reorder each triangle counter-clockwise.

    Example
    -------
    >>> orient(np.array([[0., 0, 1], [0., 1, 0]]), np.array([[0], [1], [2]])).ravel().tolist()
    [0, 2, 1]
    """
    t = t.copy()
    d1 = p[:, t[1]] - p[:, t[0]]
    d2 = p[:, t[2]] - p[:, t[0]]
    neg = d1[0] * d2[1] - d1[1] * d2[0] < 0
    t[1, neg], t[2, neg] = t[2, neg], t[1, neg].copy()
    return t


def standard_annulus(a: float, b: float, h: float, refine: float = 4.0) -> tuple[np.ndarray, np.ndarray]:
    """The FE model's disk mesh for a size h: rings graded to h/refine at the clamp and 2h/refine at the rim.

    The polygonal circles limit the accuracy (error ~ (boundary spacing)^2, the clamp the
    most), so the boundary rings are finer than the interior.  The FE model uses
    ``refine = 4`` for Morley (whose own error needs the interior resolved too) and 8 for
    Argyris (whose error is almost all boundary geometry).

    Parameters
    ----------
    a, b, h : float
        Radii and interior element size [m].
    refine : float
        Interior size over the clamp-ring spacing.

    Returns
    -------
    p, t : ndarray

    Example
    -------
    >>> p, t = standard_annulus(5.5e-3, 23e-3, 3e-3)
    >>> int(np.isclose(np.hypot(*p), 5.5e-3).sum())  # ceil(2 pi a / (h/4)) nodes on the clamp
    47
    """
    return annulus(a, b, h, h_in=h / refine, h_out=2 * h / refine)
