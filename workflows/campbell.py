"""Campbell diagrams: sweep one or both models over speed, track branches, find critical speeds.

``run_campbell`` returns a :class:`Campbell` result (``.to_dict()``,
``.save()``, ``.summary()``).  Branches come from :func:`compare.tracking.track`
(MAC and frequency continuity between neighbouring speeds, signed frequencies
through 0 Hz, crossings vs veerings).  Excitation lines ``f = k Omega / 2 pi``
are drawn for reference; a *critical speed* is where a branch can actually be
driven by one (frequencies in the space-fixed frame), found by root-finding with
extra model solves (:mod:`compare.critical`):

* order 0 — a stationary load (a head or slider) drives an n-diameter
  backward wave when its space-fixed frequency falls to zero, i.e. where the
  rotating-frame frequency equals ``n Omega``;
* order 1 — spin-synchronous excitation (mass or moment unbalance) drives the
  forward whirl of one-diameter (rocking) branches where they meet ``1X``.

Each model's critical speeds are reported with (n, s, label, speed) and paired
between the models with their difference; eigenvalues with a positive real part
are reported as instability zones (mode, speed range, growth rate); on system
``disk`` the exact spinning annulus (:mod:`diskxval.exact`) adds its critical
speeds and curves.  A critical speed in range of a nodal diameter the reduced basis lacks
(``n > reduced.diameters``) is listed in ``critical_outside_basis`` with the exact clamped-annulus
estimate (:func:`compare.critical.critical_outside_basis`), never left out silently.
"""
from __future__ import annotations

import csv
import dataclasses
import io
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional, Sequence

import numpy as np

from diskxval.case import Case, CaseError
from diskxval.io import atomic_write_text
from diskxval.progress import SILENT, Progress
from diskxval.solve_pool import ordered_map

from diskxval.compare.critical import (CriticalSpeed, InstabilityZone, critical_outside_basis, find_critical_speeds,
                                       find_instabilities, pair_critical_speeds, parse_ns)
from diskxval.compare.run import model_sizes
from diskxval.compare.models import build_model
from diskxval.compare.tracking import track

from .notebook import ResultMixin, fmt, mark, page, png_figure, png_img, table

__all__ = ["Campbell", "CriticalSpeed", "InstabilityZone", "run_campbell", "exact_disk_reference"]

#: below this fraction of the frequency window, branch differences are judged against it, not against |f|
#: (a backward wave passes through 0 Hz: a relative difference there means nothing)
REL_FLOOR = 0.05


@dataclass(frozen=True)
class Campbell(ResultMixin):
    """Tracked branches of one or two models over one speed range (``to_json``: ``campbell --json``)."""
    case_name: str
    system: str
    tracked: tuple            #: one Tracked per model
    orders: tuple
    critical: tuple = ()
    fmax: Optional[float] = None
    info: dict = field(default_factory=dict)
    end: tuple = field(default=(), repr=False)   #: each model's Modes at the last speed
    instabilities: tuple = ()                    #: InstabilityZone of every model
    exact: Optional[dict] = None                 #: system disk: exact critical speeds and curves
    #: critical speeds in range of nodal diameters a model's basis lacks (exact clamped-annulus estimates)
    critical_outside_basis: tuple = ()
    #: the check's tolerance on branch agreement [%] the notebook view marks (validate's campbell_error_pct);
    #: not a result: kept out of the JSON and of equality
    tolerance_pct: Optional[float] = field(default=None, repr=False, compare=False)

    def merged(self, other: "Campbell") -> "Campbell":
        """One result of two sweeps of the same case and system (e.g. reduced here, FE at fewer speeds).

        Keeps everything both carry: branches, critical speeds, instability zones, end modes and the
        exact reference, so nothing a single-model result reports is lost by combining.
        """
        if (other.case_name, other.system) != (self.case_name, self.system):
            raise ValueError(f"cannot merge {other.case_name}/{other.system} into {self.case_name}/{self.system}")
        return dataclasses.replace(self, tracked=self.tracked + other.tracked, critical=self.critical + other.critical,
                                   end=self.end + other.end, instabilities=self.instabilities + other.instabilities,
                                   exact=self.exact or other.exact,
                                   critical_outside_basis=self.critical_outside_basis + other.critical_outside_basis)

    def critical_of(self, model: str) -> list:
        """Critical speeds of one model."""
        return [c for c in self.critical if c.model == model]

    def critical_pairs(self) -> list:
        """The two models' critical speeds paired by (order, n, s) with their difference (both models only)."""
        if len(self.tracked) < 2:
            return []
        return pair_critical_speeds(self.critical_of(self.tracked[0].model), self.critical_of(self.tracked[1].model))

    def exact_errors(self) -> list:
        """Each model's critical speeds against the exact annulus (system disk), relative error."""
        if not self.exact:
            return []
        ref = {(c["order"], c["n"], c["s"]): c["speed_rpm"] for c in self.exact["critical_speeds"]}
        return [{"model": c.model, "n": c.n, "s": c.s, "order": c.order, "speed_rpm": c.speed_rpm,
                 "exact_rpm": ref[(c.order, c.n, c.s)], "error_rel": c.speed_rpm / ref[(c.order, c.n, c.s)] - 1}
                for c in self.critical if (c.order, c.n, c.s) in ref]

    def branch_pairs(self) -> list:
        """``(branch of model 0, branch of model 1)`` paired by MAC at the last speed (both models only).

        The last speed, not the first: at rest cos/sin pairs are degenerate and which member of a pair
        becomes the forward wave is arbitrary; at speed they are distinct travelling waves.
        """
        return [(a, b) for a, b, _ in self.branch_pair_macs()]

    def branch_pair_macs(self) -> list:
        """``(branch of model 0, branch of model 1, MAC)`` of :meth:`branch_pairs`: the pairing MAC at the last
        speed (what a hover or a table of the branch pairs shows, not the tracking MAC between speeds)."""
        if len(self.tracked) < 2 or len(self.end) < 2:
            return []
        from diskxval.compare.run import compare_modes
        ta, tb = self.tracked
        cmp = compare_modes(self.end[0], self.end[1])
        a_of = {int(i): b for b, i in enumerate(ta.mode_index[:, -1]) if i >= 0}
        b_of = {int(i): b for b, i in enumerate(tb.mode_index[:, -1]) if i >= 0}
        return [(a_of[p.a_index], b_of[p.b_index], float(p.mac)) for p in cmp.pairs
                if p.a_index in a_of and p.b_index in b_of]

    def branch_errors_pct(self) -> list:
        """Per paired branch: largest frequency difference [%] over the second model's speeds.

        Signed frequencies are compared (a reflected backward wave stays on its branch) and the
        difference is taken relative to ``max(|f|, REL_FLOOR * window)``: near 0 Hz a relative
        difference has no meaning (it was reported as "inf %").
        """
        if len(self.tracked) < 2:
            return []
        ta, tb = self.tracked
        scale = REL_FLOOR * float(ta.settings.get("f_scale_hz", np.nanmax(np.abs(ta.freq))))
        out = []
        for a, b, mac in self.branch_pair_macs():
            fa = np.interp(tb.speeds, ta.speeds, ta.signed_freq[a])
            rel = np.abs(tb.signed_freq[b] - fa) / np.maximum(np.abs(fa), scale)
            out.append({"branches": [a, b], "label": ta.labels[a][0], "mac": mac,
                        "max_error_pct": float(np.nanmax(rel) * 100) if np.any(np.isfinite(rel)) else None})
        return out

    def to_dict(self) -> dict:
        return {"case": self.case_name, "system": self.system, "orders": list(self.orders), "fmax_hz": self.fmax,
                "critical_speeds": [c.to_dict() for c in self.critical],
                "critical_speed_pairs": self.critical_pairs(),
                "critical_outside_basis": [dict(c) for c in self.critical_outside_basis],
                "instabilities": [z.to_dict() for z in self.instabilities],
                "exact": self.exact, "exact_errors": self.exact_errors(),
                "models": [t.to_dict() for t in self.tracked], "branch_agreement": self.branch_errors_pct(),
                "sizes": {m.model: model_sizes(m) for m in self.end},
                "info": self.info}

    def csv(self) -> str:
        """Long format: model, branch, speed, frequency, label, dominant part."""
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(["model", "branch", "label_at_start", "speed_rpm", "frequency_hz", "label", "part"])
        for tr in self.tracked:
            for b in range(tr.n_branches):
                parts = tr.branch_part(b)
                for k, rpm in enumerate(tr.speeds):
                    f = tr.freq[b, k]
                    if math.isfinite(f):
                        w.writerow([tr.model, b, tr.labels[b][0], f"{rpm:.6g}", f"{f:.6f}", tr.labels[b][k], parts[k]])
        return buf.getvalue()

    def plot(self, path=None):
        """The Campbell diagram: branches (first model solid, second dashed) beside decay rates; orders, events,
        critical speeds, instability zones and (system disk) the exact curves.

        Parameters
        ----------
        path : str or Path, optional
            Write the PNG there (atomically) and return the path; without it, return a matplotlib Figure.
        """
        if path is None:   # the drawing writes a file (compare.campbell_plot): the figure shows that picture
            return png_figure(self.png())
        other = self.tracked[1] if len(self.tracked) > 1 else None
        crit = [(c.speed_rpm, c.frequency_hz, f"{c.model[0]} ({c.s},{c.n}) {c.order}X {c.speed_rpm:.0f}")
                for c in self.critical]
        zones = [(z.speed_from, z.speed_to, f"{z.model} {z.label} unstable") for z in self.instabilities]
        exact = [(np.array(e["speeds_rpm"]), np.abs(np.array(e["frequency_hz"])), e["label"])
                 for e in (self.exact or {}).get("curves", [])]
        return self.tracked[0].plot(path, other=other, fmax=self.fmax, orders=self.orders,
                                    title=f"Campbell diagram: {self.case_name}, system {self.system}",
                                    critical=crit, branch_labels=True, zones=zones, exact=exact)

    def png(self) -> bytes:
        """The diagram's PNG bytes (what :meth:`save` writes)."""
        import tempfile
        with tempfile.TemporaryDirectory(prefix="diskxval-campbell-") as tmp:
            return Path(self.plot(Path(tmp) / "campbell.png")).read_bytes()

    def to_xarray(self):
        """The branches as an ``xarray.Dataset``: per model ``frequency_hz_<model>`` (signed: a backward wave past
        its critical speed is negative) and ``growth_per_s_<model>`` over (``branch_<model>``, ``speed_rpm_<model>``),
        each branch's label at the first speed as a coordinate."""
        import xarray as xr
        data = {}
        for tr in self.tracked:
            b, s = f"branch_{tr.model}", f"speed_rpm_{tr.model}"
            coords = {b: np.arange(tr.n_branches), s: np.asarray(tr.speeds, float),
                      f"label_{tr.model}": (b, [lab[0] for lab in tr.labels])}
            data[f"frequency_hz_{tr.model}"] = xr.DataArray(tr.signed_freq, dims=(b, s), coords=coords)
            data[f"growth_per_s_{tr.model}"] = xr.DataArray(-tr.decay_rate, dims=(b, s), coords=coords)
        return xr.Dataset(data, attrs={"case": self.case_name, "system": self.system})

    def html(self) -> str:
        """The notebook view: the diagram (inline PNG), the critical speeds, the branch agreement."""
        rows = [[c.model, f"({c.s},{c.n})", c.label, f"{c.order}X", fmt(c.speed_rpm, ".1f"),
                 fmt(c.frequency_hz, ".1f")] for c in self.critical]
        parts = [png_img(self.png(), "Campbell diagram"),
                 table(["model", "(s,n)", "label", "order", "speed [rpm]", "frequency [Hz]"], rows,
                       caption="critical speeds" if rows else "no critical speed in range", text_columns=(0, 2))]
        for tr in self.tracked:   # the branches: where each starts and ends
            parts.append(table(["branch", "label", f"{tr.speeds[0]:g} rpm [Hz]", f"{tr.speeds[-1]:g} rpm [Hz]"],
                               [[b, tr.labels[b][0], fmt(tr.signed_freq[b, 0], ".1f"), fmt(tr.signed_freq[b, -1], ".1f")]
                                for b in range(tr.n_branches)], caption=f"{tr.model}: {tr.n_branches} branches",
                               text_columns=(1,)))
        agreement = self.branch_errors_pct()
        if agreement:
            tol = self.tolerance_pct
            parts.append(table(["branch", "largest difference [%]"],
                               [[e["label"], fmt(e["max_error_pct"], ".3f")] for e in agreement],
                               [["", mark(e["max_error_pct"], tol)] for e in agreement],
                               caption=f"{self.tracked[1].model} vs {self.tracked[0].model}, paired by MAC"
                                       + (f" (green: <= {tol:g} %)" if tol is not None else "")))
        return page(f"Campbell: {self.case_name}, system {self.system}", *parts)

    def save(self, folder, stem: str = "campbell") -> list:
        """Write ``<stem>.csv``, ``<stem>.png`` and ``<stem>.json`` into ``folder`` (each atomically)."""
        folder = Path(folder)
        paths = [atomic_write_text(folder / f"{stem}.csv", self.csv()), self.plot(folder / f"{stem}.png"),
                 atomic_write_text(folder / f"{stem}.json", json.dumps(self.to_dict(), indent=2))]
        return [Path(p) for p in paths]

    def summary(self) -> str:
        lines = []
        for tr in self.tracked:
            lines.append(f"{tr.model}: {tr.n_branches} branches over {tr.speeds[0]:g}-{tr.speeds[-1]:g} rpm "
                         f"({len(tr.speeds)} speeds), {len(tr.veerings)} veerings, {len(tr.crossings)} crossings, "
                         f"{len(tr.ambiguous)} ambiguous intervals")
            for v in tr.veerings:
                lines.append(f"  veering {v.labels_before} near {v.speed_rpm:.0f} rpm: min gap {v.gap_hz:.2f} Hz at "
                             f"{v.freq_hz:.1f} Hz, exchange {v.exchange:.2f}, mixing {v.mixing:.2f}")
            for v in tr.approaches:  # close approaches that are not veerings, with the criterion they miss
                lines.append(f"  approach (not a veering) {v.labels_before} near {v.speed_rpm:.0f} rpm: min gap "
                             f"{v.gap_hz:.2f} Hz at {v.freq_hz:.1f} Hz: {v.reason}")
        agreement = [e for e in self.branch_errors_pct() if e["max_error_pct"] is not None]
        if agreement:
            worst = max(agreement, key=lambda e: e["max_error_pct"])
            lines.append(f"{self.tracked[1].model} vs {self.tracked[0].model}: {len(agreement)} branches paired by MAC at "
                         f"{self.tracked[0].speeds[-1]:g} rpm; largest difference {worst['max_error_pct']:.3f} % "
                         f"({worst['label']})")
        if self.critical:
            lines.append("critical speeds (root-found):")
            lines += [f"  {c.model} (s,n) = ({c.s},{c.n}) {c.label} meets {c.order}X at {c.speed_rpm:.2f} rpm"
                      + (f" ({c.frequency_hz:.1f} Hz)" if c.order else "") for c in self.critical]
        elif self.critical_outside_basis:
            lines.append("no critical speed computed in range")
        else:
            lines.append("no critical speed in range (no backward wave reaches 0 Hz, no forward rocking whirl meets 1X)")
        pairs = self.critical_pairs()
        for p in pairs:
            if p["speed_a"] is not None and p["speed_b"] is not None:
                lines.append(f"  ({p['s']},{p['n']}) {p['order']}X: {self.tracked[1].model} - {self.tracked[0].model} = "
                             f"{p['diff_rpm']:+.2f} rpm ({100 * p['diff_rel']:+.4f} %)")
            else:
                lines.append(f"  ({p['s']},{p['n']}) {p['order']}X: only in "
                             f"{self.tracked[0].model if p['speed_a'] is not None else self.tracked[1].model}")
        for e in self.exact_errors():
            lines.append(f"  exact ({e['s']},{e['n']}) {e['exact_rpm']:.2f} rpm: {e['model']} {e['speed_rpm']:.2f} rpm "
                         f"({e['error_rel']:+.2e})")
        if self.critical_outside_basis:
            lines.append("critical speeds outside the basis (not computed):")
            lines += [f"  {c['model']} (s,n) = ({c['s']},{c['n']}): {c['reason']}" for c in self.critical_outside_basis]
        if self.instabilities:
            lines.append("instability zones (Re lambda > 0):")
            lines += [f"  {z.model} {z.label}: {z.speed_from:.0f}-{z.speed_to:.0f} rpm"
                      f"{' (reaches the sweep end)' if z.partial else ''}, largest growth rate "
                      f"{z.max_growth_per_s:.4g} 1/s at {z.at_rpm:.0f} rpm ({z.frequency_hz:.1f} Hz)"
                      for z in self.instabilities]
        else:
            lines.append("no instability: every tracked eigenvalue has Re(lambda) <= 0")
        return "\n".join(lines)


def exact_disk_reference(case: Case, speeds_rpm, modes_ns, orders=(0,)) -> dict:
    """Exact spinning clamped-free annulus for system ``disk``: critical speeds in range and curves.

    Parameters
    ----------
    case : Case
    speeds_rpm : array_like
        Sweep speeds; curves are drawn at up to 41 of them.
    modes_ns : iterable of (n, s)
        The (n, s) families tracked.

    Returns
    -------
    dict
        ``{"critical_speeds": [{"order": 0, "n", "s", "speed_rpm"}], "curves": [{"label", "speeds_rpm",
        "frequency_hz"}]}`` (frequencies signed: a backward wave is negative past its critical speed).
    """
    from diskxval.exact import annulus_critical_speed, spinning_annulus_frequency
    lo, hi = float(speeds_rpm[0]), float(speeds_rpm[-1])
    crit, curves = [], []
    grid = np.linspace(lo, hi, min(41, len(speeds_rpm)))
    for n, s in sorted(set(modes_ns)):
        if n >= 2 and 0 in orders:
            c = annulus_critical_speed(case.disk, n, s, max_rpm=2 * hi + 1.0)
            if c is not None and lo <= c <= hi:
                crit.append({"order": 0, "n": n, "s": s, "speed_rpm": float(c)})
        frames = ("forward", "backward") if n > 0 else ("forward",)
        for fr in frames:
            f = [spinning_annulus_frequency(case.disk, n, s, float(x), fr) for x in grid]
            curves.append({"label": f"exact ({s},{n}) {fr if n else ''}".strip(), "speeds_rpm": grid.tolist(),
                           "frequency_hz": [float(v) for v in f]})
    return {"critical_speeds": crit, "curves": curves, "method": "Rayleigh-Ritz, checked by shooting (diskxval.exact)"}


def default_fmax(first) -> float:
    """A Campbell diagram's default window [Hz]: 1.3 x the 10th frequency of ``first`` (the modes at the first
    speed; the last one when there are fewer)."""
    return 1.3 * float(first.frequency_hz[min(9, len(first) - 1)])


def run_campbell(case: Case, system: str, model: str, speeds_rpm, orders: Sequence[int] | None = None,
                 n_branches: int | None = None, fmax: float | None = None,
                 progress: Progress = SILENT, refine_events: bool = True) -> Campbell:
    """Sweep ``model`` (``"reduced"``, ``"fem"`` or ``"both"``) over ``speeds_rpm`` and track branches.

    Parameters
    ----------
    case : Case
    system : str
    model : str
        ``"both"`` tracks the reduced model and the FE model and draws them on one plot.
    speeds_rpm : array_like
        Increasing speeds [rpm]; each validated against ``case.speeds.max_rpm``.
    orders : sequence of int, optional
        Excitation lines drawn (default ``1 .. max(n)+1``, ``n`` the largest nodal-diameter count tracked).
    n_branches : int, optional
        Branches to follow (default: modes below ``fmax``).
    fmax : float, optional
        Upper frequency of interest [Hz] (default: 1.3 x the 10th frequency at the first speed).
    progress : Progress
    refine_events : bool
        Place crossings and veerings by extra solves, independent of the grid (the tracker's default); False reads
        them off the samples (validate's FE sweep, whose 11 speeds only check the reduced model's branches: each
        extra FE solve costs a certified spectrum).

    Returns
    -------
    Campbell
    """
    for s in (speeds_rpm[0], speeds_rpm[-1]):
        case.omega(float(s))
    names = ("reduced", "fem") if model == "both" else (model,)
    if model not in ("reduced", "fem", "both"):
        raise CaseError(f"model = {model!r}: expected reduced, fem or both")
    built = {}
    if fmax is None:  # the first model's window, for both (the reduced model's first solve: milliseconds)
        m = build_model(case, system, names[0], progress, speeds_rpm)
        built[names[0]] = (m, m.solve(float(speeds_rpm[0])))
        fmax = default_fmax(built[names[0]][1])
    # each model's sweep is independent of the other's: side by side where validate lends a core (diskxval.solve_pool)
    parts = list(ordered_map(lambda name: _track_model(case, system, name, speeds_rpm, fmax, n_branches, progress,
                                                       refine_events, built.get(name)), names))
    tracked, ends = [p[0] for p in parts], [p[1] for p in parts]
    crit, zones, outside = (sum((list(p[k]) for p in parts), []) for k in (2, 3, 4))
    nmax = max(p[5] for p in parts)
    if orders is None:
        orders = tuple(range(1, nmax + 2))
    exact = None
    if system == "disk":
        fams = {parse_ns(t.labels[b][0]) for t in tracked for b in range(t.n_branches)}
        exact = exact_disk_reference(case, speeds_rpm, [f for f in fams if f[0] is not None])
    return Campbell(case.name, system, tuple(tracked), tuple(orders), tuple(crit), fmax, end=tuple(ends),
                    instabilities=tuple(zones), exact=exact, critical_outside_basis=tuple(outside))


def _track_model(case: Case, system: str, name: str, speeds_rpm, fmax: float, n_branches, progress, refine_events,
                 built=None):
    """One model's branches over the speeds: ``(tracked, modes at the last speed, critical speeds, instability
    zones, critical speeds outside its basis, largest n tracked)``; ``built``: the model and its first solve, if
    made already."""
    if built is None:
        m = build_model(case, system, name, progress, speeds_rpm)
        built = (m, m.solve(float(speeds_rpm[0])))
    m, first = built
    nb = n_branches or int(np.count_nonzero(first.frequency_hz <= fmax))
    nmax = max([0] + [lab.n for lab in first.labels[:nb]])
    with progress.step(f"campbell {name} {system}: {len(speeds_rpm)} speeds"):
        cache = {}
        # ask for modes well above fmax (branches rising out of the window must find their continuation)
        kw = {"fmax": 2.0 * fmax}   # the FE's "auto" count covers it too (an explicit fem.n_modes wins)
        if hasattr(m, "campbell"):
            cache.update({float(s): r for s, r in zip(speeds_rpm, m.campbell(list(map(float, speeds_rpm)), **kw))})
        else:
            cache[float(speeds_rpm[0])] = first
            # the FE's grid speeds are independent solves the tracker asks for one by one: made beforehand, on
            # the spare core where validate lends one (diskxval.solve_pool; the same bits either way)
            grid = [float(s) for s in speeds_rpm[1:]]
            cache.update(zip(grid, ordered_map(lambda rpm: m.solve(rpm, **kw), grid)))

        def solve(rpm):
            if rpm not in cache:
                cache[rpm] = m.solve(rpm, **kw)
            return cache[rpm]
        # a crossing's check only compares two shapes: the FE's solve there skips its spectrum count
        probe = (lambda rpm: m.solve(rpm, certify=False, **kw)) if name == "fem" else None
        tr = track(speeds_rpm, solve, case, n_branches=nb, refine_veering=refine_events, probe_fn=probe)
        end = solve(float(tr.speeds[-1]))
    with progress.step(f"campbell {name} {system}: critical speeds and stability"):
        crit, zones = find_critical_speeds(tr, solve, m), find_instabilities(tr, solve)
    outside = []
    if name == "reduced":  # the FE holds every n its mesh resolves; the reduced basis stops at n_basis
        outside = critical_outside_basis(case.disk, float(speeds_rpm[0]), float(speeds_rpm[-1]),
                                         _basis_diameters(m, case), system, name)
    return tr, end, crit, zones, outside, nmax


def _basis_diameters(model, case: Case) -> int:
    """Highest nodal-diameter count of a reduced model's disk basis (as built, else as configured)."""
    n = getattr(model, "settings", {}).get("diameters", case.reduced.diameters)
    try:
        return int(n)
    except (TypeError, ValueError):  # a size not resolved to a number ("auto" before the model chose one)
        return int(case.reduced.diameters)
