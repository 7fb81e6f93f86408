"""The FE model's own membrane prestress: plane stress in the spinning annulus.

P2 vector elements on the disk mesh, ``u = 0`` on r = a, traction-free at
r = b, body force ``rho Omega^2 (x, y)``.  Solved once for Omega = 1 rad/s;
stresses scale with Omega^2.

Example
-------
>>> from skfem import MeshTri
>>> from diskxval.meshes.annulus import annulus
>>> from diskxval.case import load_case
>>> mesh = MeshTri(*annulus(5.5e-3, 23e-3, 3e-3))
>>> sol = SpinStress(mesh, load_case("paper").disk)
>>> s = sol.stress(sol.basis)
>>> sorted(s)
['sxx', 'sxy', 'syy']
"""
from __future__ import annotations

import numpy as np
from scipy.sparse.linalg import spsolve
from skfem import Basis, ElementTriP2, ElementVector

from .forms import centrifugal, plane_stress


class SpinStress:
    """Plane-stress solution of the annulus spinning at 1 rad/s.

    Parameters
    ----------
    mesh : skfem.MeshTri
        Disk mesh centred at the origin.
    disk : diskxval.case.Disk
        Material and radii (``a`` marks the clamped inner boundary).

    Attributes
    ----------
    basis : skfem.CellBasis
        The P2 vector basis.
    u : ndarray
        Displacement DOFs [m per (rad/s)^2].
    """

    def __init__(self, mesh, disk):
        self.disk = disk
        self.basis = Basis(mesh, ElementVector(ElementTriP2()), intorder=4)
        K = plane_stress.assemble(self.basis, E=disk.E, nu=disk.nu)
        f = centrifugal.assemble(self.basis, rho=disk.rho)
        mid = mesh.p[:, mesh.facets].mean(axis=1)
        bf = mesh.boundary_facets()
        inner = bf[np.hypot(*mid[:, bf]) < 0.5 * (disk.a + disk.b)]
        fixed = self.basis.get_dofs(facets=inner).all()
        self.u = _solve(K, f, fixed, self.basis.N)

    def stress(self, basis) -> dict:
        """Cartesian stresses [Pa per (rad/s)^2] at the quadrature points of ``basis``.

        Parameters
        ----------
        basis : skfem.CellBasis
            Any basis on the same mesh (its quadrature points are used).

        Returns
        -------
        dict of ndarray, shape (nelems, nqp)
            ``sxx``, ``syy``, ``sxy``.
        """
        b = self.basis if basis is self.basis else Basis(self.basis.mesh, self.basis.elem,
                                                         quadrature=(basis.X, basis.W))
        g = b.interpolate(self.u).grad  # (2, 2, nt, nqp): g[i, j] = du_i/dx_j
        E, nu = self.disk.E, self.disk.nu
        exx, eyy, exy = g[0, 0], g[1, 1], 0.5 * (g[0, 1] + g[1, 0])
        c = E / (1 - nu**2)
        return {"sxx": c * (exx + nu * eyy), "syy": c * (eyy + nu * exx), "sxy": E / (1 + nu) * exy}


def _solve(K, f, fixed, n):
    u = np.zeros(n)
    free = np.setdiff1d(np.arange(n), fixed)
    Kc = K[free][:, free].tocsc()
    u[free] = spsolve(Kc, f[free], permc_spec="MMD_AT_PLUS_A")
    return u
