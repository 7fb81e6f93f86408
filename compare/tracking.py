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
from pathlib import Path
from typing import Callable, Sequence

import numpy as np
from scipy.optimize import linear_sum_assignment

from diskxval.io import atomic_path
from diskxval.modes import PARTS, Modes

from .events import Ambiguity, Crossing, Veering, find_crossings, find_veerings, match_events
from .mac import find_clusters, mac_matrix, normalise_columns, procrustes, relative_gap
from .observe import ObservationGrid, make_grid

__all__ = ["track", "Tracked", "Veering", "Crossing", "Ambiguity", "match_events"]

PART_COLORS = {"disk": "tab:blue", "rocking": "tab:orange", "axial": "tab:green", "baseplate": "tab:red"}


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
             orders: Sequence[float] = (), critical: Sequence[tuple] = (), branch_labels: bool = False):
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
            Engine orders ``k`` drawn as ``f = k rpm / 60`` (labelled ``kX``).
        critical : sequence of (speed_rpm, freq_hz, text)
            Critical speeds, drawn as red diamonds with their text.
        branch_labels : bool
            Write each branch's label at its right end (this model's branches).

        Returns
        -------
        Path

        Example
        -------
        >>> tr_red.plot("reports/campbell_full.png", other=tr_fem, fmax=1200, orders=(1,))  # doctest: +SKIP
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
        s_end = np.array([self.speeds[0], self.speeds[-1]])
        for k in orders:
            if k == 0:
                continue
            ax.plot(s_end, k * s_end / 60.0, ":", color="0.5", lw=0.8)
            ax.annotate(f"{k:g}X", (s_end[1], k * s_end[1] / 60.0), fontsize=7, color="0.4",
                        xytext=(2, 0), textcoords="offset points")
        for rpm, f, text in critical:
            ax.plot([rpm], [f], "D", color="crimson", ms=5)
            ax.annotate(text, (rpm, f), fontsize=7, color="crimson", xytext=(3, 3), textcoords="offset points")
        if branch_labels:  # one label per distinct end point: pairs at the same frequency share it
            seen = []
            for b in range(self.n_branches):
                good = np.flatnonzero(np.isfinite(self.freq[b]))
                if not len(good) or (fmax is not None and self.freq[b, good[-1]] > fmax):
                    continue
                f_end = self.freq[b, good[-1]]
                if any(abs(f_end - f) < 0.012 * (fmax or f_end) for f in seen):
                    continue
                seen.append(f_end)
                ax.annotate(self.labels[b][good[-1]], (self.speeds[good[-1]], f_end), fontsize=6,
                            xytext=(2, 0), textcoords="offset points", va="center")
        used = {p for tr in (self, other) if tr is not None for b in range(tr.n_branches) for p in tr.branch_part(b)}
        handles += [Line2D([], [], color=c, label=p) for p, c in PART_COLORS.items() if p in used]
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
        return Path(path)


@dataclass
class _Step:
    freq: np.ndarray
    obs: np.ndarray
    labels: tuple
    energy: np.ndarray


def track(speeds, solve_fn: Callable[[float], Modes], case=None, *, n_branches: int | None = None,
          grid: ObservationGrid | None = None, mac_min: float = 0.8, margin: float = 0.3, max_refine: int = 4,
          degenerate_tol: float = 1e-3, mac_lost: float = 0.3, veer_tol: float = 0.1, exchange_min: float = 0.5,
          zone_factor: float = 3.0, refine_veering: bool = True, verify_crossings: bool = True) -> Tracked:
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
        A step is ambiguous if an assigned MAC < ``mac_min`` or a rival MAC
        > assigned - ``margin``.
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
        Refine the speed and gap of each veering with extra solves.
    verify_crossings : bool
        Check each crossing with one solve at the interpolated crossing speed
        (a narrow veering skipped by a coarse step looks like a crossing); if
        the shapes there are mixed, split the step at that speed.

    Returns
    -------
    Tracked

    Example
    -------
    >>> from diskxval import load_case
    >>> from compare.models import build_model
    >>> model = build_model(load_case("paper-fit"), "full", "reduced")
    >>> tr = track(range(0, 3001, 500), model.solve, n_branches=4)
    >>> [round(v.speed_rpm, -2) for v in tr.veerings]   # axial and backward rocking veer (Fig. 4)
    [600.0]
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
    # never cut a (near-)repeated group in half: its other member would be an untracked rival
    f_sorted = d0.freq
    while 0 < nb < len(f_sorted) and relative_gap(f_sorted[nb - 1], f_sorted[nb]) < case.compare.cluster_tol:
        nb += 1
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
        flagged = []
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
        split = 0.5 * (s0 + s1) if (flagged or lost) and depth < max_refine else None
        if split is None and depth < max_refine and verify_crossings:
            split = _check_swaps(s0, s1, f0, shapes0, new_idx, d1.freq)
        if split is not None:
            refined.append(split)
            advance(s0, split, depth + 1)
            advance(split, s1, depth + 1)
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

    def _check_swaps(s0, s1, f0, shapes0, new_idx, f1_all):
        """Verify each frequency-order swap in a step with one solve at the interpolated crossing.

        Modes of one symmetry do not cross; a narrow veering skipped by a coarse
        step looks like a crossing with MAC ~1 on both sides.  At the crossing
        speed a true crossing still shows both branch shapes (MAC ~1), a veering
        shows mixed ones.  Returns the speed to split the step at, or None.
        """
        f1 = np.where(new_idx >= 0, f1_all[np.maximum(new_idx, 0)], np.nan)
        d0, d1_ = f0[:, None] - f0[None, :], f1[:, None] - f1[None, :]
        # a degenerate pair at either end is a tie, not an order: leaving it cannot be a crossing
        tie = degenerate_tol * 0.5 * np.abs(f0[:, None] + f0[None, :])
        d0 = np.where(np.abs(d0) <= tie, 0.0, d0)
        d1_ = np.where(np.abs(d1_) <= degenerate_tol * 0.5 * np.abs(f1[:, None] + f1[None, :]), 0.0, d1_)
        for b1, b2 in zip(*np.nonzero(np.triu(d0 * d1_ < 0))):
            t = d0[b1, b2] / (d0[b1, b2] - d1_[b1, b2])
            sx = float(s0 + t * (s1 - s0))
            if not s0 < sx < s1:
                continue
            key = (int(b1), int(b2), round(sx, 9))
            if key in verified:
                continue
            dx = data(sx)
            pair = shapes0[:, [b1, b2]]
            dx.obs = _rotate_degenerate(dx.obs, dx.freq, np.arange(len(dx.freq)), pair, degenerate_tol)
            Mx = mac_matrix(pair, dx.obs)
            r, c = linear_sum_assignment(1 - Mx)
            macs = Mx[r, c]
            verified[key] = float(macs.min())
            if macs.min() < mac_min:
                return sx
        return None

    verified: dict = {}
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

    crossings = find_crossings(S, freq, mac_step, shapes, labels, mac_min, verified, degenerate_tol)
    veer, appr = find_veerings(S, freq, idx, shapes, labels, veer_tol, exchange_min, zone_factor,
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
