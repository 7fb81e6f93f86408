"""Event speeds that do not depend on the speed grid: the tracker's model re-solved around each candidate.

The samples of a sweep only *bracket* an event; where it is, and what it is, is decided by solves placed
relative to the event itself (:mod:`compare.events` uses these):

* :class:`PairProbe` follows two tracked branches to any speed inside the sweep (the modes of that speed
  matched one-to-one to the branches' shapes at a nearby sample, by MAC and frequency continuity, in both
  orientations, as the tracker does);
* :func:`zone_edge` finds, by Brent's method, the speed beside a veering where the relative gap is back to
  a given multiple of its refined minimum (or the sweep end / the pair's next crossing if it never is);
* :func:`refine_crossing` finds the zero of the frequency difference of two branches by Brent's method
  (instead of interpolating linearly between the samples).
"""
from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq, linear_sum_assignment, minimize_scalar

from diskxval.modes import reflected_text

from .mac import mac_matrix

#: speed tolerance of Brent's method, relative to the sweep's largest speed: 1e-7 of 10000 rpm is 1e-3 rpm,
#: far below the 1 rpm to which grids are required to agree
XTOL_REL = 1e-7
#: a refined minimum of the gap nearer than this share of the sweep to its first or last speed is that end's
#: (the gap simply grows from there), not an interior minimum: 1e-3 of a 10000 rpm sweep is 10 rpm
EDGE_REL = 1e-3


class PairProbe:
    """The two branches ``(a, b)`` at any speed: frequencies (signed), shapes and labels.

    Parameters
    ----------
    data : callable ``rpm -> step``
        The tracker's solutions (``.freq``, ``.obs``, ``.labels``).
    S : ndarray
        Sample speeds.
    fsig : ndarray, shape (nb, ns)
        Signed branch frequencies at the samples (NaN where lost).
    shapes : sequence of ndarray
        Branch shapes per sample, ``(nobs, nb)``, conjugated where the branch is signed negative.
    """

    def __init__(self, data, S, fsig, shapes):
        self.data, self.S, self.fsig, self.shapes = data, np.asarray(S, float), fsig, shapes
        self.f_scale = max(float(np.nanmax(np.abs(fsig))) if np.isfinite(fsig).any() else 1.0, 1e-9)

    def __call__(self, s: float, pair, k: int):
        """``(f, w, labels)`` of branches ``pair`` at speed ``s``, matched to their shapes at sample ``k``.

        ``f`` (2,) signed frequencies [Hz], ``w`` (nobs, 2) shapes in the branches' orientation, ``labels``
        (2,) label texts (``(reflected)`` where the orientation is negative).
        """
        st = self.data(float(s))
        pair = list(pair)
        ref = self.shapes[k][:, pair]
        pred = np.array([_interp(s, self.S, self.fsig[b]) for b in pair])
        pred = np.where(np.isfinite(pred), pred, self.fsig[pair, k])
        scale = np.maximum(np.abs(pred), 0.05 * self.f_scale)[:, None]
        f = st.freq
        c_pos = 1 - mac_matrix(ref, st.obs) + np.abs(f[None, :] - pred[:, None]) / scale
        c_neg = 1 - mac_matrix(ref, st.obs.conj()) + np.abs(-f[None, :] - pred[:, None]) / scale
        neg = c_neg < c_pos
        rows, cols = linear_sum_assignment(np.where(neg, c_neg, c_pos))
        order = np.argsort(rows)
        rows, cols = rows[order], cols[order]
        sg = np.where(neg[rows, cols], -1, 1)
        w = st.obs[:, cols].copy()
        w[:, sg < 0] = w[:, sg < 0].conj()
        labels = tuple(st.labels[c] if g > 0 else reflected_text(st.labels[c]) for c, g in zip(cols, sg))
        return sg * f[cols], w, labels


def _interp(s, S, y):
    """Linear interpolation of ``y`` over the finite samples (NaN if fewer than one)."""
    ok = np.isfinite(y)
    return float(np.interp(s, S[ok], y[ok])) if ok.any() else math.nan


def rel_gap(f) -> float:
    """Relative gap ``|f0 - f1| / (|f0 + f1| / 2)`` of two signed frequencies (as on the samples)."""
    return float(abs(f[0] - f[1]) / max(0.5 * abs(f[0] + f[1]), 1e-300))


def _brent(h, lo, hi, S):
    return float(brentq(h, lo, hi, xtol=XTOL_REL * max(float(np.max(np.abs(S))), 1.0), maxiter=100))


def zone_edge(probe, pair, g, d, k, s_min, g_min, factor, side):
    """Speed beside a veering where the relative gap of ``pair`` is ``factor * g_min``.

    Parameters
    ----------
    probe : PairProbe
    pair : tuple of int
        The two branches.
    g, d : ndarray
        Relative gap and (signed) difference of the pair at the samples.
    k : int
        Sample of the discrete minimum.
    s_min, g_min : float
        Refined speed and relative gap of the minimum.
    factor : float
    side : int
        -1 (below ``s_min``) or +1 (above).

    Returns
    -------
    speed : float
        Brent's root between the two samples that bracket it (re-solved, so the same on any grid that
        brackets it); if the gap does not grow that far before the sweep's end or the pair's next crossing,
        the last sample before it.
    sample : int
        The sample nearest the edge on its outer side (its shapes identify the branches there).
    reached : bool
        The gap did reach ``factor * g_min``.
    """
    S = probe.S
    j = int(np.searchsorted(S, s_min, side="right")) if side > 0 else int(np.searchsorted(S, s_min, "left")) - 1
    last = None
    while 0 <= j < len(S) and np.isfinite(g[j]) and d[j] * d[k] > 0:
        if g[j] >= factor * g_min:
            inner = S[j - side] if last is not None else s_min

            def h(s):
                return rel_gap(probe(s, pair, j)[0]) - factor * g_min
            try:
                return _brent(h, *sorted((float(inner), float(S[j]))), S), j, True
            except ValueError:  # the re-solved gap does not bracket (a mode matched elsewhere): the sample
                return float(S[j]), j, True
        last = j
        j += side
    if last is None:  # the minimum's own neighbour already ends the zone (sweep end): the minimum itself
        return float(s_min), k, False
    return float(S[last]), last, False


def refine_crossing(probe, pair, p, q):
    """Speed and mean |f| where branches ``pair`` cross between samples ``p < q`` (Brent, re-solved).

    Returns ``None`` when the re-solved difference does not change sign over ``[S[p], S[q]]`` (then the
    caller keeps its linear interpolation).
    """
    S = probe.S

    def h(s):
        f = probe(s, pair, p if s - S[p] <= S[q] - s else q)[0]
        return abs(f[0]) - abs(f[1])
    try:
        s = _brent(h, float(S[p]), float(S[q]), S)
    except ValueError:
        return None
    f = probe(s, pair, p)[0]
    return s, float(0.5 * (abs(f[0]) + abs(f[1])))


def refine_minimum(probe, pair, k, s_lo, s_hi, end_tol):
    """Minimise the gap [Hz] of branches ``pair`` (followed from sample ``k``) on ``[s_lo, s_hi]``.

    The branches, not the sorted modes, are followed: at a degenerate sample (a cos/sin pair at rest) the
    sorted neighbour may be the other member, whose gap runs the other way.  Swapping the two members of the
    pair does not change the gap, so the mixing at a veering cannot mislead it.

    Returns ``(speed, gap, mean |f|)``, or None when the re-solved gap has no minimum inside the bracket
    (it is least within ``end_tol = (below, above)`` [rpm] of an end): the sampled minimum came from a tie
    (two modes within the tracker's ``degenerate_tol`` are assigned at will) or the gap grows from the
    sweep's end.
    """
    def gap2(s):  # near a veering the squared gap is nearly a parabola in speed: parabolic steps converge fast
        f = probe(s, pair, k)[0]
        return float((f[0] - f[1]) ** 2)
    a, b = float(s_lo) + end_tol[0], float(s_hi) - end_tol[1]
    # a minimum inside must have the gap falling into the bracket from both ends (two solves, instead of a
    # minimisation crawling to an end to find there is none)
    if not (a < b and gap2(a) < gap2(float(s_lo)) and gap2(b) < gap2(float(s_hi))):
        return None
    res = minimize_scalar(gap2, bounds=(a, b), method="bounded", options={"xatol": 1e-5 * max(b - a, 1e-9)})
    x = float(res.x)
    if x - a <= 1e-3 * (b - a) or b - x <= 1e-3 * (b - a):
        return None
    f = probe(x, pair, k)[0]
    return x, float(abs(f[0] - f[1])), float(0.5 * abs(f[0] + f[1]))


def place_zone(probe, labels, pair, g, d, k, s_min, g_min, factor):
    """Zone and characters of a refined minimum, at speeds placed by its own gap (re-solved: grid-free).

    The zone's edges are where the gap is back to ``factor`` times its minimum (or, if it never is, the
    sweep's end or the last sample before the pair's next crossing); the characters are read there, just
    outside the mixing (a two-mode veering exchanges ``1 - 1 / factor**2`` of its character at those edges),
    not farther out, where other couplings (a standing wave turning into a travelling one) change them and
    the sweep's range would decide.

    Returns
    -------
    (zone, partial), (before, after, uL, vL, uR, vR)
        Zone speeds, whether an edge was not reached, and the labels and shapes of the (lower, upper)
        branch at the lower and upper edge.
    """
    zone, reads, reached = [], [], True
    for side in (-1, +1):
        s, j, ok = zone_edge(probe, pair, g, d, k, s_min, g_min, factor, side)
        zone.append(s)
        reached = reached and ok
        if s == float(probe.S[j]):  # a sample: the tracked branches themselves
            reads.append(((labels[pair[0]][j], labels[pair[1]][j]), probe.shapes[j][:, pair[0]],
                          probe.shapes[j][:, pair[1]]))
        else:
            _, w, lab = probe(s, pair, j)
            reads.append((lab, w[:, 0], w[:, 1]))
    (before, uL, vL), (after, uR, vR) = reads
    return (tuple(zone), not reached), (before, after, uL, vL, uR, vR)
