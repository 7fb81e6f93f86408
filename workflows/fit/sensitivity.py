"""Frequency sensitivities df/dp and what the data can identify.

**Eigenvalue derivatives of the reduced model.**  At rest the reduced model's modes solve
``(lambda^2 M + lambda C + K) phi = 0`` with symmetric ``M, C, K``, so the left and right eigenvectors
coincide (plain transpose) and::

    d lambda / dp = - phi^T (lambda^2 dM/dp + lambda dC/dp + dK/dp) phi / phi^T (2 lambda M + C) phi

(undamped: ``d(omega^2)/dp = phi^T (dK/dp - omega^2 dM/dp) phi`` for ``phi^T M phi = 1``), and
``df/dp = Im(d lambda/dp) / 2 pi``.  The parameter-derivative matrices ``dM/dp, dC/dp, dK/dp`` are
**central differences of the assembled matrices** at ``p (1 +- h)``, ``h =``
:data:`MATRIX_STEP` -- exact derivatives of the discrete model as long as its DOF count does not
change.  Inside a repeated-frequency cluster (relative gap below :data:`CLUSTER_GAP`, e.g. the cos/sin
pair of an axisymmetric disk) the derivatives are the eigenvalues of the cluster's projected problem.
Elsewhere (the FE model, a model at speed, ``1 - MAC`` terms) frequencies themselves are differenced
(:data:`FREQUENCY_STEP`, see :mod:`workflows.fit.residuals`).

**Identifiability.**  The relative (scaled) sensitivity ``S_ij = (p_j / f_i) df_i/dp_j`` of the paired
targets (rows weighted like the residuals) is decomposed, ``S = U Sigma V^T``; a singular value below
:data:`SV_THRESHOLD` times the largest marks a direction in ``log p`` that changes no paired frequency
to first order.  It is named from its right singular vector: ``disk.E*disk.rho`` means raising both
by the same factor leaves the data unchanged (only ``E / rho`` is determined).

Example
-------
>>> import numpy as np
>>> S = np.array([[0.5, -0.5], [0.5, -0.5], [0.5, -0.5]])     # f ~ sqrt(E / rho) for every mode
>>> ident = identifiability(S, ["disk.E", "disk.rho"])
>>> ident["unidentifiable"], ident["determined"], round(ident["relative_singular_values"][1], 12)
(['disk.E*disk.rho'], ['disk.E*disk.rho^-1.00'], 0.0)
"""
from __future__ import annotations

import numpy as np

from diskxval.case import Case

#: relative step of the matrix central differences (truncation ~h^2, round-off ~1e-16/h: ~1e-10)
MATRIX_STEP = 1e-6
#: relative gap below which modes are treated as one repeated cluster
CLUSTER_GAP = 1e-6
#: relative singular value below which a direction is named unidentifiable
SV_THRESHOLD = 1e-3


def _assembly(case: Case, system: str):
    from diskxval import reduced
    return reduced.build(case, system).assembly


def matrix_derivatives(case: Case, system: str, params, step: float = MATRIX_STEP) -> list:
    """``(dM, dC, dK)`` per parameter: central differences of the reduced model's assembled matrices at rest.

    Parameters
    ----------
    case : Case
        At the current parameter values.
    system : str
    params : sequence of workflows.fit.params.Param
    step : float
        Relative step ``h``; the difference is taken at ``p (1 +- h)`` (``h scale`` for ``p = 0``).

    Returns
    -------
    list of tuple of ndarray
    """
    out = []
    for p in params:
        sec, name = p.key.split(".")
        v = float(getattr(getattr(case, sec), name))
        d = step * (abs(v) if v != 0 else p.scale)
        plus, minus = (_assembly(case.with_overrides([f"{p.key}={v + s * d!r}"]), system) for s in (1, -1))
        if plus.ndof != minus.ndof:
            raise ValueError(f"{p.key}: the reduced model's DOF count changes with the parameter")
        out.append(((plus.M - minus.M) / (2 * d), (plus.C - minus.C) / (2 * d), (plus.K0 - minus.K0) / (2 * d)))
    return out


def eigen_derivatives(model, modes, derivs) -> np.ndarray:
    """``df/dp`` [Hz per unit of p] of every mode of ``modes`` (reduced model at rest).

    Parameters
    ----------
    model : reduced.ReducedModel
        The model ``modes`` came from (its assembled ``M``, ``C``).
    modes : diskxval.Modes
        Solved at 0 rpm; ``vectors`` in the model's generalised coordinates.
    derivs : list of (dM, dC, dK)
        From :func:`matrix_derivatives`.

    Returns
    -------
    ndarray, shape (len(modes), len(derivs))

    Example
    -------
    >>> from diskxval import reduced
    >>> from diskxval import load_case
    >>> from diskxval.workflows.fit.params import parse_params
    >>> case = load_case("paper-fit")
    >>> model = reduced.build(case, "disk")
    >>> modes = model.solve(0.0)
    >>> ps = parse_params("disk.E", case)
    >>> D = eigen_derivatives(model, modes, matrix_derivatives(case, "disk", ps))
    >>> bool(np.allclose(D[:, 0] * case.disk.E / modes.frequency_hz, 0.5, atol=1e-8))   # f ~ sqrt(E)
    True
    """
    a = model.assembly
    lam = np.asarray(modes.eigenvalues, complex)
    V = np.asarray(modes.vectors, complex)
    f = np.abs(lam.imag)
    out = np.zeros((len(lam), len(derivs)))
    i = 0
    order = np.argsort(f, kind="stable")
    while i < len(order):  # walk clusters of (nearly) equal frequency
        j = i + 1
        while j < len(order) and abs(f[order[j]] - f[order[i]]) <= CLUSTER_GAP * max(f[order[i]], 1e-30):
            j += 1
        idx = order[i:j]
        L = lam[idx].mean()
        P = V[:, idx]
        B = P.T @ (2 * L * a.M + a.C) @ P
        for k, (dM, dC, dK) in enumerate(derivs):
            A = -(P.T @ (L * L * dM + L * dC + dK) @ P)
            dl = np.linalg.eigvals(np.linalg.solve(B, A)) if len(idx) > 1 else A.ravel() / B.ravel()
            dl = np.sort(dl.imag)
            sub = np.argsort(f[idx], kind="stable")
            out[idx[sub], k] = dl / (2 * np.pi)
        i = j
    return out


def relative(D: np.ndarray, f: np.ndarray, values) -> np.ndarray:
    """Scaled sensitivities ``(p_j / f_i) df_i/dp_j`` (dimensionless)."""
    return D * np.asarray(values, float)[None, :] / np.asarray(f, float)[:, None]


def _combination(v: np.ndarray, names) -> str:
    v = v / v[np.argmax(np.abs(v))]
    parts = []
    for c, name in zip(v, names):
        if abs(c) < 0.05:
            continue
        if abs(c - 1) < 0.005:
            parts.append(name)
        else:
            parts.append(f"{name}^{c:.2f}")
    return "*".join(parts)


def identifiability(S: np.ndarray, names, threshold: float = SV_THRESHOLD) -> dict:
    """Singular values of the scaled sensitivity matrix and the directions the data cannot determine.

    Parameters
    ----------
    S : ndarray (m, n)
        Relative sensitivities of the paired targets (weighted rows).
    names : sequence of str
        Parameter keys.
    threshold : float
        Relative singular value below which a direction is unidentifiable.

    Returns
    -------
    dict
        ``singular_values``, ``relative_singular_values``, ``right_vectors`` (rows = directions in log p,
        largest singular value first), ``threshold``, ``unidentifiable`` (names or combinations),
        ``unidentifiable_vectors``, ``determined`` (when some direction is unidentifiable: the
        combinations the data do fix, from the strong right vectors).
    """
    names = list(names)
    S = np.asarray(S, float)
    n = S.shape[1]
    if S.shape[0] == 0:
        return {"singular_values": [0.0] * n, "relative_singular_values": [0.0] * n, "right_vectors": np.eye(n).tolist(),
                "threshold": threshold, "unidentifiable": names, "unidentifiable_vectors": np.eye(n).tolist(),
                "determined": []}
    _, sv, Vt = np.linalg.svd(S, full_matrices=True)
    sv = np.concatenate([sv, np.zeros(n - len(sv))])
    rel = sv / sv[0] if sv[0] > 0 else np.zeros(n)
    for k in range(n):  # a sign convention: the largest component positive (deterministic output)
        if Vt[k, np.argmax(np.abs(Vt[k]))] < 0:
            Vt[k] = -Vt[k]
    weak = [k for k in range(n) if rel[k] < threshold]
    return {"singular_values": sv.tolist(), "relative_singular_values": rel.tolist(), "right_vectors": Vt.tolist(),
            "threshold": threshold, "unidentifiable": [_combination(Vt[k], names) for k in weak],
            "unidentifiable_vectors": [Vt[k].tolist() for k in weak],
            "determined": [_combination(Vt[k], names) for k in range(n) if k not in weak] if weak else []}
