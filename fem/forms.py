"""The physics as small pure scikit-fem forms (SI units).

Kirchhoff plate forms act on a scalar transverse field (Morley or Argyris);
the plane-stress forms act on an in-plane vector field (P2).  Coefficients
come in through ``w`` (keyword arguments of ``assemble``).

``dtheta(u, w)`` is the circumferential derivative ``d/dtheta = x d/dy - y d/dx``
about the disk centre (the origin of the disk mesh).

Example
-------
>>> from skfem import MeshTri, Basis
>>> from diskxval.fem.elements import Morley
>>> basis = Basis(MeshTri(), Morley(), intorder=4)
>>> mass.assemble(basis, rho_h=1.0).shape
(9, 9)
"""
from __future__ import annotations

from skfem import BilinearForm, LinearForm
from skfem.helpers import ddot, trace, sym_grad


def dtheta(u, w):
    """Circumferential derivative x u_y - y u_x about the origin."""
    x, y = w.x
    return x * u.grad[1] - y * u.grad[0]


@BilinearForm
def bending(u, v, w):
    """Kirchhoff bending D [nu tr(H_u) tr(H_v) + (1 - nu) H_u : H_v] (paper eq. 4), written out.

    = D [lap u lap v - (1 - nu)(u_xx v_yy + u_yy v_xx - 2 u_xy v_xy)]; explicit products are
    cheaper than the einsum behind ``ddot``.
    """
    (uxx, uxy), (_, uyy) = u.hess
    (vxx, vxy), (_, vyy) = v.hess
    return w.D * ((uxx + uyy) * (vxx + vyy) - (1 - w.nu) * (uxx * vyy + uyy * vxx - 2 * uxy * vxy))


@BilinearForm
def bending_laplacian(u, v, w):
    """lap u lap v: ``bending = D [bending_laplacian - (1 - nu) bending_twist]`` (fem.units scales these)."""
    (uxx, _), (_, uyy) = u.hess
    (vxx, _), (_, vyy) = v.hess
    return (uxx + uyy) * (vxx + vyy)


@BilinearForm
def bending_twist(u, v, w):
    """u_xx v_yy + u_yy v_xx - 2 u_xy v_xy: the part of ``bending`` weighted by -(1 - nu)."""
    (uxx, uxy), (_, uyy) = u.hess
    (vxx, vxy), (_, vyy) = v.hess
    return uxx * vyy + uyy * vxx - 2 * uxy * vxy


@BilinearForm
def mass(u, v, w):
    """Consistent mass rho h u v."""
    return w.rho_h * u * v


@BilinearForm
def spin(u, v, w):
    """A_ij = rho h int phi_i d(phi_j)/dtheta; the gyroscopic matrix is Omega (A - A^T)."""
    return w.rho_h * v * dtheta(u, w)


@BilinearForm
def spin_softening(u, v, w):
    """B_ij = rho h int dtheta(phi_i) dtheta(phi_j); enters the stiffness as -Omega^2 B."""
    return w.rho_h * dtheta(u, w) * dtheta(v, w)


@BilinearForm
def prestress(u, v, w):
    """Membrane geometric stiffness h grad(u) . sigma . grad(v) (paper eq. 7 in Cartesian form)."""
    gu, gv = u.grad, v.grad
    return w.h * (w.sxx * gu[0] * gv[0] + w.sxy * (gu[0] * gv[1] + gu[1] * gv[0]) + w.syy * gu[1] * gv[1])


@BilinearForm
def plane_stress(u, v, w):
    """Plane-stress elasticity sigma(u) : eps(v) with lam* = E nu/(1 - nu^2), mu = E/2(1 + nu)."""
    lam = w.E * w.nu / (1 - w.nu**2)
    mu = w.E / (2 * (1 + w.nu))
    eu, ev = sym_grad(u), sym_grad(v)
    return lam * trace(eu) * trace(ev) + 2 * mu * ddot(eu, ev)


@LinearForm
def centrifugal(v, w):
    """Body force rho Omega^2 (x, y) per unit volume, for Omega = 1 rad/s."""
    x, y = w.x
    return w.rho * (x * v[0] + y * v[1])


@LinearForm
def integral(v, w):
    """int phi_i dA (patch averages of w)."""
    return v


@LinearForm
def integral_dx(v, w):
    """int d(phi_i)/dx dA (patch averages of the slope w_x)."""
    return v.grad[0]


@LinearForm
def integral_dy(v, w):
    """int d(phi_i)/dy dA (patch averages of the slope w_y)."""
    return v.grad[1]
