"""Campbell tracking: follow modes across speed by MAC, find veerings and crossings.

Sorting frequencies at each speed draws a Campbell diagram whose lines never
cross, which is wrong for modes of different symmetry (they do cross) and
hides where two modes of the same symmetry *veer* (approach, mix and exchange
character — the axial / backward-rocking coupling of the paper's Fig. 4).

:func:`track` instead follows *branches*:

* Between neighbouring speeds the branches' shapes are matched to the next
  speed's modes by the Hungarian algorithm on ``1 - MAC`` plus the jump of the
  eigenvalue from its linear extrapolation (one-to-one, not a per-row argmax,
  so two branches cannot jump onto the same mode; continuity decides where MAC
  is degenerate, e.g. a forward wave and a reflected backward wave of one n).
* Branches are *signed*: each mode is also a candidate as its conjugate at
  ``-f``, so a backward wave passing through 0 Hz at its critical speed keeps
  its branch (``Tracked.sign = -1``, ``Tracked.signed_freq`` continuous).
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
  scalar minimisation of the gap with extra solves, and its zone edges and the
  speeds where the characters are read are placed by the gap itself (Brent's
  method), so the sample grid only brackets an event: any grid that brackets
  it gives the same event (:mod:`compare.event_refine`).  It also needs two branches
  that can couple (different n never veer on an axisymmetric system, nor a disk
  wave with n >= 2 on any) and a minimum gap resolved above ``degenerate_tol``
  (:mod:`compare.events`).  A close approach that fails any of these is listed
  separately as an *approach*, with its reason.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.optimize import linear_sum_assignment

from diskxval.modes import Modes, reflected_text

from .events import Ambiguity, Crossing, Veering, find_crossings, find_veerings, match_events
from .mac import find_clusters, mac_matrix, normalise_columns, procrustes, relative_gap
from .observe import ObservationGrid, make_grid
from .tracked import Tracked

__all__ = ["track", "Tracked", "Veering", "Crossing", "Ambiguity", "match_events"]

#: systems whose operators commute with rotation about the shaft (annulus on a fixed hub, or on a rigid
#: spindle with isotropic bearings): waves of different n never couple there
AXISYMMETRIC = ("disk", "rotor")



@dataclass
class _Step:
    """What the tracker keeps of one speed's solution."""
    freq: np.ndarray      #: frequencies [Hz], >= 0
    obs: np.ndarray       #: unit-norm observed shapes (nobs, m)
    labels: tuple         #: label texts
    energy: np.ndarray    #: (m, 4) kinetic-energy shares
    growth: np.ndarray    #: Re(lambda) [1/s] (positive: growing)


class _Tracker:
    """The state of one tracking run: solutions cache, the accepted chain, flags.

    A branch is a *signed* frequency: every mode ``c`` of a speed is a candidate in two
    orientations, its own shape at ``+f_c`` and the conjugate shape at ``-f_c`` (the same
    eigen-pair read with ``lambda -> conj(lambda)``).  A backward wave whose space-frame
    frequency falls through zero comes back as a positive-frequency *forward-looking* mode whose
    conjugate continues the backward shape: MAC with the conjugate is ~1, with the forward wave of
    the same ``n`` (which has MAC 1 with the reflected mode itself) ~0.  The cost of an assignment
    is ``1 - MAC + |f - f_pred| / max(|f_pred|, 0.05 f_window)`` (``f_pred`` linear extrapolation of
    the branch), so frequency continuity decides where MAC alone cannot.
    """

    def __init__(self, solve_fn, grid, p: dict, probe_fn=None):
        self.solve_fn, self.grid, self.p = solve_fn, grid, p
        self.probe_fn = probe_fn or solve_fn
        self.cache: dict = {}
        self.probes: dict = {}  # speed -> _Step of modes only compared (a crossing's check), never recorded
        self.ambiguous: list = []
        self.refined: list = []
        self.verified: dict = {}

    # -- solutions ---------------------------------------------------------------
    def data(self, s: float, modes: Modes | None = None) -> _Step:
        s = float(s)
        if s not in self.cache:
            self.cache[s] = self._step_of(modes if modes is not None else self.solve_fn(s))
        return self.cache[s]

    def probe(self, s: float) -> _Step:
        """The modes at ``s`` for a comparison only (:meth:`check_swaps`): the chain's own if it has them, else
        ``probe_fn``'s (the FE's without its spectrum count: a probe that missed a mode shows mixed shapes, which
        splits the step, and the split solves ``s`` again with ``solve_fn``)."""
        s = float(s)
        if s in self.cache:
            return self.cache[s]
        if s not in self.probes:
            self.probes[s] = self._step_of(self.probe_fn(s))
        return self.probes[s]

    def _step_of(self, m: Modes) -> _Step:
        return _Step(m.frequency_hz.copy(), normalise_columns(self.grid.observe(m)), tuple(l.text for l in m.labels),
                     np.asarray(m.energy, float).copy(), np.asarray(m.eigenvalues, complex).real.copy())

    # -- the chain -------------------------------------------------------------------
    def start(self, s0: float, first: Modes, n_branches: int | None, cluster_tol: float):
        """Branches = the lowest modes at the first speed, never cutting a (near-)repeated group."""
        d0 = self.data(s0, first)
        nb = min(n_branches or len(d0.freq), len(d0.freq))
        while 0 < nb < len(d0.freq) and relative_gap(d0.freq[nb - 1], d0.freq[nb]) < cluster_tol:
            nb += 1  # its other member would be an untracked rival
        self.nb = nb
        self.f_scale = max(float(np.max(np.abs(d0.freq[:nb]))) if nb else 1.0, 1e-9)
        self.rec_s, self.rec_idx, self.rec_sign = [float(s0)], [np.arange(nb)], [np.ones(nb, int)]
        self.rec_shape, self.rec_mac = [d0.obs[:, :nb].copy()], [np.ones(nb)]

    def signed(self, k: int) -> np.ndarray:
        """Signed branch frequencies at chain position ``k`` (NaN where lost)."""
        idx, sign = self.rec_idx[k], self.rec_sign[k]
        f = self.cache[self.rec_s[k]].freq
        return np.where(idx >= 0, sign * f[np.maximum(idx, 0)], np.nan)

    def growth(self, k: int) -> np.ndarray:
        """Branch growth rates Re(lambda) [1/s] at chain position ``k`` (NaN where lost)."""
        idx = self.rec_idx[k]
        g = self.cache[self.rec_s[k]].growth
        return np.where(idx >= 0, g[np.maximum(idx, 0)], np.nan)

    def predict(self, s1: float):
        """Linear extrapolation of each branch's signed frequency [Hz] and growth rate [1/s] to ``s1``."""
        f1, g1 = self.signed(-1), self.growth(-1)
        if len(self.rec_s) < 2:
            return f1, g1
        s0, sp = self.rec_s[-2], self.rec_s[-1]
        out = []
        for x1, x0 in ((f1, self.signed(-2)), (g1, self.growth(-2))):
            slope = np.where(np.isfinite(x0), (x1 - x0) / (sp - s0), 0.0)
            out.append(x1 + slope * (s1 - sp))
        return tuple(out)

    def run(self, speeds):
        """Advance over every step, splitting uncertain ones (an explicit work list, no recursion)."""
        for s1 in speeds[1:]:
            todo = [(float(s1), 0)]
            while todo:
                target, depth = todo.pop()
                split = self.step(target, depth)
                if split is not None:
                    self.refined.append(split)
                    todo += [(target, depth + 1), (split, depth + 1)]

    def step(self, s1: float, depth: int):
        """Try the step from the chain's last speed to ``s1``; record it, or return a speed to split at."""
        s0 = self.rec_s[-1]
        new_idx, new_sign, new_mac, flagged, lost, shapes0 = self.assign(s1)
        can_split = depth < self.p["max_refine"]
        if (flagged or lost) and can_split:
            return 0.5 * (s0 + s1)
        if can_split and self.p["verify_crossings"]:
            split = self.check_swaps(s0, s1, shapes0, new_idx)
            if split is not None:
                return split
        if flagged or lost:
            self.flag(s0, s1, flagged, lost)
        self.record(s1, new_idx, new_sign, new_mac)
        return None

    def assign(self, s1: float):
        """Match the branches to the modes at ``s1`` (Hungarian on the signed cost, both orientations)."""
        p = self.p
        idx0 = self.rec_idx[-1]
        active = np.flatnonzero(idx0 >= 0)
        d1 = self.data(s1)
        f0 = self.signed(-1)
        shapes0 = self.rec_shape[-1]
        # degenerate groups of the next speed first take the basis nearest the current shapes ...
        d1.obs = _rotate_degenerate(d1.obs, d1.freq, np.arange(len(d1.freq)), shapes0[:, active], p["degenerate_tol"])
        # ... and degenerate groups of the current branches the basis nearest the next modes
        shapes0 = _rotate_degenerate(shapes0, f0, active, d1.obs, p["degenerate_tol"])
        self.rec_shape[-1] = shapes0
        nb = self.nb
        new_idx, new_sign, new_mac = np.full(nb, -1), np.ones(nb, int), np.full(nb, np.nan)
        flagged = []
        if not (len(active) and d1.obs.shape[1]):
            return new_idx, new_sign, new_mac, flagged, [int(b) for b in active], shapes0
        A = shapes0[:, active]
        pred, gpred = (x[active] for x in self.predict(s1))
        mac_pos, mac_neg = mac_matrix(A, d1.obs), mac_matrix(A, d1.obs.conj())
        # jump of the eigenvalue lambda / 2 pi (signed frequency and growth rate) relative to the branch's own
        # frequency, floored near 0 Hz at 5 % of the window: the growth separates the two members of a
        # flutter pair, which share frequency and shape
        scale = np.maximum(np.abs(pred), 0.05 * self.f_scale)[:, None]
        dg = (d1.growth[None, :] - np.nan_to_num(gpred)[:, None]) / (2 * np.pi)
        pen = lambda f: np.hypot(f[None, :] - pred[:, None], dg) / scale
        c_pos, c_neg = 1 - mac_pos + pen(d1.freq), 1 - mac_neg + pen(-d1.freq)
        neg = c_neg < c_pos
        cost = np.where(neg, c_neg, c_pos)
        mac = np.where(neg, mac_neg, mac_pos)
        rows, cols = linear_sum_assignment(cost)
        for r, c in zip(rows, cols):
            b, m = active[r], mac[r, c]
            rival = min(np.delete(cost[r], c).min(initial=np.inf), np.delete(cost[:, c], r).min(initial=np.inf))
            if m < p["mac_min"] or rival < cost[r, c] + p["margin"]:
                flagged.append((int(b), float(m), float(1 - rival)))
            if m >= p["mac_lost"]:
                new_idx[b], new_sign[b], new_mac[b] = c, -1 if neg[r, c] else 1, m
        # a branch predicted above the highest computed mode has left the model's window: it ends, unflagged
        top = float(np.max(d1.freq)) if len(d1.freq) else 0.0
        gone = {int(b) for b, f in zip(active, pred) if abs(f) > top and new_idx[b] < 0}
        flagged = [x for x in flagged if x[0] not in gone]
        lost = [int(b) for b in active if new_idx[b] < 0 and int(b) not in gone]
        return new_idx, new_sign, new_mac, flagged, lost, shapes0

    def check_swaps(self, s0, s1, shapes0, new_idx):
        """Verify each frequency-order swap in a step with one solve at the interpolated crossing.

        Modes of one symmetry do not cross; a narrow veering skipped by a coarse
        step looks like a crossing with MAC ~1 on both sides.  At the crossing
        speed a true crossing still shows both branch shapes (MAC ~1), a veering
        shows mixed ones.  Returns the speed to split the step at, or None.
        """
        tol = self.p["degenerate_tol"]
        f0 = np.abs(self.signed(-1))
        f1_all = self.cache[float(s1)].freq
        f1 = np.where(new_idx >= 0, f1_all[np.maximum(new_idx, 0)], np.nan)
        d0, d1 = f0[:, None] - f0[None, :], f1[:, None] - f1[None, :]
        # a degenerate pair at either end is a tie, not an order: leaving it cannot be a crossing
        d0 = np.where(np.abs(d0) <= tol * 0.5 * np.abs(f0[:, None] + f0[None, :]), 0.0, d0)
        d1 = np.where(np.abs(d1) <= tol * 0.5 * np.abs(f1[:, None] + f1[None, :]), 0.0, d1)
        for b1, b2 in zip(*np.nonzero(np.triu(d0 * d1 < 0))):
            t = d0[b1, b2] / (d0[b1, b2] - d1[b1, b2])
            sx = float(s0 + t * (s1 - s0))
            key = (int(b1), int(b2), round(sx, 9))
            if not s0 < sx < s1 or key in self.verified:
                continue
            dx = self.probe(sx)
            pair = shapes0[:, [b1, b2]]
            obs = _rotate_degenerate(dx.obs, dx.freq, np.arange(len(dx.freq)), pair, tol)
            Mx = np.maximum(mac_matrix(pair, obs), mac_matrix(pair, obs.conj()))
            r, c = linear_sum_assignment(1 - Mx)
            self.verified[key] = float(Mx[r, c].min())
            if Mx[r, c].min() < self.p["mac_min"]:
                return sx
        return None

    def flag(self, s0, s1, flagged, lost):
        reason = "lost (no mode at the next speed resembles it)" if lost else "assignment uncertain"
        fl = sorted(set([b for b, _, _ in flagged] + lost))
        mm = {b: (m, r) for b, m, r in flagged}
        self.ambiguous.append(Ambiguity(s0, s1, tuple(int(b) for b in fl),
                                        tuple(float(mm.get(b, (0.0, 0.0))[0]) for b in fl),
                                        tuple(float(mm.get(b, (0.0, 0.0))[1]) for b in fl), reason))

    def record(self, s1, new_idx, new_sign, new_mac):
        d1 = self.cache[float(s1)]
        shapes1 = np.zeros_like(self.rec_shape[-1])
        ok = new_idx >= 0
        obs = d1.obs[:, new_idx[ok]]
        shapes1[:, ok] = np.where(new_sign[ok] < 0, obs.conj(), obs)
        self.rec_s.append(float(s1))
        self.rec_idx.append(new_idx)
        self.rec_sign.append(new_sign)
        self.rec_shape.append(shapes1)
        self.rec_mac.append(new_mac)

    # -- results ---------------------------------------------------------------------
    def branches(self):
        """Arrays over (branch, speed): |f|, mode index, sign, step MAC, energy, growth, labels."""
        S = np.array(self.rec_s)
        idx, sign, mac_step = np.array(self.rec_idx).T, np.array(self.rec_sign).T, np.array(self.rec_mac).T
        freq = np.full(idx.shape, np.nan)
        growth = np.full(idx.shape, np.nan)
        energy = np.full(idx.shape + (4,), np.nan)
        labels = [[""] * len(S) for _ in range(self.nb)]
        for k, s in enumerate(S):
            st = self.cache[s]
            for b in np.flatnonzero(idx[:, k] >= 0):
                c = idx[b, k]
                freq[b, k], growth[b, k], energy[b, k] = st.freq[c], st.growth[c], st.energy[c]
                labels[b][k] = st.labels[c] if sign[b, k] > 0 else reflected_text(st.labels[c])
        return S, freq, idx, sign, mac_step, energy, growth, labels


def track(speeds, solve_fn: Callable[[float], Modes], case=None, *, n_branches: int | None = None,
          grid: ObservationGrid | None = None, mac_min: float = 0.8, margin: float = 0.3, max_refine: int = 4,
          degenerate_tol: float = 1e-3, mac_lost: float = 0.3, veer_tol: float = 0.1, exchange_min: float = 0.5,
          zone_factor: float = 3.0, refine_veering: bool = True, verify_crossings: bool = True,
          probe_fn: Callable[[float], Modes] | None = None) -> Tracked:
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
        Branches to follow: the lowest modes at the first speed (default all),
        extended so that no group closer than ``case.compare.cluster_tol`` is cut.
        Ask the model for a few more modes than this so branches rising out of
        the window are not forced onto wrong modes.
    grid : ObservationGrid, optional
        Default: a light grid (8 x 32 disk, 16 x 12 plate points).
    mac_min, margin : float
        A step is ambiguous if an assigned MAC < ``mac_min`` or a rival's cost
        is within ``margin`` of the assigned one (cost = 1 - MAC + frequency jump / scale).
    max_refine : int
        Largest number of halvings of an ambiguous step.
    degenerate_tol : float
        Relative gap below which a group's basis is arbitrary and is rotated
        onto the neighbouring speed's modes (a cos/sin pair at rest, an FE
        pair split by mesh asymmetry, ~2e-4 at a 3 mm mesh).  This is the
        resolution of the tracker: two modes closer than this are followed by
        character, so a veering whose minimum gap is below it (e.g. an FE
        mesh coupling n = 1 to n = 2) is reported as a crossing.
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
        Place every event by extra solves (:mod:`compare.event_refine`), so that it does not depend on the
        grid: a crossing's speed is the root of the re-solved frequency difference, a close approach's
        minimum is minimised, its zone edges root-found, its characters read there.  Without it, all are
        read off the samples.
    verify_crossings : bool
        Check each crossing with one solve at the interpolated crossing speed
        (a narrow veering skipped by a coarse step looks like a crossing); if
        the shapes there are mixed, split the step at that speed.
    probe_fn : callable ``speed_rpm -> Modes``, optional
        The model at a crossing's check, whose modes are compared and never recorded (default ``solve_fn``): the
        FE's solve without its spectrum count (``certify=False``), a step split there solving again with
        ``solve_fn``.

    Returns
    -------
    Tracked

    Example
    -------
    >>> from diskxval import load_case
    >>> from diskxval.compare.models import build_model
    >>> model = build_model(load_case("paper-fit"), "full", "reduced")
    >>> tr = track(range(0, 3001, 500), model.solve, n_branches=4)
    >>> [round(v.speed_rpm, -2) for v in tr.veerings]   # axial and backward rocking veer (Fig. 4)
    [600.0]
    """
    speeds = np.unique(np.asarray(speeds, float))
    if len(speeds) < 2:
        raise ValueError("track needs at least two speeds")
    first = solve_fn(float(speeds[0]))
    case = case if case is not None else first.case
    grid = grid if grid is not None else make_grid(case, first.system, nr=8, ntheta=32, nx=16, ny=12)
    settings = {"mac_min": mac_min, "margin": margin, "max_refine": max_refine, "degenerate_tol": degenerate_tol,
                "mac_lost": mac_lost, "veer_tol": veer_tol, "exchange_min": exchange_min,
                "zone_factor": zone_factor, "verify_crossings": verify_crossings}
    tk = _Tracker(solve_fn, grid, settings, probe_fn)
    tk.start(float(speeds[0]), first, n_branches, case.compare.cluster_tol)
    tk.run(speeds)
    S, freq, idx, sign, mac_step, energy, growth, labels = tk.branches()
    shapes = tk.rec_shape  # list over speeds of (nobs, nb)
    n_track = len(tk.cache.keys() | tk.probes.keys())  # a probe re-solved by a split counts once
    data = tk.data if refine_veering else None
    crossings = find_crossings(S, freq, mac_step, shapes, labels, mac_min, tk.verified, degenerate_tol, data,
                               sign=sign)
    veer, appr = find_veerings(S, freq, idx, shapes, labels, veer_tol, exchange_min, zone_factor, data,
                               sign=sign, tie_tol=degenerate_tol, axisymmetric=first.system in AXISYMMETRIC)
    # solves: what following the branches took; event_solves: the extra ones that place the events
    settings = dict(settings, grid=grid.to_dict(), solves=n_track,
                    event_solves=len(tk.cache.keys() | tk.probes.keys()) - n_track,
                    f_scale_hz=tk.f_scale)
    return Tracked(first.model, first.system, S, freq, idx, mac_step, tuple(tuple(l) for l in labels), energy,
                   tuple(veer), tuple(appr), tuple(crossings), tuple(tk.ambiguous), tuple(sorted(tk.refined)),
                   settings, sign=sign, growth=growth, shapes=tuple(shapes), grid=grid)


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
        pick = _independent_targets(Q.conj().T @ targets, len(cols))
        if len(pick) < len(cols):
            continue
        rot = normalise_columns(C @ procrustes(targets[:, pick], C))
        r, c = linear_sum_assignment(-mac_matrix(C, rot))
        shapes[:, cols[r]] = rot[:, c]
    return shapes


#: a target whose part inside the group's span is at most this share new (not already spanned by the targets
#: picked before it) is a repeat of them
_REPEAT_SHARE = 0.5


def _independent_targets(coords, k):
    """Indices (sorted) of ``k`` targets that fill a group's span, largest share first, repeats skipped.

    ``coords`` are the targets' coordinates in an orthonormal basis of the span (``Q^H t``).  Past a
    critical speed the reflected backward wave and the forward wave of the same ``n`` have the same
    observed shape (MAC 1), so two targets can be one direction: rotating the group onto both would
    mix its members 50/50 (measured: a (0,3) forward / (1,2) backward crossing at 29815 rpm read as a
    veering).  Greedy Gram-Schmidt keeps a target only if at least half of its share is new.
    """
    share = np.sum(np.abs(coords) ** 2, axis=0)
    basis, pick = [], []
    for t in np.argsort(-share, kind="stable"):
        if len(pick) == k or share[t] <= 0:
            break
        x = coords[:, t].copy()
        for e in basis:
            x -= e * (e.conj() @ x)
        new = float(np.vdot(x, x).real)
        if new <= _REPEAT_SHARE * share[t]:
            continue
        basis.append(x / math.sqrt(new))
        pick.append(int(t))
    return np.sort(np.array(pick, int))
