"""Events along tracked Campbell branches: crossings and veerings (and what they are made of).

Used by :func:`compare.tracking.track` once the branches are known:

* a **crossing** is a sign change of the frequency difference of two branches
  (ties at a sample are bridged over); its speed is the root of the re-solved
  difference (Brent's method), not the linear interpolation of the samples;
* a **veering** is an interior local minimum of the relative gap of two
  frequency-adjacent branches, below ``veer_tol``, whose characters are
  exchanged across it.

The samples only *bracket* an event; with the tracker's solutions (``data``) every candidate is placed by
solves of its own (:mod:`compare.event_refine`), so any grid that brackets it gives the same event: the
minimum is a bounded scalar minimisation of the gap of the two *branches* (followed by MAC, not by sorted
index, so the other member of a degenerate pair cannot stand in); a discrete minimum at the first or last
sample is a candidate too (a finer grid may have a sample inside the first step), kept only if its refined
minimum lies inside the sweep by more than ``EDGE_REL`` of it; a refined minimum at an interior end of its
bracket is no minimum (a tie assigned at will made it); the zone's edges are Brent roots of
``gap = zone_factor x minimum``, and the characters (exchange, labels before/after) are read there.

A candidate is a veering only if all of these hold (else it is listed as an *approach* with the
``reason``; docs/compare.md):

1. **the two can couple**: waves of different ``n`` on an axisymmetric system (``disk``, ``rotor``)
   are orthogonal, and a disk wave with ``n >= 2`` exerts no net force or moment on the hub, so it
   cannot couple to a different ``n`` on any system: such branches cross exactly;
2. **a resolved gap**: the refined minimum gap is at least ``tie_tol`` (the tracker's
   ``degenerate_tol``) of the frequency.  Below it the tracker treats the two as a tie (degenerate
   pair) and the eigen-solver's vectors of a near-degenerate pair are an arbitrary basis of their
   span, so neither the "exchange" nor the "mixing" read there says anything about coupling; a
   crossing refined to 2e-5 Hz of 2889 Hz (7e-9) is a crossing;
3. **a real exchange**: ``exchange >= exchange_min``, the characters read at the zone's edges (a
   two-mode veering has exchanged ``1 - 1/zone_factor**2`` = 8/9 there; farther out other couplings
   and the sweep's range would decide), blind to the direction of travel (:func:`_char`: a standing
   wave at rest and the travelling wave it becomes are one character).
   ``mixing`` is reported, read off the eigenvector solved at the refined minimum (not the tracker's
   basis), but not required: its reference characters are the branches at the zone's lower edge,
   which need not be the uncoupled modes (at rest a (0,1) reference is a standing
   wave, the veering partner at speed a travelling one: paper-fit's 625 rpm veering mixes 0.10).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from diskxval.modes import label_fields

from .event_refine import EDGE_REL, PairProbe, place_zone, refine_crossing, refine_minimum
from .mac import mac_matrix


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
        Speeds where the gap is back to ``zone_factor`` times its minimum (Brent roots when
        ``refined``; the sweep's end, or the last sample before the pair crosses, where it never is).
    exchange : float
        Mean MAC of each branch at the upper zone edge with the other branch at
        the lower one: ~1 for a full exchange of character, ~0 for none.
    mixing : float
        At the minimum, ``2 min(a, b) / (a + b)`` with ``a, b`` the MACs of the
        lower branch with the two incoming shapes: 1 = half/half.
    labels_before, labels_after : tuple of str
        Labels of (lower, upper) at the zone edges.
    refined, partial : bool
        Minimum, zone and characters placed by extra solves; zone cut by the end of the sweep (or a crossing).
    reason : str
        Empty for a veering; for an approach, which criterion it fails (module docstring).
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
    reason: str = ""

    def to_dict(self) -> dict:
        return {"branches": list(self.branches), "speed_rpm": self.speed_rpm, "gap_hz": self.gap_hz,
                "freq_hz": self.freq_hz, "gap_rel": self.gap_rel, "zone_rpm": list(self.zone_rpm),
                "exchange": self.exchange, "mixing": self.mixing, "labels_before": list(self.labels_before),
                "labels_after": list(self.labels_after), "refined": self.refined, "partial": self.partial,
                "reason": self.reason}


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
        ``mac_own >= mac_min`` and, if verified, ``mac_at_crossing >= mac_min``;
        otherwise the crossing may be an unresolved veering.
    labels : tuple of str
    mac_at_crossing : float
        Smaller MAC of the two branches with the modes solved at the crossing
        speed (NaN if not verified).
    """
    branches: tuple
    speed_rpm: float
    freq_hz: float
    mac_own: float
    mac_cross: float
    clean: bool
    labels: tuple = ()
    mac_at_crossing: float = float("nan")

    def to_dict(self) -> dict:
        return {"branches": list(self.branches), "speed_rpm": self.speed_rpm, "freq_hz": self.freq_hz,
                "mac_own": self.mac_own, "mac_cross": self.mac_cross, "clean": self.clean,
                "labels": list(self.labels),
                "mac_at_crossing": None if math.isnan(self.mac_at_crossing) else self.mac_at_crossing}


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


def find_crossings(S, freq, mac_step, shapes, labels, mac_min, verified, tie_tol, data=None, sign=None):
    """Crossings of tracked branches: sign changes of their frequency difference (ties bridged over).

    Parameters
    ----------
    S, freq, mac_step, shapes, labels
        Speeds, branch frequencies (``|f|``), step MACs, observed shapes per speed and label texts.
    mac_min : float
        Smallest MAC of a clean crossing.
    verified : dict
        ``(b1, b2, speed) -> MAC`` of the tracker's solves at would-be crossings.
    tie_tol : float
        Relative gap below which two branches are tied at a sample.
    data : callable ``rpm -> step``, optional
        The tracker's solutions: the crossing speed is then the root of the re-solved difference (Brent's
        method, :func:`compare.event_refine.refine_crossing`), the same on any grid; without it, the linear
        interpolation of the sampled difference.
    sign : ndarray, optional
        +-1 per branch and speed (the signed branches of the tracker).

    Returns
    -------
    list of Crossing
        Sorted by speed.
    """
    out = []
    nb = freq.shape[0]
    sgn = np.ones(freq.shape, int) if sign is None else np.asarray(sign)
    probe = PairProbe(data, S, sgn * freq, shapes) if data is not None else None
    for i in range(nb):
        for j in range(i + 1, nb):
            # signed: a backward wave reflected through 0 Hz (sign -1) meets another branch's |f| without meeting
            # its eigenvalue (-i w vs +i w): no crossing, though the |f| curves cross
            d = sgn[i] * freq[i] - sgn[j] * freq[j]
            # a tie at a sample (a degenerate pair, or a crossing landing on a sample) is bridged over
            d = np.where(np.abs(d) <= tie_tol * 0.5 * np.abs(freq[i] + freq[j]), 0.0, d)
            nz = np.flatnonzero(np.isfinite(d) & (d != 0))
            for p, q in zip(nz[:-1], nz[1:]):
                if d[p] * d[q] > 0:
                    continue
                t = d[p] / (d[p] - d[q])
                s = S[p] + t * (S[q] - S[p])
                f = freq[i, p] + t * (freq[i, q] - freq[i, p])
                root = refine_crossing(probe, (i, j), p, q) if probe is not None else None
                if root is not None:
                    s, f = root
                own = float(np.nanmin(np.r_[mac_step[i, p + 1:q + 1], mac_step[j, p + 1:q + 1]]))
                cross = float(mac_matrix(shapes[p][:, [i]], shapes[q][:, [j]])[0, 0])
                at = [m for (b1, b2, sx), m in verified.items() if {b1, b2} == {i, j} and S[p] <= sx <= S[q]]
                mac_at = float(min(at)) if at else float("nan")
                clean = own >= mac_min and (not at or mac_at >= mac_min)
                out.append(Crossing((i, j), float(s), float(f), own, cross, bool(clean),
                                    (labels[i][p], labels[j][p]), mac_at))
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


def _wave(text: str):
    """``(n, part, mixed)`` of a disk/rocking/axial label, ``None`` for plate and rigid-body labels."""
    f = label_fields(text)
    return (f[1], f[2], f[3]) if f and f[2] in ("disk", "rocking", "axial") else None


def decoupled(text_a: str, text_b: str, axisymmetric: bool) -> bool:
    """Whether two modes cannot couple by symmetry, read off their labels.

    On an axisymmetric system (an annulus clamped to a rigid hub on isotropic bearings, or a fixed
    hub) the operators commute with rotation, so circumferential harmonics ``n`` never couple.  On
    any system a pure disk wave with ``n >= 2`` has no net clamp force or moment, so the hub (the only
    path to the spindle and the baseplate) does not feel it: it cannot couple to another ``n``.

    Example
    -------
    >>> decoupled("(0,3) disk forward", "(1,2) disk backward", False), decoupled("(0,1) disk", "(0,0) disk", False)
    (True, False)
    """
    a, b = _wave(text_a), _wave(text_b)
    if a is None or b is None or a[0] == b[0]:
        return False
    return axisymmetric or (a[1] == b[1] == "disk" and not (a[2] or b[2]) and max(a[0], b[0]) >= 2)


def find_veerings(S, freq, idx, shapes, labels, veer_tol, exchange_min, zone_factor, data, sign=None,
                  tie_tol: float = 0.0, axisymmetric: bool = False):
    """Veerings and approaches of tracked branches (the criteria: module docstring).

    Parameters
    ----------
    S, freq, idx, shapes, labels
        Speeds, branch frequencies, mode indices, observed shapes per speed and label texts.
    veer_tol, exchange_min, zone_factor : float
        See :func:`compare.tracking.track`.
    data : callable ``rpm -> step`` or None
        The tracker's solutions (``.freq``, ``.obs``, ``.labels``): with it each candidate's minimum, zone
        and exchange are placed by extra solves (:mod:`compare.event_refine`), so that they do not depend on
        the grid; without it they are read at the samples.
    sign : ndarray, optional
        +-1 per branch and speed: the frequencies are signed, so a backward wave reflected through
        0 Hz is not taken to approach a branch it merely passes in ``|f|``.
    tie_tol : float
        Smallest resolved relative gap (the tracker's ``degenerate_tol``).
    axisymmetric : bool
        The system is axisymmetric (``disk``, ``rotor``): different ``n`` never veer.

    Returns
    -------
    veerings, approaches : list of Veering

    Example
    -------
    >>> # find_veerings is called by compare.tracking.track; see tests/test_compare_tracking.py
    """
    veer, appr = [], []
    nb, ns = freq.shape
    sgn = np.ones(freq.shape, int) if sign is None else np.asarray(sign)
    freq = sgn * freq
    probe = PairProbe(data, S, freq, shapes) if data is not None else None
    for i in range(nb):
        for j in range(i + 1, nb):
            # signed: a backward wave reflected through 0 Hz (sign -1) meets another branch's |f| without meeting
            # its eigenvalue (-i w vs +i w): no crossing, though the |f| curves cross
            d = sgn[i] * freq[i] - sgn[j] * freq[j]
            g = np.abs(d) / (0.5 * np.abs(freq[i] + freq[j]))
            for k in _minima(g, d, veer_tol, probe is not None):
                lo_f, hi_f = sorted((freq[i, k], freq[j, k]))
                others = np.delete(freq[:, k], [i, j])
                if np.any((others > lo_f) & (others < hi_f)):
                    continue  # not adjacent: a third branch lies between
                v = _candidate(S, freq, shapes, labels, (i, j), k, g, d, probe,
                               dict(exchange_min=exchange_min, zone_factor=zone_factor, tie_tol=tie_tol,
                                    axisymmetric=axisymmetric))
                if v is not None:
                    (appr if v.reason else veer).append(v)
    veer.sort(key=lambda v: v.speed_rpm)
    appr.sort(key=lambda v: v.speed_rpm)
    return veer, appr


def _minima(g, d, veer_tol, ends: bool):
    """Samples of a discrete minimum of the relative gap ``g`` below ``veer_tol`` without a sign change of ``d``.

    With ``ends`` the first and last samples count too (their minimum may lie inside the first or last step,
    where a finer grid has an interior sample; the refinement decides).
    """
    ns = len(g)
    out = []
    for k in range(ns):
        nbr = [m for m in (k - 1, k + 1) if 0 <= m < ns]
        if not ends and len(nbr) < 2:
            continue
        if not (np.isfinite(g[[k] + nbr]).all() and g[k] < veer_tol and all(g[k] <= g[m] for m in nbr)
                and any(g[k] < g[m] for m in nbr) and d[nbr[0]] * d[nbr[-1]] > 0 and d[k] * d[nbr[0]] > 0):
            continue  # not a minimum, too wide, or the two cross (sign change)
        out.append(k)
    return out


def _candidate(S, freq, shapes, labels, pair, k, g, d, probe, p):
    """One close approach at sample ``k``: refined, its zone and exchange placed, classified (None: not one)."""
    i, j = pair
    lo, hi = (i, j) if freq[i, k] < freq[j, k] else (j, i)
    ns = len(S)
    s_min, gap, fmid, refined = float(S[k]), float(abs(d[k])), float(0.5 * abs(freq[i, k] + freq[j, k])), False
    if probe is not None:
        a, b = float(S[max(k - 1, 0)]), float(S[min(k + 1, ns - 1)])
        # a sweep end must be left by EDGE_REL of the sweep (a threshold of its own, not of the grid); an
        # interior bracket end by round-off of the minimiser
        tol = [EDGE_REL * float(S[-1] - S[0]) if e in (0, ns - 1) else 1e-3 * (b - a)
               for e in (max(k - 1, 0), min(k + 1, ns - 1))]
        got = refine_minimum(probe, (lo, hi), k, a, b, tol)
        if got is None:
            return None
        (s_min, gap, fmid), refined = got, True
    # re-solved: the characters are read at the zone's edges, placed by the gap; off the samples (no solves):
    # farther out than the zone, where the two are least mixed
    if refined:
        (zone, partial), (before, after, uL, vL, uR, vR) = place_zone(probe, labels, (lo, hi), g, d, k, s_min,
                                                                  gap / fmid, p["zone_factor"])
    else:
        L, R = _zone(g, d, k, p["zone_factor"])
        zone = (float(S[L]), float(S[R]))
        partial = bool(g[L] < p["zone_factor"] * g[k] or g[R] < p["zone_factor"] * g[k])
        L2, R2 = _zone(g, d, k, 10 * p["zone_factor"])
        before, after = (labels[lo][L2], labels[hi][L2]), (labels[lo][R2], labels[hi][R2])
        uL, vL, uR, vR = shapes[L2][:, lo], shapes[L2][:, hi], shapes[R2][:, lo], shapes[R2][:, hi]
    exchange = _exchange(uL, vL, uR, vR)
    mixing = _mixing(uL, vL, shapes[k][:, lo])
    if refined:  # the mixing of the eigenvector at the minimum, not of the tracker's rotated basis
        mixing = _mixing(uL, vL, probe(s_min, (lo, hi), k)[1][:, 0])
    sym = decoupled(*before, p["axisymmetric"]) or decoupled(*after, p["axisymmetric"])
    tie_tol, exchange_min = p["tie_tol"], p["exchange_min"]
    reason = ("different n: orthogonal by symmetry, they cross" if sym else
              f"gap {gap / fmid:.1e} of f below the tie tolerance {tie_tol:g}: unresolved, a crossing"
              if gap < tie_tol * fmid else
              f"exchange {exchange:.2f} < {exchange_min:g}" if exchange < exchange_min else "")
    return Veering((int(lo), int(hi)), s_min, gap, fmid, gap / fmid, zone, float(exchange), float(mixing),
                   before, after, refined, partial, reason)


def _char(u, v) -> float:
    """Share of ``u``'s character in ``v``'s, blind to the direction of travel.

    A wave's character is its family (nodal circles, diameters, part), not whether it stands or travels:
    a standing ``cos n theta`` (a split pair at rest) has MAC 1/2 with the travelling wave it becomes, but
    lies in the span of that wave and its conjugate (the opposite travelling wave).  So: the larger of the
    two ways round of the MAC of one shape with the span ``{w, conj w}`` of the other (a real shape spans one
    direction: the plain MAC).
    """
    def share(x, w):
        q, r = np.linalg.qr(np.column_stack([w, w.conj()]))
        q = q[:, np.abs(np.diag(r)) > 1e-9 * max(abs(r[0, 0]), 1e-300)]
        return float(np.sum(np.abs(q.conj().T @ x) ** 2) / max(np.vdot(x, x).real, 1e-300))
    return max(share(u, v), share(v, u))


def _exchange(uL, vL, uR, vR) -> float:
    """Mean share of each branch at the upper edge in the other branch at the lower edge (:func:`_char`).

    Where the two branches are one family (a forward and a backward wave of one ``n``), the span cannot tell
    them apart: the plain MAC is used.
    """
    if _char(uL, vL) >= 0.5 or _char(uR, vR) >= 0.5:
        return 0.5 * (_mac1(uR, vL) + _mac1(vR, uL))
    return 0.5 * (_char(uR, vL) + _char(vR, uL))


def _mac1(u, v) -> float:
    return float(mac_matrix(u[:, None], v[:, None])[0, 0])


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


def match_events(ta, tb, speed_tol: float | None = None) -> list:
    """Pair the crossings and veerings of two tracked models (e.g. reduced vs FE).

    Events pair when they are of the same kind and involve the same two labels
    (read before the event, so a veering's exchange does not matter), nearest
    in speed first; what has no counterpart is listed with ``None`` on the
    missing side, never dropped.

    Parameters
    ----------
    ta, tb : Tracked
    speed_tol : float, optional
        Largest speed difference [rpm] for a pair; default a quarter of the sweep.

    Returns
    -------
    list of dict
        ``{"kind", "labels", "speed_a", "speed_b", "freq_a", "freq_b", "gap_a", "gap_b"}`` sorted by speed.

    Example
    -------
    >>> from diskxval import load_case
    >>> from diskxval.compare.models import build_model
    >>> from diskxval.compare.tracking import track
    >>> model = build_model(load_case("paper-fit"), "full", "reduced")
    >>> a = track(range(0, 3001, 500), model.solve, n_branches=4)
    >>> [(e["kind"], e["speed_a"] == e["speed_b"]) for e in match_events(a, a)]   # a model against itself
    [('veering', True), ('crossing', True)]
    """
    if speed_tol is None:
        speed_tol = 0.25 * float(max(ta.speeds[-1] - ta.speeds[0], tb.speeds[-1] - tb.speeds[0]))

    def items(tr):
        out = [("crossing", frozenset(c.labels), c.speed_rpm, c.freq_hz, 0.0) for c in tr.crossings]
        out += [("veering", frozenset(v.labels_before), v.speed_rpm, v.freq_hz, v.gap_hz) for v in tr.veerings]
        return out

    ea, eb = items(ta), items(tb)
    used_b, out = set(), []
    cand = sorted(((abs(x[2] - y[2]), i, j) for i, x in enumerate(ea) for j, y in enumerate(eb)
                   if x[0] == y[0] and x[1] == y[1] and abs(x[2] - y[2]) <= speed_tol))
    used_a = set()
    for _, i, j in cand:  # nearest-in-speed first: deterministic, and each event used once
        if i in used_a or j in used_b:
            continue
        used_a.add(i)
        used_b.add(j)
        x, y = ea[i], eb[j]
        out.append({"kind": x[0], "labels": sorted(x[1]), "speed_a": x[2], "speed_b": y[2], "freq_a": x[3],
                    "freq_b": y[3], "gap_a": x[4] if x[0] == "veering" else None,
                    "gap_b": y[4] if y[0] == "veering" else None})
    for i, x in enumerate(ea):
        if i not in used_a:
            out.append({"kind": x[0], "labels": sorted(x[1]), "speed_a": x[2], "speed_b": None, "freq_a": x[3],
                        "freq_b": None, "gap_a": x[4] if x[0] == "veering" else None, "gap_b": None})
    for j, y in enumerate(eb):
        if j not in used_b:
            out.append({"kind": y[0], "labels": sorted(y[1]), "speed_a": None, "speed_b": y[2], "freq_a": None,
                        "freq_b": y[3], "gap_a": None, "gap_b": y[4] if y[0] == "veering" else None})
    out.sort(key=lambda e: (e["speed_a"] if e["speed_a"] is not None else e["speed_b"]))
    return out
