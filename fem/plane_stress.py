"""The FE model's own membrane prestress: plane stress in the spinning annulus.

P2 vector elements on the disk mesh, ``u = 0`` on r = a, traction-free at
r = b, body force ``rho Omega^2 (x, y)``.  Solved once for Omega = 1 rad/s;
stresses scale with Omega^2.

:meth:`SpinStress.hub_reaction` is the hub's share of the prestress (docs/physics.md "Hub
reaction"): the disk's pull on the hub is the discrete clamp reaction ``f - K u`` on the fixed
DOFs, and a tilt of the rigid hub moves its rim against these (dead) forces at second order.
Using the discrete reaction, not the computed ``sigma_r(a)``, makes it cancel the disk's own
prestress of a rigid tilt exactly (the test field ``x_j e_i`` is in the P2 space).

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
        self._fixed, self._reaction = fixed, (f - K @ self.u)[fixed]  # the disk's pull on the hub

    def hub_reaction(self) -> np.ndarray:
        """The hub's stiffness on ``(theta_x, theta_y)`` [N m / rad per (rad/s)^2, per unit thickness].

        With the disk's clamp forces ``F_k`` at the clamp DOF locations ``x_k`` (in-plane, dead),
        a hub rotation ``phi = (theta_x, theta_y, 0)`` moves ``x_k`` by ``1/2 phi x (phi x x_k)`` at
        second order, so the forces' potential is ``1/2 phi^T H phi`` with
        ``H = (sum F . x) I - sym(sum F x^T)``.  An axisymmetric pull ``f`` per unit rim length gives
        ``H = pi a^2 f I``.

        Returns
        -------
        ndarray, shape (2, 2)
        """
        dofs = self.basis.dofs  # ElementVector(P2): row 0 of the nodal and facet DOFs is u_x, row 1 u_y
        xy = self.basis.doflocs[:, self._fixed]
        F = np.zeros((2, self._fixed.size))
        is_x = np.isin(self._fixed, np.concatenate([dofs.nodal_dofs[0], dofs.facet_dofs[0]]))
        F[0, is_x], F[1, ~is_x] = self._reaction[is_x], self._reaction[~is_x]
        m = F @ xy.T  # sum F_a x_b over the clamp DOFs
        return np.trace(m) * np.eye(2) - 0.5 * (m + m.T)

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
