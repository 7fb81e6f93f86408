"""The reduced model's ``diskxval.modes.Observer``: DOFs -> physical displacements.

``disk(r, theta)`` gives the absolute ``W`` in the space-fixed frame (hub rigid
motion included, docs/physics.md), ``base(x, y)`` the plate ``w_B``, ``spindle()``
the 5 spindle coordinates; each a dense ``(npoints, ndof)`` array, or ``None``
for a part the system lacks.  Evaluations are cached per point set (the labels
of a Campbell sweep reuse the same grid at every speed).
"""
from __future__ import annotations

import numpy as np

from .cache import memo
from .disk import disk_field


class ReducedObserver:
    """Linear maps from the reduced DOFs to observed fields.

    Parameters
    ----------
    assembly : reduced.assemble.Assembly
    """

    def __init__(self, assembly):
        self.assembly = assembly
        self.ndof = assembly.ndof
        self._cache = {}

    def _cached(self, key, make):
        """Evaluate ``make()`` once per point set; results are read-only."""
        key = (key[0],) + tuple(np.ascontiguousarray(k).tobytes() for k in key[1:])
        if key not in self._cache:
            if len(self._cache) > 16:
                self._cache.clear()
            out = make()
            if out is not None:
                out.setflags(write=False)
            self._cache[key] = out
        return self._cache[key]

    def disk(self, r, theta):
        """``W(r, theta)`` per DOF, shape (npoints, ndof); None without a disk."""
        a = self.assembly
        if "disk" not in a.slices:
            return None
        r, theta = np.broadcast_arrays(np.asarray(r, float).ravel(), np.asarray(theta, float).ravel())

        def make():
            out = np.zeros((r.size, self.ndof))
            nd = a.disk.nd
            rigid = "spindle" in a.slices
            full = memo(a.disk.evaluations, (np.ascontiguousarray(r).tobytes(), np.ascontiguousarray(theta).tobytes(),
                                             rigid), lambda: disk_field(a.disk, r, theta, rigid=rigid))
            out[:, :nd] = full[:, :nd]
            if "spindle" in a.slices:
                out[:, a.slices["spindle"]] = full[:, nd:]
            return out
        return self._cached(("disk", r, theta), make)

    def base(self, x, y):
        """``w_B(x, y)`` per DOF, shape (npoints, ndof); None without a baseplate."""
        a = self.assembly
        if "base" not in a.slices:
            return None
        x, y = np.broadcast_arrays(np.asarray(x, float).ravel(), np.asarray(y, float).ravel())

        def make():
            out = np.zeros((x.size, self.ndof))
            out[:, a.slices["base"]] = a.plate.evaluate_on(x, y)  # shared by the plate's scaled copies
            return out
        return self._cached(("base", x, y), make)

    def spindle(self):
        """``(z, x, y, theta_x, theta_y)`` per DOF, shape (5, ndof); None without a spindle."""
        a = self.assembly
        if "spindle" not in a.slices:
            return None

        def make():
            out = np.zeros((5, self.ndof))
            out[:, a.slices["spindle"]] = np.eye(5)
            return out
        return self._cached(("spindle",), make)
