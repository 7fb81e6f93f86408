"""Convergence studies: a model solved on a ladder of settings, per-mode order and extrapolation.

A *ladder* is a list of ``--set``-style override lists, coarse to fine.  Each
rung is solved; modes are followed from rung to rung by their labels
``(s, n, whirl, part)`` and order of appearance, so a cos/sin pair stays a
pair.  For each followed mode the study reports the sequence, the observed
order ``p`` in ``error ~ h^p`` with ``h = DOF^(-1/d)`` (``d = 2`` for the FE
mesh ladder, ``d = 1`` for mode-count ladders), a Richardson-extrapolated value
with an error estimate (distance between the last two extrapolations, or the
last step when extrapolation is not possible) and, where an exact value
exists, the distance to it.

Example
-------
>>> from diskxval.case import load_case
>>> from diskxval.workflows.convergence import run_convergence
>>> study = run_convergence(load_case("paper"), "disk", "reduced",
...                         [["reduced.radial=%d" % s] for s in (1, 2, 4, 8)])   # doctest: +SKIP
>>> study.modes[0].order                                                       # doctest: +SKIP
"""
from __future__ import annotations

import json
import math
import textwrap
import time
from dataclasses import dataclass, field
from typing import Callable, Optional, Sequence

import numpy as np
from scipy.optimize import brentq

from diskxval.io import atomic_path, atomic_write_text
from diskxval.progress import SILENT, Progress
from .figure_agg import tight_layout

TITLE_CHARS = 58  #: a figure title's longest line: 10 pt text over the 6.4 in figure, with a margin
#: the figures' dots per inch, made and saved at: laid out where the PNG draws them (text extents and the log
#: axes' tick labels measured once, not once at 100 dpi and again at the PNG's 120)
FIGURE_DPI = 120


def observed_order(h: Sequence[float], f: Sequence[float]) -> float:
    """Observed order ``p`` from the last three values of a sequence (any refinement ratios).

    Solves ``(f1 - f2)/(f2 - f3) = (h1^p - h2^p)/(h2^p - h3^p)`` for ``p`` in ``[1e-3, 40]`` by Brent's
    method (``scipy.optimize.brentq``, to ``4 eps`` relative: what 200 bisection steps reached, in a few
    dozen evaluations).  Returns ``nan`` when the sequence is not monotone (no asymptotic range yet) or
    the ratio is not bracketed in that range.

    Example
    -------
    >>> h = [0.4, 0.2, 0.1]
    >>> round(observed_order(h, [1 + 3 * x**2 for x in h]), 10)
    2.0
    """
    h1, h2, h3 = (float(x) for x in h[-3:])
    f1, f2, f3 = (float(x) for x in f[-3:])
    d1, d2 = f1 - f2, f2 - f3
    if d2 == 0 or d1 == 0 or d1 * d2 < 0:
        return float("nan")
    target = d1 / d2

    def g(p):
        return (h1**p - h2**p) / (h2**p - h3**p) - target

    lo, hi = 1e-3, 40.0
    if g(lo) * g(hi) > 0:
        return float("nan")
    return float(brentq(g, lo, hi, xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=200))


def richardson(h: Sequence[float], f: Sequence[float], p: float) -> float:
    """Richardson extrapolation of the last two values of a ladder with order ``p``.

    The arithmetic is :func:`fem.extrapolate.richardson` (the project's one
    implementation), applied with ``ratio = h[-2] / h[-1]``.

    Parameters
    ----------
    h, f : sequence of float
        Size measures and values, coarse to fine.
    p : float
        Convergence order.

    Returns
    -------
    float

    Example
    -------
    >>> round(richardson([0.2, 0.1], [100.12, 100.03], 2.0), 9)   # f = 100 + 3 h^2
    100.0
    """
    from diskxval.fem.extrapolate import richardson as extrapolate
    return float(extrapolate(float(f[-2]), float(f[-1]), ratio=float(h[-2]) / float(h[-1]), order=p))


def fitted_order(h: Sequence[float], err: Sequence[float]) -> float:
    """Least-squares slope of ``log err`` against ``log h`` (the fitted convergence order)."""
    h, err = np.asarray(h, float), np.abs(np.asarray(err, float))
    keep = err > 0
    if keep.sum() < 2:
        return float("nan")
    return float(np.polyfit(np.log(h[keep]), np.log(err[keep]), 1)[0])


@dataclass(frozen=True)
class ModeSequence:
    """One mode followed over the ladder."""
    label: str
    key: tuple
    values: tuple            #: frequency [Hz] on each rung (nan where not found)
    order: float             #: observed order from the last three rungs
    extrapolated: float      #: Richardson value [Hz]
    error_estimate: float    #: |extrapolated - last| or |last - previous| [Hz]
    exact: Optional[float] = None

    @property
    def error_to_exact(self) -> Optional[list]:
        """Relative distance of each rung to the exact value."""
        if self.exact is None:
            return None
        return [abs(v - self.exact) / self.exact for v in self.values]

    def to_dict(self) -> dict:
        return {"label": self.label, "values_hz": list(self.values), "order": _num(self.order),
                "extrapolated_hz": _num(self.extrapolated), "error_estimate_hz": _num(self.error_estimate),
                "exact_hz": self.exact, "relative_error_to_exact": self.error_to_exact}


def _num(x):
    return None if x is None or (isinstance(x, float) and not math.isfinite(x)) else float(x)


@dataclass(frozen=True)
class Convergence:
    """Result of :func:`run_convergence`."""
    model: str
    system: str
    parameter: str
    ladder: tuple
    dofs: tuple
    seconds: tuple   #: wall-clock build + solve of each rung [s]; ``to_dict`` puts it under ``"timings"``
    dim: int
    modes: tuple = field(default=())

    @property
    def h(self) -> np.ndarray:
        """Size measure ``DOF^(-1/dim)`` of each rung."""
        return np.asarray(self.dofs, float) ** (-1.0 / self.dim)

    def to_dict(self) -> dict:
        return {"model": self.model, "system": self.system, "parameter": self.parameter,
                "ladder": [list(r) for r in self.ladder], "dofs": list(self.dofs),
                "dim": self.dim, "modes": [m.to_dict() for m in self.modes],
                # wall-clock times only here (diskxval.io.split_timings): build + solve of each rung
                "timings": {"rung_s": list(self.seconds)}}

    def save(self, path) -> None:
        atomic_write_text(path, json.dumps(self.to_dict(), indent=2))

    def table(self) -> str:
        lines = [f"{self.model} / {self.system}: convergence over {self.parameter}",
                 "rungs: " + ", ".join(f"{' '.join(r) or 'case'} ({d} DOF, {t:.2f} s)"
                                        for r, d, t in zip(self.ladder, self.dofs, self.seconds)),
                 f"{'mode':<26} {'last [Hz]':>11} {'order [-]':>9} {'extrap [Hz]':>12} {'est err [Hz]':>12} "
                 f"{'exact [Hz]':>10} {'rel err [-]':>11}"]
        for m in self.modes:
            exact = f"{m.exact:10.3f}" if m.exact else f"{'-':>10}"
            err = f"{m.error_to_exact[-1]:11.2e}" if m.exact else f"{'-':>11}"  # (last - exact) / exact
            lines.append(f"{m.label:<26} {m.values[-1]:>11.3f} {m.order:>9.2f} {m.extrapolated:>12.3f} "
                         f"{m.error_estimate:>12.2e} {exact} {err}")
        return "\n".join(lines)

    def curves(self) -> tuple:
        """What :meth:`plot` draws: one curve per label, and the modes it cannot draw.

        Returns
        -------
        drawn : list of (str, list of ndarray)
            Legend text and the relative-error arrays of the modes sharing that label (a cos/sin
            pair is one legend entry, ``"x2"``); each array has ``nan`` where the error is not
            positive (equal to the reference to round-off: nothing to put on a log axis).
        undrawn : list of str
            Labels of modes with fewer than two positive errors (converged to round-off over
            the ladder, or no reference value), named in the figure instead of the legend.
        """
        groups: dict = {}
        undrawn = []
        for m in self.modes:
            ref = m.exact if m.exact else m.extrapolated
            err = np.full(len(m.values), np.nan)
            if ref and math.isfinite(ref):
                e = np.abs(np.asarray(m.values, float) - ref) / abs(ref)
                err = np.where(e > 0, e, np.nan)
            if np.count_nonzero(np.isfinite(err)) < 2:
                undrawn.append(m.label)
                continue
            key = m.label + ("" if m.exact else " (vs extrap.)")
            groups.setdefault(key, []).append(err)
        drawn = [(k + (f" x{len(v)}" if len(v) > 1 else ""), v) for k, v in groups.items()]
        return drawn, sorted(set(undrawn))

    def title(self) -> str:
        """The figure's title; a long one on two lines, the parameter whole on the second.

        A long parameter ("fem.mesh_size h0 x (2, 1.41, 1), argyris") ran off both edges of the figure.

        Example
        -------
        >>> Convergence("fem", "disk", "fem.mesh_size h0 x (2, 1.41, 1), argyris", (), (), (), 2).title().splitlines()
        ['fem disk: convergence over', 'fem.mesh_size h0 x (2, 1.41, 1), argyris']
        """
        head = f"{self.model} {self.system}: convergence over"
        if len(head) + 1 + len(self.parameter) <= TITLE_CHARS:
            return f"{head} {self.parameter}"
        return head + "\n" + textwrap.fill(self.parameter, TITLE_CHARS)

    def figure(self, against: str = "dofs"):
        """The convergence figure (matplotlib ``Figure``) that :meth:`plot` saves.

        Log-log relative error (to exact, else to the extrapolated value) against DOFs or
        seconds.  Legend entries only for drawn lines (modes sharing a label share a colour and
        one entry); modes that cannot be drawn are named under the axes.  The x ticks are the
        rungs themselves (labelled in plain numbers, any closer than 15 % to the previous
        labelled one left unlabelled), so narrow ladders get readable, non-overlapping ticks.
        """
        from matplotlib.ticker import FixedLocator, NullFormatter
        from .figure_agg import subplots  # no pyplot: the caller's backend and figure list are untouched
        x = np.asarray(self.dofs if against == "dofs" else self.seconds, float)
        drawn, undrawn = self.curves()
        fig, ax = subplots(figsize=(6.4, 4.6), dpi=FIGURE_DPI)
        for k, (label, errs) in enumerate(drawn):
            for j, err in enumerate(errs):
                ok = np.isfinite(err)
                ax.loglog(x[ok], err[ok], "o-", ms=3, color=f"C{k % 10}", label=label if j == 0 else None)
        ax.set_xlabel("degrees of freedom" if against == "dofs" else "wall time [s]")
        ax.set_ylabel("relative frequency error")
        ax.set_title(self.title(), fontsize=10)
        ticks = []
        for v in np.sort(x[np.isfinite(x) & (x > 0)]):
            if not ticks or v / ticks[-1] > 1.15:
                ticks.append(v)
        ax.xaxis.set_major_locator(FixedLocator(ticks))
        ax.xaxis.set_minor_locator(FixedLocator([v for v in x if v not in ticks]))  # unlabelled rungs
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.set_xticklabels([f"{v:.0f}" if against == "dofs" else f"{v:.2g}" for v in ticks])
        ax.grid(True, which="both", alpha=0.3)
        if drawn:
            ax.legend(fontsize=6, ncol=2)
        if undrawn:
            fig.text(0.01, 0.01, "not drawn (error zero to round-off or no reference): " + ", ".join(undrawn),
                     fontsize=6, va="bottom", wrap=True)
        tight_layout(fig, rect=(0, 0.04 if undrawn else 0, 1, 1))
        return fig

    def plot(self, path, against: str = "dofs") -> None:
        """Save :meth:`figure` to ``path`` (PNG, written atomically)."""
        fig = self.figure(against)  # a pyplot-free figure: freed with its last reference, nothing to close
        with atomic_path(path) as tmp:
            fig.savefig(tmp, dpi=FIGURE_DPI)

    def write_figures(self, folder, stem: str, timings: bool = False) -> list:
        """``<stem>_dofs.png`` and, only with ``timings``, ``<stem>_seconds.png`` in ``folder``.

        The error against wall time is opt-in: its x axis is a measurement, so that PNG differs from run
        to run while every other output of the same inputs is byte-identical.

        Parameters
        ----------
        folder : str or Path
        stem : str
        timings : bool
            Also the figure against seconds (``diskxval converge --timings``).

        Returns
        -------
        list of Path

        Example
        -------
        >>> [p.name for p in study.write_figures("out", "disk_reduced_0")]   # doctest: +SKIP
        ['disk_reduced_0_dofs.png']
        """
        from pathlib import Path
        out = []
        for against in ("dofs", "seconds") if timings else ("dofs",):
            out.append(Path(folder) / f"{stem}_{against}.png")
            self.plot(out[-1], against=against)
        return out


def mode_keys(modes) -> list:
    """Label keys with an occurrence counter, so the k-th ``(0,2) disk`` on one rung meets the k-th on the next."""
    seen: dict = {}
    keys = []
    for lab in modes.labels:
        base = (lab.s, lab.n, lab.whirl, lab.part, lab.plate_mn if lab.part == "baseplate" else None)
        seen[base] = seen.get(base, 0) + 1
        keys.append(base + (seen[base],))
    return keys


def run_convergence(case, system: str, model: str, ladder: Sequence[Sequence[str]], n_track: int = 10,
                    speed_rpm: float = 0.0, dim: Optional[int] = None, parameter: str = "",
                    exact: Optional[Callable] = None, progress: Progress = SILENT, build=None) -> Convergence:
    """Solve ``model`` for ``system`` on each rung of ``ladder`` and follow the lowest modes.

    Parameters
    ----------
    case : Case
        Base case; each rung's overrides are applied to it.
    system, model : str
        As for :func:`compare.models.build_model`.
    ladder : sequence of sequence of str
        Overrides per rung, coarse to fine.
    n_track : int
        How many of the finest rung's lowest modes to follow.
    dim : int, optional
        ``h = DOF^(-1/dim)``; default 2 for ``fem`` and 1 for ``reduced``.
    exact : callable, optional
        ``exact(label) -> Hz or None`` for the distance to an exact value.
    build : callable, optional
        ``build(case, system, model)``; default :func:`compare.models.build_model`.

    Returns
    -------
    Convergence
    """
    if build is None:
        from diskxval.compare.models import build_model as build
    dim = dim or (2 if model == "fem" else 1)
    results, dofs, secs = [], [], []
    for i, rung in enumerate(ladder):
        c = case.with_overrides(list(rung))
        t0 = time.perf_counter()
        m = build(c, system, model)
        modes = m.solve(speed_rpm)
        secs.append(time.perf_counter() - t0)
        dofs.append(int(m.ndof))
        results.append(modes)
        progress.say(f"convergence {model} {system} rung {i + 1}/{len(ladder)}: {dofs[-1]} DOF, {secs[-1]:.2f} s")
    finest = results[-1]
    keys_per_rung = [dict(zip(mode_keys(r), r.frequency_hz)) for r in results]
    h = np.asarray(dofs, float) ** (-1.0 / dim)
    seqs = []
    for key, lab in list(zip(mode_keys(finest), finest.labels))[:n_track]:
        vals = [kp.get(key, float("nan")) for kp in keys_per_rung]
        good = [j for j, v in enumerate(vals) if math.isfinite(v)]
        hv, fv = h[good], np.asarray(vals)[good]
        p = observed_order(hv, fv) if len(good) >= 3 else float("nan")
        if math.isfinite(p):
            ext = richardson(hv, fv, p)
            prev = richardson(hv[:-1], fv[:-1], p) if len(good) >= 4 else fv[-2]
            est = max(abs(ext - fv[-1]), abs(ext - prev) if len(good) >= 4 else 0.0)
        else:
            ext = fv[-1]
            est = abs(fv[-1] - fv[-2]) if len(good) >= 2 else float("nan")
        ex = exact(lab) if exact else None
        seqs.append(ModeSequence(lab.text, key, tuple(float(v) for v in vals), p, float(ext), float(est), ex))
    name = parameter or ", ".join(sorted({o.split("=")[0] for r in ladder for o in r}))
    return Convergence(model, system, name, tuple(tuple(r) for r in ladder), tuple(dofs), tuple(secs), dim,
                       tuple(seqs))


def default_ladders(case, system: str, model: str) -> list:
    """The standard ladders ``[(parameter, ladder), ...]`` for a system and model.

    Reduced: radial functions per n (systems with a disk) and plate modes (systems with a plate).
    FE: the mesh ladder h0 x (2, 1.41, 1, 0.71) for each element type.
    """
    out = []
    if model == "reduced":
        if system in ("disk", "rotor", "full"):
            out.append(("reduced.radial", [[f"reduced.radial={s}"] for s in (1, 2, 3, 4, 6, 8, 10)]))
        if system in ("base", "full"):
            # both plate bases (issue 14): Legendre + static foot shapes converges fast, beam products slowly
            out.append(("reduced.plate_modes (legendre)", [["reduced.plate_basis=legendre", f"reduced.plate_modes={p}"]
                                                           for p in (8, 12, 16, 24, 32, 48, 64, 96)]))
            out.append(("reduced.plate_modes (beam)", [["reduced.plate_basis=beam", f"reduced.plate_modes={p}"]
                                                       for p in (8, 16, 32, 64, 128, 256)]))
    elif model == "fem":
        h0 = case.fem.mesh_size
        for element in ("morley", "argyris"):
            out.append((f"fem.mesh_size ({element})",
                        [[f"fem.element={element}", f"fem.mesh_size={h0 * f!r}"] for f in (2.0, 1.41, 1.0, 0.71)]))
    return out
