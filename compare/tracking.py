"""Campbell tracking: follow modes across speed by MAC, find veerings and crossings.

Sorting frequencies at each speed draws a Campbell diagram whose lines never
cross, which is wrong for modes of different symmetry (they do cross) and
hides where two modes of the same symmetry *veer* (approach, mix and exchange
character — the axial / backward-rocking coupling of the paper's Fig. 4).

:func:`track` instead follows *branches*:

* Between neighbouring speeds the branches' shapes are matched to the next
  speed's modes by the Hungarian algorithm on ``1 - MAC`` (one-to-one, not a
  per-row argmax, so two branches cannot jump onto the same mode).
* A degenerate group (a cos/sin pair at rest) has no preferred basis, so
  before matching its basis is rotated (Procrustes) onto the next speed's
  modes in its span; otherwise standing waves would look 50 % like each
  travelling wave.
* A step is *ambiguous* when an assigned MAC is below ``mac_min`` or an
  alternative comes within ``margin`` of it; the tracker then asks
  ``solve_fn`` for the midpoint speed and retries both halves, down to
  ``max_refine`` halvings.  What is still ambiguous is reported, not forced.
* A **crossing** is a sign change of the frequency difference of two
  branches, each keeping MAC ~1 with itself.  A **veering** is an interior
  local minimum of the relative gap of two frequency-adjacent branches, below
  ``veer_tol``, across which the branches exchange character (MAC of each
  branch after the zone with the *other* branch before it, ``exchange``
  >= ``exchange_min``).  Its speed and minimum gap are refined by a bounded
  scalar minimisation of the gap with extra solves.  A close approach without
  exchange is listed separately as an *approach*.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np
from scipy.optimize import linear_sum_assignment, minimize_scalar

from diskxval.io import atomic_path
from diskxval.modes import PARTS, Modes

from .mac import find_clusters, mac_matrix, normalise_columns, procrustes
from .observe import ObservationGrid, make_grid

PART_COLORS = {"disk": "tab:blue", "rocking": "tab:orange", "axial": "tab:green", "baseplate": "tab:red"}


@dataclass(frozen=True)
class Veering:
    """A veering (or, with low ``exchange``, a close approach) of two branches.

    Attributes
    ----------
    branches : tuple of int
        Lower and upper branch at the minimum.
    speed_rpm, gap_hz : float
        Speed of the minimum gap and the gap [Hz] (refined when ``refined``).
    freq_hz : float
        Mean frequency of the two at the minimum.
    gap_rel : float
        ``gap / freq``.
    zone_rpm : tuple of float
        Speeds where the gap is back to ``zone_factor`` times its minimum.
    exchange : float
        Mean MAC of each branch after the zone with the other branch before
        it: ~1 for a full exchange of character, ~0 for none.
    mixing : float
        At the minimum, ``2 min(a, b) / (a + b)`` with ``a, b`` the MACs of the
        lower branch with the two incoming shapes: 1 = half/half.
    labels_before, labels_after : tuple of str
        Labels of (lower, upper) at the zone edges.
    refined, partial : bool
        Minimum refined with extra solves; zone cut by the end of the sweep.
    """
    branches: tuple
    speed_rpm: float
    gap_hz: float
    freq_hz: float
    gap_rel: float
    zone_rpm: tuple
    exchange: float
    mixing: float
    labels_before: tuple = ()
    labels_after: tuple = ()
    refined: bool = False
    partial: bool = False

    def to_dict(self) -> dict:
        return {"branches": list(self.branches), "speed_rpm": self.speed_rpm, "gap_hz": self.gap_hz,
                "freq_hz": self.freq_hz, "gap_rel": self.gap_rel, "zone_rpm": list(self.zone_rpm),
                "exchange": self.exchange, "mixing": self.mixing, "labels_before": list(self.labels_before),
                "labels_after": list(self.labels_after), "refined": self.refined, "partial": self.partial}


@dataclass(frozen=True)
class Crossing:
    """Two branches whose frequencies cross while each keeps its shape.

    Attributes
    ----------
    branches : tuple of int
    speed_rpm, freq_hz : float
        Linear interpolation of the zero of the frequency difference.
    mac_own : float
        Smallest step MAC of the two branches across the crossing (~1 if clean).
    mac_cross : float
        MAC of one branch before with the other after (~0 if clean).
    clean : bool
        ``mac_own >= mac_min``; otherwise the crossing may be an unresolved veering.
    labels : tuple of str
    """
    branches: tuple
    speed_rpm: float
    freq_hz: float
    mac_own: float
    mac_cross: float
    clean: bool
    labels: tuple = ()

    def to_dict(self) -> dict:
        return {"branches": list(self.branches), "speed_rpm": self.speed_rpm, "freq_hz": self.freq_hz,
                "mac_own": self.mac_own, "mac_cross": self.mac_cross, "clean": self.clean,
                "labels": list(self.labels)}


@dataclass(frozen=True)
class Ambiguity:
    """A speed step whose assignment stayed uncertain after refinement.

    Attributes
    ----------
    speed_from, speed_to : float
    branches : tuple of int
    macs : tuple of float
        Assigned MACs of those branches.
    rivals : tuple of float
        Best alternative MAC of each.
    reason : str
    """
    speed_from: float
    speed_to: float
    branches: tuple
    macs: tuple
    rivals: tuple
    reason: str

    def to_dict(self) -> dict:
        return {"speed_from": self.speed_from, "speed_to": self.speed_to, "branches": list(self.branches),
                "macs": list(self.macs), "rivals": list(self.rivals), "reason": self.reason}


@dataclass(frozen=True)
class Tracked:
    """Branches of one model across speed.

    Attributes
    ----------
    model, system : str
    speeds : ndarray, shape (ns,)
        Requested speeds plus those added by refinement, increasing [rpm].
    freq : ndarray, shape (nb, ns)
        Branch frequencies [Hz]; NaN once a branch is lost.
    mode_index : ndarray of int, shape (nb, ns)
        Index of the branch's mode in that speed's ``Modes`` (-1 if lost).
    mac_step : ndarray, shape (nb, ns)
        MAC with the same branch at the previous speed (1 at the first).
    labels : tuple of tuple of str
        ``labels[b][k]``: label text of branch ``b`` at speed ``k``.
    energy : ndarray, shape (nb, ns, 4)
        Kinetic-energy shares (disk, rocking, axial, baseplate).
    veerings, approaches, crossings, ambiguous : tuple
    refined_speeds : tuple of float
        Speeds added by step refinement (veering refinement solves not included).
    settings : dict
    """
    model: str
    system: str
    speeds: np.ndarray
    freq: np.ndarray
    mode_index: np.ndarray
    mac_step: np.ndarray
    labels: tuple
    energy: np.ndarray = field(repr=False)
    veerings: tuple = ()
    approaches: tuple = ()
    crossings: tuple = ()
    ambiguous: tuple = ()
    refined_speeds: tuple = ()
    settings: dict = field(default_factory=dict)

    @property
    def n_branches(self) -> int:
        return self.freq.shape[0]

    def branch_part(self, b: int) -> list:
        """Dominant part of branch ``b`` at each speed."""
        return [PARTS[int(np.argmax(e))] if np.all(np.isfinite(e)) else "" for e in self.energy[b]]

    def to_dict(self) -> dict:
        """JSON-able: speeds, branches (frequencies, indices, step MACs, labels), events."""
        def fl(v):
            return [None if not math.isfinite(x) else float(x) for x in v]
        return {"model": self.model, "system": self.system, "speeds_rpm": fl(self.speeds),
                "settings": dict(self.settings), "refined_speeds": list(self.refined_speeds),
                "branches": [{"branch": b, "label": self.labels[b][0], "frequency_hz": fl(self.freq[b]),
                              "mode_index": [int(i) for i in self.mode_index[b]], "mac_step": fl(self.mac_step[b]),
                              "labels": list(self.labels[b]), "part": self.branch_part(b)}
                             for b in range(self.n_branches)],
                "veerings": [v.to_dict() for v in self.veerings],
                "approaches": [v.to_dict() for v in self.approaches],
                "crossings": [c.to_dict() for c in self.crossings],
                "ambiguous": [a.to_dict() for a in self.ambiguous]}

    def plot(self, path, other: "Tracked | None" = None, fmax: float | None = None, title: str | None = None,
             orders: Sequence[float] = ()):
        """Campbell diagram of this model (solid) and optionally another (dashed) on one figure.

        Line colour follows each branch's dominant part at each speed, so a
        veering shows as a colour exchange.  Veerings are circled, crossings
        marked ``x``, ambiguous speed intervals shaded.

        Parameters
        ----------
        path : str or Path
            Image file (format from the suffix), written atomically.
        other : Tracked, optional
            Second model (e.g. FE) drawn dashed.
        fmax : float, optional
            Upper frequency limit [Hz].
        title : str, optional
        orders : sequence of float
            Engine orders ``k`` drawn as ``f = k rpm / 60``.

        Returns
        -------
        Path
        """
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
        from matplotlib.lines import Line2D

        fig = Figure(figsize=(7.5, 5.5))
        FigureCanvasAgg(fig)
        ax = fig.add_subplot(111)
        handles = []
        for tr, ls, alpha in ((self, "-", 1.0), (other, "--", 0.8)):
            if tr is None:
                continue
            for b in range(tr.n_branches):
                parts = tr.branch_part(b)
                k0 = 0
                for k in range(1, len(tr.speeds) + 1):  # one segment per run of constant dominant part
                    if k == len(tr.speeds) or parts[k] != parts[k0]:
                        sl = slice(k0, min(k + 1, len(tr.speeds)))
                        ax.plot(tr.speeds[sl], tr.freq[b, sl], ls, color=PART_COLORS.get(parts[k0], "gray"),
                                lw=1.3, alpha=alpha)
                        k0 = k
            for v in tr.veerings:
                ax.plot([v.speed_rpm], [v.freq_hz], "o", mfc="none", mec="k", ms=12)
            for c in tr.crossings:
                ax.plot([c.speed_rpm], [c.freq_hz], "x", color="0.3", ms=6)
            for a in tr.ambiguous:
                ax.axvspan(a.speed_from, a.speed_to, color="red", alpha=0.08, lw=0)
            handles.append(Line2D([], [], color="k", ls=ls, label=tr.model))
        for k in orders:
            s = np.array([self.speeds[0], self.speeds[-1]])
            ax.plot(s, k * s / 60.0, ":", color="0.5", lw=0.8)
        handles += [Line2D([], [], color=c, label=p) for p, c in PART_COLORS.items()]
        ax.legend(handles=handles, fontsize=8, loc="best")
        ax.set_xlabel("speed [rpm]")
        ax.set_ylabel("frequency [Hz]")
        if fmax is not None:
            ax.set_ylim(0, fmax)
        ax.set_title(title or f"Campbell diagram, system {self.system}")
        ax.grid(alpha=0.3)
        fig.tight_layout()
        with atomic_path(path) as tmp:
            fig.savefig(tmp, dpi=120)
        from pathlib import Path
        return Path(path)


@dataclass
class _Step:
    freq: np.ndarray
    obs: np.ndarray
    labels: tuple
    energy: np.ndarray


def track(speeds, solve_fn: Callable[[float], Modes], case=None, *, n_branches: int | None = None,
          grid: ObservationGrid | None = None, mac_min: float = 0.8, margin: float = 0.3, max_refine: int = 4,
          degenerate_tol: float = 1e-4, mac_lost: float = 0.3, veer_tol: float = 0.1, exchange_min: float = 0.5,
          zone_factor: float = 3.0, refine_veering: bool = True) -> Tracked:
    """Track modes across speed.

    Parameters
    ----------
    speeds : array_like
        Speeds [rpm], increasing (sorted and de-duplicated here).
    solve_fn : callable ``speed_rpm -> Modes``
        The model (e.g. ``reduced.build(case, "full").solve``); called again
        at intermediate speeds where refinement is needed.
    case : Case, optional
        For the observation grid; defaults to the first Modes' case.
    n_branches : int, optional
        Branches to follow: the lowest modes at the first speed (default all).
        Ask the model for a few more modes than this so branches rising out of
        the window are not forced onto wrong modes.
    grid : ObservationGrid, optional
        Default: a light grid (8 x 32 disk, 16 x 12 plate points).
    mac_min, margin : float
        A step is ambiguous if an assigned MAC < ``mac_min`` or a rival MAC
        > assigned - ``margin``.
    max_refine : int
        Largest number of halvings of an ambiguous step.
    degenerate_tol : float
        Relative gap below which a group's basis is arbitrary and is rotated
        onto the next speed's modes.
    mac_lost : float
        Below this assigned MAC a branch is declared lost (its continuation is
        not among the next speed's modes).
    veer_tol : float
        Largest relative gap at a veering.
    exchange_min : float
        Smallest exchange MAC for a veering (else it is an approach).
    zone_factor : float
        The zone ends where the gap is back to this multiple of its minimum.
    refine_veering : bool
        Refine the speed and gap of each veering with extra solves.

    Returns
    -------
    Tracked

    Example
    -------
    >>> from diskxval import load_case
    >>> from compare.toys import two_dof_modes
    >>> case = load_case("paper")
    >>> tr = track(range(0, 10001, 1000), lambda s: two_dof_modes(case, s, coupling=10.0))
    >>> v = tr.veerings[0]
    >>> round(v.speed_rpm), round(v.gap_hz, 3)
    (5000, 20.0)
    """
    speeds = np.unique(np.asarray(speeds, float))
    if len(speeds) < 2:
        raise ValueError("track needs at least two speeds")
    cache: dict[float, _Step] = {}
    first = solve_fn(float(speeds[0]))
    case = case if case is not None else first.case
    grid = grid if grid is not None else make_grid(case, first.system, nr=8, ntheta=32, nx=16, ny=12)

    def data(s: float, modes: Modes | None = None) -> _Step:
        s = float(s)
        if s not in cache:
            m = modes if modes is not None else solve_fn(s)
            cache[s] = _Step(m.frequency_hz.copy(), normalise_columns(grid.observe(m)),
                             tuple(l.text for l in m.labels), np.asarray(m.energy, float).copy())
        return cache[s]

    d0 = data(speeds[0], first)
    nb = min(n_branches or len(d0.freq), len(d0.freq))
    rec_s, rec_idx, rec_shape, rec_mac = [float(speeds[0])], [np.arange(nb)], [d0.obs[:, :nb].copy()], [np.ones(nb)]
    ambiguous: list[Ambiguity] = []
    refined: list[float] = []

    def advance(s0: float, s1: float, depth: int):
        idx0, shapes0 = rec_idx[-1], rec_shape[-1]
        active = np.flatnonzero(idx0 >= 0)
        d1 = data(s1)
        f0 = np.where(idx0 >= 0, cache[s0].freq[np.maximum(idx0, 0)], np.nan)
        # degenerate groups of the next speed first take the basis nearest the current shapes ...
        d1.obs = _rotate_degenerate(d1.obs, d1.freq, np.arange(len(d1.freq)), shapes0[:, active], degenerate_tol)
        # ... and degenerate groups of the current branches the basis nearest the next modes
        shapes0 = _rotate_degenerate(shapes0, f0, active, d1.obs, degenerate_tol)
        rec_shape[-1] = shapes0
        M = mac_matrix(shapes0[:, active], d1.obs)
        new_idx = np.full(nb, -1)
        new_mac = np.full(nb, np.nan)
        flagged, rivals = [], []
        if len(active) and d1.obs.shape[1]:
            rows, cols = linear_sum_assignment(1 - M)
            for r, c in zip(rows, cols):
                b = active[r]
                m = M[r, c]
                rival = max(np.delete(M[r], c).max(initial=0.0), np.delete(M[:, c], r).max(initial=0.0))
                if m < mac_min or rival > m - margin:
                    flagged.append((b, m, rival))
                if m >= mac_lost:
                    new_idx[b], new_mac[b] = c, m
        lost = [b for b in active if new_idx[b] < 0]
        if (flagged or lost) and depth < max_refine:
            mid = 0.5 * (s0 + s1)
            refined.append(mid)
            advance(s0, mid, depth + 1)
            advance(mid, s1, depth + 1)
            return
        if flagged or lost:
            reason = "lost (no mode at the next speed resembles it)" if lost else "assignment uncertain"
            fl = sorted(set([b for b, _, _ in flagged] + lost))
            mm = {b: (m, r) for b, m, r in flagged}
            ambiguous.append(Ambiguity(s0, s1, tuple(int(b) for b in fl),
                                       tuple(float(mm.get(b, (0.0, 0.0))[0]) for b in fl),
                                       tuple(float(mm.get(b, (0.0, 0.0))[1]) for b in fl), reason))
        shapes1 = np.zeros_like(shapes0)
        ok = new_idx >= 0
        shapes1[:, ok] = d1.obs[:, new_idx[ok]]
        rec_s.append(float(s1))
        rec_idx.append(new_idx)
        rec_shape.append(shapes1)
        rec_mac.append(new_mac)

    for s0, s1 in zip(speeds[:-1], speeds[1:]):
        advance(float(s0), float(s1), 0)

    S = np.array(rec_s)
    idx = np.array(rec_idx).T
    mac_step = np.array(rec_mac).T
    freq = np.full(idx.shape, np.nan)
    energy = np.full(idx.shape + (4,), np.nan)
    labels = [[""] * len(S) for _ in range(nb)]
    for k, s in enumerate(S):
        st = cache[s]
        for b in range(nb):
            if idx[b, k] >= 0:
                freq[b, k] = st.freq[idx[b, k]]
                energy[b, k] = st.energy[idx[b, k]]
                labels[b][k] = st.labels[idx[b, k]]
    shapes = rec_shape  # list over speeds of (nobs, nb)

    crossings = _crossings(S, freq, mac_step, shapes, labels, mac_min)
    veer, appr = _veerings(S, freq, idx, shapes, labels, veer_tol, exchange_min, zone_factor,
                           data if refine_veering else None)
    settings = {"mac_min": mac_min, "margin": margin, "max_refine": max_refine, "degenerate_tol": degenerate_tol,
                "mac_lost": mac_lost, "veer_tol": veer_tol, "exchange_min": exchange_min,
                "zone_factor": zone_factor, "grid": grid.to_dict(), "solves": len(cache)}
    return Tracked(first.model, first.system, S, freq, idx, mac_step, tuple(tuple(l) for l in labels), energy,
                   tuple(veer), tuple(appr), tuple(crossings), tuple(ambiguous), tuple(sorted(refined)), settings)


def _rotate_degenerate(shapes, freq, cols_in, targets, tol):
    """Re-basis each degenerate group of ``shapes`` onto the ``targets`` lying in its span.

    A degenerate group's eigenvectors are any basis of its span; choosing the
    basis closest to the neighbouring speed's shapes keeps standing/travelling
    waves (and two modes meeting exactly at a sample) trackable.  Each rotated
    vector is given back to the group member it resembles most, so a branch
    keeps its identity when the group is really two crossing modes.
    """
    shapes = shapes.copy()
    if len(cols_in) < 2 or targets.shape[1] == 0:
        return shapes
    for grp in find_clusters(freq[cols_in], tol):
        if len(grp) < 2:
            continue
        cols = cols_in[grp]
        C = shapes[:, cols]
        Q, _ = np.linalg.qr(C)
        proj = np.sum(np.abs(Q.conj().T @ targets) ** 2, axis=0)  # share of each target inside span(C)
        pick = np.sort(np.argsort(-proj, kind="stable")[:len(cols)])
        if len(pick) < len(cols):
            continue
        rot = normalise_columns(C @ procrustes(targets[:, pick], C))
        r, c = linear_sum_assignment(-mac_matrix(C, rot))
        shapes[:, cols[r]] = rot[:, c]
    return shapes


def _crossings(S, freq, mac_step, shapes, labels, mac_min):
    out = []
    nb = freq.shape[0]
    for i in range(nb):
        for j in range(i + 1, nb):
            d = freq[i] - freq[j]
            nz = np.flatnonzero(np.isfinite(d) & (d != 0))  # an exact tie at a sample is bridged over
            for p, q in zip(nz[:-1], nz[1:]):
                if d[p] * d[q] > 0:
                    continue
                t = d[p] / (d[p] - d[q])
                s = S[p] + t * (S[q] - S[p])
                f = freq[i, p] + t * (freq[i, q] - freq[i, p])
                own = float(np.nanmin(np.r_[mac_step[i, p + 1:q + 1], mac_step[j, p + 1:q + 1]]))
                cross = float(mac_matrix(shapes[p][:, [i]], shapes[q][:, [j]])[0, 0])
                out.append(Crossing((i, j), float(s), float(f), own, cross, own >= mac_min,
                                    (labels[i][p], labels[j][p])))
    out.sort(key=lambda c: (c.speed_rpm, c.freq_hz))
    return out


def _zone(g, d, k, factor):
    """Indices (L, R) around ``k`` where the gap is back to ``factor`` times ``g[k]`` (or the sweep ends)."""
    L = R = k
    while L > 0 and np.isfinite(g[L - 1]) and g[L] < factor * g[k] and d[L - 1] * d[k] > 0:
        L -= 1
    while R < len(g) - 1 and np.isfinite(g[R + 1]) and g[R] < factor * g[k] and d[R + 1] * d[k] > 0:
        R += 1
    return L, R


def _veerings(S, freq, idx, shapes, labels, veer_tol, exchange_min, zone_factor, data):
    veer, appr = [], []
    nb, ns = freq.shape

    def mac(a, ka, b, kb):
        return float(mac_matrix(shapes[ka][:, [a]], shapes[kb][:, [b]])[0, 0])

    for i in range(nb):
        for j in range(i + 1, nb):
            fi, fj = freq[i], freq[j]
            d = fi - fj
            g = np.abs(d) / (0.5 * (fi + fj))
            for k in range(1, ns - 1):
                gk = g[k]
                if not (np.isfinite(g[k - 1:k + 2]).all() and gk < veer_tol and gk <= g[k - 1]
                        and gk <= g[k + 1] and (gk < g[k - 1] or gk < g[k + 1]) and d[k - 1] * d[k + 1] > 0):
                    continue  # not an interior minimum, too wide, or the two cross (sign change)
                lo_f, hi_f = sorted((fi[k], fj[k]))
                others = np.delete(freq[:, k], [i, j])
                if np.any((others > lo_f) & (others < hi_f)):
                    continue  # not adjacent: a third branch lies between
                L, R = _zone(g, d, k, zone_factor)
                partial = bool(g[L] < zone_factor * gk or g[R] < zone_factor * gk)
                lo, hi = (i, j) if fi[k] < fj[k] else (j, i)
                # characters are read farther out than the zone, where the two are least mixed
                L2, R2 = _zone(g, d, k, 10 * zone_factor)
                exchange = 0.5 * (mac(lo, R2, hi, L2) + mac(hi, R2, lo, L2))
                mixing = _mixing(shapes[L2][:, lo], shapes[L2][:, hi], shapes[k][:, lo])
                s_min, gap, fmid, refined = float(S[k]), float(abs(d[k])), float(0.5 * (fi[k] + fj[k])), False
                if data is not None and abs(int(idx[i, k]) - int(idx[j, k])) == 1:
                    s_min, gap, fmid, refined = _refine_gap(data, S[k - 1], S[k + 1], min(idx[i, k], idx[j, k]),
                                                            s_min, gap, fmid)
                v = Veering((int(lo), int(hi)), s_min, gap, fmid, gap / fmid, (float(S[L]), float(S[R])),
                            float(exchange), float(mixing), (labels[lo][L2], labels[hi][L2]),
                            (labels[lo][R2], labels[hi][R2]), refined, partial)
                (veer if exchange >= exchange_min else appr).append(v)
    veer.sort(key=lambda v: v.speed_rpm)
    appr.sort(key=lambda v: v.speed_rpm)
    return veer, appr


def _mixing(u, v, w) -> float:
    """How evenly ``w`` mixes the characters ``u`` and ``v``: 0 = pure, 1 = half/half.

    ``u, v`` are orthonormalised (Gram-Schmidt) so that their overlap on the
    observation grid does not count as mixing.
    """
    e1 = u / np.linalg.norm(u)
    v2 = v - e1 * (e1.conj() @ v)
    if np.linalg.norm(v2) < 1e-12:
        return 0.0
    e2 = v2 / np.linalg.norm(v2)
    a, b = abs(e1.conj() @ w) ** 2, abs(e2.conj() @ w) ** 2
    return float(2 * min(a, b) / (a + b)) if a + b > 0 else 0.0


def _refine_gap(data, s_lo, s_hi, lower, s0, gap0, f0):
    """Minimise the gap between sorted modes ``lower`` and ``lower + 1`` on ``[s_lo, s_hi]``."""
    def gap(s):
        f = data(s).freq
        return float(f[lower + 1] - f[lower]) if lower + 1 < len(f) else math.inf
    res = minimize_scalar(gap, bounds=(float(s_lo), float(s_hi)), method="bounded",
                          options={"xatol": 1e-5 * max(float(s_hi - s_lo), 1e-9)})
    if not res.success:
        return s0, gap0, f0, False
    if res.fun > gap0:  # the sample itself was the better minimum; it has been checked
        return s0, gap0, f0, True
    f = data(res.x).freq
    return float(res.x), float(res.fun), float(0.5 * (f[lower] + f[lower + 1])), True
