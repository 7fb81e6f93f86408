"""The result of Campbell tracking: branches of one model across speed (:func:`diskxval.compare.tracking.track`).

A frozen container with its JSON form (``to_dict``) and its Campbell diagram (``plot``); the tracker that fills
it is :mod:`diskxval.compare.tracking`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from diskxval.modes import PARTS


__all__ = ["Tracked"]


@dataclass(frozen=True)
class Tracked:
    """Branches of one model across speed.

    Attributes
    ----------
    model, system : str
    speeds : ndarray, shape (ns,)
        Requested speeds plus those added by refinement, increasing [rpm].
    freq : ndarray, shape (nb, ns)
        Branch frequencies [Hz] as a solver reports them (>= 0); NaN once a branch is lost.
    mode_index : ndarray of int, shape (nb, ns)
        Index of the branch's mode in that speed's ``Modes`` (-1 if lost).
    mac_step : ndarray, shape (nb, ns)
        MAC with the same branch at the previous speed (1 at the first).
    labels : tuple of tuple of str
        ``labels[b][k]``: label text of branch ``b`` at speed ``k`` (``"... backward (reflected)"``
        where the branch is a backward wave past its critical speed).
    energy : ndarray, shape (nb, ns, 4)
        Kinetic-energy shares (disk, rocking, axial, baseplate).
    veerings, approaches, crossings, ambiguous : tuple
    refined_speeds : tuple of float
        Speeds added by step refinement (veering refinement solves not included).
    settings : dict
    sign : ndarray of int, shape (nb, ns)
        +1, or -1 where the branch is the conjugate of the reported mode (a backward wave past
        0 Hz): ``signed_freq = sign * freq`` is continuous through the critical speed.
    growth : ndarray, shape (nb, ns)
        ``Re(lambda)`` [1/s]: negative = decaying, positive = unstable.
    shapes : tuple of ndarray
        Observed branch shapes per speed, ``(nobs, nb)`` (conjugated where ``sign < 0``).
    grid : ObservationGrid
        The grid of ``shapes``.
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
    sign: np.ndarray = field(default=None, repr=False)
    growth: np.ndarray = field(default=None, repr=False)
    shapes: tuple = field(default=(), repr=False)
    grid: object = field(default=None, repr=False)

    @property
    def n_branches(self) -> int:
        return self.freq.shape[0]

    @property
    def signed_freq(self) -> np.ndarray:
        """Branch frequencies [Hz] with the sign of the wave: negative past a critical speed."""
        return self.freq if self.sign is None else self.sign * self.freq

    @property
    def decay_rate(self) -> np.ndarray:
        """``-Re(lambda)`` [1/s] of each branch at each speed (negative: growing)."""
        return np.zeros_like(self.freq) if self.growth is None else -self.growth

    def branch_part(self, b: int) -> list:
        """Dominant part of branch ``b`` at each speed."""
        return [PARTS[int(np.argmax(e))] if np.all(np.isfinite(e)) else "" for e in self.energy[b]]

    def to_dict(self) -> dict:
        """JSON-able: speeds, branches (frequencies, signs, growth, indices, step MACs, labels), events."""
        def fl(v):
            return [None if not math.isfinite(x) else float(x) for x in v]
        sign = self.sign if self.sign is not None else np.ones(self.freq.shape, int)
        return {"model": self.model, "system": self.system, "speeds_rpm": fl(self.speeds),
                "settings": dict(self.settings), "refined_speeds": list(self.refined_speeds),
                "branches": [{"branch": b, "label": self.labels[b][0], "frequency_hz": fl(self.freq[b]),
                              "signed_frequency_hz": fl(self.signed_freq[b]), "sign": [int(x) for x in sign[b]],
                              "growth_rate_per_s": fl(-self.decay_rate[b]),
                              "mode_index": [int(i) for i in self.mode_index[b]], "mac_step": fl(self.mac_step[b]),
                              "labels": list(self.labels[b]), "part": self.branch_part(b)}
                             for b in range(self.n_branches)],
                "veerings": [v.to_dict() for v in self.veerings],
                "approaches": [v.to_dict() for v in self.approaches],
                "crossings": [c.to_dict() for c in self.crossings],
                "ambiguous": [a.to_dict() for a in self.ambiguous]}

    def plot(self, path, other: "Tracked | None" = None, fmax: float | None = None, title: str | None = None,
             orders: Sequence[float] = (), critical: Sequence[tuple] = (), branch_labels: bool = False,
             zones: Sequence[tuple] = (), exact: Sequence[tuple] = ()):
        """Campbell diagram (this model solid, another dashed) beside the branches' decay rates.

        See :func:`compare.campbell_plot.plot_campbell` for the parameters.

        Example
        -------
        >>> tr_red.plot("reports/campbell_full.png", other=tr_fem, fmax=1200, orders=(1,))  # doctest: +SKIP
        """
        from .campbell_plot import plot_campbell
        return plot_campbell(self, path, other=other, fmax=fmax, title=title, orders=orders, critical=critical,
                             branch_labels=branch_labels, zones=zones, exact=exact)
