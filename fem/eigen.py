"""Sparse eigen-solvers of the FE model: one import for the pieces that live in modules of their own.

* :mod:`diskxval.fem.factorization` -- the factorisation backends (MKL PARDISO, SuperLU on a cached
  ordering, CHOLMOD; ``DISKXVAL_FEM_SOLVER``): :func:`factorize`, :func:`symmetric_factor`;
* :mod:`diskxval.fem.dofscale` -- the DOF scaling ``1/sqrt(diag K)`` every solve and count applies
  (Argyris derivative DOFs differ by many orders of magnitude from the value DOFs): :func:`scaled_pencil`,
  :func:`scaled`, :func:`shifted`;
* :mod:`diskxval.fem.symmetric` -- the symmetric shift-invert solve at rest, by the block Lanczos of
  fem/lanczos.py or ARPACK (``DISKXVAL_FEM_EIGENSOLVER``): :func:`solve_symmetric`;
* :mod:`diskxval.fem.gyroscopic` -- spinning or damped modes: the direct first-order solve
  :func:`solve_gyroscopic` and the rest-mode projection :class:`RestBasis`;
* :mod:`diskxval.fem.spectrum` -- Sturm / inertia counts certifying a solve: :func:`inertia`,
  :func:`check_symmetric_count`, :func:`check_gyroscopic_count`.

The names below are re-exported (the same objects), so ``fem.eigen.X`` and the module's own ``X`` are one.

Example
-------
>>> import scipy.sparse as sp
>>> K = sp.diags([4.0, 9.0, 16.0]).tocsr(); M = sp.identity(3, format="csr")
>>> w2, V = solve_symmetric(K, M, 2)
>>> w2.round(6).tolist()
[4.0, 9.0]
"""
from __future__ import annotations

# re-exports: also the helpers fem.model, the tests and the benchmarks reach through this module
from diskxval.fem.dofscale import (diagonal_positions, entry_factors, scale_factors, scale_rows, scaling_matrix,
                                   scaled, scaled_pencil, shifted)  # noqa: F401
from diskxval.fem.factorization import (BACKENDS, ORDERINGS_KEPT, ORDERINGS, PermutedLU, factor_backend,
                                        mass_product, new_ordering, pattern_ordering, pardiso_module, is_real, symmetric_lu,
                                        factorize, symmetric_factor)  # noqa: F401
from diskxval.fem.gyroscopic import RestBasis, solve_gyroscopic, upper_half
from diskxval.fem.lanczos import SEED, block_lanczos  # SEED: also the Arnoldi start vectors' (determinism)
from diskxval.fem.spectrum import GAP_TOL, check_gyroscopic_count, check_symmetric_count, count_shift, inertia
from diskxval.fem.symmetric import EIGENSOLVERS, SHIFT, eigensolver_name, arpack, solve_symmetric  # noqa: F401

__all__ = ["BACKENDS", "EIGENSOLVERS", "GAP_TOL", "SEED", "SHIFT", "RestBasis", "arpack", "block_lanczos",
           "check_gyroscopic_count", "check_symmetric_count", "count_shift", "factorize", "inertia", "scaled",
           "scaled_pencil", "shifted", "solve_gyroscopic", "solve_symmetric", "symmetric_factor", "upper_half"]

#: the re-exported objects' examples run with this module's doctests (doctest skips imported names otherwise)
__test__ = {name: globals()[name] for name in ("factorize", "inertia", "RestBasis", "arpack", "count_shift")}
