"""MAC, AutoMAC, clusters of repeated frequencies, subspace similarity and Procrustes.

All functions work on *observation matrices* (columns = modes, rows =
weighted physical observations, see :mod:`compare.observe`), complex allowed:
gyroscopic modes are travelling waves with complex shapes.

The Hermitian MAC ``|a^H b|^2 / (a^H a)(b^H b)`` is invariant to scaling and
complex phase of either vector.  It is meaningless for one vector of a
repeated-frequency pair (any rotation of a cos/sin pair is as good an
eigenvector), so pairs are compared as *subspaces* through their principal
angles, and, once matched, one side's basis is rotated onto the other's
(orthogonal Procrustes) to get per-mode numbers.
"""
from __future__ import annotations

import numpy as np
import scipy.linalg as sla
from scipy.optimize import linear_sum_assignment

#: Frequencies below this [Hz] count as zero when forming relative gaps (rigid-body modes).
F_ZERO = 1e-6


def normalise_columns(obs: np.ndarray) -> np.ndarray:
    """Columns scaled to unit 2-norm (zero columns stay zero)."""
    obs = np.asarray(obs, complex)
    nrm = np.linalg.norm(obs, axis=0)
    return obs / np.where(nrm > 0, nrm, 1.0)


def mac_matrix(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Hermitian Modal Assurance Criterion between the columns of ``A`` and ``B``.

    Parameters
    ----------
    A : ndarray, shape (nobs, na)
    B : ndarray, shape (nobs, nb)

    Returns
    -------
    ndarray of float, shape (na, nb)
        ``MAC[i, j] = |A_i^H B_j|^2 / (|A_i|^2 |B_j|^2)`` in [0, 1]; 0 where a
        column is zero.

    Example
    -------
    >>> import numpy as np
    >>> A = np.array([[1.0], [1j]])
    >>> round(float(mac_matrix(A, 2j * A)[0, 0]), 12)
    1.0
    """
    An, Bn = normalise_columns(A), normalise_columns(B)
    return np.clip(np.abs(An.conj().T @ Bn) ** 2, 0.0, 1.0)


def automac(A: np.ndarray) -> np.ndarray:
    """MAC of a mode set with itself (diagonal 1; off-diagonal shows spatial aliasing).

    Example
    -------
    >>> import numpy as np
    >>> float(automac(np.eye(3)).trace())
    3.0
    """
    return mac_matrix(A, A)


def relative_gap(f1, f2) -> np.ndarray:
    """``|f1 - f2| / max(|f1|, |f2|)``, with frequencies below ``F_ZERO`` counted as equal."""
    f1, f2 = np.asarray(f1, float), np.asarray(f2, float)
    den = np.maximum(np.maximum(np.abs(f1), np.abs(f2)), F_ZERO)
    return np.where(den > F_ZERO, np.abs(f1 - f2) / den, 0.0)


def find_clusters(freq, tol: float) -> list:
    """Groups of (near-)repeated frequencies.

    Neighbours in frequency order whose relative gap is below ``tol`` join the
    same cluster (a chain rule: the gap, not the spread, decides, which is the
    quantity that makes a per-vector MAC ill-defined).

    Parameters
    ----------
    freq : array_like, shape (m,)
        Frequencies [Hz], any order.
    tol : float
        Relative gap below which two neighbours belong together.

    Returns
    -------
    list of ndarray of int
        Mode indices of each cluster, clusters in increasing frequency,
        indices in increasing frequency inside a cluster.

    Example
    -------
    >>> [c.tolist() for c in find_clusters([100.0, 300.0, 100.5, 200.0], 0.02)]
    [[0, 2], [3], [1]]
    """
    f = np.asarray(freq, float)
    order = np.argsort(f, kind="stable")
    clusters, cur = [], []
    for k in order:
        if cur and relative_gap(f[cur[-1]], f[k]) >= tol:
            clusters.append(np.array(cur, int))
            cur = []
        cur.append(int(k))
    if cur:
        clusters.append(np.array(cur, int))
    return clusters


def subspace_mac(A: np.ndarray, B: np.ndarray) -> float:
    """Subspace similarity: mean ``cos^2`` of the principal angles between ``span A`` and ``span B``.

    Equals the MAC when both are single vectors and 1 when the smaller span
    lies in the larger one, whatever basis either side chose.

    Parameters
    ----------
    A : ndarray, shape (nobs, p)
    B : ndarray, shape (nobs, q)

    Returns
    -------
    float in [0, 1]

    Example
    -------
    >>> import numpy as np
    >>> c, s = np.cos(0.7), np.sin(0.7)
    >>> round(subspace_mac(np.eye(3)[:, :2], np.eye(3)[:, :2] @ [[c, -s], [s, c]]), 12)
    1.0
    """
    A, B = normalise_columns(A), normalise_columns(B)
    if not (np.any(A) and np.any(B)):
        return 0.0
    ang = sla.subspace_angles(A, B)
    return float(np.clip(np.mean(np.cos(ang) ** 2), 0.0, 1.0))


def procrustes(X: np.ndarray, Y: np.ndarray) -> np.ndarray:
    """Unitary change of basis of ``Y``'s columns that best reproduces ``X``'s columns.

    With ``p = X.shape[1] <= q = Y.shape[1]`` and ``Y^H X = U S V^H`` (full
    ``U``), ``T = [U[:, :p] V^H, U[:, p:]]`` is ``q x q`` unitary; the first
    ``p`` columns of ``Y T`` are the least-squares rotation of ``Y`` onto ``X``
    (orthogonal Procrustes) and the last ``q - p`` span what ``Y`` has and ``X``
    has not.  Columns should be normalised first (see :func:`normalise_columns`).

    Parameters
    ----------
    X : ndarray, shape (nobs, p)
    Y : ndarray, shape (nobs, q), ``q >= p``

    Returns
    -------
    T : ndarray of complex, shape (q, q)

    Example
    -------
    >>> import numpy as np
    >>> Y = np.eye(2); X = Y @ [[0.0, 1.0], [1.0, 0.0]]
    >>> np.allclose(Y @ procrustes(X, Y), X)
    True
    """
    p, q = X.shape[1], Y.shape[1]
    if p > q:
        raise ValueError(f"procrustes: X has {p} columns, more than Y's {q}")
    U, _, Vh = np.linalg.svd(Y.conj().T @ X, full_matrices=True)
    return np.hstack([U[:, :p] @ Vh, U[:, p:]])


def assign(cost: np.ndarray, unpaired_cost: float, forbidden: np.ndarray | None = None):
    """Optimal one-to-one assignment where leaving both sides unpaired is an option.

    The cost matrix is bordered by "unpaired" slots (cost ``unpaired_cost``
    per item left alone), so a pair is made only when it is cheaper than
    leaving both its members unpaired, and one excellent pair is not traded
    for two mediocre ones just to pair more items.

    Parameters
    ----------
    cost : ndarray, shape (n, m)
    unpaired_cost : float
        Cost of leaving one item of either side unpaired.
    forbidden : ndarray of bool, shape (n, m), optional
        Pairs that must not be made.

    Returns
    -------
    list of (int, int)
        Pairs ``(i, j)`` sorted by ``i``.

    Example
    -------
    >>> import numpy as np
    >>> assign(np.array([[0.0, 0.3], [0.3, 9.0]]), 0.2, np.array([[0, 0], [0, 1]], bool))
    [(0, 0)]
    """
    cost = np.asarray(cost, float)
    n, m = cost.shape
    if n == 0 or m == 0:
        return []
    big = 1e6 + 10 * (np.abs(cost[np.isfinite(cost)]).max(initial=0.0) + abs(unpaired_cost))
    forb = np.zeros((n, m), bool) if forbidden is None else np.asarray(forbidden, bool)
    c = np.where(forb | ~np.isfinite(cost), big, cost)
    full = np.full((n + m, m + n), big)
    full[:n, :m] = c
    full[:n, m:][np.arange(n), np.arange(n)] = unpaired_cost
    full[n:, :m][np.arange(m), np.arange(m)] = unpaired_cost
    full[n:, m:] = 0.0
    rows, cols = linear_sum_assignment(full)
    return sorted((int(i), int(j)) for i, j in zip(rows, cols) if i < n and j < m and not forb[i, j]
                  and np.isfinite(cost[i, j]))
