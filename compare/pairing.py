"""Pairing two mode sets: clusters, subspace assignment, Procrustes, gates, leftovers.

Algorithm (all on weighted observation matrices, see :mod:`compare.observe`):

1. **Clusters.**  Each side's modes are grouped by frequency: neighbours with
   relative gap below ``cluster_tol`` form a cluster (a cos/sin pair at rest,
   a nearly split pair, a dense group).
2. **Cluster assignment.**  Every cluster of ``a`` is compared with every
   cluster of ``b`` by the mean ``cos^2`` of their principal angles
   (``scipy.linalg.subspace_angles``); ``scipy.optimize.linear_sum_assignment``
   picks the one-to-one cluster assignment of least total cost
   ``1 - similarity + 0.1 * gap / freq_tol``, with "unpaired" as an option
   (:func:`compare.mac.assign`).  Pairs below ``mac_floor`` or farther apart
   than ``freq_tol`` are forbidden.
3. **Rotation.**  Inside a matched cluster pair the larger (or, if equal, the
   ``b``) side's basis is rotated onto the other (orthogonal Procrustes), so
   that each ``a`` vector gets the ``b`` combination that reproduces it.  The
   rotated vector's frequency is the ``|T|^2``-weighted mean of the cluster's
   frequencies (exact for a degenerate cluster).  Each rotated vector is
   attributed to one original mode (assignment on ``|T|^2``).
4. **Gates.**  Per mode, the rotated MAC must reach ``mac_floor`` and the
   relative frequency error stay within ``freq_tol``.
5. **Leftovers.**  Whatever is not paired (unmatched clusters, the extra
   directions of a larger cluster, pairs that failed a gate) gets a second,
   per-vector assignment under the same gates.  What still stays unpaired is
   returned with a reason.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .mac import assign, find_clusters, mac_matrix, normalise_columns, procrustes, relative_gap, subspace_mac

#: Weight of the frequency gap (in units of freq_tol) against 1 - MAC in the assignment costs.
FREQ_WEIGHT = 0.1


@dataclass(frozen=True)
class Pair:
    """One mode of ``a`` paired with one mode of ``b``.

    Attributes
    ----------
    a_index, b_index : int
        Mode indices in the two ``Modes`` (for a rotated cluster, the original
        mode contributing most to the rotated vector).
    freq_a, freq_b : float
        Frequencies [Hz]; ``freq_b`` is that of the (rotated) ``b`` vector.
    error_pct : float
        ``100 (freq_a - freq_b) / freq_b``: the ``a`` (reduced) model relative to the ``b`` (FE) reference
        it is judged against; positive = ``a`` over-predicts.
    mac : float
        MAC after rotation inside the cluster (the meaningful one).
    mac_raw : float
        MAC between the original modes ``a_index`` and ``b_index`` (before rotation).
    cluster_a, cluster_b : int
        Cluster ids (positions in ``clusters_a`` / ``clusters_b``).
    cluster_mac : float
        Mean ``cos^2`` of the principal angles between the two clusters.
    rotated : str
        ``""`` (no rotation), ``"a"`` or ``"b"``: the side whose basis was rotated.
    stage : str
        ``"cluster"`` (paired inside a matched cluster) or ``"leftover"``.
    mix : tuple of (int, float)
        Original modes of the rotated side and their weights ``|T|^2`` in this vector.
    """
    a_index: int
    b_index: int
    freq_a: float
    freq_b: float
    error_pct: float
    mac: float
    mac_raw: float
    cluster_a: int
    cluster_b: int
    cluster_mac: float
    rotated: str = ""
    stage: str = "cluster"
    mix: tuple = ()

    def to_dict(self) -> dict:
        return {"a_index": self.a_index, "b_index": self.b_index, "freq_a": self.freq_a,
                "freq_b": self.freq_b, "error_pct": self.error_pct, "mac": self.mac, "mac_raw": self.mac_raw,
                "cluster_a": self.cluster_a, "cluster_b": self.cluster_b, "cluster_mac": self.cluster_mac,
                "rotated": self.rotated, "stage": self.stage,
                "mix": [{"index": i, "weight": w} for i, w in self.mix]}


@dataclass(frozen=True)
class PairingResult:
    """Output of :func:`pair_observed`.

    Attributes
    ----------
    pairs : tuple of Pair
        Sorted by ``freq_a``.
    unpaired : tuple of dict
        ``{"side", "index", "frequency_hz", "cluster", "reason", "best_mac", "best_index"}``.
    clusters_a, clusters_b : tuple of tuple of int
    mac : ndarray, shape (na, nb)
        Raw (unrotated) MAC matrix.
    """
    pairs: tuple
    unpaired: tuple
    clusters_a: tuple
    clusters_b: tuple
    mac: np.ndarray = field(repr=False)

    def to_dict(self) -> dict:
        return {"pairs": [p.to_dict() for p in self.pairs], "unpaired": [dict(u) for u in self.unpaired],
                "clusters_a": [list(c) for c in self.clusters_a], "clusters_b": [list(c) for c in self.clusters_b]}


@dataclass
class _Cand:
    """A vector waiting to be paired: an original mode or a rotated combination."""
    side: str
    index: int
    vec: np.ndarray
    freq: float
    cluster: int
    mix: tuple = ()


def _rotate(big: np.ndarray, small: np.ndarray, idx_big, f_big):
    """Rotate the ``big`` cluster's basis onto ``small``; return rotated vectors, freqs, indices, mixes."""
    T = procrustes(small, big)
    W = np.abs(T) ** 2                      # W[k, c]: share of original mode k in rotated vector c
    vecs = big @ T
    freqs = W.T @ f_big
    # attribute each rotated vector to one original mode, one-to-one, by largest share
    rows, cols = np.array(assign(-W, 1e3)).T if len(W) else (np.zeros(0, int), np.zeros(0, int))
    owner = np.empty(W.shape[1], int)
    owner[cols] = np.asarray(idx_big)[rows]
    mixes = [tuple((int(idx_big[k]), float(W[k, c])) for k in np.argsort(-W[:, c], kind="stable")
                   if W[k, c] > 1e-6) for c in range(W.shape[1])]
    return vecs, freqs, owner, mixes


def pair_observed(obs_a, freq_a, obs_b, freq_b, mac_floor: float = 0.6, freq_tol: float = 0.25,
                  cluster_tol: float = 0.02, names: tuple = ("a", "b")) -> PairingResult:
    """Pair the modes of two models from their observation matrices.

    Parameters
    ----------
    obs_a, obs_b : ndarray of complex, shapes (nobs, na), (nobs, nb)
        Weighted observations on the *same* points (:meth:`ObservationGrid.observe`).
    freq_a, freq_b : array_like
        Frequencies [Hz] of the columns.
    mac_floor : float
        Lowest MAC (after rotation) accepted for a pair.
    freq_tol : float
        Largest relative frequency difference ``|fb - fa| / max(fa, fb)`` for a pair.
    cluster_tol : float
        Relative gap below which neighbouring modes form a cluster.
    names : (str, str)
        How the unpaired reasons name the two sides (e.g. ``("reduced", "fem")``).

    Returns
    -------
    PairingResult

    Example
    -------
    >>> import numpy as np
    >>> c, s = np.cos(0.4), np.sin(0.4)
    >>> A = np.eye(3); B = A @ [[c, -s, 0], [s, c, 0], [0, 0, 1]]
    >>> res = pair_observed(A, [10, 10, 20], B, [10, 10, 21])
    >>> [round(p.mac, 6) for p in res.pairs]
    [1.0, 1.0, 1.0]
    """
    P = _problem(obs_a, freq_a, obs_b, freq_b, mac_floor, freq_tol, cluster_tol, names)
    matches = _match_clusters(P)
    pairs, left_a, left_b = [], _unmatched(P, "a", {i for i, _ in matches}), _unmatched(P, "b", {j for _, j in matches})
    for i, j in matches:
        got, la, lb = _pair_inside_clusters(P, i, j)
        pairs += got
        left_a += la
        left_b += lb
    got, left_a, left_b = _pair_leftovers(P, left_a, left_b)
    pairs += got
    unpaired = _unpaired_reasons(P, pairs, left_a, left_b)
    pairs.sort(key=lambda p: (p.freq_a, p.a_index))
    return PairingResult(tuple(pairs), tuple(unpaired), tuple(tuple(int(k) for k in c) for c in P.ca),
                         tuple(tuple(int(k) for k in c) for c in P.cb), P.raw)


@dataclass
class _Problem:
    """Both sides' normalised observations, frequencies, clusters and the gates (shared by the steps)."""
    A: np.ndarray
    B: np.ndarray
    fa: np.ndarray
    fb: np.ndarray
    ca: list
    cb: list
    raw: np.ndarray
    mac_floor: float
    freq_tol: float
    u_cost: float
    names: tuple = ("a", "b")  #: how the reasons name the sides
    S: np.ndarray = None  #: cluster similarities (mean cos^2 of principal angles), set by _match_clusters

    def cand(self, side: str, k: int, cluster: int) -> _Cand:
        """An original (unrotated) mode as a candidate."""
        X, f = (self.A, self.fa) if side == "a" else (self.B, self.fb)
        return _Cand(side, int(k), X[:, k], float(f[k]), cluster)


def _problem(obs_a, freq_a, obs_b, freq_b, mac_floor, freq_tol, cluster_tol, names=("a", "b")) -> _Problem:
    """Step 0: normalise the columns, cluster each side by frequency, raw MAC matrix."""
    A, B = normalise_columns(obs_a), normalise_columns(obs_b)
    fa, fb = np.asarray(freq_a, float), np.asarray(freq_b, float)
    if A.shape[0] != B.shape[0]:
        raise ValueError(f"observation rows differ: {A.shape[0]} vs {B.shape[0]} (use one grid for both)")
    u_cost = 0.5 * ((1 - mac_floor) + FREQ_WEIGHT)  # two unpaired items cost as much as the worst allowed pair
    return _Problem(A, B, fa, fb, find_clusters(fa, cluster_tol), find_clusters(fb, cluster_tol),
                    mac_matrix(A, B), mac_floor, freq_tol, u_cost, tuple(names))


def _match_clusters(P: _Problem) -> list:
    """Steps 1-2: one-to-one cluster assignment on principal angles and frequency gap; sets ``P.S``."""
    ca, cb = P.ca, P.cb
    Fa = np.array([P.fa[I].mean() for I in ca])
    Fb = np.array([P.fb[J].mean() for J in cb])
    gap = relative_gap(Fa[:, None], Fb[None, :]) if len(ca) and len(cb) else np.zeros((len(ca), len(cb)))
    # principal angles only where the frequency gate can pass (the rest is forbidden anyway)
    S = np.zeros((len(ca), len(cb)))
    for i, j in zip(*np.nonzero(gap <= P.freq_tol)):
        S[i, j] = subspace_mac(P.A[:, ca[i]], P.B[:, cb[j]])
    P.S = S
    forbid = (S < P.mac_floor) | (gap > P.freq_tol)
    return assign(1 - S + FREQ_WEIGHT * gap / P.freq_tol, P.u_cost, forbid)


def _unmatched(P: _Problem, side: str, matched: set) -> list:
    """The modes of the clusters of one side that found no cluster partner, as leftover candidates."""
    clusters = P.ca if side == "a" else P.cb
    return [P.cand(side, k, c) for c, idx in enumerate(clusters) if c not in matched for k in idx]


def _pair_inside_clusters(P: _Problem, i: int, j: int) -> tuple:
    """Steps 3-4: rotate inside the matched clusters ``(i, j)``, pair under the per-mode gates.

    Returns ``(pairs, leftover a candidates, leftover b candidates)``.
    """
    A, B, fa, fb = P.A, P.B, P.fa, P.fb
    I, J = P.ca[i], P.cb[j]
    p, q = len(I), len(J)
    if p == q == 1:
        cand_a, cand_b, rotated = [P.cand("a", I[0], i)], [P.cand("b", J[0], j)], ""
    elif p <= q:  # rotate b's basis onto a's vectors
        vecs, freqs, owner, mixes = _rotate(B[:, J], A[:, I], J, fb[J])
        cand_a = [P.cand("a", k, i) for k in I]
        cand_b = [_Cand("b", int(owner[c]), vecs[:, c], float(freqs[c]), j, mixes[c]) for c in range(q)]
        rotated = "b"
    else:  # a has more vectors: rotate a onto b, the extra a directions are left over
        vecs, freqs, owner, mixes = _rotate(A[:, I], B[:, J], I, fa[I])
        cand_b = [P.cand("b", k, j) for k in J]
        cand_a = [_Cand("a", int(owner[c]), vecs[:, c], float(freqs[c]), i, mixes[c]) for c in range(p)]
        rotated = "a"
    k = min(p, q)
    pairs, left_a, left_b = [], [], []
    for ta, tb in zip(cand_a[:k], cand_b[:k]):
        pr = _make_pair(ta, tb, P.raw, P.S[i, j], rotated, "cluster", P.mac_floor, P.freq_tol)
        if pr is None:
            left_a.append(ta)
            left_b.append(tb)
        else:
            pairs.append(pr)
    return pairs, left_a + cand_a[k:], left_b + cand_b[k:]


def _pair_leftovers(P: _Problem, left_a: list, left_b: list) -> tuple:
    """Step 5: per-vector assignment of what is left, under the same gates.

    Returns ``(pairs, still-left a candidates, still-left b candidates)``.
    """
    if not (left_a and left_b):
        return [], left_a, left_b
    Va = np.column_stack([c.vec for c in left_a])
    Vb = np.column_stack([c.vec for c in left_b])
    M = mac_matrix(Va, Vb)
    g = relative_gap(np.array([c.freq for c in left_a])[:, None], np.array([c.freq for c in left_b])[None, :])
    pairs, done_a, done_b = [], set(), set()
    for ia, ib in assign(1 - M + FREQ_WEIGHT * g / P.freq_tol, P.u_cost, (M < P.mac_floor) | (g > P.freq_tol)):
        ta, tb = left_a[ia], left_b[ib]
        sim = P.S[ta.cluster, tb.cluster] or subspace_mac(P.A[:, P.ca[ta.cluster]], P.B[:, P.cb[tb.cluster]])
        pr = _make_pair(ta, tb, P.raw, sim, "a" if ta.mix else ("b" if tb.mix else ""), "leftover",
                        P.mac_floor, P.freq_tol)
        if pr is not None:
            pairs.append(pr)
            done_a.add(ia)
            done_b.add(ib)
    return (pairs, [c for n, c in enumerate(left_a) if n not in done_a],
            [c for n, c in enumerate(left_b) if n not in done_b])


def _unpaired_reasons(P: _Problem, pairs: list, left_a: list, left_b: list) -> list:
    """What stays unpaired, each with its reason, sorted by frequency."""
    paired_a = {p.a_index: p for p in pairs}
    paired_b = {p.b_index: p for p in pairs}
    # reasons use the candidate's own (possibly rotated) vector against every original mode of the other side
    name = dict(zip("ab", P.names))
    unpaired = [_why(c, mac_matrix(c.vec[:, None], P.B)[0], P.fb, paired_b, "b", P.mac_floor, P.freq_tol, c.freq,
                     name) for c in left_a]
    unpaired += [_why(c, mac_matrix(c.vec[:, None], P.A)[0], P.fa, paired_a, "a", P.mac_floor, P.freq_tol, c.freq,
                      name) for c in left_b]
    unpaired.sort(key=lambda u: (u["frequency_hz"], u["side"], u["index"]))
    return unpaired


def _make_pair(ta: _Cand, tb: _Cand, raw, sim, rotated, stage, mac_floor, freq_tol):
    """A Pair if the two candidates pass the MAC floor and the frequency tolerance, else None."""
    m = float(mac_matrix(ta.vec[:, None], tb.vec[:, None])[0, 0])
    if m < mac_floor or relative_gap(ta.freq, tb.freq) > freq_tol:
        return None
    err = 100.0 * (ta.freq - tb.freq) / tb.freq if tb.freq > 0 else float("nan")  # (a - b)/b: a judged against b
    return Pair(ta.index, tb.index, ta.freq, tb.freq, float(err), m, float(raw[ta.index, tb.index]),
                ta.cluster, tb.cluster, float(sim), rotated, stage, ta.mix or tb.mix)


def _why(c: _Cand, raw_row, f_other, paired_other, other, mac_floor, freq_tol, freq, name) -> dict:
    """Reason a candidate stayed unpaired, in words and numbers."""
    near = np.flatnonzero(relative_gap(freq, f_other) <= freq_tol)
    best_mac, best = (0.0, -1)
    if len(near):
        k = near[int(np.argmax(raw_row[near]))]
        best_mac, best = float(raw_row[k]), int(k)
    if not len(near):
        reason = f"no {name[other]} mode within freq_tol = {freq_tol:g}"
    elif best_mac < mac_floor:
        reason = f"best MAC {best_mac:.2f} with {name[other]} mode {best} < mac_floor = {mac_floor:g}"
    elif best in paired_other:
        mate = paired_other[best]
        reason = (f"best match {name[other]} mode {best} (MAC {best_mac:.2f}) is paired with "
                  f"{name[c.side]} mode {mate.a_index if other == 'b' else mate.b_index}")
    else:
        reason = "no acceptable counterpart left"
    if c.mix:
        reason += "; a direction left over in a cluster larger than its counterpart"
    return {"side": c.side, "index": int(c.index), "frequency_hz": float(freq), "cluster": int(c.cluster),
            "reason": reason, "best_mac": best_mac, "best_index": best}
