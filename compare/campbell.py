"""Campbell diagrams: sweep one or both models over speed, track branches, find critical speeds.

``run_campbell`` returns a :class:`Campbell` result (``.to_dict()``,
``.save()``, ``.summary()``).  Branches come from :func:`compare.tracking.track`
(MAC between neighbouring speeds, crossings vs veerings).  *Critical speeds*
are where a branch meets an excitation line ``f = k Omega / 2 pi``
(``k = 0`` is a stationary load: a backward wave whose space-fixed frequency
falls to zero; ``k >= 1`` are spin harmonics).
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

from .models import build_model
from .tracking import Tracked, track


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


def critical_speeds(tr: Tracked, orders: Sequence[int]) -> list:
    """Linear interpolation of each branch's crossings with each excitation line.

    Order 0 (a stationary load) is detected where a branch's frequency falls
    below 1 % of its value at rest (the eigen-solution reflects at 0 Hz).
    """
    out = []
    s = tr.speeds
    for b in range(tr.n_branches):
        f = tr.freq[b]
        for k in orders:
            if k == 0:
                f0 = f[0]
                hit = np.flatnonzero(np.isfinite(f) & (f < 0.01 * f0))
                if len(hit):
                    j = int(hit[0])
                    out.append(CriticalSpeed(tr.model, b, tr.labels[b][j], 0, float(s[j]), float(f[j])))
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

    def to_dict(self) -> dict:
        return {"case": self.case_name, "system": self.system, "orders": list(self.orders), "fmax_hz": self.fmax,
                "critical_speeds": [c.to_dict() for c in self.critical],
                "models": [t.to_dict() for t in self.tracked], "info": self.info}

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
        if self.critical:
            lines.append("critical speeds:")
            lines += [f"  {c.model} {c.label} meets {c.order}X at {c.speed_rpm:.0f} rpm ({c.frequency_hz:.1f} Hz)"
                      for c in self.critical]
        else:
            lines.append(f"no critical speed in range (excitation orders {', '.join(map(str, self.orders))})")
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
        Excitation orders (default ``0 .. max(n)+1``, with ``n`` the largest nodal-diameter count tracked).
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
    tracked, nmax = [], 0
    for name in names:
        m = build_model(case, system, name, progress)
        first = m.solve(float(speeds_rpm[0]))
        if fmax is None:
            fmax = 1.3 * float(first.frequency_hz[min(9, len(first) - 1)])
        nb = n_branches or int(np.count_nonzero(first.frequency_hz <= fmax))
        nmax = max([nmax] + [lab.n for lab in first.labels[:nb]])
        with progress.step(f"campbell {name} {system}: {len(speeds_rpm)} speeds"):
            cache = {float(speeds_rpm[0]): first}
            if hasattr(m, "campbell"):
                cache.update({float(s): r for s, r in zip(speeds_rpm, m.campbell(list(map(float, speeds_rpm))))})

            def solve(rpm, m=m, cache=cache):
                return cache[rpm] if rpm in cache else m.solve(rpm)
            tracked.append(track(speeds_rpm, solve, case, n_branches=nb))
    if orders is None:
        orders = tuple(range(0, nmax + 2))
    crit = tuple(c for t in tracked for c in critical_speeds(t, orders))
    return Campbell(case.name, system, tuple(tracked), tuple(orders), crit, fmax)
