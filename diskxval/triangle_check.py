"""The checks every triangle mesh a user gives passes (a ``fem.mesh`` file, a ``shape = "mesh"`` baseplate):
indices, finite nodes, no degenerate, folded or non-manifold cells; orphan nodes dropped, cells made
counter-clockwise.  In the core package because the case's own checks read a baseplate's mesh file.
"""
from __future__ import annotations

import numpy as np

from diskxval.errors import CaseError


def check_triangles(p: np.ndarray, t: np.ndarray, name: str = "<mesh>") -> tuple[np.ndarray, np.ndarray]:
    """Check cells; drop orphan nodes; orient triangles counter-clockwise.

    Parameters
    ----------
    p : ndarray, shape (2, npoints)
    t : ndarray, shape (3, ncells)
    name : str
        Used in the error message.

    Returns
    -------
    p, t : the cleaned mesh.

    Raises
    ------
    CaseError
        Degenerate, folded or non-manifold cells, bad indices.

    Example
    -------
    >>> check_triangles(np.array([[0., 1, 2], [0., 0, 0]]), np.array([[0], [1], [2]]))
    Traceback (most recent call last):
    ...
    diskxval.errors.CaseError: mesh <mesh>: 1 degenerate cell(s) (zero area), first is cell 0
    """
    t = np.asarray(t, dtype=np.int64)
    p = np.asarray(p, float)
    if t.min() < 0 or t.max() >= p.shape[1]:
        raise CaseError(f"mesh {name}: cell node index out of range 0..{p.shape[1] - 1}")
    if not np.isfinite(p).all():
        raise CaseError(f"mesh {name}: non-finite node coordinates")
    used = np.unique(t)
    if len(used) < p.shape[1]:  # orphan nodes: renumber
        new = -np.ones(p.shape[1], dtype=np.int64)
        new[used] = np.arange(len(used))
        p, t = p[:, used], new[t]
    e = [p[:, t[(k + 1) % 3]] - p[:, t[k]] for k in range(3)]
    area2 = e[0][0] * (-e[2][1]) - e[0][1] * (-e[2][0])
    longest2 = np.max([np.sum(d * d, axis=0) for d in e], axis=0)
    bad = np.flatnonzero(np.abs(area2) <= 1e-10 * longest2)
    if len(bad):
        raise CaseError(f"mesh {name}: {len(bad)} degenerate cell(s) (zero area), first is cell {bad[0]}")
    t = t.copy()
    neg = area2 < 0
    t[1, neg], t[2, neg] = t[2, neg], t[1, neg].copy()
    edges = np.sort(np.hstack([t[[0, 1]], t[[1, 2]], t[[2, 0]]]), axis=0)
    opposite = np.hstack([t[2], t[0], t[1]])
    key = edges[0] * p.shape[1] + edges[1]
    order = np.argsort(key, kind="stable")
    uniq, first, count = np.unique(key[order], return_index=True, return_counts=True)
    if count.max() > 2:
        raise CaseError(f"mesh {name}: non-manifold edge shared by {count.max()} cells "
                        f"(nodes {uniq[count.argmax()] // p.shape[1]}, {uniq[count.argmax()] % p.shape[1]})")
    # an interior edge must have its two opposite nodes on opposite sides, else the cells fold over
    pair = first[count == 2]
    k1, k2 = order[pair], order[pair + 1]
    a, b = p[:, edges[0, k1]], p[:, edges[1, k1]]
    side = [(b[0] - a[0]) * (p[1, opposite[k]] - a[1]) - (b[1] - a[1]) * (p[0, opposite[k]] - a[0]) for k in (k1, k2)]
    folded = np.flatnonzero(side[0] * side[1] >= 0)
    if len(folded):
        cell = k1[folded[0]] % t.shape[1]
        raise CaseError(f"mesh {name}: {len(folded)} inverted (folded) cell pair(s), first at cell {cell}")
    return p, t
