"""The ``thickness`` step of ``diskxval validate``: the baseplate-thickness sweep from thin to rigid, its figure,
text and the thick-plate check (the study: :mod:`diskxval.workflows.thickness_study`).
"""
from __future__ import annotations

import math

import numpy as np

from diskxval.io import atomic_path

from . import studies
from .report import Check, Section, Table
from .validate_text import fmt_value, mm_text, settings_text, signed_text, tolerance
from .figure_agg import tight_layout


def _plot_thickness(path, red, fe, plan):
    from .figure_agg import subplots  # no pyplot: the caller's backend and figure list are untouched
    fig, ax = subplots(figsize=(7, 4.8))
    # reduced: tracked branches, joined; FE: a few thicknesses far apart, markers only (a line would invent the
    # curve between them)
    for sweep, style, colour, name in ((red, "-", "C0", "reduced"), (fe, "none", "C3", "FE")):
        H = np.array(sweep["thickness_m"]) * 1e3
        for k, b in enumerate(sweep["branches"]):
            F = np.array([np.nan if f is None else f for f in b["hz"]])
            ax.plot(H, F, ls=style, marker="o" if name == "reduced" else "s", ms=3 if name == "reduced" else 6,
                    mfc="none", color=colour, lw=1,
                    label=("reduced, tracked branches" if name == "reduced" else "FE, paired with the reduced "
                           "branches by MAC") if k == 0 else None)
    for k, f in enumerate(red["rotor_hz"]):
        ax.axhline(f, ls=":", color="0.4", lw=0.8, label="reduced, rigid base" if k == 0 else None)
    ax.axvline(plan["h_case"] * 1e3, color="0.6", lw=0.8)
    ax.set_xscale("log")
    lo, hi = plan["reduced"][0] * 1e3, plan["reduced"][-1] * 1e3
    ticks = [t for t in (0.1, 0.2, 0.3, 0.5, 1, 2, 3, 5, 10, 20, 30, 50) if lo * 0.999 <= t <= hi * 1.001]
    ax.set_xticks(ticks, [f"{t:g}" for t in ticks])
    ax.minorticks_off()
    ax.set_xlabel("baseplate thickness [mm] (grey line: the case's)" if not plan.get("general") else
                  "plate's own h [mm]; all its thicknesses x one factor (grey line: the case's)")
    ax.set_ylabel("frequency [Hz]")
    ax.set_title("Full system at rest vs baseplate thickness")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    tight_layout(fig)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=120)


def step_thickness(case, progress, folder, state):
    """Baseplate thickness from thin to rigid: tracked branches, FE points, the thick-plate limit.

    A general plate is swept by one factor on every thickness (:func:`studies.thickness_scaled`), and the
    thick-plate rows are checked against the rigid base only when its rigid supports hold the plate by
    themselves and its foot is at least ``RIGID_RATIO_MIN`` times stiffer than the rotor's supports; a plate
    resting on springs keeps their compliance however thick it is, so its rows are reported and the text
    says why.  A mesh file whose ``thickness`` field sets the plate's thickness is not run (the section says so).
    """
    why = studies.thickness_unscalable(case)
    if why:   # a mesh file's own thickness field: nothing to scale through the case (docs/baseplates.md)
        sec = Section("Baseplate thickness")
        sec.text = f"Not run: {why} (docs/baseplates.md, \"Thickness study on a general plate\")."
        return [sec], {"thickness_sweep": {"not_run": why}}
    plan = studies.thickness_plan(case, progress=progress)

    with progress.step("thickness sweep"):
        sweep = studies.thickness_sweep(case, plan["reduced"], plan["fem"], progress=progress)
    red, fe = sweep["reduced"], sweep["fem"]
    results = {"thickness_sweep": {"plan": plan, **sweep}}
    _plot_thickness(folder / "thickness_sweep.png", red, fe, plan)
    sec = Section("Baseplate thickness")
    k = plan["stiffness_case"]
    sec.figures.append(("thickness_sweep.png", f"Lowest {len(red['branches'])} branches of the full system vs "
                        f"baseplate thickness: reduced branches tracked by MAC between neighbouring thicknesses "
                        f"({len(red['thickness_m'])} incl. the tracker's extra points), FE points paired with the "
                        f"reduced modes by MAC at {len(fe['thickness_m'])} thicknesses ({settings_text(case)}); "
                        "dotted: rigid base" + ("; every thickness of the plate scaled by one factor, the axis the "
                                                "plate's own h" if plan.get("general") else "")))
    h_r = plan["h_rigid"]
    ok = plan["ratio"] >= studies.RIGID_RATIO_MIN
    if plan.get("general"):
        ok = ok and plan["supports"]["holds"]
        sec.text = _general_text(case, plan, red, k, h_r, ok)
    else:
        sec.text = (f"The sweep runs from {mm_text(plan['reduced'][0])} ({studies.THIN_FACTOR:g} x the case's "
                    f"{mm_text(plan['h_case'])}) to {mm_text(h_r)}. At the case's thickness the plate under the foot has axial "
                    f"stiffness {k['axial']:.3g} N/m and tilt stiffness {k['tilt']:.3g} N m/rad (modal sum of the reduced "
                    f"plate), {plan['ratio_case']:.3g} x the rotor's supports (kz = {case.rotor.kz:.3g} N/m, k_theta = "
                    f"{case.rotor.k_theta:.3g} N m/rad, the softer ratio); plate stiffness grows as h^3, so at "
                    f"{mm_text(h_r)} it is {plan['ratio']:.3g} x"
                    + (f" (the target {plan['target_ratio']:g} x would need a plate beyond the thin-plate limit "
                       f"min(La, Lb)/5 = {mm_text(plan['limit'])}; the sweep stops at 95 % of it)" if plan["capped"] else "")
                    + ". " + (f"That plate is taken as rigid: each rigid-base mode is compared with the full-system mode "
                              "there whose disk and spindle motion it is (shape match, not labels)." if ok else
                              f"That is less than {studies.RIGID_RATIO_MIN:g} x, so the plate cannot be called rigid: the "
                              "rigid-base differences are reported, not checked."))
    rows = [[r_["label"], fmt_value(r_["rotor_hz"]), fmt_value(r_["full_hz"]), signed_text(r_["error_pct"], 4),
             fmt_value(f_["full_hz"]), signed_text(f_["error_pct"], 4)] for r_, f_ in zip(red["rigid"], fe["rigid"])]
    sec.tables.append(Table(["rigid-base mode (reduced)", "rigid base [Hz]", f"reduced at {mm_text(h_r)} [Hz]",
                             "(full - rigid)/rigid [%]", f"FE at {mm_text(h_r)} [Hz]", "FE (full - rigid)/rigid [%]"],
                            rows, caption=f"thickest plate vs rigid base; rigid base from each model's rotor system"
                            + ("" if ok or not plan.get("general") else " (reported, not checked: see the text)")))
    factor = f"factor {plan['factor_rigid']:.4g} on every thickness; " if plan.get("general") else ""
    if ok:
        sec.checks += [Check(f"thick plate -> rigid base ({m})", f"largest |full - rotor| / rotor at h_B = {mm_text(h_r)} "
                             f"({factor}{plan['ratio']:.3g} x the supports' stiffness; a missing mode fails)",
                             studies.rigid_limit_error_pct(s), tolerance(case, "thick_base_pct"), "%")
                       for m, s in (("reduced", red), ("FE", fe))]
    return [sec], results


def _general_text(case, plan, red, k, h_r, ok) -> str:
    """The section's text on a general plate: the factor, the files, the stiffness measured, the decision."""
    p, sup, s_r = case.baseplate, plan["supports"], plan["factor_rigid"]
    regions = sorted({r.h for r in p.regions if not math.isnan(r.h)})
    text = (f"One factor s scales every thickness of the plate, its own h and each region's that sets one"
            + (f" ({', '.join(mm_text(h) for h in regions)} at the case's thickness)" if regions else " (no region "
               "sets one)")
            + f", from s = {studies.THIN_FACTOR:g} to s = {s_r:.4g}: the axis is the plate's own h, "
            f"{mm_text(plan['reduced'][0])} to {mm_text(h_r)} (the case's {mm_text(plan['h_case'])}). The reduced "
            f"model's baseplate is modal at every thickness: "
            + (f"the modal file the FE writes for each plate ({red['fe_baseplate_solves']} FE solves of the "
               "baseplate alone, one per thickness the tracker visited, its probes included; the FE points reuse "
               "them)" if sup["springs"] else
               "the FE's file of the case's plate scaled exactly (no support is a spring, so the stiffness goes as "
               "s^3 and the mass as s: frequencies x s, mass-normalised shapes x s^-1/2, static flexibility x "
               f"s^-3), one FE solve for all {red['thicknesses_visited']} thicknesses the tracker visited")
            + f". At the case's thickness the plate under the foot has axial stiffness "
            f"{k['axial']:.3g} N/m and tilt stiffness {k['tilt']:.3g} N m/rad (the FE's static flexibility at the "
            f"foot{', springs included' if sup['springs'] else ''}), {plan['ratio_case']:.3g} x the rotor's "
            f"supports (kz = {case.rotor.kz:.3g} N/m, k_theta = {case.rotor.k_theta:.3g} N m/rad, the softer "
            f"ratio); at s = {s_r:.4g} it is {plan['ratio']:.3g} x"
            + (", measured on that plate's file" if sup["springs"] else ""))
    if abs(plan["ratio"] - plan["ratio_law"]) > 1e-6 * plan["ratio_law"]:
        text += f" (the h^3 law of a plate on rigid supports would give {plan['ratio_law']:.3g} x)"
    if not sup["holds"]:
        text += (f". The sweep goes up to where the thickest part ({mm_text(plan['h_thickest'])} at the case's "
                 f"thickness) reaches 95 % of the thin-plate limit min(box sides)/5 = {mm_text(plan['limit'])}")
    elif plan["capped"]:
        text += (f" (the target {plan['target_ratio']:g} x would need the thickest part, "
                 f"{mm_text(plan['h_thickest'])} at the case's thickness, beyond the thin-plate limit "
                 f"min(box sides)/5 = {mm_text(plan['limit'])}; the sweep stops at 95 % of it)")
    text += ". "
    if not sup["holds"]:
        b = sup["bound"]
        bound = ("nothing holds one of its rigid-body motions, so the foot has no stiffness in it at all"
                 if sup["bound_ratio"] == 0 else
                 f"a rigid plate on them would give the foot at most {b['axial']:.3g} N/m and {b['tilt']:.3g} "
                 f"N m/rad, {sup['bound_ratio']:.3g} x the rotor's supports")
        return text + (f"The rigid supports alone do not hold the plate ({sup['why']}): however thick, it stays a "
                       f"body on its springs, and {bound}. A thick plate on compliant supports is no rigid base, so "
                       "the rigid-base differences below are reported, not checked: they show what the springs "
                       "and the bearings leave.")
    if ok:
        return text + (f"The rigid supports alone hold the plate ({sup['why']}) and the foot is at least "
                       f"{studies.RIGID_RATIO_MIN:g} x stiffer than the rotor's supports, so that plate is taken as "
                       "rigid: each rigid-base mode is compared with the full-system mode there whose disk and "
                       "spindle motion it is (shape match, not labels).")
    return text + (f"The rigid supports alone hold the plate ({sup['why']}), but {plan['ratio']:.3g} x is less than "
                   f"{studies.RIGID_RATIO_MIN:g} x, so the plate cannot be called rigid: the rigid-base differences "
                   "are reported, not checked.")
