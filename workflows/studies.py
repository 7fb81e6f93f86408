"""The studies the validation report is made of; each returns plain numbers (no rendering).

* :func:`at_rest` — one system at rest, both models, paired (with exact values where they exist);
* :func:`thickness_plan` / :func:`thickness_sweep` — baseplate thickness (paper Fig. 5): the range and
  the "rigid" point from the case's own stiffnesses, branches tracked by MAC between thicknesses; on a
  general plate one factor on every thickness (:func:`thickness_scaled`), the rigid limit only where the
  rigid supports hold the plate by themselves (:func:`support_limit`);
* :func:`pivot_couplings` — axial/rocking coupling with the foot at the plate centre and at the case's
  position (a theorem only for doubly symmetric supports, :func:`doubly_symmetric`);
* :func:`paper_reading` — the case's reference reading (for the paper: ``paper-fit``) against the
  reference's Ritz column, with the one matching rule of :func:`compare.tables.match_reference`.

The thickness study's FE points and the pivot's points run through the sweep engine
(:func:`workflows.sweep.engine.solve_points`), the one way the application runs many points.  Data
flows one way: this module imports the sweep, never the reverse; the two numbers both judge a point by
(:func:`band_limit`, :func:`coupling_measure`) live below both, in :mod:`workflows.sweep.measures`.

Error convention everywhere: ``100 (model - reference) / reference``, positive = the model over-predicts.
A missing value (a reference row or branch without a counterpart) is ``None`` and makes
:func:`max_abs` return NaN, so the check it feeds fails instead of ignoring it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from diskxval.case import Case, CaseError, load_case
from diskxval.exact import annulus_frequency, ss_plate_frequency
from diskxval.progress import SILENT, Progress

from diskxval.compare.models import build_model, compare_both
from diskxval.compare.tables import REF_COLUMNS, match_reference
from diskxval.workflows.sweep.measures import band_limit, coupling_measure  # noqa: F401 (studies' API too)
# the thickness study (its own modules), importable from here as before
from .thickness_plate import (RIGID_RATIO, RIGID_RATIO_MIN, THIN_FACTOR, support_limit,  # noqa: F401
                              thickness_scaled, thickness_unscalable, modal_foot_stiffness)
from .thickness_study import (foot_stiffness, max_abs, rigid_limit_error_pct, sweep_records,  # noqa: F401
                              thickness_plan, thickness_sweep)

#: the thickness sweep's "rigid" plate: foot stiffness this many times the rotor's support stiffness
def worst(values):
    """The value of largest magnitude with its sign (None if any value is missing or there is none).

    Example
    -------
    >>> worst([0.1, -0.3, 0.2]), worst([0.1, None])
    (-0.3, None)
    """
    vals = list(values)
    if not vals or any(v is None or not math.isfinite(v) for v in vals):
        return None
    return max(vals, key=abs)


def exact_for(case: Case, system: str):
    """``exact(mode_dict) -> Hz or None``: the clamped-free annulus for ``disk``, SSSS plate for ``base``."""
    if system == "disk":
        return lambda d: annulus_frequency(case.disk, d["n"], d["s"]) if d["part"] == "disk" else None
    if system == "base" and case.baseplate.edges == "SSSS":
        return lambda d: ss_plate_frequency(case.baseplate, *d["plate_mn"]) if d.get("plate_mn") else None
    return None


def exact_name(case: Case, system: str) -> str:
    """What :func:`exact_for` compares against, in words ("" when nothing)."""
    return {"disk": "the Bessel-function clamped-free annulus",
            "base": "the closed-form simply supported plate" if case.baseplate.edges == "SSSS" else ""}.get(system, "")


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
        """Largest |reduced - FE| / FE in % over the in-band pairs (NaN if none)."""
        return max_abs([p.error_pct for p in self.in_band()])

    def worst_error_pct(self):
        """The in-band (reduced - FE) / FE [%] of largest magnitude, signed."""
        return worst([p.error_pct for p in self.in_band()])

    def min_mac(self) -> float:
        return min((p.mac for p in self.in_band()), default=float("nan"))

    def exact_errors_pct(self, side: str) -> list:
        """(model - exact) / exact in % for each in-band mode with an exact value."""
        if self.exact is None:
            return []
        modes = self.comparison.modes_a if side == "a" else self.comparison.modes_b
        out = []
        for i in range(len(modes)):
            if modes.frequency_hz[i] > self.band_hz:
                continue
            ex = self.exact(modes.mode_dict(i))
            if ex:
                out.append(100 * (modes.frequency_hz[i] - ex) / ex)
        return out

    def to_dict(self) -> dict:
        return {"system": self.system, "band_hz": self.band_hz,
                "timings": {f"{model}_s": t for model, t in self.seconds.items()},  # diskxval.io.split_timings
                "max_abs_error_pct": self.max_error_pct(), "worst_error_pct": self.worst_error_pct(),
                "min_mac": self.min_mac(), "unpaired_in_band": len(self.unpaired_in_band()),
                "exact_error_pct_reduced": self.exact_errors_pct("a"),
                "exact_error_pct_fem": self.exact_errors_pct("b"),
                "sizes": self.sizes(),
                "comparison": self.comparison.to_dict(self.exact)}

    def sizes(self) -> dict:
        """The sizes both models used and, for the automatic ones, why (``Modes.info``)."""
        a, b = self.comparison.modes_a.info, self.comparison.modes_b.info
        st = a.get("settings", {})
        plate = {k: st[k] for k in ("plate", "plate_source", "residual") if k in st}
        return {"reduced": dict(a.get("sizing") or {}, ndof=a.get("ndof"), **plate),
                "fem": dict(b.get("n_modes") or {"value": len(self.comparison.modes_b), "chosen": "fem.n_modes"},
                            ndof=b.get("ndof"))}


def at_rest(case: Case, system: str, progress: Progress = SILENT) -> AtRest:
    """Solve ``system`` at 0 rpm with both models and pair the modes."""
    cmp, t = compare_both(case, system, 0.0, progress)
    return AtRest(system, cmp, band_limit(cmp.modes_b, cmp.modes_a.info['settings']['diameters'], case.compare.band_hz), exact_for(case, system), t)


# ----------------------------------------------------------------------------- thickness
def doubly_symmetric(edges: str) -> bool:
    """Supports symmetric about both centre lines: x=0 like x=La and y=0 like y=Lb.

    Only then does every plate mode have zero slope or zero deflection at the centre, which makes
    "a centre foot decouples axial and rocking motion" a theorem.

    Example
    -------
    >>> doubly_symmetric("CCCC"), doubly_symmetric("SCSC"), doubly_symmetric("CSCF")
    (True, True, False)
    """
    return edges[0] == edges[2] and edges[1] == edges[3]


def pivot_couplings(case: Case, speeds_rpm, models=("reduced", "fem"), workers: int = 0,
                    scheduler: str | None = None, progress: Progress = SILENT) -> list:
    """Coupling measure (:func:`coupling_measure`, over every mode) with the foot at the plate centre and at
    the case's position, at each speed, through the sweep engine.

    Two foot positions (a listed pair of ``joint.xi``, ``joint.zeta``) x the speeds, one
    :func:`workflows.sweep.point.solve_point` each (both models when ``"fem"`` is asked for), in this
    process with ``workers=0``, else on a Dask cluster.

    Returns
    -------
    list of dict
        Per model (in ``models`` order), per speed (increasing): ``model``, ``speed_rpm``,
        ``coupling_centre``, ``coupling_case``.

    Example
    -------
    >>> case = load_case("paper", ["reduced.radial=3", "reduced.plate_modes=16"])
    >>> row, = pivot_couplings(case, [0.0], models=("reduced",))
    >>> bool(row["coupling_centre"] < 1e-15 < row["coupling_case"])
    True
    """
    p, j = case.baseplate, case.joint
    speeds = sorted({float(s) for s in speeds_rpm})
    recs = sweep_records(case, {"speed": speeds}, {"joint.xi": [p.La / 2, j.xi], "joint.zeta": [p.Lb / 2, j.zeta]},
                    workers, scheduler, progress, fe="all" if "fem" in models else "none")
    at = {(foot, s): recs[f * len(speeds) + k] for f, foot in enumerate(("centre", "case"))
          for k, s in enumerate(speeds)}  # C order: foot position, then speed
    return [{"model": m, "speed_rpm": s, "coupling_centre": at["centre", s][f"coupling_{m}"],
             "coupling_case": at["case", s][f"coupling_{m}"]} for m in models for s in speeds]


def pivot_coupling(case: Case, model: str, speed_rpm: float = 0.0) -> dict:
    """Coupling measure with the foot at the plate centre and at the case's position (one model, one speed)."""
    return pivot_couplings(case, [speed_rpm], models=(model,))[0]


# ----------------------------------------------------------------------------- reference reading
def ritz_columns(case: Case) -> tuple:
    """Reference columns that are assumed-mode (Ritz) estimates (``reference.ritz_columns``)."""
    return tuple(c for c in case.reference.get("ritz_columns", ()) if c in REF_COLUMNS)


def has_reading(case: Case) -> bool:
    """Whether the case carries reference rows with a value in a Ritz column (the reading's subject)."""
    cols = ritz_columns(case)
    return any(row.get(c) is not None for row in case.reference.get("rows", []) for c in cols)


def reading_case(case: Case) -> Case:
    """The case that reads the reference's Ritz column: ``reference.reading`` (an embedded case or path)."""
    name = case.reference.get("reading")
    return case if not name or name == case.name else load_case(name)


def paper_reading(case: Case, progress: Progress = SILENT) -> dict:
    """The reference's reading (``reference.reading``, reduced model) against its Ritz column.

    Each reference row of a Ritz column is matched to the reading's modes by the tables' rule
    (:func:`compare.tables.match_reference`: same ``(n, s)`` or ``plate_mn``, within ``freq_tol``,
    one-to-one, conditions such as the plate edges met).  A row without a match is kept with
    ``ours_hz = None`` (a failure, never dropped).

    Returns
    -------
    dict
        ``case`` (the reading's name), ``column``, ``rows``: ``table, system, label, paper_hz, ours_hz,
        ours_label, error_pct`` with ``error_pct = 100 (ours - reference) / reference``.
    """
    cols = ritz_columns(case)
    if not has_reading(case):
        raise CaseError(f"validate --steps paper: case {case.name!r} has no reference rows with a Ritz column "
                        "(reference.ritz_columns); nothing to read")
    fit = reading_case(case)
    col = cols[0]
    rows = []
    for system in dict.fromkeys(r["system"] for r in fit.reference.get("rows", []) if r.get(col) is not None):
        m = build_model(fit, system, "reduced", progress).solve(0.0)
        table = [{"f_a": float(m.frequency_hz[i]), "f_b": None, "lab_a": m.mode_dict(i), "lab_b": None}
                 for i in range(len(m))]
        for slot, j in match_reference(table, fit.reference, system, fit.compare.freq_tol, fit):
            v = slot["values"][col]
            if v is None:
                continue
            f = None if j is None else table[j]["f_a"]
            rows.append({"table": slot["table"], "system": system, "label": slot["label"], "paper_hz": v,
                         "ours_hz": f, "ours_label": "-" if j is None else m.labels[j].text,
                         "error_pct": None if f is None else 100 * (f - v) / v})
    return {"case": fit.name, "column": col, "rows": rows}
