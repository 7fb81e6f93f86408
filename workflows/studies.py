"""The studies the validation report is made of; each returns plain numbers (no rendering).

* :func:`at_rest` — one system at rest, both models, paired (with exact values where they exist);
* :func:`thickness_plan` / :func:`thickness_sweep` — baseplate thickness (paper Fig. 5): the range and
  the "rigid" point from the case's own stiffnesses, branches tracked by MAC between thicknesses;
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

import numpy as np

from diskxval.case import Case, CaseError, load_case
from diskxval.exact import annulus_frequency, ss_plate_frequency
from diskxval.progress import SILENT, Progress

from diskxval.compare.models import build_model, compare_both
from diskxval.compare.tables import REF_COLUMNS, match_reference
from diskxval.workflows.sweep.definition import SweepDefinition
from diskxval.workflows.sweep.engine import MAX_MODES, solve_points
from diskxval.workflows.sweep.measures import band_limit, coupling_measure  # noqa: F401 (studies' API too)

#: the thickness sweep's "rigid" plate: foot stiffness this many times the rotor's support stiffness
RIGID_RATIO = 1000.0
#: below this ratio at the thickest allowed plate the rigid-base limit is reported, not checked
RIGID_RATIO_MIN = 100.0
#: the thinnest plate of the sweep relative to the case's thickness
THIN_FACTOR = 0.75


def max_abs(values) -> float:
    """Largest magnitude; NaN if any value is missing (None or not finite) or there is none.

    Example
    -------
    >>> max_abs([0.1, -0.3]), math.isnan(max_abs([None, None, 0.2])), math.isnan(max_abs([]))
    (0.3, True, True)
    """
    vals = list(values)
    if not vals or any(v is None or not math.isfinite(v) for v in vals):
        return float("nan")
    return max(abs(v) for v in vals)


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
def foot_stiffness(case: Case) -> dict:
    """Static stiffness of the plate under the foot, from the reduced plate's modal sum.

    ``w / F = sum_k phi_k(foot)^2 / omega_k^2`` with mass-normalised modes (the model's own
    truncated basis, so the number is what the model sees); a tilt is a couple of two forces a
    foot side apart (``max(foot, La / 1000)`` for a point foot), about each axis.

    Returns
    -------
    dict
        ``axial`` [N/m], ``tilt`` [N m/rad] (the softer axis) at the case's thickness.
    """
    m = build_model(case, "base", "reduced").solve(0.0)
    w2 = np.maximum(m.omega, 1e-9) ** 2
    j, p = case.joint, case.baseplate
    c = max(j.foot, p.La / 1000)
    pts_x = np.array([j.xi, j.xi - c / 2, j.xi + c / 2, j.xi, j.xi])
    pts_y = np.array([j.zeta, j.zeta, j.zeta, j.zeta - c / 2, j.zeta + c / 2])
    W = m.base_w(pts_x, pts_y).real
    axial = 1 / float(np.sum(W[0] ** 2 / w2))
    tilt = min(1 / float(np.sum(((W[2] - W[1]) / c) ** 2 / w2)), 1 / float(np.sum(((W[4] - W[3]) / c) ** 2 / w2)))
    return {"axial": axial, "tilt": tilt}


def thickness_plan(case: Case, n_reduced: int = 11, n_fem: int = 5) -> dict:
    """Thicknesses of the sweep, from the case: ``THIN_FACTOR h`` up to a plate stiff enough to be rigid.

    The rigid point is where the plate under the foot is ``RIGID_RATIO`` times stiffer than the
    rotor's supports, in both axial (vs ``kz``) and tilt (vs ``k_theta``) senses (a plate's
    stiffness goes as ``h^3``), capped below the thin-plate limit ``min(La, Lb)/5`` the case
    validator enforces.

    Returns
    -------
    dict
        ``reduced``, ``fem`` (thicknesses [m], the case's own included), ``h_case``, ``h_rigid``,
        ``ratio`` (stiffness ratio reached at ``h_rigid``), ``ratio_case``, ``capped``, ``limit``.
    """
    p, r = case.baseplate, case.rotor
    k = foot_stiffness(case)
    ratio_case = min(k["axial"] / r.kz, k["tilt"] / r.k_theta)
    limit = min(p.La, p.Lb) / 5
    h_target = p.h * (RIGID_RATIO / ratio_case) ** (1 / 3)
    cap = 0.95 * limit
    h_rigid = min(h_target, cap)
    h_rigid = max(h_rigid, p.h)  # a case already stiffer than the target sweeps down to it
    lo = THIN_FACTOR * p.h

    hs = np.geomspace(lo, h_rigid, n_reduced)  # log-spaced, the point nearest the case's own moved onto it
    k_case = 1 + int(np.argmin(np.abs(np.log(hs[1:-1] / p.h))))
    hs[k_case] = p.h
    # the FE at a subset (same values, so each FE point pairs with a reduced solve): ends, the case, between
    pick = sorted(set(np.round(np.linspace(0, n_reduced - 1, n_fem - 1)).astype(int).tolist()) | {k_case})
    return {"reduced": [float(h) for h in hs], "fem": [float(hs[k]) for k in pick], "h_case": p.h,
            "h_rigid": float(h_rigid),
            "ratio_case": ratio_case, "ratio": ratio_case * (h_rigid / p.h) ** 3, "capped": h_target > cap,
            "limit": limit, "stiffness_case": k, "target_ratio": RIGID_RATIO}


def _rigid_match(rotor, thick, n_modes: int) -> list:
    """Each of the rotor's lowest modes with the thick-plate mode whose disk and spindle motion it is.

    Shapes, not labels (the labels of a near-degenerate pair are not stable): both systems are observed
    on the disk (polar grid) and the spindle (tilts scaled by the outer radius); a rotor mode's
    similarity to a thick-plate mode is the share of its observed shape inside the span of that mode's
    repeated-frequency cluster; one-to-one by least ``1 - share``, only within 25 % in frequency and a
    share >= 0.6 (the pairing floor of the tables).
    """
    from diskxval.compare.mac import assign, find_clusters, normalise_columns
    d = rotor.case.disk
    R, T = np.meshgrid(np.linspace(d.a, d.b, 6)[1:], np.linspace(0, 2 * np.pi, 32, endpoint=False))
    scale = np.array([1.0, 1.0, 1.0, d.b, d.b])[:, None]

    def obs(m):
        return normalise_columns(np.vstack([m.disk_w(R, T), scale * m.spindle_q()]))
    k = min(n_modes, len(rotor))
    f0 = rotor.frequency_hz[:k]
    keep = np.flatnonzero(thick.frequency_hz <= 1.25 * float(f0.max()))
    fa, A, B = thick.frequency_hz[keep], obs(rotor)[:, :k], obs(thick)[:, keep]
    share = np.zeros((k, len(keep)))
    for c in find_clusters(fa, 1e-3):
        Q, _ = np.linalg.qr(B[:, c])
        share[:, c] = (np.linalg.norm(Q.conj().T @ A, axis=0) ** 2)[:, None]
    gap = np.abs(fa[None, :] - f0[:, None]) / f0[:, None]
    match = dict(assign(1 - share + 0.1 * gap, 0.5, (share < 0.6) | (gap > 0.25)))
    out = []
    for i in range(k):
        j = match.get(i)
        fj = None if j is None else float(fa[j])
        out.append({"label": rotor.labels[i].text, "rotor_hz": float(f0[i]), "full_hz": fj,
                    "error_pct": None if fj is None else float(100 * (fj - f0[i]) / f0[i])})
    return out


def _where(workers, scheduler) -> str:
    return f"scheduler {scheduler}" if scheduler else ("in this process" if not workers else f"{workers} workers")


def _records(case: Case, grid: dict, listed: dict, workers, scheduler, progress: Progress, fe: str = "all") -> list:
    """The records of a sweep over exactly these values (:func:`workflows.sweep.engine.solve_points`).

    Every mode is recorded (:data:`workflows.sweep.engine.MAX_MODES` slots); a record whose slots are all
    filled may have cut the model's spectrum, and the study refuses it rather than judge a part of it.
    """
    d = SweepDefinition.from_values(grid, listed, fe=fe)
    rows = solve_points(case, d, "full", n_modes=MAX_MODES, workers=workers, scheduler=scheduler,
                        quiet=progress.quiet)
    for p, rec in rows:
        if math.isfinite(rec["reduced_hz"][-1]) or (rec["fe"] and math.isfinite(rec["fem_hz"][-1])):
            raise CaseError(f"sweep point {p.flat} ({p.describe()}): more than {MAX_MODES} modes; the study "
                            "records every mode of a point (lower reduced.* or fem.n_modes)")
    return [rec for _, rec in rows]


def thickness_sweep(case: Case, thicknesses, fem_thicknesses=(), n_modes: int = 8,
                    progress: Progress = SILENT, workers: int = 0, scheduler: str | None = None) -> dict:
    """Full-system frequencies over baseplate thickness as tracked branches, and the rigid-base limit.

    The reduced model's branches are its ``n_modes`` lowest modes at the thinnest plate, followed
    by MAC between neighbouring thicknesses (:func:`compare.tracking.track` on ``u = ln(h / h_0)``,
    which halves an ambiguous step with an extra solve), never by sorting frequencies.  The FE
    thicknesses (a subset of ``thicknesses``) run through the sweep engine (one
    :func:`workflows.sweep.point.solve_point` each, in this process with ``workers=0``, else on a Dask
    cluster), which pairs the FE modes with the reduced ones by MAC (:func:`compare.run.compare_modes`),
    so an FE point belongs to the reduced branch it pairs with.  The rigid-base limit compares shapes,
    which a record does not carry: the thickest FE plate is solved once more here for them.

    Parameters
    ----------
    case : Case
    thicknesses, fem_thicknesses : sequence of float
        Baseplate thicknesses [m] of the reduced tracker and of the FE (used exactly).
    n_modes : int
        Branches followed (the lowest modes at the thinnest plate).
    progress : Progress
    workers, scheduler
        Where the FE points solve (:func:`workflows.sweep.engine.solve_points`): 0 = this process, no
        cluster (validate's choice); N = a LocalCluster of N workers; or an existing scheduler's address.

    Returns
    -------
    dict
        ``reduced`` and ``fem``, each with ``thickness_m`` (solved, increasing), ``branches`` (``label``
        at the case's thickness, ``hz`` per thickness, None once lost or unpaired), ``rotor_hz``,
        ``rotor_labels`` (lowest ``n_modes`` on a rigid base), ``rigid`` (per rigid-base mode the
        thickest plate's mode with the same disk and spindle motion, ``error_pct`` =
        (full - rotor)/rotor [%], None when none matches); ``reduced`` also ``events`` (tracker counts).
    """
    from diskxval.compare.tracking import track
    hs = np.asarray(sorted(thicknesses), float)
    solved = {}

    def solve(u):
        h = float(hs[0] * math.exp(u))
        solved[h] = build_model(case.with_overrides([f"baseplate.h={h!r}"]), "full", "reduced", progress).solve(0.0)
        return solved[h]
    with progress.step(f"reduced: full system at {len(hs)} thicknesses"):
        tr = track(np.log(hs / hs[0]), solve, case, n_branches=n_modes)
    h_red = hs[0] * np.exp(tr.speeds)
    k_case = int(np.argmin(np.abs(np.log(h_red / case.baseplate.h))))
    labels = [tr.labels[b][k_case] or tr.labels[b][0] for b in range(tr.n_branches)]
    rotor = build_model(case, "rotor", "reduced", progress).solve(0.0)
    red = {"model": "reduced", "thickness_m": [float(h) for h in h_red],
           "branches": [{"label": labels[b], "hz": [float(f) if math.isfinite(f) else None for f in tr.freq[b]]}
                        for b in range(tr.n_branches)],
           "rotor_hz": [float(f) for f in rotor.frequency_hz[:n_modes]],
           "rotor_labels": [lab.text for lab in rotor.labels[:n_modes]],
           "rigid": _rigid_match(rotor, solved[max(solved)], n_modes),
           "events": {"veerings": len(tr.veerings), "crossings": len(tr.crossings), "ambiguous": len(tr.ambiguous)}}
    fe_h = sorted(float(h) for h in fem_thicknesses)
    fe_hz = [[None] * len(fe_h) for _ in range(tr.n_branches)]
    if fe_h:  # the FE points through the sweep engine: one solve_point each, every reduced mode recorded
        with progress.step(f"FE full at {len(fe_h)} thicknesses (sweep engine, {_where(workers, scheduler)})"):
            recs = _records(case, {"baseplate.h": fe_h}, {}, workers, scheduler, progress)
        for q, (h, rec) in enumerate(zip(fe_h, recs)):
            k = int(np.argmin(np.abs(h_red - h)))  # the tracked reduced solve at this thickness (same value)
            for b in range(tr.n_branches):
                i = int(tr.mode_index[b, k])  # the record's slot i is reduced mode i (its modes in order)
                fe_hz[b][q] = float(rec["pair_fem_hz"][i]) if 0 <= i < len(rec["paired"]) and rec["paired"][i] else None
    fem = {"model": "fem", "thickness_m": fe_h, "branches": [{"label": labels[b], "hz": fe_hz[b]}
                                                           for b in range(tr.n_branches)]}
    if fe_h:  # the rigid-base limit compares shapes, which a record does not carry: one solve here
        with progress.step(f"FE full at h_B = {fe_h[-1] * 1e3:.3g} mm (shapes for the rigid-base limit)"):
            thick_fe = build_model(case.with_overrides([f"baseplate.h={fe_h[-1]!r}"]), "full", "fem",
                                   progress).solve(0.0)
        rotor_fe = build_model(case, "rotor", "fem", progress).solve(0.0)
        fem.update(rotor_hz=[float(f) for f in rotor_fe.frequency_hz[:n_modes]],
                   rotor_labels=[lab.text for lab in rotor_fe.labels[:n_modes]],
                   rigid=_rigid_match(rotor_fe, thick_fe, n_modes))
    return {"reduced": red, "fem": fem}


def rigid_limit_error_pct(sweep: dict) -> float:
    """Largest |full - rotor| / rotor in % at the thickest plate (NaN if a rigid-base mode has no match)."""
    return max_abs([r["error_pct"] for r in sweep["rigid"]])


# ----------------------------------------------------------------------------- pivot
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
    recs = _records(case, {"speed": speeds}, {"joint.xi": [p.La / 2, j.xi], "joint.zeta": [p.Lb / 2, j.zeta]},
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
