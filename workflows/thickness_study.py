"""The baseplate-thickness study of ``diskxval validate``: the plan of thicknesses, the sweep (reduced branches
tracked by MAC, FE points paired with them) and the rigid-base limit (docs/validation.md); a general plate's
parts are :mod:`diskxval.workflows.thickness_plate`'s.
"""
from __future__ import annotations

import math

import numpy as np

from diskxval.case import Case, CaseError
from diskxval.progress import SILENT, Progress
from diskxval.solve_pool import ordered_map

from diskxval.compare.models import build_model
from diskxval.workflows.sweep.definition import SweepDefinition
from diskxval.workflows.sweep.engine import MAX_MODES, solve_points

from .thickness_plate import RIGID_RATIO, THIN_FACTOR, general_thickness_plan, has_springs, plan_points, thickness_cases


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


def thickness_plan(case: Case, n_reduced: int = 11, n_fem: int = 5, progress: Progress = SILENT) -> dict:
    """Thicknesses of the sweep, from the case: ``THIN_FACTOR h`` up to a plate stiff enough to be rigid.

    The rigid point is where the plate under the foot is ``RIGID_RATIO`` times stiffer than the
    rotor's supports, in both axial (vs ``kz``) and tilt (vs ``k_theta``) senses (a plate's
    stiffness goes as ``h^3``), capped below the thin-plate limit ``min(La, Lb)/5`` the case
    validator enforces.

    A general plate (``baseplate.shape = "outline"`` or ``"mesh"``) is planned by
    :func:`general_thickness_plan`: one factor scales every thickness of the plate, the thicknesses
    listed are the plate's own ``h``, and the stiffness at the thickest plate is measured, not
    extrapolated (screws on springs bound it).

    Parameters
    ----------
    case : Case
    n_reduced, n_fem : int
        Thicknesses of the reduced tracker and of the FE (a subset of the former).
    progress : Progress
        Where a general plate's FE solves report (its foot stiffness comes from the FE's modal files).

    Returns
    -------
    dict
        ``reduced``, ``fem`` (thicknesses [m], the case's own included), ``h_case``, ``h_rigid``,
        ``ratio`` (stiffness ratio reached at ``h_rigid``), ``ratio_case``, ``capped``, ``limit``;
        a general plate adds the keys listed in :func:`general_thickness_plan`.

    Raises
    ------
    CaseError
        A mesh file whose ``thickness`` cell field sets the plate's thickness (:func:`thickness_unscalable`).
    """
    if case.baseplate.shape != "rectangle":
        return general_thickness_plan(case, n_reduced, n_fem, progress)
    p, r = case.baseplate, case.rotor
    k = foot_stiffness(case)
    ratio_case = min(k["axial"] / r.kz, k["tilt"] / r.k_theta)
    limit = min(p.La, p.Lb) / 5
    h_target = p.h * (RIGID_RATIO / ratio_case) ** (1 / 3)
    cap = 0.95 * limit
    h_rigid = min(h_target, cap)
    h_rigid = max(h_rigid, p.h)  # a case already stiffer than the target sweeps down to it
    hs, fe = plan_points(THIN_FACTOR * p.h, h_rigid, p.h, n_reduced, n_fem)
    return {"reduced": hs, "fem": fe, "h_case": p.h,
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


def sweep_records(case: Case, grid: dict, listed: dict, workers, scheduler, progress: Progress, fe: str = "all") -> list:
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

    On a general plate a thickness ``h`` means the factor ``h / h_case`` on every thickness of the plate
    (:func:`thickness_scaled`: its own ``h`` and each region's).  Its reduced model's baseplate is a modal file
    of that plate: without springs the FE's file of the case's plate scaled exactly (:func:`_scaled_modal_file`,
    one FE solve in all); with springs the file the FE writes for each plate
    (:func:`diskxval.compare.models.fe_modal_baseplate`, keyed by the plate): one FE solve of the baseplate
    (60 modes) per thickness the tracker visits, its probes at crossings and ambiguous steps included, shared by
    the FE point at the same thickness.  The tracker does not place veerings and crossings by extra solves
    (``refine_veering=False``): the study reports their count only, and the branches and counts are the same (paper,
    hdd35: branches within 2.5e-5, counts equal); on hdd35-cast (Argyris 6 mm) that is 19 FE baseplate solves and
    71 s for the step instead of 90 and 274 s.  The reduced sizes are chosen once, at the thinnest plate.
    No case field scales the regions, so the FE points go through the sweep engine one scaled case at a time
    (one point each; with ``workers`` > 0 one cluster per point: keep 0).

    Parameters
    ----------
    case : Case
    thicknesses, fem_thicknesses : sequence of float
        Baseplate thicknesses [m] of the reduced tracker and of the FE (used exactly); on a general plate the
        plate's own ``h``.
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
        (full - rotor)/rotor [%], None when none matches); ``reduced`` also ``events`` (tracker counts),
        and on a general plate ``factor`` (per thickness), ``thicknesses_visited`` (the tracker's solves, probes
        included) and ``fe_baseplate_solves`` (the FE solves of the baseplate their modal files cost: one per
        thickness with springs, else 1, :func:`_scaled_modal_file`).
    """
    from diskxval.compare.tracking import track
    hs = np.asarray(sorted(thicknesses), float)
    general = case.baseplate.shape != "rectangle"
    plain_at = thickness_cases(case, list(hs) + [float(h) for h in fem_thicknesses], progress)
    # a rectangle's reduced sizes chosen once, at the thinnest plate (the most plate modes in the band: the
    # richest basis), for every thickness: an "auto" size would be chosen again at each of the tracker's ~45 solves
    # (15 s of the step on the paper drive), for a plate that only gets stiffer. (A general plate's reduced plate
    # is its modal file, made when the model is built: sized there.)
    from diskxval.reduced.sizing import choose_sizes
    sizes = None if general else choose_sizes(plain_at(float(hs[0])), "full")

    def at(h):
        return plain_at(h) if sizes is None else sizes.apply(plain_at(h))
    solved = {}

    def solve(u):
        h = float(hs[0] * math.exp(u))
        solved[h] = build_model(at(h), "full", "reduced", progress).solve(0.0)
        return solved[h]

    def reduced_branches():
        with progress.step(f"reduced: full system at {len(hs)} thicknesses"):
            # events are not placed by extra solves (refine_veering): the study reports only their count, which the
            # branches give, and on a general plate with springs each solve costs an FE solve (19 instead of 90 on
            # hdd35-cast)
            return track(np.log(hs / hs[0]), solve, case, n_branches=n_modes, refine_veering=False)
    fe_h = sorted(float(h) for h in fem_thicknesses)

    def fe_records():  # the FE points through the sweep engine: one solve_point each, every reduced mode recorded
        if not fe_h:
            return []
        with progress.step(f"FE full at {len(fe_h)} thicknesses (sweep engine, {_where(workers, scheduler)})"):
            if general:  # no case field scales the regions: one engine call per scaled case, its one point at rest
                return [r for h in fe_h for r in sweep_records(at(h), {"speed": [0.0]}, {}, workers, scheduler,
                                                                 progress)]
            return sweep_records(sizes.apply(case), {"baseplate.h": fe_h}, {}, workers, scheduler, progress)
    # the reduced tracker and the FE points are independent: side by side where validate lends a core (solve_pool)
    tr, recs = ordered_map(lambda job: job(), (reduced_branches, fe_records))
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
    if general:  # the factor on every thickness, and the FE solves the modal baseplates cost (one per thickness)
        red.update(factor=[float(h / case.baseplate.h) for h in h_red], thicknesses_visited=len(solved),
                   fe_baseplate_solves=len(solved) if has_springs(case.baseplate) else 1)
    fe_hz = [[None] * len(fe_h) for _ in range(tr.n_branches)]
    for q, (h, rec) in enumerate(zip(fe_h, recs)):
        k = int(np.argmin(np.abs(h_red - h)))  # the tracked reduced solve at this thickness (same value)
        for b in range(tr.n_branches):
            i = int(tr.mode_index[b, k])  # the record's slot i is reduced mode i (its modes in order)
            fe_hz[b][q] = float(rec["pair_fem_hz"][i]) if 0 <= i < len(rec["paired"]) and rec["paired"][i] else None
    fem = {"model": "fem", "thickness_m": fe_h, "branches": [{"label": labels[b], "hz": fe_hz[b]}
                                                           for b in range(tr.n_branches)]}
    if fe_h:  # the rigid-base limit compares shapes, which a record does not carry: one solve here
        with progress.step(f"FE full at h_B = {fe_h[-1] * 1e3:.3g} mm (shapes for the rigid-base limit)"):
            thick_fe = build_model(at(fe_h[-1]), "full", "fem", progress).solve(0.0)
        rotor_fe = build_model(case, "rotor", "fem", progress).solve(0.0)
        fem.update(rotor_hz=[float(f) for f in rotor_fe.frequency_hz[:n_modes]],
                   rotor_labels=[lab.text for lab in rotor_fe.labels[:n_modes]],
                   rigid=_rigid_match(rotor_fe, thick_fe, n_modes))
    return {"reduced": red, "fem": fem}


def rigid_limit_error_pct(sweep: dict) -> float:
    """Largest |full - rotor| / rotor in % at the thickest plate (NaN if a rigid-base mode has no match)."""
    return max_abs([r["error_pct"] for r in sweep["rigid"]])


# ----------------------------------------------------------------------------- pivot
