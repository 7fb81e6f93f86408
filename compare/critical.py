"""Critical speeds and instability zones along tracked Campbell branches, by root-finding.

* **Order 0** (a stationary load drives an n-diameter backward wave when it stands still in
  space): a tracked branch's *signed* frequency changes sign between two samples.  The bracket is
  confirmed by the model's stiffness inertia (``lambda = 0`` is a root of
  ``lambda^2 M + lambda (C + G) + K`` iff ``K(Omega)`` is singular, so the number of negative
  eigenvalues of ``K`` changes exactly there) and the root is found by Brent's method on the
  ``j``-th eigenvalue of ``K(Omega) v = mu M v`` with extra model evaluations.  A label change
  without such a zero crossing is never a critical speed; a change of the inertia that no tracked
  branch accounts for is still reported (labelled from a solve at the root).  Models without a
  stiffness interface (toys) root-find the branch's signed frequency itself.
* **Order 1** (spin-synchronous excitation: unbalance drives the forward whirl of one-diameter,
  rocking, branches): ``f - rpm / 60`` changes sign on an ``n = 1`` forward branch; Brent's method on
  the branch frequency re-solved at each trial speed (the mode matched by MAC to the branch).
* **Instability zones**: runs of samples where a branch's ``Re(lambda)`` is positive; edges refined
  by Brent's method on the growth rate with extra solves; reported with the largest growth rate.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from diskxval.modes import label_fields

from .mac import mac_matrix, normalise_columns

XTOL_REL = 1e-9        #: root tolerance relative to the speed (the brief: 1e-6 of the model's own value)
PAIR_TOL = 1e-5        #: relative speed within which two stiffness roots are one (a mesh-split cos/sin pair)
GROWTH_TOL = 1e-7      #: Re(lambda) / |lambda| above which a mode counts as growing (round-off is ~1e-12)


@dataclass(frozen=True)
class CriticalSpeed:
    """A branch meeting the excitation line ``f = order * rpm / 60`` (order 0: a backward wave at 0 Hz)."""
    model: str
    branch: int            #: tracked branch (-1: found by the stiffness inertia only)
    label: str             #: branch label just below the critical speed
    n: int                 #: nodal diameters
    s: int                 #: nodal circles
    order: int
    speed_rpm: float
    frequency_hz: float
    method: str            #: "stiffness" (root of an eigenvalue of K) or "branch" (root of the branch frequency)

    def to_dict(self) -> dict:
        return dict(self.__dict__)


@dataclass(frozen=True)
class InstabilityZone:
    """Speeds over which a branch grows (``Re(lambda) > 0``)."""
    model: str
    branch: int
    label: str
    speed_from: float
    speed_to: float
    max_growth_per_s: float    #: largest Re(lambda) [1/s]
    at_rpm: float
    frequency_hz: float        #: |f| at the largest growth
    partial: bool              #: the zone reaches an end of the sweep

    def to_dict(self) -> dict:
        return dict(self.__dict__)


def parse_ns(label: str):
    """``(n, s)`` from a label text ``"(s,n) part ..."`` (None if it has none)."""
    f = label_fields(label)
    return (f[1], f[0]) if f else (None, None)


class BranchProbe:
    """Re-solve a model at any speed and pick the mode that continues a tracked branch.

    The branch shape at sample ``k`` (conjugated where its sign is negative) is compared by MAC with
    each mode at the new speed in both orientations; ties (MAC-degenerate conjugate waves) are
    broken by the frequency distance to the linear interpolation of the branch.
    """

    def __init__(self, tr, solve_fn):
        self.tr, self.solve_fn = tr, solve_fn
        self.solves = 0
        self.f_scale = float(tr.settings.get("f_scale_hz", np.nanmax(np.abs(tr.freq))))

    def __call__(self, b: int, k: int, s: float):
        """``(signed frequency [Hz], growth Re(lambda) [1/s])`` of branch ``b`` at speed ``s`` near sample ``k``."""
        tr = self.tr
        modes = self.solve_fn(float(s))
        self.solves += 1
        obs = normalise_columns(tr.grid.observe(modes))
        ref = tr.shapes[k][:, [b]]
        f_pred = float(np.interp(s, tr.speeds, tr.signed_freq[b]))
        f = modes.frequency_hz
        best, out = -np.inf, (math.nan, math.nan)
        for sign, o in ((1, obs), (-1, obs.conj())):
            score = mac_matrix(ref, o)[0] - np.abs(sign * f - f_pred) / max(abs(f_pred), 0.05 * self.f_scale)
            c = int(np.argmax(score))
            if score[c] > best:
                best, out = score[c], (sign * float(f[c]), float(modes.eigenvalues[c].real))
        return out


def _brent(g, lo, hi):
    return brentq(g, lo, hi, xtol=XTOL_REL * max(abs(hi), 1.0), rtol=4 * np.finfo(float).eps, maxiter=200)


def find_critical_speeds(tr, solve_fn, model=None, orders=(0, 1)) -> list:
    """Critical speeds of one tracked model (see the module docstring).

    Parameters
    ----------
    tr : compare.tracking.Tracked
    solve_fn : callable ``rpm -> Modes``
        The model's solve (extra solves for order 1 and for models without a stiffness interface).
    model : object, optional
        With ``stiffness_inertia(rpm)`` and ``stiffness_eigenvalue(rpm, j)`` (both models have them).
    orders : sequence of int
        0 and/or 1.

    Returns
    -------
    list of CriticalSpeed
        Sorted by speed.

    Example
    -------
    >>> from diskxval import load_case
    >>> from diskxval.compare.models import build_model
    >>> from diskxval.compare.tracking import track
    >>> model = build_model(load_case("paper"), "disk", "reduced")
    >>> tr = track(range(24000, 28001, 1000), lambda s: model.solve(s, fmax=1500), n_branches=6)
    >>> [(c.n, round(c.speed_rpm, 1)) for c in find_critical_speeds(tr, model.solve, model)]
    [(2, 25217.3), (3, 26521.5)]
    """
    probe = BranchProbe(tr, solve_fn)
    out = []
    if 0 in orders:
        out += _order0(tr, probe, model)
    if 1 in orders:
        out += _order1(tr, probe)
    return sorted(out, key=lambda c: (c.speed_rpm, c.order, c.n))


def _sign_changes(tr):
    """``(branch, k)`` where the signed frequency changes sign between samples k and k + 1."""
    sf = tr.signed_freq
    hits = []
    for b in range(tr.n_branches):
        for k in range(len(tr.speeds) - 1):
            a, c = sf[b, k], sf[b, k + 1]
            if np.isfinite(a) and np.isfinite(c) and a * c < 0:
                hits.append((b, k))
    return hits


def _order0(tr, probe, model):
    S = tr.speeds
    flips = _sign_changes(tr)
    if model is None or not hasattr(model, "stiffness_inertia"):
        out = []
        for b, k in flips:
            g = lambda s, b=b, k=k: probe(b, k, s)[0]
            root = _brent(g, S[k], S[k + 1])
            n, s_ = parse_ns(tr.labels[b][k])
            out.append(CriticalSpeed(tr.model, b, tr.labels[b][k], n, s_, 0, float(root), 0.0, "branch"))
        return out
    inertia = {}

    def N(k):
        if k not in inertia:
            inertia[k] = model.stiffness_inertia(float(S[k]))
        return inertia[k]

    steps = {k for _, k in flips}
    # inertia changes no tracked branch accounts for: bisect the sample list where the ends differ
    todo = [(0, len(S) - 1)]
    while todo:
        lo, hi = todo.pop()
        if N(lo) == N(hi) or hi - lo < 1:
            continue
        if hi - lo == 1:
            steps.add(lo)
            continue
        mid = (lo + hi) // 2
        todo += [(lo, mid), (mid, hi)]
    out = []
    for k in sorted(steps):
        n0, n1 = N(k), N(k + 1)
        if n0 == n1:
            continue  # a sign flip of a tracked branch that K does not confirm: not a critical speed
        roots, j = [], min(n0, n1)
        while j < max(n0, n1):
            g = lambda s, j=j: model.stiffness_eigenvalue(float(s), j)
            r = float(_brent(g, S[k], S[k + 1]))
            roots.append(r)
            # a degenerate pair (cos/sin; an FE mesh splits it by ~1e-7 in speed) crosses as one: skip its partner
            past = model.stiffness_inertia(r * (1 + PAIR_TOL)) if r * (1 + PAIR_TOL) < S[k + 1] else n1
            j = max(j + 1, min(past, max(n0, n1)) if n1 > n0 else j + 1)
        mine = [b for b, kk in flips if kk == k]
        for r in roots:
            b = _nearest_branch(tr, mine, k, r)
            if b is not None:
                mine.remove(b)
                label = tr.labels[b][k]
                n, s_ = parse_ns(label)
            else:
                b, label, n, s_ = -1, *_label_at_zero(probe, r)
            out.append(CriticalSpeed(tr.model, int(b), label, n, s_, 0, r, 0.0, "stiffness"))
    return out


def _nearest_branch(tr, candidates, k, root):
    """The flipping branch whose linearly interpolated zero is nearest ``root``."""
    if not candidates:
        return None
    S, sf = tr.speeds, tr.signed_freq

    def zero(b):
        a, c = sf[b, k], sf[b, k + 1]
        return S[k] + a / (a - c) * (S[k + 1] - S[k])
    return min(candidates, key=lambda b: abs(zero(b) - root))


def _label_at_zero(probe, rpm):
    """Label, n, s of the mode nearest 0 Hz at ``rpm`` (a critical speed of an untracked mode)."""
    modes = probe.solve_fn(float(rpm) * (1 - 1e-4))  # just below: the backward wave is still a travelling wave
    probe.solves += 1
    i = int(np.argmin(np.abs(modes.frequency_hz)))
    lab = modes.labels[i]
    return lab.text, lab.n, lab.s


def _order1(tr, probe):
    out = []
    S = tr.speeds
    d = tr.signed_freq - S[None, :] / 60.0
    for b in range(tr.n_branches):
        for k in range(len(S) - 1):
            lab = tr.labels[b][k]
            n, s_ = parse_ns(lab)
            if n != 1 or "forward" not in lab or not (np.isfinite(d[b, k]) and np.isfinite(d[b, k + 1])):
                continue
            if d[b, k] * d[b, k + 1] >= 0:
                continue
            g = lambda s, b=b, k=k: probe(b, k, s)[0] - s / 60.0
            root = float(_brent(g, S[k], S[k + 1]))
            out.append(CriticalSpeed(tr.model, b, lab, n, s_, 1, root, root / 60.0, "branch"))
    return out


def find_instabilities(tr, solve_fn=None) -> list:
    """Instability zones of one tracked model: where a branch's ``Re(lambda)`` is positive.

    Parameters
    ----------
    tr : compare.tracking.Tracked
    solve_fn : callable ``rpm -> Modes``, optional
        Extra solves refine each zone edge by Brent's method; without it edges are interpolated.

    Returns
    -------
    list of InstabilityZone
        Sorted by speed.

    Example
    -------
    >>> zones = find_instabilities(tr, model.solve)   # doctest: +SKIP
    >>> [(z.label, z.speed_from, z.speed_to, z.max_growth_per_s) for z in zones]   # doctest: +SKIP
    """
    if tr.growth is None:
        return []
    S = tr.speeds
    probe = BranchProbe(tr, solve_fn) if solve_fn is not None else None
    mag = 2 * np.pi * np.maximum(np.abs(tr.freq), 1e-9) + np.abs(tr.growth)
    grow = np.where(np.isfinite(tr.growth), tr.growth - GROWTH_TOL * mag, -np.inf)
    out = []
    for b in range(tr.n_branches):
        pos = grow[b] > 0
        k = 0
        while k < len(S):
            if not pos[k]:
                k += 1
                continue
            k0 = k
            while k + 1 < len(S) and pos[k + 1]:
                k += 1
            lo = _edge(tr, probe, b, k0 - 1, k0, grow) if k0 > 0 else float(S[0])
            hi = _edge(tr, probe, b, k, k + 1, grow) if k + 1 < len(S) else float(S[-1])
            seg = slice(k0, k + 1)
            j = k0 + int(np.nanargmax(tr.growth[b, seg]))
            out.append(InstabilityZone(tr.model, b, tr.labels[b][j], lo, hi, float(tr.growth[b, j]), float(S[j]),
                                       float(tr.freq[b, j]), bool(k0 == 0 or k + 1 == len(S))))
            k += 1
    return _merge(sorted(out, key=lambda z: (z.speed_from, z.branch)))


def _merge(zones):
    """Join zones of one model and label that touch (a flutter pair's branches may swap at a sample)."""
    out = []
    for z in zones:
        prev = next((p for p in reversed(out) if p.model == z.model and p.label == z.label
                     and z.speed_from <= p.speed_to + 1e-9 * max(abs(p.speed_to), 1.0)), None)
        if prev is None:
            out.append(z)
            continue
        best = prev if prev.max_growth_per_s >= z.max_growth_per_s else z
        out[out.index(prev)] = InstabilityZone(z.model, best.branch, z.label, prev.speed_from,
                                               max(prev.speed_to, z.speed_to), best.max_growth_per_s, best.at_rpm,
                                               best.frequency_hz, prev.partial or z.partial)
    return out


def _edge(tr, probe, b, k_out, k_in, grow):
    """Zone edge between a stable sample ``k_out`` and an unstable ``k_in`` (Brent with solves, else linear)."""
    S = tr.speeds
    if probe is None or not np.isfinite(grow[b, k_out]):
        a, c = grow[b, k_out], grow[b, k_in]
        return float(S[k_out] + (0 - a) / (c - a) * (S[k_in] - S[k_out])) if np.isfinite(a) else float(S[k_in])

    def g(s):
        f, gr = probe(b, k_in, s)
        return gr - GROWTH_TOL * (2 * np.pi * abs(f) + abs(gr))
    lo, hi = sorted((float(S[k_out]), float(S[k_in])))
    try:
        return float(brentq(g, lo, hi, xtol=1e-7 * max(hi, 1.0), maxiter=100))
    except ValueError:  # the re-solved branch does not change sign (e.g. matched another mode): interpolate
        return float(0.5 * (lo + hi))


def pair_critical_speeds(crit_a, crit_b) -> list:
    """Pair two models' critical speeds by (order, n, s), nearest in speed first; unmatched kept.

    Returns
    -------
    list of dict
        ``{"order", "n", "s", "label", "speed_a", "speed_b", "diff_rpm", "diff_rel"}``; a missing side is None.

    Example
    -------
    >>> a = [CriticalSpeed("reduced", 0, "(0,2) disk backward", 2, 0, 0, 25217.3, 0.0, "stiffness")]
    >>> b = [CriticalSpeed("fem", 3, "(0,2) disk backward", 2, 0, 0, 25220.0, 0.0, "stiffness")]
    >>> p, = pair_critical_speeds(a, b)
    >>> round(p["diff_rpm"], 1), p["n"]
    (2.7, 2)
    """
    cand = sorted((abs(x.speed_rpm - y.speed_rpm), i, j) for i, x in enumerate(crit_a) for j, y in enumerate(crit_b)
                  if (x.order, x.n, x.s) == (y.order, y.n, y.s))
    used_a, used_b, out = set(), set(), []
    for _, i, j in cand:
        if i in used_a or j in used_b:
            continue
        used_a.add(i)
        used_b.add(j)
        x, y = crit_a[i], crit_b[j]
        out.append({"order": x.order, "n": x.n, "s": x.s, "label": x.label, "speed_a": x.speed_rpm,
                    "speed_b": y.speed_rpm, "diff_rpm": y.speed_rpm - x.speed_rpm,
                    "diff_rel": (y.speed_rpm - x.speed_rpm) / x.speed_rpm})
    for i, x in enumerate(crit_a):
        if i not in used_a:
            out.append({"order": x.order, "n": x.n, "s": x.s, "label": x.label, "speed_a": x.speed_rpm,
                        "speed_b": None, "diff_rpm": None, "diff_rel": None})
    for j, y in enumerate(crit_b):
        if j not in used_b:
            out.append({"order": y.order, "n": y.n, "s": y.s, "label": y.label, "speed_a": None,
                        "speed_b": y.speed_rpm, "diff_rpm": None, "diff_rel": None})
    return sorted(out, key=lambda p: p["speed_a"] if p["speed_a"] is not None else p["speed_b"])


#: systems whose disk is clamped on a hub that moves: the clamped-annulus estimate is approximate there
_MOVING_HUB = ("rotor", "full")
#: the highest n tried (``reduced.diameters`` allows 30); the scan stops long before in any real range
_N_SCAN_MAX = 30


def critical_outside_basis(disk, speed_lo: float, speed_hi: float, n_basis: int, system: str = "disk",
                           model: str = "reduced") -> list:
    """Order-0 critical speeds in a speed range of nodal diameters ``n > n_basis`` (not computed by the model).

    A model whose basis holds only ``n <= n_basis`` cannot have a critical speed of a higher ``n``;
    instead of leaving it out silently, each one whose exact clamped-free annulus critical speed
    (:func:`diskxval.exact.annulus_critical_speed`, the lowest, ``s = 0``) lies in
    ``[speed_lo, speed_hi]`` is listed with that estimate. The scan goes up in ``n`` and stops at the
    first ``n >= 3`` whose critical speed is above the range: from ``n = 3`` on the ``s = 0``
    frequency grows roughly like ``n^2`` and its critical speed ``60 f_rot / n`` with it (``n = 2``
    may lie above ``n = 3``, so it never stops the scan).

    Parameters
    ----------
    disk : diskxval.case.Disk
    speed_lo, speed_hi : float
        The sweep's speed range [rpm].
    n_basis : int
        Highest nodal-diameter count the model's basis holds.
    system : str
        ``"disk"`` (the estimate is the exact reference) or ``"rotor"``/``"full"`` (approximate: said in
        the reason); ``"base"`` has no disk and gets an empty list.
    model : str
        Named in each entry.

    Returns
    -------
    list of dict
        ``{"model", "n", "s", "speed_rpm_exact", "reason"}``, increasing ``n``.

    Example
    -------
    >>> from diskxval import load_case
    >>> [(c["n"], round(c["speed_rpm_exact"])) for c in
    ...  critical_outside_basis(load_case("paper").disk, 0, 40000, 4)]
    [(5, 38399)]
    """
    from diskxval.exact import annulus_critical_speed
    if system not in ("disk",) + _MOVING_HUB:
        return []
    out = []
    for n in range(max(2, int(n_basis) + 1), _N_SCAN_MAX + 1):
        c = annulus_critical_speed(disk, n, 0, max_rpm=2 * float(speed_hi) + 1.0)
        if c is None or c > speed_hi:
            if n >= 3:
                break
            continue
        if c < speed_lo:
            continue
        reason = (f"not computed: outside the basis (n = {n}; the {model} basis holds n <= {n_basis}), the exact "
                  f"clamped annulus puts it at {c:.2f} rpm")
        if system in _MOVING_HUB:
            reason += (f" (approximate on system {system}: the annulus is clamped at a, here the hub moves, which "
                       "couples n = 0, 1 only; an n >= 2 disk mode hardly moves the hub)")
        out.append({"model": model, "n": n, "s": 0, "speed_rpm_exact": float(c), "reason": reason})
    return out
