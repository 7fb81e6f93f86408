"""Campbell diagrams: sweep one or both models over speed, track branches, find critical speeds.

``run_campbell`` returns a :class:`Campbell` result (``.to_dict()``,
``.save()``, ``.summary()``).  Branches come from :func:`compare.tracking.track`
(MAC between neighbouring speeds, crossings vs veerings).  Excitation lines
``f = k Omega / 2 pi`` are drawn for reference; a *critical speed* is marked
where a branch can actually be driven by one (frequencies in the space-fixed
frame):

* order 0 — a stationary load (a head or slider) drives an n-diameter
  backward wave when its space-fixed frequency falls to zero, i.e. where the
  rotating-frame frequency equals ``n Omega``;
* order 1 — spin-synchronous excitation (mass or moment unbalance) drives the
  forward whirl of one-diameter (rocking) branches where they meet ``1X``.
"""
from __future__ import annotations

import csv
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

from compare.models import build_model
from compare.tracking import Tracked, track


@dataclass(frozen=True)
class CriticalSpeed:
    """A branch meeting the excitation line ``f = order * rpm / 60``."""
    model: str
    branch: int
    label: str
    order: int
    speed_rpm: float
    frequency_hz: float

    def to_dict(self) -> dict:
        return dict(self.__dict__)


def _drivable(label: str, order: int) -> bool:
    """Whether an excitation of ``order`` drives a branch with this label (see the module docstring)."""
    if order == 0:
        return "backward" in label
    return order == 1 and label.startswith("(") and label.split(",")[1].startswith("1)") and "forward" in label


def critical_speeds(tr: Tracked, orders: Sequence[int] = (0, 1)) -> list:
    """Speeds where a branch meets an excitation line that can drive it (linear interpolation).

    Order 0 (a stationary load) is detected where a backward branch's signed
    frequency changes sign (the solver reports the continuation as a forward wave).
    """
    out = []
    s = tr.speeds
    for b in range(tr.n_branches):
        f = tr.freq[b]
        for k in orders:
            if not any(_drivable(lab, k) for lab in tr.labels[b]):
                continue
            if k == 0:
                # past the critical speed the backward wave's frequency changes sign: the solver reports
                # it with positive frequency as a *forward* wave, so the signed frequency crosses zero
                sign = np.array([1.0 if "backward" in lab else -1.0 if "forward" in lab else np.nan
                                 for lab in tr.labels[b]])
                fs = sign * f
                for j in range(len(s) - 1):
                    if np.isfinite(fs[j]) and np.isfinite(fs[j + 1]) and fs[j] > 0 > fs[j + 1]:
                        t = fs[j] / (fs[j] - fs[j + 1])
                        rpm = s[j] + t * (s[j + 1] - s[j])
                        out.append(CriticalSpeed(tr.model, b, tr.labels[b][j], 0, float(rpm), 0.0))
                continue
            d = f - k * s / 60.0
            for j in range(len(s) - 1):
                if not (math.isfinite(d[j]) and math.isfinite(d[j + 1])) or d[j] * d[j + 1] > 0 or d[j] == d[j + 1]:
                    continue
                t = d[j] / (d[j] - d[j + 1])
                rpm = s[j] + t * (s[j + 1] - s[j])
                out.append(CriticalSpeed(tr.model, b, tr.labels[b][j], int(k), float(rpm), float(k * rpm / 60.0)))
    return sorted(out, key=lambda c: (c.speed_rpm, c.frequency_hz))


@dataclass(frozen=True)
class Campbell:
    """Tracked branches of one or two models over one speed range."""
    case_name: str
    system: str
    tracked: tuple            #: one Tracked per model
    orders: tuple
    critical: tuple = ()
    fmax: Optional[float] = None
    info: dict = field(default_factory=dict)
    end: tuple = field(default=(), repr=False)   #: each model's Modes at the last speed

    def branch_pairs(self) -> list:
        """``(branch of model 0, branch of model 1)`` paired by MAC at the last speed (both models only).

        The last speed, not the first: at rest cos/sin pairs are degenerate and which member of a pair
        becomes the forward wave is arbitrary; at speed they are distinct travelling waves.
        """
        if len(self.tracked) < 2 or len(self.end) < 2:
            return []
        from compare.run import compare_modes
        ta, tb = self.tracked
        cmp = compare_modes(self.end[0], self.end[1])
        a_of = {int(i): b for b, i in enumerate(ta.mode_index[:, -1]) if i >= 0}
        b_of = {int(i): b for b, i in enumerate(tb.mode_index[:, -1]) if i >= 0}
        return [(a_of[p.a_index], b_of[p.b_index]) for p in cmp.pairs if p.a_index in a_of and p.b_index in b_of]

    def branch_errors_pct(self) -> list:
        """Per paired branch: largest relative frequency difference [%] over the second model's speeds."""
        if len(self.tracked) < 2:
            return []
        ta, tb = self.tracked
        out = []
        for a, b in self.branch_pairs():
            fa = np.interp(tb.speeds, ta.speeds, ta.freq[a])
            rel = np.abs(tb.freq[b] - fa) / fa
            out.append({"branches": [a, b], "label": ta.labels[a][0],
                        "max_error_pct": float(np.nanmax(rel) * 100) if np.any(np.isfinite(rel)) else None})
        return out

    def to_dict(self) -> dict:
        return {"case": self.case_name, "system": self.system, "orders": list(self.orders), "fmax_hz": self.fmax,
                "critical_speeds": [c.to_dict() for c in self.critical],
                "models": [t.to_dict() for t in self.tracked], "branch_agreement": self.branch_errors_pct(),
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

    def plot(self, path) -> Path:
        """PNG: branches (first model solid, second dashed), excitation lines, events, critical speeds."""
        other = self.tracked[1] if len(self.tracked) > 1 else None
        return self.tracked[0].plot(path, other=other, fmax=self.fmax, orders=self.orders,
                                    title=f"Campbell diagram: {self.case_name}, system {self.system}",
                                    critical=[(c.speed_rpm, c.frequency_hz, f"{c.order}X") for c in self.critical],
                                    branch_labels=True)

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
        agreement = self.branch_errors_pct()
        if agreement:
            worst = max((e for e in agreement if e["max_error_pct"] is not None), key=lambda e: e["max_error_pct"])
            lines.append(f"{self.tracked[1].model} vs {self.tracked[0].model}: {len(agreement)} branches paired by MAC at "
                         f"{self.tracked[0].speeds[-1]:g} rpm; largest difference {worst['max_error_pct']:.3f} % "
                         f"({worst['label']})")
        if self.critical:
            lines.append("critical speeds:")
            lines += [f"  {c.model} {c.label} meets {c.order}X at {c.speed_rpm:.0f} rpm ({c.frequency_hz:.1f} Hz)"
                      for c in self.critical]
        else:
            lines.append("no critical speed in range (no backward wave reaches 0 Hz, no forward rocking whirl meets 1X)")
        return "\n".join(lines)


def run_campbell(case: Case, system: str, model: str, speeds_rpm, orders: Sequence[int] | None = None,
                 n_branches: int | None = None, fmax: float | None = None,
                 progress: Progress = SILENT) -> Campbell:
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

    Returns
    -------
    Campbell
    """
    for s in (speeds_rpm[0], speeds_rpm[-1]):
        case.omega(float(s))
    names = ("reduced", "fem") if model == "both" else (model,)
    if model not in ("reduced", "fem", "both"):
        raise CaseError(f"model = {model!r}: expected reduced, fem or both")
    tracked, ends, nmax = [], [], 0
    for name in names:
        m = build_model(case, system, name, progress)
        first = m.solve(float(speeds_rpm[0]))
        if fmax is None:
            fmax = 1.3 * float(first.frequency_hz[min(9, len(first) - 1)])
        nb = n_branches or int(np.count_nonzero(first.frequency_hz <= fmax))
        nmax = max([nmax] + [lab.n for lab in first.labels[:nb]])
        with progress.step(f"campbell {name} {system}: {len(speeds_rpm)} speeds"):
            cache = {}
            # ask for modes well above fmax (branches rising out of the window must find their continuation)
            kw = {"fmax": 2.0 * fmax} if name == "reduced" else {}
            if hasattr(m, "campbell"):
                cache.update({float(s): r for s, r in zip(speeds_rpm, m.campbell(list(map(float, speeds_rpm)), **kw))})
            else:
                cache[float(speeds_rpm[0])] = first

            def solve(rpm, m=m, cache=cache, kw=kw):
                if rpm not in cache:
                    cache[rpm] = m.solve(rpm, **kw)
                return cache[rpm]
            tracked.append(track(speeds_rpm, solve, case, n_branches=nb))
            ends.append(solve(float(tracked[-1].speeds[-1])))
    if orders is None:
        orders = tuple(range(1, nmax + 2))
    crit = tuple(c for t in tracked for c in critical_speeds(t))
    return Campbell(case.name, system, tuple(tracked), tuple(orders), crit, fmax, end=tuple(ends))
