"""Unit-coefficient plate matrices, assembled once per mesh and scaled per case (sweep reuse).

The plate forms are linear in their material coefficients, so for one mesh and element

* bending ``K = D [K_lap - (1 - nu) K_twist]`` (paper eq. 4; ``D = E h^3 / 12 (1 - nu^2)``), with
  ``K_lap = int lap(u) lap(v)`` and ``K_twist = int (u_xx v_yy + u_yy v_xx - 2 u_xy v_xy)``: exact for
  any ``E``, ``h`` *and* ``nu``;
* mass, spin and spin softening ``= rho h`` times their unit matrices;
* the membrane prestress per Omega^2 ``= rho h S_1(nu)``: the plane-stress displacement of the body
  force ``rho Omega^2 r`` is ``rho/E`` times that of unit density and modulus, so the stress is
  ``rho sigma_1(nu)``, independent of ``E`` and ``h`` (one plane-stress solve per ``nu``).

:func:`plate_units` keeps the :class:`PlateUnits` of the last few meshes (keyed by the mesh's node
and cell arrays and the element, so any geometry or mesh-size change misses), which is what a sweep
over material and thickness fields reuses: no basis, assembly or plane-stress solve per point.
Scaling a unit matrix agrees with a fresh assembly to rounding (tests/test_fem_units.py: 1e-14).

Example
-------
>>> from skfem import MeshTri
>>> from diskxval.meshes.rectangle import rectangle
>>> u = plate_units(MeshTri(*rectangle(0.1, 0.08, 2e-2)), "morley")
>>> u is plate_units(MeshTri(*rectangle(0.1, 0.08, 2e-2)), "morley")   # same mesh: cached
True
>>> K = u.bending(D=2.0, nu=0.3)
>>> K.shape == (u.basis.N, u.basis.N)
True
"""
from __future__ import annotations

from functools import cached_property

import numpy as np
import scipy.sparse as sp
from skfem import Basis

from diskxval.cache import LRU, array_key

from .assembly import assemble
from .elements import make_element
from .pattern import same_pattern
from .forms import bending_laplacian, bending_twist, mass, prestress, spin, spin_softening

INTORDER = {"morley": 4, "argyris": 10}  # exact for the mass-type forms (degree 2p)
CACHE_SIZE = 4  #: meshes kept per process (disk and baseplate of the last two geometries)
_CACHE = LRU("fem plate units", CACHE_SIZE)


def combine(A, a: float, B=None, b: float = 0.0) -> sp.csr_matrix:
    """``a A + b B`` as a new CSR matrix (index arrays copied: the cached units are never shared);
    entry by entry when B has A's stored pattern (one element-DOF layout), one pass over the values."""
    if B is None or same_pattern(A, B):
        data = a * A.data if B is None else a * A.data + b * B.data
        return sp.csr_matrix((data, A.indices.copy(), A.indptr.copy()), shape=A.shape)
    return sp.csr_matrix(a * A + b * B)


class PlateUnits:
    """Mesh-only data of a Kirchhoff plate part: basis and unit-coefficient matrices.

    Parameters
    ----------
    mesh : skfem.MeshTri
    element : str
        ``"morley"`` or ``"argyris"``.

    Attributes
    ----------
    basis : skfem.CellBasis
    K_lap, K_twist, M1 : scipy.sparse.csr_matrix
        ``int lap u lap v``, ``int (u_xx v_yy + u_yy v_xx - 2 u_xy v_xy)``, ``int u v``.
    """

    def __init__(self, mesh, element: str, key: tuple | None = None):
        self.mesh, self.element = mesh, element
        self.key = key or _key(mesh, element)  # identifies the mesh in caches that outlive this object
        self.elem = make_element(element)
        self.basis = Basis(mesh, self.elem, intorder=INTORDER[element])
        self.K_lap = assemble(bending_laplacian, self.basis)
        self.K_twist = assemble(bending_twist, self.basis)
        self.M1 = assemble(mass, self.basis, rho_h=1.0)
        self._release()
        self._spin = None
        self._prestress = {}  # (nu, a, b) -> (S_1, H_1)
        self.memo = {}  # geometry-only results of the parts (clamp DOFs, rigid fields, foot operators)

    def _release(self):
        """Drop the assembler's element-major copy of the basis (70 MB for the paper's Argyris disk): the
        cache keeps matrices, and the rare later assembly (spin terms) rebuilds it once."""
        if getattr(self.basis, "_fem_phi", None) is not None:
            object.__delattr__(self.basis, "_fem_phi")

    def bending(self, D: float, nu: float) -> sp.csr_matrix:
        """``D [K_lap - (1 - nu) K_twist]``: the assembled ``fem.forms.bending``."""
        return combine(self.K_lap, D, self.K_twist, -D * (1 - nu))

    def mass(self, rho_h: float) -> sp.csr_matrix:
        """Consistent mass ``rho h int u v``."""
        return combine(self.M1, rho_h)

    def free_mass(self, key: tuple, free: np.ndarray):
        """``M_1[free][:, free]`` as a block-product operator (:func:`fem.spmm.product`), kept in :attr:`memo`
        under ``("free mass",) + key`` (``key``: what ``free`` is a function of, e.g. the clamp radii)."""
        k = ("free mass",) + tuple(key)
        if k not in self.memo:
            from .spmm import product
            self.memo[k] = product(self.M1[free][:, free])
        return self.memo[k]

    def spin_units(self):
        """Unit (``rho h = 1``) spin matrix ``A_1`` and spin softening ``B_1``, assembled on first use."""
        if self._spin is None:
            self._spin = (assemble(spin, self.basis, rho_h=1.0), assemble(spin_softening, self.basis, rho_h=1.0))
            self._release()
        return self._spin

    def spin(self, rho_h: float):
        """Spin matrix ``A`` and spin softening ``B`` (``fem.forms.spin``, ``spin_softening``) at ``rho h``."""
        return tuple(combine(X, rho_h) for X in self.spin_units())

    def prestress_unit(self, disk) -> sp.csr_matrix:
        """``S_1(nu)``: the prestress matrix of unit density and thickness (one plane-stress solve per nu)."""
        return self._prestress_solve(disk)[0]

    def hub_reaction_unit(self, disk) -> np.ndarray:
        """``H_1(nu)``: the hub's (theta_x, theta_y) stiffness of unit density and thickness, from the same
        plane-stress solve as :meth:`prestress_unit` (:meth:`fem.plane_stress.SpinStress.hub_reaction`)."""
        return self._prestress_solve(disk)[1]

    def _prestress_solve(self, disk):
        from .plane_stress import SpinStress
        key = (disk.nu, disk.a, disk.b)  # the radii mark the clamped edge of the plane-stress solve
        if key not in self._prestress:
            sol = SpinStress(self.mesh, _UnitMaterial(disk.a, disk.b, disk.nu))
            self._prestress[key] = (assemble(prestress, self.basis, h=1.0, **sol.stress(self.basis)),
                                    sol.hub_reaction())
            self._release()
        return self._prestress[key]

    def prestress(self, disk) -> sp.csr_matrix:
        """Membrane geometric stiffness per (rad/s)^2, ``rho h S_1(nu)``, of the spinning annulus ``disk``."""
        return combine(self.prestress_unit(disk), disk.rho * disk.h)


class PartMatrices:
    """``K`` and ``M`` of a plate part on all its DOFs, made on first use from its mesh's units (a coupled
    build scales the projected units itself and never needs them): needs ``units`` and ``material``."""

    @cached_property
    def K(self) -> sp.csr_matrix:
        """Bending stiffness ``D [K_lap - (1 - nu) K_twist]``."""
        return self.units.bending(self.material.D, self.material.nu)

    @cached_property
    def M(self) -> sp.csr_matrix:
        """Consistent mass ``rho h M_1``."""
        return self.units.mass(self.material.rho * self.material.h)


class _UnitMaterial:
    """An annulus of unit density and modulus (the plane-stress solve of :meth:`PlateUnits.prestress`)."""

    def __init__(self, a, b, nu):
        self.a, self.b, self.nu, self.E, self.rho = a, b, nu, 1.0, 1.0


def _key(mesh, element: str) -> tuple:
    return element, array_key(mesh.p, mesh.t)


def plate_units(mesh, element: str) -> PlateUnits:
    """The :class:`PlateUnits` of this mesh and element, built on first use and then reused.

    Parameters
    ----------
    mesh : skfem.MeshTri
    element : str

    Returns
    -------
    PlateUnits
    """
    key = _key(mesh, element)
    return _CACHE.get(key, lambda: PlateUnits(mesh, element, key))


def clear():
    """Forget every cached mesh (tests, or to free memory)."""
    _CACHE.clear()
