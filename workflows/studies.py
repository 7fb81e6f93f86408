"""The studies the validation report is made of; each returns plain numbers (no rendering).

* :func:`at_rest` — one system at rest, both models, paired (with exact values where they exist);
* :func:`thickness_sweep` — baseplate thickness (paper Fig. 5), full vs rigid-base frequencies;
* :func:`pivot_coupling` — the foot at the plate centre decouples axial and rocking motion;
* :func:`paper_reading` — the ``paper-fit`` reading against the paper's Analytical column.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from diskxval.case import Case, load_case
from diskxval.exact import annulus_frequency, ss_plate_frequency
from diskxval.progress import SILENT, Progress

from compare.models import build_model, compare_both


def exact_for(case: Case, system: str):
    """``exact(mode_dict) -> Hz or None``: the clamped-free annulus for ``disk``, SSSS plate for ``base``."""
    if system == "disk":
        return lambda d: annulus_frequency(case.disk, d["n"], d["s"]) if d["part"] == "disk" else None
    if system == "base" and case.baseplate.edges == "SSSS":
        return lambda d: ss_plate_frequency(case.baseplate, *d["plate_mn"]) if d.get("plate_mn") else None
    return None


def band_limit(modes_b, diameters: int) -> float:
    """Upper frequency [Hz] where both models claim to represent every mode.

    Below the FE's highest computed mode (less 5 %, so a pair is not cut) and
    below the first FE mode with more nodal diameters than the reduced basis has.
    """
    f = modes_b.frequency_hz
    top = 0.95 * float(f.max())
    beyond = [float(fi) for fi, lab in zip(f, modes_b.labels) if lab.n > diameters and lab.part == "disk"]
    return min([top] + [0.999 * fi for fi in beyond])  # strictly below the first mode the basis lacks


@dataclass
class AtRest:
    """One system at rest, both models."""
    system: str
    comparison: object
    band_hz: float
    exact: object = None
    seconds: dict = field(default_factory=dict)

    def in_band(self):
        return [p for p in self.comparison.pairs if max(p.freq_a, p.freq_b) <= self.band_hz]

    def unpaired_in_band(self):
        return [u for u in self.comparison.unpaired if u["frequency_hz"] <= self.band_hz]

    def max_error_pct(self) -> float:
        return max((abs(p.error_pct) for p in self.in_band()), default=float("nan"))

    def min_mac(self) -> float:
        return min((p.mac for p in self.in_band()), default=float("nan"))

    def exact_errors_pct(self, side: str) -> list:
        """|model - exact| / exact in % for each in-band mode with an exact value."""
        if self.exact is None:
            return []
        modes = self.comparison.modes_a if side == "a" else self.comparison.modes_b
        out = []
        for i in range(len(modes)):
            if modes.frequency_hz[i] > self.band_hz:
                continue
            ex = self.exact(modes.mode_dict(i))
            if ex:
                out.append(100 * abs(modes.frequency_hz[i] - ex) / ex)
        return out

    def to_dict(self) -> dict:
        return {"system": self.system, "band_hz": self.band_hz, "seconds": self.seconds,
                "max_abs_error_pct": self.max_error_pct(), "min_mac": self.min_mac(),
                "unpaired_in_band": len(self.unpaired_in_band()),
                "exact_error_pct_reduced": self.exact_errors_pct("a"),
                "exact_error_pct_fem": self.exact_errors_pct("b"),
                "comparison": self.comparison.to_dict(self.exact)}


def at_rest(case: Case, system: str, progress: Progress = SILENT) -> AtRest:
    """Solve ``system`` at 0 rpm with both models and pair the modes."""
    cmp, t = compare_both(case, system, 0.0, progress)
    return AtRest(system, cmp, band_limit(cmp.modes_b, case.reduced.diameters), exact_for(case, system), t)


def thickness_sweep(case: Case, thicknesses, n_modes: int = 8, model: str = "reduced",
                    progress: Progress = SILENT) -> dict:
    """Full-system frequencies over baseplate thickness, and the rigid-base (``rotor``) frequencies.

    Returns
    -------
    dict
        ``thickness_m``, ``full_hz`` (list per thickness of the lowest ``n_modes``), ``labels``,
        ``rotor_hz`` (lowest ``n_modes`` on a rigid base).
    """
    rotor = build_model(case, "rotor", model, progress).solve(0.0)
    full, labels = [], []
    for h in thicknesses:
        m = build_model(case.with_overrides([f"baseplate.h={h!r}"]), "full", model, progress).solve(0.0)
        full.append([float(f) for f in m.frequency_hz[:n_modes]])
        labels.append([lab.text for lab in m.labels[:n_modes]])
    return {"model": model, "thickness_m": [float(h) for h in thicknesses], "full_hz": full, "labels": labels,
            "rotor_hz": [float(f) for f in rotor.frequency_hz[:n_modes]]}


def rigid_limit_error_pct(sweep: dict) -> float:
    """Largest |full - rotor| / rotor in % at the thickest plate of a sweep (lowest modes)."""
    full = np.asarray(sweep["full_hz"][-1])
    rot = np.asarray(sweep["rotor_hz"])
    k = min(len(full), len(rot))
    return float(np.max(np.abs(full[:k] - rot[:k]) / rot[:k]) * 100)


def coupling_measure(modes) -> float:
    """Largest ``min(axial share, rocking share)`` over the modes: 0 when no mode mixes the two."""
    e = np.asarray(modes.energy)
    return float(np.max(np.minimum(e[:, 1], e[:, 2]))) if len(e) else float("nan")


def pivot_coupling(case: Case, model: str, speed_rpm: float = 0.0) -> dict:
    """Coupling measure with the foot at the plate centre and at the case's position."""
    p = case.baseplate
    centre = case.with_overrides([f"joint.xi={p.La / 2!r}", f"joint.zeta={p.Lb / 2!r}"])
    out = {}
    for name, c in (("centre", centre), ("case", case)):
        m = build_model(c, "full", model).solve(speed_rpm)
        out[name] = coupling_measure(m)
    return {"model": model, "speed_rpm": speed_rpm, "coupling_centre": out["centre"], "coupling_case": out["case"]}


def paper_reading(progress: Progress = SILENT) -> dict:
    """The embedded ``paper-fit`` reading, reduced model, against the paper's Analytical column.

    Each reference row with an analytical value is matched to the reduced mode of the same system with
    the same ``(n, s)`` (or ``plate_mn``) nearest in frequency; split pairs take the two nearest.
    """
    case = load_case("paper-fit")
    rows = []
    solved, used_by_system = {}, {}
    for ref in case.reference.get("rows", []):
        val = ref.get("analytical")
        if val is None:
            continue
        system = ref["system"]
        if system not in solved:
            solved[system] = build_model(case, system, "reduced", progress).solve(0.0)
        m = solved[system]
        vals = val if isinstance(val, list) else [val]
        cand = [i for i, lab in enumerate(m.labels) if (
            (ref.get("plate_mn") is not None and lab.plate_mn is not None and list(lab.plate_mn) == ref["plate_mn"])
            or (ref.get("plate_mn") is None and lab.n == ref.get("n") and lab.s == ref.get("s")))]
        used = used_by_system.setdefault(system, set())  # one mode answers one published row
        for v in vals:
            best = min((i for i in cand if i not in used), key=lambda i: abs(m.frequency_hz[i] - v), default=None)
            if best is None:
                rows.append({"table": ref["table"], "system": system, "label": ref["label"], "paper_hz": v,
                             "ours_hz": None, "error_pct": None})
                continue
            used.add(best)
            f = float(m.frequency_hz[best])
            rows.append({"table": ref["table"], "system": system, "label": ref["label"], "paper_hz": v,
                         "ours_hz": f, "ours_label": m.labels[best].text, "error_pct": 100 * (f - v) / v})
    return {"case": "paper-fit", "rows": rows}


def max_abs(values) -> float:
    vals = [abs(v) for v in values if v is not None and math.isfinite(v)]
    return max(vals) if vals else float("nan")
