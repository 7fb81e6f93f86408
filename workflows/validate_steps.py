"""The steps of ``diskxval validate``: each runs one study for a case and returns its report sections and results.

A step is ``step_<name>(case, progress, folder, state) -> (sections, results)``; :data:`diskxval.workflows.validate.STEPS`
lists them in report order and :func:`diskxval.workflows.validate.run_steps` runs them.  Studies live in
:mod:`diskxval.workflows.studies`; this module turns their numbers into checks, tables and figures.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from diskxval.case import SYSTEMS
from diskxval.solve_pool import ordered_map

from . import studies
from .report import Check, Section, Table
from .validate_text import (fmt_value, mm_text, reference_intro, settings_text, signed_text,
                            tolerance)
from .validate_thickness import step_thickness  # noqa: F401  (the steps are importable from here)


def _sizes_row(system, r) -> list:
    """One row of the sizes table: what each model used for ``system`` at rest and why."""
    sz = r.sizes()
    red, fe = sz["reduced"], sz["fem"]
    chosen = set(red.get("chosen", ()))
    parts = []
    for key, name in (("diameters", "n <= {}"), ("radial", "{} radial"), ("plate_modes", "{} plate")):
        val = red.get(key)
        if isinstance(val, int):
            parts.append(name.format(val) + (" (auto)" if key in chosen else ""))
    est = red.get("estimate")
    why = "; ".join(f"{k}: {v}" for k, v in red.get("reasons", {}).items() if k != "system")
    if fe.get("chosen") == "auto":
        why += ("; " if why else "") + f"FE: {fe['why']}"
    if red.get("plate") == "modal":   # the comparison then checks coupling and truncation, not the plate model
        why = (f"baseplate: modal, its modes from {red.get('plate_source') or 'a file'}"
               f"{' with residual flexibility' if red.get('residual') else ''}; ") + why
    return [system, str(red.get("ndof", "")), ", ".join(parts) or "(as given)",
            fmt_value(est, ".1e") if est is not None else "-", f"{fe['value']}" + (" (auto)" if fe.get("chosen") == "auto"
                                                                               else ""), why or "-"]


def step_at_rest(case, progress, folder, state):
    from diskxval.compare.tables import reference_source
    from . import findings as fnd
    results = {"at_rest": {}}
    sec = Section("Natural frequencies at rest: reduced vs FE")
    exacts = [f"{s}: {studies.exact_name(case, s)}" for s in SYSTEMS if studies.exact_name(case, s)]
    sec.text = (f"Each system is solved at 0 rpm by both models ({settings_text(case)}); modes are paired by MAC "
                "on common observation points (repeated cos/sin pairs as subspaces, see docs/compare.md). Errors "
                "are (reduced - FE)/FE: positive = the reduced model over-predicts. "
                + (f"'exact' is {'; '.join(exacts)}. " if exacts else "")
                + "Checks apply below each system's band limit, where both models represent every mode.\n\n"
                + reference_intro(case)
                + (" The case's [reference] was dropped: "
                   f"{case.reference_dropped.removeprefix('reference dropped: ')}; published values hold only for "
                   "the drive they were measured on." if case.reference_dropped else ""))
    test = state.get("test")  # a modal test (validate_measured.load): paired with its system's at-rest modes
    tested = None
    out = state.setdefault("at_rest", {})
    found, sizes_rows = [], []
    def solved(system):
        with progress.step(f"at rest: {system}"):
            return studies.at_rest(case, system, progress)
    # the systems are independent solves: on the spare core where validate lends one (diskxval.solve_pool)
    for system, r in zip(SYSTEMS, ordered_map(solved, SYSTEMS)):
        out[system] = r
        results["at_rest"][system] = r.to_dict()
        rows = r.comparison.rows(r.exact)
        if test is not None and system == test.modes.system:
            from . import validate_measured as vm
            with progress.step(f"at rest: {system} vs test {Path(case.measured.test).name}"):
                tested = (vm.correlate_at_rest(test, r, case), r)
            vm.fill_rows(rows, tested[0])
            sec.text += (f"\n\nSystem {system}'s table has the modal test {Path(case.measured.test).name} in its "
                         "'test exp.' column: each row shows the test mode paired with its reduced mode (else its FE "
                         "mode) by MAC on the test points; the section on the test below has the details.")
        found += fnd.row_findings(case, system, rows) + fnd.coverage_findings(case, system, rows)
        sec.tables.append(Table(*_comparison_table(r, rows, reference_source(case.reference)),
                                caption=f"System {system} at rest (band <= {r.band_hz:.0f} Hz)"))
        sizes_rows.append(_sizes_row(system, r))
        n_un = len(r.unpaired_in_band())
        tol_un = tolerance(case, "unpaired")
        w = r.worst_error_pct()
        sec.checks += [
            Check(f"{system}: reduced vs FE frequency", f"largest |reduced - FE| / FE over {len(r.in_band())} "
                  f"in-band pairs (signed worst {signed_text(w, 3)} %)", r.max_error_pct(),
                  tolerance(case, "at_rest_error_pct"), "%"),
            Check(f"{system}: reduced vs FE shape", "1 - smallest in-band pair MAC", 1 - r.min_mac(),
                  tolerance(case, "at_rest_mac")),
            Check(f"{system}: every in-band mode paired", f"count: {n_un} unpaired, required {tol_un:g}",
                  float(n_un), tol_un, "modes"),
        ]
        if system == "disk":
            for side, model, key in (("a", "reduced", "exact_reduced_pct"), ("b", "FE", "exact_fem_pct")):
                errs = r.exact_errors_pct(side)
                sec.checks.append(Check(f"disk: {model} vs exact annulus", f"largest |{model} - exact| / exact over "
                                        f"{len(errs)} in-band modes (signed worst {signed_text(studies.worst(errs), 4)} %)",
                                        studies.max_abs(errs), tolerance(case, key), "%"))
    results["findings"] = state["findings"] = found  # the reading step (same process group) adds its own
    sections = [sec]
    if case.reference.get("rows"):
        fs = Section(f"What this run finds about the {reference_source(case.reference)}'s values")
        fs.text = (f"Each statement is a rule applied to this run's numbers (workflows/findings.py): a value agrees "
                   f"when within {fnd.AGREE_PCT:g} % of the converged value (exact where it exists, else FE); a Ritz "
                   f"column value more than max({fnd.RITZ_MARGIN_PCT:g} %, 2 x |reduced - FE|/FE) below it cannot come "
                   "from this case's properties; rows whose conditions differ from the case are not compared.\n\n"
                   + "\n\n".join(fnd.summarise(found)))
        sections.append(fs)
    if tested is not None:
        from . import validate_measured as vm
        ts, results["test_correlation"] = vm.section(case, *tested, folder, tolerance)
        sections.append(ts)
    sec.tables.append(Table(["system", "reduced DOFs", "reduced sizes", "estimate", "FE modes", "why"], sizes_rows,
                            caption="Sizes: chosen from the band compare.band_hz unless the case gives a number "
                                    "(reduced: docs/reduced.md section 5; FE: docs/fem.md)"))
    return sections, results


def _comparison_table(r, rows, source="reference"):
    cols = [("label", "label", None), ("f_a", "reduced [Hz]", ".2f"), ("f_b", "FE [Hz]", ".2f"),
            ("error_pct", "(reduced - FE)/FE [%]", "signed"), ("mac", "MAC", ".4f")]
    if any(row.get("exact") is not None for row in rows):
        cols.append(("exact", "exact [Hz]", ".2f"))
    for c, name in (("analytical", "analytical"), ("fem", "FEM"), ("experiment", "exp.")):
        if any(row.get(c) is not None for row in rows):
            cols.append((c, f"{source} {name} [Hz]", ".0f"))
    if any(row.get("test") is not None for row in rows):  # a modal test's modes, paired by MAC
        cols += [("test", "test exp. [Hz]", ".2f"), ("test_error_pct", "(reduced - test)/test [%]", "signed")]
    out = []
    for row in rows:
        if min(x for x in (row.get("f_a"), row.get("f_b")) if x is not None) > 1.5 * r.band_hz:
            continue
        out.append([row.get(k) or "" if f is None else signed_text(row.get(k)) if f == "signed" else fmt_value(row.get(k), f)
                    for k, _, f in cols])
    return [h for _, h, _ in cols], out


def step_paper_reading(case, progress, folder, state):
    from diskxval.compare.tables import reference_source
    from . import findings as fnd
    if not studies.has_reading(case):
        from diskxval.errors import CaseError
        raise CaseError(f"--steps paper: case {case.name!r} carries no reference rows in a Ritz column "
                        "(reference.ritz_columns); there is nothing to read")
    with progress.step("reference reading"):
        pr = studies.paper_reading(case, progress)
    src = reference_source(case.reference)
    fit = studies.reading_case(case)
    tol = tolerance(case, "paper_fit_pct")
    found = fnd.reading_findings(case, pr, tol)
    results = {"paper_reading": pr, "findings": list(state.get("findings", [])) + found}
    sec = Section(f"Reading of the {src}'s {pr['column']} column (case {pr['case']})")
    sec.text = (f"Case {fit.name}: {fit.description} Its reduced model ({settings_text(fit, 'reduced')}) is matched "
                f"to the {src}'s {pr['column']} values by the tables' rule; error = (ours - {src})/{src}.\n\n"
                + "\n\n".join(f["text"] for f in found))
    sec.tables.append(Table(["table", "system", "row", f"{src} {pr['column']} [Hz]", f"{pr['case']} reduced [Hz]",
                             "our label", f"(ours - {src})/{src} [%]"],
                            [[r["table"], r["system"], r["label"], fmt_value(r["paper_hz"], ".0f"), fmt_value(r["ours_hz"]),
                              r.get("ours_label", "-"), signed_text(r["error_pct"])] for r in pr["rows"]]))
    scope = case.reference.get("reading_tables") or sorted({r["table"] for r in pr["rows"]})
    errs = [r["error_pct"] for r in pr["rows"] if r["table"] in scope]
    missing = sum(e is None for e in errs)
    sec.checks.append(Check(f"{pr['case']} reproduces {src} Tables {', '.join(scope)}",
                            f"largest |ours - {src}| / {src} over {len(errs)} values ({missing} without a mode, "
                            "which fails)", studies.max_abs(errs), tol, "%"))
    return [sec], results


def campbell_agreement(both) -> dict:
    """Per branch pair (MAC at the top speed, kept as ``mac``): signed worst (reduced - FE)/FE over the FE speeds [%].

    A branch lost by either tracker at one of those speeds gives ``None`` (a failure, never dropped);
    branches of either model with no partner are counted.
    """
    if len(both.tracked) < 2:
        return {"pairs": [], "unpaired_reduced": [], "unpaired_fem": []}
    ta, tb = both.tracked
    pairs = both.branch_pair_macs()
    out = []
    for a, b, mac in pairs:
        fa = np.interp(tb.speeds, ta.speeds, ta.freq[a])
        rel = 100 * (fa - tb.freq[b]) / tb.freq[b]
        vals = [float(v) if math.isfinite(v) else None for v in rel]
        out.append({"branches": [a, b], "label": ta.labels[a][0], "mac": mac, "worst_pct": studies.worst(vals),
                    "max_abs_pct": studies.max_abs(vals)})
    pa, pb = {a for a, _, _ in pairs}, {b for _, b, _ in pairs}
    return {"pairs": out, "unpaired_reduced": [ta.labels[k][0] for k in range(ta.n_branches) if k not in pa],
            "unpaired_fem": [tb.labels[k][0] for k in range(tb.n_branches) if k not in pb]}


def step_campbell(case, progress, folder, state, fem_speeds: int = 11):
    from diskxval.compare.models import build_model
    from .campbell import default_fmax, run_campbell
    from diskxval.case import parse_speed_range
    speeds = parse_speed_range(case.speeds.campbell, "speeds.campbell", case.speeds.max_rpm)
    sec = Section("Campbell diagram of the full system: reduced (solid) and FE (dashed)")
    fmax = default_fmax(build_model(case, "full", "reduced", progress, speeds).solve(float(speeds[0])))
    fspeeds = np.linspace(speeds[0], speeds[-1], fem_speeds)

    def sweep(model):
        with progress.step(f"campbell: {model}"):
            if model == "reduced":
                return run_campbell(case, "full", "reduced", speeds, fmax=fmax, progress=progress)
            # the FE's 11 speeds check the reduced branches; its events are read off them (no extra certified solves)
            return run_campbell(case, "full", "fem", fspeeds, fmax=fmax, progress=progress, refine_events=False)
    # the two sweeps are independent: side by side where validate lends a core (diskxval.solve_pool)
    red, fe = ordered_map(sweep, ("reduced", "fem"))
    both = red.merged(fe)  # keeps both models' critical speeds, instability zones and end modes
    both.plot(folder / "campbell_full.png")
    (folder / "campbell_full.csv").write_text(both.csv())
    agree = campbell_agreement(both)
    results = {"campbell": {**both.to_dict(), "agreement": agree}}
    tr, tf = red.tracked[0], fe.tracked[0]
    sec.figures.append(("campbell_full.png", f"Campbell diagram, system full, {speeds[0]:g}-{speeds[-1]:g} rpm "
                        f"({settings_text(case)}): colour = dominant part, circles = veerings, x = crossings, "
                        "dotted = excitation orders"))

    def speeds_text(t, asked):
        k = len(t.refined_speeds)
        return f"{asked} requested speeds" + (f" plus {k} added by the tracker's refinement" if k else "")
    veer = [(t.model, v) for t in (tr, tf) for v in t.veerings]
    vtext = ("No veering was found in this range." if not veer else
             "Veerings found (two branches approach and exchange character): "
             + "; ".join(f"{m} {' / '.join(v.labels_before)} near {v.speed_rpm:.0f} rpm, least gap {v.gap_hz:.2f} Hz "
                         f"at {v.freq_hz:.1f} Hz" for m, v in veer) + " (the reduced model's events are placed by "
             "extra solves, the FE's read off its speeds: a check of the branches, not of the event speeds).")
    sec.text = (f"The reduced model is solved at {speeds_text(tr, len(speeds))} "
                f"({len(tr.speeds)} in all), the FE model at {speeds_text(tf, fem_speeds)} ({len(tf.speeds)} in all); "
                "branches are followed by MAC between neighbouring speeds and paired between the models by MAC at "
                f"the top speed. Errors are (reduced - FE)/FE at the FE's speeds. {vtext}\n\n"
                + "\n\n".join([red.summary(), fe.summary()]))
    sec.tables.append(Table(["branch (label at rest)", "signed worst (reduced - FE)/FE over the FE speeds [%]"],
                            [[e["label"], signed_text(e["worst_pct"], 3)] for e in agree["pairs"]]))
    n_un = len(agree["unpaired_reduced"]) + len(agree["unpaired_fem"])
    sec.checks.append(Check("Campbell: reduced vs FE branches", f"largest |reduced - FE| / FE over {len(tf.speeds)} FE "
                            f"speeds, {len(agree['pairs'])} branch pairs (a lost branch fails)",
                            studies.max_abs([e["max_abs_pct"] for e in agree["pairs"]]),
                            tolerance(case, "campbell_error_pct"), "%"))
    sec.checks.append(Check("Campbell: every branch paired", f"count: {n_un} branches without a partner at the top "
                            "speed, required 0", float(n_un), 0.0, "branches"))
    return [sec], results


def step_pivot(case, progress, folder, state):
    from diskxval.case import parse_speed_range
    top = float(parse_speed_range(case.speeds.campbell, "speeds.campbell", case.speeds.max_rpm)[-1])
    edges = case.baseplate.edges
    theorem = studies.doubly_symmetric(edges)
    with progress.step("pivot: coupling (sweep engine)"):
        out = studies.pivot_couplings(case, (0.0, top), progress=progress)
    results = {"pivot": {"doubly_symmetric": theorem, "rows": out}}
    sec = Section("Pivot position: axial-rocking coupling with the foot at the plate centre")
    sec.tables.append(Table(["model", "speed [rpm]", "coupling, centre foot", "coupling, case foot"],
                            [[o["model"], f"{o['speed_rpm']:.0f}", f"{o['coupling_centre']:.2e}",
                              f"{o['coupling_case']:.2e}"] for o in out],
                            caption=f"coupling = largest min(axial, rocking) kinetic-energy share over the modes "
                                    f"({settings_text(case)}; centre = (La/2, Lb/2))"))
    if theorem:
        sec.text = (f"The edges {edges} are symmetric about both centre lines of the plate, so every plate mode has "
                    "either zero slope or zero deflection at the centre: a foot there cannot couple the axial and "
                    "rocking motions. Checked for both models at rest and at the top Campbell speed.")
        sec.checks += [Check(f"centre foot decouples ({o['model']}, {o['speed_rpm']:.0f} rpm)",
                             "largest min(axial, rocking) energy share", o["coupling_centre"],
                             tolerance(case, "pivot_coupling")) for o in out]
    else:
        sec.text = (f"The edges {edges} are not symmetric about both centre lines, so a centre foot need not "
                    "decouple the axial and rocking motions; the coupling is reported, not checked.")
    return [sec], results


def step_convergence(case, progress, folder, state):
    from diskxval.exact import annulus_frequency
    from .convergence import run_convergence
    sec = Section("Convergence studies")

    def exact(lab):
        return annulus_frequency(case.disk, lab.n, lab.s) if lab.part == "disk" else None
    from diskxval.reduced import choose_sizes
    from diskxval.compare.models import fe_modal_baseplate
    sized = fe_modal_baseplate(case, "full")   # a general plate: the FE's modal baseplate, as the at-rest tables used
    r = choose_sizes(sized, "full").apply(sized).reduced
    radial = sorted({s for s in (1, 2, 3, 4, 6) if s < r.radial} | {r.radial})
    plates = sorted({p for p in (4, 8, 16, 32) if p < r.plate_modes} | {r.plate_modes})
    h0 = case.fem.mesh_size
    elements = [case.fem.element] + [e for e in ("morley", "argyris") if e != case.fem.element][:1]
    other = "beam" if r.plate_basis == "legendre" else "legendre"   # issue 14: both plate bases' curves
    others = (16, 32, 64, 128) if other == "beam" else plates
    if r.plate == "modal":   # component mode synthesis: kept modes N, with and without the residual flexibility
        plate_plan = [("full", "reduced", f"reduced.plate_modes {plates} (modal baseplate + residual flexibility)",
                       [[f"reduced.plate_modes={p}"] for p in plates], 8, None),
                      ("full", "reduced", f"reduced.plate_modes {plates} (modal baseplate, no residual, for comparison)",
                       [["reduced.residual=false", f"reduced.plate_modes={p}"] for p in plates], 8, None)]
    else:
        plate_plan = [("full", "reduced", f"reduced.plate_modes {plates} ({r.plate_basis} basis)",
                       [[f"reduced.plate_modes={p}"] for p in plates], 8, None),
                      ("full", "reduced", f"reduced.plate_modes {list(others)} ({other} basis, for comparison)",
                       [[f"reduced.plate_basis={other}", f"reduced.plate_modes={p}"] for p in others], 8, None)]
    plan = [("disk", "reduced", f"reduced.radial {radial}", [[f"reduced.radial={s}"] for s in radial], 7, exact),
            *plate_plan]
    plan += [("disk", "fem", f"fem.mesh_size h0 x (2, 1.41, 1), {e}",
              [[f"fem.element={e}", f"fem.mesh_size={h0 * f!r}"] for f in (2.0, 1.41, 1.0)], 7, exact)
             for e in elements]
    def ladder_study(item):
        system, model, param, ladder, n, ex = item
        with progress.step(f"convergence: {model} {system} over {param}"):
            return run_convergence(case, system, model, ladder, n_track=n, exact=ex, parameter=param, progress=progress)
    studies_ = list(ordered_map(ladder_study, plan))  # independent ladders: on a spare core (diskxval.solve_pool)
    results = {"convergence": [s.to_dict() for s in studies_]}
    for k, s in enumerate(studies_):
        name = f"convergence_{k}_{s.model}_{s.system}.png"
        s.plot(folder / name)
        sec.figures.append((name, f"{s.model} {s.system}: relative error vs DOFs over {s.parameter}"))
        sec.tables.append(Table(["mode", "last rung [Hz]", "observed order", "extrapolated [Hz]",
                                 "extrapolation error estimate [Hz]", "exact [Hz]"],
                                [[m.label, fmt_value(m.values[-1], ".3f"), fmt_value(m.order), fmt_value(m.extrapolated, ".3f"),
                                  fmt_value(m.error_estimate, ".2e"), fmt_value(m.exact, ".3f")] for m in s.modes],
                                caption=f"{s.model} {s.system} over {s.parameter}: DOFs {list(s.dofs)}"))
    sec.text = (f"The last rung of each ladder is the case's own setting (reduced: {r.radial} radial functions, "
                f"{r.plate_modes} plate modes of the {r.plate_basis} basis, the one validated here, with the {other} "
                f"basis's ladder for comparison; FE: {mm_text(h0)}), the one the at-rest tables use. The reduced radial "
                "basis is compared with the exact annulus; the plate-mode ladder has no exact value (its table gives "
                f"the extrapolated frequencies). FE ladders: {', '.join(elements)} at h0 x (2, 1.41, 1), h0 = "
                f"{mm_text(h0)}; the element validated in this report is {case.fem.element}.")
    for s, e in zip([s for s in studies_ if s.model == "fem"], elements):
        errs = [m.error_to_exact for m in s.modes if m.exact]
        if e == "morley":  # nonconforming: eigenvalues converge at order 2 in h (a theorem for this element)
            orders = [m.order for m in s.modes if math.isfinite(m.order)]
            sec.checks.append(Check("FE morley: observed order in h", f"|median observed order - 2| over {len(orders)} "
                                    f"of {len(s.modes)} disk modes", abs(float(np.median(orders)) - 2) if orders
                                    else float("nan"), tolerance(case, "fem_order")))
        grows = sum(1 for er in errs if not all(b < a for a, b in zip(er, er[1:])))
        sec.checks.append(Check(f"FE {e}: error to exact falls with h", f"count: {grows} of {len(errs)} disk modes "
                                "whose error to the exact annulus does not fall on every refinement, required 0",
                                float(grows), 0.0, "modes"))
        if e == case.fem.element:
            sec.checks.append(Check(f"FE {e}: finest rung vs exact", "largest |FE - exact| / exact at h0 over "
                                    f"{len(errs)} disk modes", studies.max_abs([100 * er[-1] for er in errs]),
                                    tolerance(case, "exact_fem_pct"), "%"))
    return [sec], results


def step_images(case, progress, folder, state):
    from .image_checks import verify_mode_image
    from .images import plotter_pool, render_pair
    from .png_writer import background_writes
    sec = Section("Mode shapes: reduced (left) and FE (right)")
    if "at_rest" not in state:  # images draw the pairs found at rest
        step_at_rest(case, progress, folder, state)
    at_rest = state["at_rest"]
    checked = []
    # one window per layout for all the pictures: a new one's first render costs several times a later one's
    # and each PNG encoded on a writer thread while the next picture is drawn (png_writer; the same bytes)
    with progress.step("images"), plotter_pool(), background_writes():
        for system, limit in (("disk", 7), ("base", 4), ("full", 8)):
            r = at_rest[system]
            cmp = r.comparison
            for p in r.in_band()[:limit]:
                name = f"images/{system}_{p.a_index:02d}_{p.b_index:02d}.png"
                fe = cmp.aligned_b(p)  # the FE member of a repeated pair turned onto the reduced shape
                render_pair(cmp.modes_a, p.a_index, fe, 0, folder / name)
                lab = cmp.modes_a.labels[p.a_index].text
                sec.figures.append((name, f"{system}: {lab}, reduced {p.freq_a:.1f} Hz, FE {p.freq_b:.1f} Hz, "
                                    f"MAC {p.mac:.3f}"))
                # the plan view is only read back, not published: its pixels, never a file (no PNG encoded)
                top = render_pair(cmp.modes_a, p.a_index, fe, 0, None, view="top", antialias=False)
                v = verify_mode_image(top, cmp.modes_a, p.a_index, pair=True, column=0, other=fe)
                checked.append({"system": system, "image": name, "label": lab,
                                **{k: (list(x) if isinstance(x, tuple) else x) for k, x in v.items()}})
    results = {"images": checked}
    bad = sum(not c["ok"] for c in checked)
    tol = tolerance(case, "image_mismatch")
    sec.text = (f"Each pair ({settings_text(case)}) is drawn twice: an oblique view for people and a plan view that "
                "the report reads back (colour -> sign of w) to count nodal diameters and plate half-waves, checked "
                "against the label.")
    what = "count differs from the label"
    if case.baseplate.shape != "rectangle":  # a general plate's label has no half-wave count (docs/images.md)
        from .image_checks import SIGN_AGREEMENT, SIGN_DEAD_BAND
        sec.text += (" The general baseplate is drawn as it is (its outline less its holes: the reduced model's "
                     "modal plate on a mesh of the plate, the FE on its own mesh), with the foot patch and the disk's "
                     "outline in grey and the point supports as green discs (rigid) or rings (springs). Its modes "
                     "are labelled 'baseplate #k', with no half-wave count to check: the plate's plan view is "
                     "checked instead for no colour in its holes or outside its outline, and for its read-back "
                     f"sign pattern agreeing with its model's own field and with the other model's panel (at least "
                     f"{100 * SIGN_AGREEMENT:.0f} % of the samples above {SIGN_DEAD_BAND:g} of the peak in both); "
                     "the disk's nodal diameters are counted as on the rectangle.")
        what = "differs from the label (disk) or from its field and the other panel (plate)"
    sec.checks.append(Check("images show the labelled mode", f"count: {bad} of {len(checked)} images whose read-back "
                            f"{what}, required {tol:g}", float(bad), tol, "images"))
    return [sec], results
