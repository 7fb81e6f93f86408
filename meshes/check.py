"""Reading, writing and checking triangle meshes (any format meshio reads).

:func:`read_mesh` returns clean ``(p, t)`` arrays or raises
:class:`diskxval.CaseError` with one line naming the file and the problem:
not triangles only, degenerate cells, folded (inverted) cells, non-manifold
edges.  Orphan nodes are removed silently.  :func:`check_annulus` and
:func:`check_rectangle` then check that the boundary is the expected one.

Example
-------
>>> import tempfile, os
>>> from diskxval.meshes.annulus import annulus
>>> p, t = annulus(1.0, 2.0, 0.5)
>>> path = os.path.join(tempfile.mkdtemp(), "a.vtu")
>>> write_mesh(path, p, t)
>>> q, s = read_mesh(path)
>>> q.shape == p.shape
True
"""
from __future__ import annotations

import contextlib
import io
from pathlib import Path

import numpy as np

from diskxval import CaseError
from diskxval.io import atomic_path
from diskxval.triangle_check import check_triangles  # noqa: F401  (importable from here as before)

IGNORED = {"vertex", "line", "line3"}  # boundary annotations (e.g. gmsh physical lines) carry no area


def write_mesh(path, p: np.ndarray, t: np.ndarray) -> None:
    """Write a triangle mesh with meshio (format from the suffix), atomically.

    Parameters
    ----------
    path : str or Path
    p : ndarray, shape (2, npoints)
    t : ndarray, shape (3, ncells)

    Example
    -------
    >>> import tempfile, os
    >>> write_mesh(os.path.join(tempfile.mkdtemp(), "x.vtu"), np.array([[0., 1, 0], [0., 0, 1]]),
    ...            np.array([[0], [1], [2]]))
    """
    import meshio
    pts = np.column_stack([p[0], p[1], np.zeros(p.shape[1])])
    with atomic_path(path) as tmp:
        meshio.write(str(tmp), meshio.Mesh(pts, [("triangle", np.asarray(t.T, dtype=np.int64))]))


def read_mesh(path) -> tuple[np.ndarray, np.ndarray]:
    """Read and check a triangle mesh.

    Parameters
    ----------
    path : str or Path
        Any file meshio reads (``.vtu``, ``.msh``, ``.xdmf`` ...).

    Returns
    -------
    p : ndarray, shape (2, npoints)
    t : ndarray of int, shape (3, ncells)

    Raises
    ------
    CaseError
        One line: ``mesh FILE: PROBLEM``.

    Example
    -------
    >>> read_mesh("/nonexistent.vtu")
    Traceback (most recent call last):
    ...
    diskxval.errors.CaseError: mesh /nonexistent.vtu: no such file
    """
    import meshio
    path = Path(path)
    if not path.exists():
        raise CaseError(f"mesh {path}: no such file")
    try:
        # meshio prints its own messages and calls sys.exit() on some unreadable files
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            m = meshio.read(str(path))
    except (Exception, SystemExit) as exc:  # many types; the user needs one line
        text = f"{type(exc).__name__}: {exc}" if not isinstance(exc, SystemExit) else "unreadable file"
        raise CaseError(f"mesh {path}: meshio cannot read it ({text})".splitlines()[0]) from None
    kinds = sorted({c.type for c in m.cells} - IGNORED - {"triangle"})
    if kinds:
        raise CaseError(f"mesh {path}: expected triangles only, found {', '.join(kinds)} cells")
    tri = [c.data for c in m.cells if c.type == "triangle"]
    if not tri:
        raise CaseError(f"mesh {path}: no triangle cells")
    pts = np.asarray(m.points, float)
    if pts.shape[1] > 2 and np.ptp(pts[:, 2]) > 1e-9 * max(np.ptp(pts[:, :2]), 1e-300):
        raise CaseError(f"mesh {path}: expected a flat mesh in the x-y plane (z varies)")
    return check_triangles(pts[:, :2].T, np.vstack(tri).T, str(path))


def boundary_nodes(t: np.ndarray) -> np.ndarray:
    """Node indices on edges used by one cell only.

    Example
    -------
    >>> boundary_nodes(np.array([[0], [1], [2]])).tolist()
    [0, 1, 2]
    """
    edges = np.sort(np.hstack([t[[0, 1]], t[[1, 2]], t[[2, 0]]]), axis=0)
    uniq, count = np.unique(edges, axis=1, return_counts=True)
    return np.unique(uniq[:, count == 1])


def check_annulus(p: np.ndarray, t: np.ndarray, a: float, b: float, name: str = "<mesh>") -> None:
    """Require the boundary to be the two circles r = a and r = b (centre at the origin).

    Raises
    ------
    CaseError
        Boundary nodes off both circles, or a circle missing.

    Example
    -------
    >>> from diskxval.meshes.annulus import annulus
    >>> check_annulus(*annulus(1.0, 2.0, 0.5), 1.0, 2.0)
    """
    r = np.hypot(*p[:, boundary_nodes(t)])
    tol = 1e-4 * (b - a)
    inner, outer = np.abs(r - a) < tol, np.abs(r - b) < tol
    if not inner.any() or not outer.any():
        raise CaseError(f"mesh {name}: expected boundaries at r = a = {a:g} and r = b = {b:g} m (disk centred at "
                        f"the origin), found boundary radii {r.min():g}..{r.max():g} m")
    off = ~(inner | outer)
    if off.any():
        raise CaseError(f"mesh {name}: {off.sum()} boundary node(s) on neither r = a = {a:g} nor r = b = {b:g} m, "
                        f"e.g. at r = {r[off][0]:g} m")


def check_rectangle(p: np.ndarray, t: np.ndarray, La: float, Lb: float, name: str = "<mesh>") -> None:
    """Require the boundary to be the rectangle [0, La] x [0, Lb] with all four edges found.

    Raises
    ------
    CaseError

    Example
    -------
    >>> from diskxval.meshes.rectangle import rectangle
    >>> check_rectangle(*rectangle(2.0, 1.0, 0.5), 2.0, 1.0)
    """
    q = p[:, boundary_nodes(t)]
    tol = 1e-4 * min(La, Lb)
    on = [np.abs(q[0]) < tol, np.abs(q[1]) < tol, np.abs(q[0] - La) < tol, np.abs(q[1] - Lb) < tol]
    if np.any(p[0] < -tol) or np.any(p[0] > La + tol) or np.any(p[1] < -tol) or np.any(p[1] > Lb + tol):
        raise CaseError(f"mesh {name}: nodes outside the baseplate [0, {La:g}] x [0, {Lb:g}] m")
    off = ~np.any(on, axis=0)
    if off.any() or not all(m.any() for m in on):
        raise CaseError(f"mesh {name}: boundary is not the rectangle [0, {La:g}] x [0, {Lb:g}] m"
                        + (f" (boundary node at {q[0][off][0]:g}, {q[1][off][0]:g})" if off.any() else ""))


def snap_to_circles(p: np.ndarray, t: np.ndarray, a: float, b: float) -> np.ndarray:
    """Put boundary nodes exactly on their circle (removes file rounding).

    Example
    -------
    >>> from diskxval.meshes.annulus import annulus
    >>> p, t = annulus(1.0, 2.0, 0.5)
    >>> bool(np.allclose(snap_to_circles(p, t, 1.0, 2.0), p))
    True
    """
    p = p.copy()
    nodes = boundary_nodes(t)
    r = np.hypot(*p[:, nodes])
    target = np.where(np.abs(r - a) < np.abs(r - b), a, b)
    p[:, nodes] *= target / r
    return p
