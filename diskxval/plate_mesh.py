"""A baseplate's triangle mesh with what the FE model needs to find on it (the generated outline meshes,
:mod:`diskxval.meshes.outline`, and a user's mesh file, :mod:`diskxval.plate_mesh_file`, both give one).

Example
-------
>>> import numpy as np
>>> m = OutlineMesh(np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]), np.array([[0], [1], [2]]), np.array([-1]))
>>> m.area()
0.5
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class OutlineMesh:
    """A baseplate mesh with what the FE model needs to find on it.

    Attributes
    ----------
    p : ndarray, shape (2, npoints)
    t : ndarray, shape (3, ncells)
    region : ndarray of int, shape (ncells,)
        Index of the ``baseplate.regions`` entry each cell belongs to (-1: the plate's own properties).
    curves : dict
        ``"edge:K"`` / ``"hole:K"`` / ``"outline"`` -> indices of the boundary facets (``skfem`` facet numbering
        of ``MeshTri(p, t)``) on that curve.
    points : tuple of int
        The node of each ``baseplate.supports`` entry of kind ``point`` (in order).
    """
    p: np.ndarray
    t: np.ndarray
    region: np.ndarray
    curves: dict = field(default_factory=dict)
    points: tuple = ()
    #: the ``skfem.MeshTri`` of ``p, t`` with its facets built (the classification's, reused by the FE)
    mesh: object = field(default=None, compare=False, repr=False)

    def area(self) -> float:
        """Total area of the cells [m^2]."""
        e1 = self.p[:, self.t[1]] - self.p[:, self.t[0]]
        e2 = self.p[:, self.t[2]] - self.p[:, self.t[0]]
        return float(0.5 * np.abs(e1[0] * e2[1] - e1[1] * e2[0]).sum())
