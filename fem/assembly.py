"""Fast assembly of scalar bilinear forms, the forms themselves unchanged.

A ``@BilinearForm`` of ``fem.forms`` is a sum of products of components of
``u`` and ``v`` (value, gradient, Hessian) with coefficient fields.  Calling
the form on unit *probe* fields ``E_a`` (component ``a`` equal to one, the rest
zero) gives each coefficient ``c_ab(x)`` -- 49 cheap calls instead of one call
per pair of basis functions (441 for Argyris).  The element matrices are then
batched matrix products over the quadrature points:

    K_e[t, i, j] = sum_ab sum_q c_ab[t, q] dx[t, q] v_b[i, t, q] u_a[j, t, q]

Same matrix as ``form.assemble(basis)`` (tests/test_fem_solvers.py checks it to
1e-12); the two are timed side by side in ``benchmarks/bench_kernels.py`` (docs/fem.md).

Example
-------
>>> from skfem import MeshTri, Basis
>>> from diskxval.fem.elements import Morley
>>> from diskxval.fem.forms import mass
>>> b = Basis(MeshTri(), Morley(), intorder=4)
>>> float(abs(assemble(mass, b, rho_h=1.0) - mass.assemble(b, rho_h=1.0)).max()) < 1e-14
True
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from skfem.assembly.form.form import FormExtraParams
from skfem.element.discrete_field import DiscreteField

# components: value, u_x, u_y, u_xx, u_xy, u_yx, u_yy
NCOMP = 7


def _components(field) -> np.ndarray:
    """(7, nt, nq) components of one basis function's DiscreteField."""
    return np.concatenate([np.asarray(field)[None], field.grad, field.hess.reshape((4,) + field.shape)])


def _probe(a: int, shape) -> DiscreteField:
    comp = np.zeros((NCOMP,) + shape)
    comp[a] = 1.0
    return DiscreteField(value=comp[0], grad=comp[1:3], hess=comp[3:7].reshape((2, 2) + shape))


def _element_major(basis) -> np.ndarray:
    """All basis components as (7, nt, nbasis, nq), cached on the basis (built once)."""
    phi = getattr(basis, "_fem_phi", None)
    if phi is None:
        first = np.asarray(basis.basis[0][0])
        phi = np.empty((NCOMP, first.shape[0], len(basis.basis), first.shape[1]))
        for i, b in enumerate(basis.basis):
            phi[:, :, i, :] = _components(b[0])
        object.__setattr__(basis, "_fem_phi", phi)
    return phi


def assemble(form, basis, **params) -> sp.csr_matrix:
    """Assemble a scalar bilinear form (linear in each of u, v) on a plate basis.

    Parameters
    ----------
    form : skfem.BilinearForm
        One of ``fem.forms`` (uses ``u``, ``u.grad``, ``u.hess`` and ``w`` coefficients).
    basis : skfem.CellBasis
        A Morley or Argyris basis.
    **params
        Coefficients, as for ``form.assemble``.

    Returns
    -------
    scipy.sparse.csr_matrix, shape (basis.N, basis.N)
        Rows: test functions v; columns: trial functions u (skfem's convention).
    """
    shape = basis.dx.shape
    w = FormExtraParams({**basis.default_parameters(), **form._normalize_asm_kwargs(dict(params), basis)})
    probes = [_probe(a, shape) for a in range(NCOMP)]
    phi = _element_major(basis)  # (7, nt, nbasis, nq)
    nt, nb = phi.shape[1], phi.shape[2]
    Ke = np.zeros((nt, nb, nb))
    for a in range(NCOMP):          # trial component
        for c in range(NCOMP):      # test component
            coef = np.asarray(form.form(probes[a], probes[c], w), float)
            if not np.any(coef):
                continue
            cdx = np.broadcast_to(coef, shape) * basis.dx
            Ke += np.matmul(phi[c] * cdx[:, None, :], phi[a].transpose(0, 2, 1))  # (nt, test, trial)
    dofs = basis.element_dofs  # (nbasis, nt)
    rows = np.broadcast_to(dofs.T[:, :, None], Ke.shape).ravel()
    cols = np.broadcast_to(dofs.T[:, None, :], Ke.shape).ravel()
    return sp.coo_matrix((Ke.ravel(), (rows, cols)), shape=(basis.N, basis.N)).tocsr()
