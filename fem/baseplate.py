"""The baseplate: a Kirchhoff rectangle with per-edge supports and a foot patch.

Edges in the order x=0, y=0, x=La, y=Lb, each ``S`` (simply supported),
``C`` (clamped) or ``F`` (free).  On straight edges the exact consequences
of the support are imposed on the Argyris DOFs: S fixes ``u, u_t, u_tt``;
C fixes ``u, u_x, u_y, u_n, u_tt, u_tn``.  Morley: S fixes vertex ``u``; C adds
facet ``u_n``.

Example
-------
>>> from diskxval import load_case
>>> from skfem import MeshTri
>>> from diskxval.meshes.rectangle import rectangle
>>> case = load_case("paper")
>>> p = case.baseplate
>>> part = BasePart(MeshTri(*rectangle(p.La, p.Lb, 8e-3)), p, "morley")
>>> part.foot_operator(case.joint).shape[0]
3
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from skfem import Basis

from diskxval.meshes.rectangle import foot_cells
from .forms import integral, integral_dx, integral_dy
from .units import INTORDER, PartMatrices, plate_units
# Argyris nodal DOF rows: u, u_x, u_y, u_xx, u_xy, u_yy
_SS = {0: (0, 2, 5), 1: (0, 1, 3), 2: (0, 2, 5), 3: (0, 1, 3)}   # u, u_t, u_tt per edge
_CC = (0, 1, 2, 4)                                                 # u, u_x, u_y, u_xy ...
_TT = {0: 5, 1: 3, 2: 5, 3: 3}                                     # ... plus u_tt


class BasePart(PartMatrices):
    """Matrices of the supported baseplate.

    Parameters
    ----------
    mesh : skfem.MeshTri
        Mesh of [0, La] x [0, Lb].
    plate : diskxval.case.Baseplate
    element : str
    units : fem.units.PlateUnits, optional
        The mesh's unit-coefficient matrices (default: :func:`fem.units.plate_units`, reused).

    Attributes
    ----------
    basis : skfem.CellBasis
    K, M : scipy.sparse.csr_matrix
    fixed, free : ndarray of int
    """

    def __init__(self, mesh, plate, element: str, units=None):
        self.units = units if units is not None else plate_units(mesh, element)
        self.mesh, self.plate, self.element = self.units.mesh, plate, element
        self.material = plate  # D, nu, rho, h of K and M (PartMatrices)
        self.elem, self.basis = self.units.elem, self.units.basis
        memo = self.units.memo
        if ("fixed", plate.edges, plate.La, plate.Lb) not in memo:  # geometry only: once per mesh and supports
            memo["fixed", plate.edges, plate.La, plate.Lb] = self._fixed()
        self.fixed = memo["fixed", plate.edges, plate.La, plate.Lb]
        self.free = np.setdiff1d(np.arange(self.basis.N), self.fixed)
        #: what the matrices are of the mesh's units: K = D [K_lap - (1 - nu) K_twist], M = rho_h M_1
        self.scale = {"D": plate.D, "nu": plate.nu, "rho_h": plate.rho * plate.h}
        self.geometry_key = (self.units.key, plate.edges, plate.La, plate.Lb)  # mesh and supports

    def free_mass_unit(self):
        """``M_1`` on the free DOFs as a block-product operator (``fem.spmm``), kept per mesh and supports."""
        return self.units.free_mass(("fixed", self.plate.edges, self.plate.La, self.plate.Lb), self.free)

    @property
    def ndof(self) -> int:
        return self.basis.N

    @property
    def floating(self) -> bool:
        """No support at all: the plate has rigid-body modes."""
        return len(self.fixed) == 0

    def _edge(self, k: int):
        m, p = self.mesh, self.plate
        tol = 1e-6 * min(p.La, p.Lb)
        coord, value = [(0, 0.0), (1, 0.0), (0, p.La), (1, p.Lb)][k]
        bf = m.boundary_facets()
        on = np.all(np.abs(m.p[coord, m.facets[:, bf]] - value) < tol, axis=0)
        facets = bf[on]
        return np.unique(m.facets[:, facets]), facets

    def _fixed(self) -> np.ndarray:
        b = self.basis
        out = []
        for k, kind in enumerate(self.plate.edges):
            if kind == "F":
                continue
            nodes, facets = self._edge(k)
            if self.element == "morley":
                out.append(b.nodal_dofs[0, nodes])
                if kind == "C":
                    out.append(b.facet_dofs[0, facets])
                continue
            rows = _SS[k] if kind == "S" else _CC + (_TT[k],)
            out += [b.nodal_dofs[r, nodes] for r in rows]
            if kind == "C":
                out.append(b.facet_dofs[0, facets])
        return np.unique(np.concatenate(out)) if out else np.zeros(0, dtype=np.int64)

    def foot_operator(self, joint) -> sp.csr_matrix:
        """Rows (w_bar, w_bar_x, w_bar_y): averages of w, w_x, w_y over the foot patch.

        A foot of side 0 is a point: the values at (xi, zeta).

        Parameters
        ----------
        joint : diskxval.case.Joint

        Returns
        -------
        scipy.sparse.csr_matrix, shape (3, N)
        """
        key = ("foot", joint.xi, joint.zeta, joint.foot)
        if key not in self.units.memo:  # geometry only: once per mesh and foot
            self.units.memo[key] = self._foot_operator(joint)
        return self.units.memo[key].copy()

    def _foot_operator(self, joint) -> sp.csr_matrix:
        if joint.foot == 0:
            from .shapes import locate
            x = np.array([[joint.xi], [joint.zeta]])
            cells = locate(self.mesh, x)
            val, dx, dy = self.elem.evaluate(self.mesh, x, cells)
            cols = self.basis.element_dofs[:, cells].T
            rows = [sp.csr_matrix((v.ravel(), (np.zeros(v.size, int), cols.ravel())), shape=(1, self.ndof))
                    for v in (val, dx, dy)]
            return sp.vstack(rows).tocsr()
        if getattr(self.plate, "shape", "") == "mesh":   # a mesh file need not resolve the patch: clipped cells
            return self._clipped_foot_operator(joint)
        cells = foot_cells(self.mesh.p, self.mesh.t, joint.xi, joint.zeta, joint.foot)
        sub = Basis(self.mesh, self.elem, intorder=INTORDER[self.element], elements=cells)
        area = float(sub.dx.sum())
        rows = [f.assemble(sub) / area for f in (integral, integral_dx, integral_dy)]
        return sp.csr_matrix(np.vstack(rows))

    def _clipped_foot_operator(self, joint) -> sp.csr_matrix:
        """The foot averages integrated over the patch clipped out of each cell (``shape = "mesh"``): exact on any
        mesh (a degree-6 rule on each clipped piece covers Argyris's quintic ``w``), not only one whose edges
        include the patch's (:func:`diskxval.meshes.mesh_file.patch_quadrature`)."""
        from diskxval.meshes.mesh_file import patch_quadrature
        x, w, cells = patch_quadrature(self.mesh.p, self.mesh.t, joint.xi, joint.zeta, joint.foot)
        values = self.elem.evaluate(self.mesh, x, cells)            # (nq, nlocal) each: w, w_x, w_y
        cols = self.basis.element_dofs[:, cells].T.ravel()
        rows = [np.bincount(cols, weights=(w[:, None] * v).ravel(), minlength=self.ndof) / w.sum() for v in values]
        return sp.csr_matrix(np.vstack(rows))
