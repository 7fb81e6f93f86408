"""Library entry point: compare two ``Modes`` of the same system and speed.

Example
-------
>>> from diskxval import load_case
>>> from diskxval.compare.models import build_model
>>> from diskxval.compare.run import compare_modes
>>> case = load_case("paper-fit")
>>> a = build_model(case, "disk", "reduced").solve(0.0)
>>> b = build_model(case.with_overrides(["disk.E=2.6e9"]), "disk", "reduced").solve(0.0)
>>> cmp = compare_modes(a, b, case)
>>> len(cmp.pairs) == len(a), len(cmp.unpaired), round(min(p.mac for p in cmp.pairs), 6)
(True, 0, 1.0)
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Mapping

import numpy as np

from diskxval.case import Case
from diskxval.modes import Modes

from .mac import automac
from .observe import ObservationGrid, make_grid
from .pairing import Pair, pair_observed
from .tables import build_rows, render

__all__ = ["compare_modes", "Comparison", "Pair"]


@dataclass(frozen=True)
class Comparison:
    """Result of :func:`compare_modes`.

    Attributes
    ----------
    modes_a, modes_b : Modes
        The compared mode sets (``a`` = reduced, ``b`` = FE by convention).
    pairs : tuple of Pair
        Paired modes, by increasing ``a`` frequency.
    unpaired : tuple of dict
        ``{"side", "model", "index", "label", "frequency_hz", "cluster", "reason", "best_mac", "best_index",
        "out_of_band"}``; ``out_of_band`` marks modes above the other model's highest computed
        mode (they cannot be judged; tables list them in one footer line).
    clusters_a, clusters_b : tuple of tuple of int
        Repeated-frequency clusters of each side.
    mac : ndarray, shape (na, nb)
        Raw Hermitian MAC matrix (unrotated).
    automac_a, automac_b : ndarray
        Each side's AutoMAC on the observation grid (off-diagonal values near 1
        mean the grid cannot tell two modes apart).
    settings : dict
        ``mac_floor``, ``freq_tol``, ``cluster_tol`` and the grid description.
    grid : ObservationGrid
    """
    modes_a: Modes = field(repr=False)
    modes_b: Modes = field(repr=False)
    pairs: tuple
    unpaired: tuple
    clusters_a: tuple
    clusters_b: tuple
    mac: np.ndarray = field(repr=False)
    automac_a: np.ndarray = field(repr=False)
    automac_b: np.ndarray = field(repr=False)
    settings: Mapping = field(default_factory=dict)
    grid: ObservationGrid | None = field(default=None, repr=False)

    @property
    def summary(self) -> dict:
        """Counts and worst values: ``n_pairs``, ``n_unpaired_a/b`` (in band), ``n_out_of_band_a/b``,
        ``max_abs_error_pct``, ``min_mac``, and the largest off-diagonal AutoMAC of each side among
        the modes both models computed (a grid check)."""
        errs = [abs(p.error_pct) for p in self.pairs if math.isfinite(p.error_pct)]

        fa, fb = self.modes_a.frequency_hz, self.modes_b.frequency_hz
        top = min(fa.max(initial=0.0), fb.max(initial=0.0))

        def off(am, f):  # largest off-diagonal AutoMAC in band: near 1 means the grid cannot tell modes apart
            k = np.flatnonzero(f <= top)
            sub = am[np.ix_(k, k)]
            return float((sub - np.diag(np.diag(sub))).max(initial=0.0)) if sub.size else None
        return {"n_pairs": len(self.pairs),
                "n_unpaired_a": sum(u["side"] == "a" and not u["out_of_band"] for u in self.unpaired),
                "n_unpaired_b": sum(u["side"] == "b" and not u["out_of_band"] for u in self.unpaired),
                "n_out_of_band_a": sum(u["side"] == "a" and u["out_of_band"] for u in self.unpaired),
                "n_out_of_band_b": sum(u["side"] == "b" and u["out_of_band"] for u in self.unpaired),
                "max_abs_error_pct": max(errs) if errs else None,
                "min_mac": min((p.mac for p in self.pairs), default=None),
                "automac_offdiag_max_a": off(self.automac_a, fa), "automac_offdiag_max_b": off(self.automac_b, fb)}

    def aligned_b(self, pair: Pair) -> Modes:
        """The ``b`` side of a pair as a one-mode ``Modes``, rotated inside its cluster onto the ``a`` mode.

        Inside a repeated cluster (a cos/sin pair) the FE basis is arbitrary; the least-squares
        combination of the cluster's ``b`` modes that best matches ``a``'s observed shape is what the pair's
        MAC was computed for, and what a side-by-side picture should show.

        Parameters
        ----------
        pair : Pair
            One of ``self.pairs``.

        Returns
        -------
        Modes
            One mode: the combination, scaled like its members (``v^H M v = 1`` when they are
            M-orthonormal), with ``pair.b_index``'s frequency and label.
        """
        b = self.modes_b
        members = list(self.clusters_b[pair.cluster_b]) if pair.rotated == "b" else [pair.b_index]
        j = pair.b_index
        if len(members) > 1:
            obs_a = self.grid.observe(self.modes_a.select([pair.a_index]))[:, 0]
            obs_b = self.grid.observe(b.select(members))
            t = np.linalg.lstsq(obs_b, obs_a, rcond=None)[0]
            t = t / np.linalg.norm(t)
            vec = b.vectors[:, members] @ t
        else:
            vec = b.vectors[:, j]
        info = dict(b.info, mode_numbers={0: j}, combined_from=members)
        return Modes(b.model, b.system, b.speed_rpm, b.eigenvalues[[j]], vec[:, None], b.observer,
                     b.energy[[j]], (b.labels[j],), b.case, b.frame, info)

    def rows(self, exact: Callable | Mapping | None = None, reference: bool = True) -> list:
        """Table rows (see :func:`compare.tables.build_rows`)."""
        return build_rows(self, exact=exact, reference=reference)

    def table(self, fmt: str = "text", exact: Callable | Mapping | None = None, reference: bool = True,
              title: str | None = None) -> str:
        """The frequency table as ``"text"``, ``"md"``, ``"tex"``, ``"csv"`` or ``"json"``.

        Parameters
        ----------
        fmt : str
        exact : callable or mapping, optional
            Exact frequencies, see :func:`compare.tables.build_rows`.
        reference : bool
            Include the paper's values of the same system (0 rpm only).
        title : str, optional
            Defaults to models, system and speed.

        Returns
        -------
        str
        """
        a, b = self.modes_a, self.modes_b
        if title is None:
            title = f"{a.model} vs {b.model}: system {a.system}, {a.speed_rpm:g} rpm"
        return render(self.rows(exact, reference), fmt, a.model, b.model, title)

    def to_dict(self, exact: Callable | Mapping | None = None) -> dict:
        """JSON-able result: pairs with both modes' ``mode_dict``, unpaired, clusters, settings, table rows."""
        a, b = self.modes_a, self.modes_b
        pairs = []
        for p in self.pairs:
            d = {"a": a.mode_dict(p.a_index), "b": b.mode_dict(p.b_index)}
            d.update(p.to_dict())
            pairs.append(d)
        return {"model_a": a.model, "model_b": b.model, "system": a.system, "speed_rpm": float(a.speed_rpm),
                "settings": dict(self.settings), "sizes": {"a": model_sizes(a), "b": model_sizes(b)},
                "summary": self.summary, "pairs": pairs,
                "unpaired": [dict(u) for u in self.unpaired],
                "clusters_a": [list(c) for c in self.clusters_a], "clusters_b": [list(c) for c in self.clusters_b],
                "table": self.rows(exact)}


def model_sizes(modes: Modes) -> dict:
    """The sizes a model solved with (``Modes.info``): ``ndof``, ``settings`` and, for automatic sizes, why
    (the reduced model's ``sizing``, the FE's ``n_modes``)."""
    return {k: modes.info[k] for k in ("ndof", "settings", "sizing", "n_modes") if k in modes.info}


def compare_modes(modes_a: Modes, modes_b: Modes, case: Case | None = None, *, mac_floor: float | None = None,
                  freq_tol: float | None = None, cluster_tol: float | None = None,
                  grid: ObservationGrid | None = None) -> Comparison:
    """Pair the modes of two models of the same system at the same speed.

    Parameters
    ----------
    modes_a, modes_b : Modes
        ``a`` = reduced, ``b`` = FE (the convention of the tables; the
        algorithm is symmetric except that, in equal-size clusters, ``b``'s
        basis is rotated onto ``a``'s).
    case : Case, optional
        Weights, tolerances (``case.compare``) and reference rows; defaults to
        ``modes_a.case``.
    mac_floor, freq_tol, cluster_tol : float, optional
        Override ``case.compare``.
    grid : ObservationGrid, optional
        Observation points; default :func:`compare.observe.make_grid`.

    Returns
    -------
    Comparison

    Raises
    ------
    ValueError
        Different systems, speeds or frames.

    Example
    -------
    >>> from diskxval import load_case
    >>> from diskxval.compare.models import build_model
    >>> case = load_case("paper-fit")
    >>> stiffer = case.with_overrides([f"disk.E={case.disk.E * 1.02**2!r}"])   # f ~ sqrt(E): +2 %
    >>> a = build_model(case, "disk", "reduced").solve(0.0)
    >>> cmp = compare_modes(a, build_model(stiffer, "disk", "reduced").solve(0.0), case)
    >>> round(cmp.pairs[0].error_pct, 6), cmp.summary["n_unpaired_a"]  # (a - b)/b = 1/1.02 - 1
    (-1.960784, 0)
    """
    case = case if case is not None else modes_a.case
    if case is None:
        raise ValueError("compare_modes needs a case (none given and modes_a.case is None)")
    if modes_a.system != modes_b.system:
        raise ValueError(f"systems differ: {modes_a.system!r} vs {modes_b.system!r}")
    if abs(modes_a.speed_rpm - modes_b.speed_rpm) > 1e-9 * max(1.0, abs(modes_a.speed_rpm)):
        raise ValueError(f"speeds differ: {modes_a.speed_rpm:g} vs {modes_b.speed_rpm:g} rpm")
    if modes_a.frame != modes_b.frame:
        raise ValueError(f"frames differ: {modes_a.frame!r} vs {modes_b.frame!r}")
    cs = case.compare
    mac_floor = cs.mac_floor if mac_floor is None else mac_floor
    freq_tol = cs.freq_tol if freq_tol is None else freq_tol
    cluster_tol = cs.cluster_tol if cluster_tol is None else cluster_tol
    grid = grid if grid is not None else make_grid(case, modes_a.system)
    obs_a, obs_b = grid.observe(modes_a), grid.observe(modes_b)
    res = pair_observed(obs_a, modes_a.frequency_hz, obs_b, modes_b.frequency_hz, mac_floor=mac_floor,
                        freq_tol=freq_tol, cluster_tol=cluster_tol, names=(modes_a.model, modes_b.model))
    unpaired = []
    top = {"a": float(np.max(modes_a.frequency_hz, initial=0.0)), "b": float(np.max(modes_b.frequency_hz, initial=0.0))}
    for u in res.unpaired:
        m, other = (modes_a, modes_b) if u["side"] == "a" else (modes_b, modes_a)
        o = "b" if u["side"] == "a" else "a"
        d = dict(u, model=m.model, label=m.labels[u["index"]].text, out_of_band=False)
        # a mode above everything the other model computed cannot be judged: say so, apart from real misses
        if u["frequency_hz"] > top[o]:
            d.update(out_of_band=True, reason=f"out of band: above {other.model}'s highest computed mode "
                                              f"({top[o]:.1f} Hz)")
        elif u["frequency_hz"] * (1 + freq_tol) > top[o]:
            d["reason"] += f" (near {other.model}'s band edge {top[o]:.1f} Hz: its partner may not be computed)"
        unpaired.append(d)
    settings = {"mac_floor": mac_floor, "freq_tol": freq_tol, "cluster_tol": cluster_tol, "grid": grid.to_dict()}
    return Comparison(modes_a, modes_b, res.pairs, tuple(unpaired), res.clusters_a, res.clusters_b, res.mac,
                      automac(obs_a), automac(obs_b), settings, grid)
