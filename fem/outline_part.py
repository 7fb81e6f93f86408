"""The FE baseplate of a general plate (issue 23, part 3): gmsh mesh, per-cell thickness and material, supports.

The plate of ``shape = "outline"`` is meshed by :func:`diskxval.meshes.outline.outline_mesh`; each cell takes
the properties of the region it lies in (the plate's own elsewhere), so the bending stiffness and the mass
are assembled with cell-wise coefficients ``D = E h^3 / 12 (1 - nu^2)``, ``nu`` and ``rho h`` (the forms of
:mod:`diskxval.fem.forms`, unchanged).  The supports become the reduction ``q = R q_r`` of
:mod:`diskxval.fem.plate_supports`; point springs add diagonal stiffness.

The part offers what the rectangle's :class:`diskxval.fem.baseplate.BasePart` offers to the coupling: ``units``
with ``K_lap`` (here the whole bending stiffness, its coefficients inside), ``K_twist`` (zero) and ``M1`` (the
mass, ``rho h`` inside), so ``scale = {D: 1, nu: 1, rho_h: 1}`` makes the coupling's
``D [K_lap - (1 - nu) K_twist]`` and ``rho_h M1`` these matrices; and ``R`` in place of the free-DOF list.

Example
-------
>>> from diskxval import load_case
>>> case = load_case("paper", ["baseplate.shape=outline", "baseplate.outline={circle = [0.03, 0.03, 0.04]}",
...                            'baseplate.supports=[{kind = "clamped", on = "outline"}]', "fem.element=morley"])
>>> part = outline_part(case, 6e-3)
>>> bool(part.R.shape[0] == part.ndof > part.R.shape[1]), part.floating
(True, False)
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from skfem import MeshTri

from diskxval.cache import LRU, array_key

from .assembly import assemble
from .baseplate import BasePart
from .forms import bending, mass
from .plate_supports import reduction
from .units import PlateUnits

_UNITS = LRU("fem outline plate units", 4)


class RegionUnits(PlateUnits):
    """:class:`fem.units.PlateUnits` of a plate whose coefficients vary by cell: ``K_lap`` is the bending
    stiffness with ``D``, ``nu`` per cell, ``K_twist`` is zero, ``M1`` is the mass with ``rho h`` per cell."""

    def __init__(self, mesh, element: str, key: tuple, D, nu, rho_h):
        from .elements import make_element
        from skfem import Basis
        from .units import INTORDER
        self.mesh, self.element, self.key = mesh, element, key
        self.elem = make_element(element)
        self.basis = Basis(mesh, self.elem, intorder=INTORDER[element])
        nq = self.basis.dx.shape[1]
        cell = lambda c: np.repeat(np.asarray(c, float)[:, None], nq, axis=1)   # (ncells, nqp)
        self.K_lap = assemble(bending, self.basis, D=cell(D), nu=cell(nu))
        self.K_twist = sp.csr_matrix(self.K_lap.shape)
        self.M1 = assemble(mass, self.basis, rho_h=cell(rho_h))
        self._release()
        self._spin, self._prestress, self.memo = None, {}, {}


def cell_properties(plate, region, thickness=None) -> dict:
    """``D``, ``nu``, ``rho_h`` [SI] of each cell from its region index (-1: the plate's own; ``thickness``: a mesh
    file's per-cell ``h`` in place of the plate's, regions still win)."""
    props = {k: np.full(region.shape, getattr(plate, k), float) for k in ("h", "E", "rho", "nu")}
    if thickness is not None:
        props["h"] = np.array(thickness, float)
    for k, reg in enumerate(plate.regions):
        sel = region == k
        for name in ("h", "E", "rho", "nu"):
            v = getattr(reg, name)
            if not np.isnan(v):
                props[name][sel] = v
    h, E, rho, nu = (props[k] for k in ("h", "E", "rho", "nu"))
    return {"D": E * h**3 / (12 * (1 - nu**2)), "nu": nu, "rho_h": rho * h}


class OutlinePart(BasePart):
    """Matrices, reduction and foot operator of a general baseplate (see the module docstring).

    Parameters
    ----------
    om : diskxval.meshes.outline.OutlineMesh
    plate : diskxval.case.Baseplate
    element : str

    Attributes
    ----------
    R : scipy.sparse.csr_matrix
        ``q = R q_r``: the supports' reduction.
    springs : list of (dof, stiffness)
    floating : bool
        No support at all: the plate has rigid-body modes.
    """

    def __init__(self, om, plate, element: str):
        mesh = om.mesh if getattr(om, "mesh", None) is not None else MeshTri(om.p, om.t)
        props = cell_properties(plate, om.region, getattr(om, "thickness", None))
        key = (element, array_key(om.p, om.t), array_key(*(props[k] for k in ("D", "nu", "rho_h"))))
        self.units = _UNITS.get(key, lambda: RegionUnits(mesh, element, key, **props))
        self.mesh, self.plate, self.element, self.om = self.units.mesh, plate, element, om
        self.material = plate
        self.elem, self.basis = self.units.elem, self.units.basis
        memo = self.units.memo
        if ("reduction", plate.supports) not in memo:
            memo["reduction", plate.supports] = reduction(self.basis, self.mesh, om, plate, element)
        self.R, self.springs, n_constrained = memo["reduction", plate.supports]
        self._floating = n_constrained == 0 and not self.springs
        self.free = None   # the coupling uses R (not a list of free DOFs)
        self.scale = {"D": 1.0, "nu": 1.0, "rho_h": 1.0}   # the coefficients are inside the units
        self.geometry_key = (self.units.key, plate.supports)

    @property
    def floating(self) -> bool:
        """No support and no spring: the plate has rigid-body modes."""
        return self._floating

    @property
    def n_reduced(self) -> int:
        """Generalised coordinates of the plate after the supports."""
        return self.R.shape[1]

    def spring_matrix(self) -> sp.csr_matrix:
        """The point springs on the plate's full DOFs (diagonal)."""
        n = self.ndof
        if not self.springs:
            return sp.csr_matrix((n, n))
        d, k = zip(*self.springs)
        return sp.csr_matrix((k, (d, d)), shape=(n, n))

    def free_mass_unit(self):
        """``R^T M1 R`` as a block-product operator (``fem.spmm``): the plate's mass on its reduced coordinates."""
        k = ("reduced mass", self.plate.supports)
        if k not in self.units.memo:
            from .spmm import product
            self.units.memo[k] = product(sp.csr_matrix(self.R.T @ self.units.M1 @ self.R))
        return self.units.memo[k]


def outline_part(case, h: float | None = None) -> OutlinePart:
    """The :class:`OutlinePart` of a case's general baseplate, meshed at ``h`` (default ``fem.mesh_size``)."""
    from diskxval.meshes.outline import outline_mesh
    from .geometry import BOUNDARY_REFINE
    h = case.fem.mesh_size if h is None else h
    if case.baseplate.shape == "mesh":   # a user's mesh file: its own triangles, whatever h
        from diskxval.meshes.mesh_file import read_plate_mesh
        om = read_plate_mesh(case.baseplate, case.joint)
    else:
        om = outline_mesh(case.baseplate, case.joint, h, curve_refine=BOUNDARY_REFINE[case.fem.element])
    return OutlinePart(om, case.baseplate, case.fem.element)
