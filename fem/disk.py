"""The disk: a Kirchhoff annulus (Morley or Argyris) on its own mesh, centred at the origin.

Assembles, on the *absolute* transverse displacement W (docs/physics.md):
bending ``K``, consistent mass ``M``, the spin matrix ``A`` (gyroscopic
``G = Omega (A - A^T)``), the spin softening ``B`` (``-Omega^2 B``) and the
membrane geometric stiffness per Omega^2 ``S`` from the FE's own
plane-stress solve.  The inner edge r = a is tied to the rigid hub:
``W = z + y theta_x - x theta_y`` there, i.e. the clamp DOFs (``u`` and,
for Argyris, ``u_x, u_y``; ``u_n`` on facets) equal the rigid field's, and the
Argyris second-derivative DOFs stay free (DESIGN 3.8).

Example
-------
>>> from diskxval import load_case
>>> from skfem import MeshTri
>>> from diskxval.meshes.annulus import annulus
>>> case = load_case("paper")
>>> part = DiskPart(MeshTri(*annulus(case.disk.a, case.disk.b, 3e-3)), case.disk, "morley")
>>> part.rigid.shape[1]
3
"""
from __future__ import annotations

import numpy as np

from .elements import facet_normals
from .units import INTORDER, PartMatrices, plate_units  # noqa: F401  (INTORDER re-exported)


class DiskPart(PartMatrices):
    """Matrices of the clamped-at-the-hub annulus.

    Parameters
    ----------
    mesh : skfem.MeshTri
        Annulus mesh centred at the origin, boundary nodes on r = a and r = b.
    disk : diskxval.case.Disk
    element : str
        ``"morley"`` or ``"argyris"``.
    units : fem.units.PlateUnits, optional
        The mesh's unit-coefficient matrices (default: :func:`fem.units.plate_units`, reused for
        every disk on the same mesh; only the material and thickness scalings are per part).

    Attributes
    ----------
    basis : skfem.CellBasis
    K, M, A, B, S : scipy.sparse.csr_matrix
        Bending, mass, spin, spin softening, prestress (per (rad/s)^2), on all disk DOFs.
    rigid : ndarray, shape (N, 3)
        DOF vectors of the rigid fields for unit (z, theta_x, theta_y).
    clamped : ndarray of int
        DOFs fixed by the hub (equal to the rigid field there).
    free : ndarray of int
        All other DOFs (the elastic w_D).
    """

    def __init__(self, mesh, disk, element: str, units=None):
        self.units = units if units is not None else plate_units(mesh, element)
        self.mesh, self.disk, self.element = self.units.mesh, disk, element
        self.material = disk  # D, nu, rho, h of K and M (PartMatrices)
        self.basis = self.units.basis
        self._spin = None
        memo = self.units.memo
        if ("clamped", disk.a, disk.b) not in memo:  # geometry only: once per mesh
            memo["rigid"] = self._rigid()
            memo["clamped", disk.a, disk.b] = self._clamped()
        self.rigid, self.clamped = memo["rigid"], memo["clamped", disk.a, disk.b]
        self.free = np.setdiff1d(np.arange(self.basis.N), self.clamped)
        #: what the matrices are of the mesh's units: K = D [K_lap - (1 - nu) K_twist], M = rho_h M_1
        self.scale = {"D": disk.D, "nu": disk.nu, "rho_h": disk.rho * disk.h}
        self.geometry_key = (self.units.key, disk.a, disk.b)  # mesh and clamp: what the DOF maps depend on

    def free_mass_unit(self):
        """``M_1`` on the elastic DOFs as a block-product operator (``fem.spmm``), kept per mesh and clamp."""
        return self.units.free_mass(("clamped", self.disk.a, self.disk.b), self.free)

    def _spin_matrices(self):
        # only needed when spinning: scaled from the mesh's unit matrices on first use
        if self._spin is None:
            self._spin = self.units.spin(self.disk.rho * self.disk.h) + (self.units.prestress(self.disk),)
        return self._spin

    @property
    def A(self):
        """Spin matrix rho h int phi_i dtheta(phi_j) (gyroscopic G = Omega (A - A^T))."""
        return self._spin_matrices()[0]

    @property
    def B(self):
        """Spin softening rho h int dtheta(phi_i) dtheta(phi_j) (stiffness -Omega^2 B)."""
        return self._spin_matrices()[1]

    @property
    def S(self):
        """Membrane geometric stiffness per (rad/s)^2 from the FE plane-stress solve."""
        return self._spin_matrices()[2]

    @property
    def ndof(self) -> int:
        """Number of disk DOFs (before the clamp)."""
        return self.basis.N

    def _rigid(self) -> np.ndarray:
        """Interpolants of W = 1, y, -x (exact: linear fields lie in P2 and P5)."""
        b, m = self.basis, self.mesh
        R = np.zeros((b.N, 3))
        x, y = m.p
        nd = b.nodal_dofs
        R[nd[0], 0], R[nd[0], 1], R[nd[0], 2] = 1.0, y, -x
        if self.element == "argyris":  # u_x, u_y of y (theta_x) and -x (theta_y)
            R[nd[2], 1] = 1.0
            R[nd[1], 2] = -1.0
        n = facet_normals(m)
        fd = b.facet_dofs[0]
        R[fd, 1] = n[1]
        R[fd, 2] = -n[0]
        return R

    def _clamped(self) -> np.ndarray:
        m, b = self.mesh, self.basis
        bf = m.boundary_facets()
        mid = m.p[:, m.facets[:, bf]].mean(axis=1)
        inner = bf[np.hypot(*mid) < 0.5 * (self.disk.a + self.disk.b)]
        nodes = np.unique(m.facets[:, inner])
        rows = [0, 1, 2] if self.element == "argyris" else [0]  # u (u_x, u_y); second derivatives free
        dofs = [b.nodal_dofs[k, nodes] for k in rows] + [b.facet_dofs[0, inner]]
        return np.unique(np.concatenate(dofs))

    def mass_total(self) -> float:
        """FE mass of the disk [kg] (1^T M 1 over the polygonal domain)."""
        return self.scale["rho_h"] * self._rigid_gram()[0, 0]

    def tilt_inertia(self) -> float:
        """FE diametral inertia of the disk about x [kg m^2]."""
        return self.scale["rho_h"] * self._rigid_gram()[1, 1]

    def _rigid_gram(self) -> np.ndarray:
        """``R^T M_1 R`` of the unit rigid fields (geometry only: once per mesh)."""
        memo = self.units.memo
        if "rigid gram" not in memo:
            memo["rigid gram"] = self.rigid.T @ (self.units.M1 @ self.rigid)
        return memo["rigid gram"]
