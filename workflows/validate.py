"""``diskxval validate``: every study for one case, PASS/FAIL per check, one report folder.

Steps (each timed, progress on stderr): the four systems at rest with both
models; the paper reading; a Campbell sweep of the full system with both
models; the baseplate-thickness sweep (paper Fig. 5); the pivot-position check;
convergence studies; mode-shape images.  Output (``index.html``,
``report.md``, ``results.json``, ``timings.json``, figures) is staged, then each
file is renamed into ``out``; files of the previous run not made again are
removed, a user's own files are never touched (:class:`diskxval.io.OwnedFolder`),
and an interrupted run keeps the old report.  Exit code: 0 all checks pass,
1 a check failed, 2 bad input, 3 a numerical failure.
"""
from __future__ import annotations

import math
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from diskxval.case import SYSTEMS, Case
from diskxval.io import OwnedFolder, atomic_path
from diskxval.progress import SILENT, Progress

from . import studies
from .report import Check, Report, Section, Table

#: default tolerances; a case's ``[checks]`` table overrides any of them
DEFAULT_CHECKS = {
    "at_rest_error_pct": 1.0,      # reduced vs FE, every paired mode in band, %
    "at_rest_mac": 0.1,            # 1 - smallest MAC of an in-band pair
    "unpaired": 0.5,               # in-band modes left unpaired (count)
    "exact_reduced_pct": 0.05,     # reduced disk vs exact Bessel annulus, %
    "exact_fem_pct": 0.5,          # FE disk vs exact Bessel annulus, %
    "paper_fit_pct": 1.0,          # paper-fit reading vs the paper's Analytical column, %
    "campbell_error_pct": 2.0,     # reduced vs FE tracked branches over the sweep, %
    "thick_base_pct": 0.5,         # thickest plate vs rigid base, %
    "pivot_coupling": 1e-6,        # min(axial, rocking) energy share with a centre foot
    "fem_order": 0.5,              # |observed Morley order - 2|
    "image_mismatch": 0.5,         # images whose read-back nodal count differs from the label (count)
}


def tolerance(case: Case, name: str) -> float:
    return float(case.checks.get(name, DEFAULT_CHECKS[name]))


def _fmt(x, spec=".2f"):
    return "-" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, spec)


# ----------------------------------------------------------------------------- steps
def step_at_rest(case, progress, folder, state):
    results = {}
    sec = (Section("Natural frequencies at rest: reduced vs FE, with the paper's columns"))
    sec.text = ("Each system is solved at 0 rpm by both models; modes are paired by MAC on common observation "
                "points (repeated cos/sin pairs as subspaces, see docs/compare.md). The paper's Analytical / FEM / "
                "Experiment values are attached to the matching rows (Tables 3(a), 3(b), 4); 'exact' is the "
                "Bessel-function annulus (system disk) or the closed-form simply supported plate. Checks apply "
                "below the band limit, where both models represent every mode.")
    results["at_rest"] = {}
    out = state.setdefault("at_rest", {})
    for system in SYSTEMS:
        with progress.step(f"at rest: {system}"):
            r = studies.at_rest(case, system, progress)
        out[system] = r
        results["at_rest"][system] = r.to_dict()
        sec.tables.append(Table(*_comparison_table(r), caption=f"System {system} at rest (band <= {r.band_hz:.0f} Hz)"))
        sec.checks += [
            Check(f"{system}: frequency agreement", f"largest |FE - reduced| / reduced over {len(r.in_band())} "
                  "in-band pairs", r.max_error_pct(), tolerance(case, "at_rest_error_pct"), "%"),
            Check(f"{system}: shape agreement", "1 - smallest in-band pair MAC", 1 - r.min_mac(),
                  tolerance(case, "at_rest_mac")),
            Check(f"{system}: nothing unpaired", "in-band modes left unpaired", float(len(r.unpaired_in_band())),
                  tolerance(case, "unpaired")),
        ]
        if system == "disk":
            sec.checks += [
                Check("disk: reduced vs exact", "largest error of the reduced disk vs the Bessel annulus",
                      studies.max_abs(r.exact_errors_pct("a")), tolerance(case, "exact_reduced_pct"), "%"),
                Check("disk: FE vs exact", "largest error of the FE disk vs the Bessel annulus",
                      studies.max_abs(r.exact_errors_pct("b")), tolerance(case, "exact_fem_pct"), "%")]
    return [sec], results


def _comparison_table(r):
    header = ["label", "reduced [Hz]", "FE [Hz]", "error %", "MAC", "exact [Hz]", "paper analytical", "paper FEM",
              "paper exp."]
    rows = []
    for row in r.comparison.rows(r.exact):
        if min(x for x in (row.get("f_a"), row.get("f_b")) if x is not None) > 1.5 * r.band_hz:
            continue
        rows.append([row.get("label", ""), _fmt(row.get("f_a")), _fmt(row.get("f_b")), _fmt(row.get("error_pct")),
                     _fmt(row.get("mac"), ".4f"), _fmt(row.get("exact"), ".2f"), _fmt(row.get("analytical"), ".0f"),
                     _fmt(row.get("fem"), ".0f"), _fmt(row.get("experiment"), ".0f")])
    return header, rows


def _pct(ref, n, ex) -> str:
    v = ref.get(("disk", n, 0), {}).get("fem")
    return "-" if v is None else f"{100 * (v - ex[n]) / ex[n]:+.1f} %"


def _paper_differences(case, pr) -> str:
    """What differs from the paper and why, in words, with this run's numbers."""
    from diskxval.exact import annulus_frequency
    d = case.disk
    ex = {n: annulus_frequency(d, n, 0) for n in range(4)}
    ref = {(r.get("system"), r.get("n"), r.get("s")): r for r in case.reference.get("rows", []) if "n" in r}
    def col(n, c):
        v = ref.get(("disk", n, 0), {}).get(c)
        return f"{v:.0f}" if v is not None else "-"
    fit_err = studies.max_abs([r["error_pct"] for r in pr["rows"] if r["table"] in ("3a", "4")])
    return (
        f"Disk (Table 3(a)). With the printed properties (E = {d.E / 1e9:g} GPa) the exact clamped-free annulus gives "
        f"(0,0) {ex[0]:.1f}, (0,1) {ex[1]:.1f}, (0,2) {ex[2]:.1f}, (0,3) {ex[3]:.1f} Hz, and both our models converge to "
        f"these. The paper's FEM column ({col(0, 'fem')}, {col(1, 'fem')}, {col(2, 'fem')}, {col(3, 'fem')}) agrees for "
        f"n <= 1 and is {_pct(ref, 2, ex)} and {_pct(ref, 3, ex)} off for n = 2, 3 (its mesh is unknown). Its Analytical column ({col(0, 'analytical')}, "
        f"{col(1, 'analytical')}, {col(2, 'analytical')}, {col(3, 'analytical')}) lies below the converged plate-theory "
        "values: a one-function Ritz estimate is an upper bound, so the paper cannot have used E = 2.5 GPa there. "
        f"The case paper-fit (E = 2.4 GPa, rotor totals including the disk, the CCCC plate by its (1,1) and (2,1) "
        f"modes only, a point foot at xi = zeta = Lb/2, one radial function per n) reproduces every Table 3(a) and "
        f"Table 4 Analytical number within {fit_err:.2f} % (table below; docs/reduced.md).\n\n"
        "Baseplate (Table 3(b)). The paper's eq. 17 names simply supported sines, but its Analytical (1,1) = 972 Hz "
        "is an all-clamped plate (ours: CCCC, see the base table above). Its FEM and experiment rows for the higher "
        "modes belong to the real plate, clamped on its long sides in a jig, which the case does not model "
        "(edges can be set per side: --set baseplate.edges=...); those rows are shown, not checked.\n\n"
        "Flexible base (Table 4). The paper's rocking and axial frequencies on the flexible plate (414, 417, 402, 583) "
        "come from a 2-mode plate with a point foot: refining either model with a point foot lowers the rocking "
        "frequency without limit (a moment on a Kirchhoff plate point has no finite stiffness, see the convergence "
        "study). With the converged 60-mode plate and the case's finite foot the numbers above are what plate "
        f"theory gives; they depend on the foot size ({case.joint.foot * 1e3:g} mm here), which the paper does not state.")


def step_paper_reading(case, progress, folder, state):
    with progress.step("paper reading"):
        pr = studies.paper_reading(progress)
    results = {"paper_reading": pr}
    sec = (Section("How the paper's Analytical column is reproduced (case paper-fit)"))
    sec.text = _paper_differences(case, pr)
    sec.tables.append(Table(["table", "system", "row", "paper analytical [Hz]", "paper-fit reduced [Hz]", "our label",
                             "error %"],
                            [[r["table"], r["system"], r["label"], _fmt(r["paper_hz"], ".0f"), _fmt(r["ours_hz"]),
                              r.get("ours_label", "-"), _fmt(r["error_pct"])] for r in pr["rows"]]))
    t34 = [r["error_pct"] for r in pr["rows"] if r["table"] in ("3a", "4")]
    sec.checks.append(Check("paper-fit reproduces Tables 3(a), 4", "largest |paper-fit - paper analytical| / paper",
                            studies.max_abs(t34), tolerance(case, "paper_fit_pct"), "%"))
    return [sec], results


def step_campbell(case, progress, folder, state, fem_speeds: int = 11):
    from .campbell import run_campbell
    from diskxval.case import parse_speed_range
    speeds = parse_speed_range(case.speeds.campbell, "speeds.campbell", case.speeds.max_rpm)
    results = {}
    sec = (Section("Campbell diagram of the full system: reduced (solid) and FE (dashed)"))
    with progress.step("campbell: reduced"):
        red = run_campbell(case, "full", "reduced", speeds, progress=progress)
    fspeeds = np.linspace(speeds[0], speeds[-1], fem_speeds)
    with progress.step("campbell: FE"):
        fe = run_campbell(case, "full", "fem", fspeeds, fmax=red.fmax, progress=progress)
    both = type(red)(red.case_name, "full", red.tracked + fe.tracked, red.orders, red.critical + fe.critical, red.fmax,
                     end=red.end + fe.end)
    both.plot(folder / "campbell_full.png")
    (folder / "campbell_full.csv").write_text(both.csv())
    results["campbell"] = both.to_dict()
    sec.figures.append(("campbell_full.png", "Campbell diagram, system full: colour = dominant part, circles = "
                        "veerings, x = crossings, dotted = excitation orders"))
    errs = [e["max_error_pct"] for e in results["campbell"]["branch_agreement"] if e["max_error_pct"] is not None]
    err = max(errs) if errs else float("nan")
    lines = [red.summary(), fe.summary()]
    sec.text = ("The reduced model is swept at every speed of speeds.campbell, the FE model at "
                f"{fem_speeds} speeds; branches are followed by MAC between neighbouring speeds. "
                "With the flexible base the axial mode and the backward rocking mode approach and exchange "
                "character as speed rises (the paper's Fig. 4 circle): listed below as veerings.\n\n"
                + "\n\n".join(lines))
    sec.tables.append(Table(["branch (label at rest)", "largest |FE - reduced| / reduced over the sweep [%]"],
                            [[e["label"], _fmt(e["max_error_pct"], ".3f")] for e in results["campbell"]["branch_agreement"]]))
    sec.checks.append(Check("Campbell: reduced vs FE", f"largest branch-to-branch frequency difference over the FE "
                            f"speeds ({len(errs)} branches paired by MAC at the top speed)", err,
                            tolerance(case, "campbell_error_pct"), "%"))
    return [sec], results


def step_thickness(case, progress, folder, state):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    hs = [0.3e-3, 0.35e-3, 0.4e-3, 0.45e-3, 0.5e-3, 0.6e-3, 0.7e-3, 0.8e-3, 1.2e-3, 2e-3, 5e-3]
    with progress.step("thickness sweep: reduced"):
        red = studies.thickness_sweep(case, hs, progress=progress)
    with progress.step("thickness sweep: FE"):
        fe = studies.thickness_sweep(case, [0.3e-3, 0.4e-3, 0.6e-3, 0.8e-3, 5e-3], model="fem", progress=progress)
    results = {"thickness_sweep": {"reduced": red, "fem": fe}}
    fig, ax = plt.subplots(figsize=(7, 4.8))
    H = np.array(red["thickness_m"]) * 1e3
    F = np.array(red["full_hz"])
    for k in range(F.shape[1]):
        ax.plot(H, F[:, k], "o-", ms=3, color="C0", label="reduced, flexible base" if k == 0 else None)
    Hf = np.array(fe["thickness_m"]) * 1e3
    Ff = np.array(fe["full_hz"])
    for k in range(Ff.shape[1]):
        ax.plot(Hf, Ff[:, k], "s", mfc="none", color="C3", label="FE, flexible base" if k == 0 else None)
    for k, f in enumerate(red["rotor_hz"]):
        ax.axhline(f, ls=":", color="0.4", lw=0.8, label="reduced, rigid base" if k == 0 else None)
    ax.set_xscale("log")
    ticks = [0.3, 0.4, 0.5, 0.6, 0.8, 1.2, 2, 5]
    ax.set_xticks(ticks, [f"{t:g}" for t in ticks])
    ax.minorticks_off()
    ax.set_xlabel("baseplate thickness [mm]")
    ax.set_ylabel("frequency [Hz]")
    ax.set_title("Natural frequencies vs baseplate thickness at rest (paper Fig. 5)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.tight_layout()
    with atomic_path(folder / "thickness_sweep.png") as tmp:
        fig.savefig(tmp, dpi=120)
    plt.close(fig)
    sec = Section("Baseplate thickness (paper Fig. 5)")
    sec.figures.append(("thickness_sweep.png", "Lowest frequencies of the full system vs baseplate thickness; dotted: "
                        "rigid base"))
    sec.text = ("Thin plates couple the axial and rocking modes to the plate; as the plate thickens every frequency "
                "converges to its rigid-base value, as the paper states. Checked at 5 mm.")
    sec.checks += [Check(f"thick plate -> rigid base ({m})", "largest |full - rotor| / rotor at h_B = 5 mm",
                         studies.rigid_limit_error_pct(s), tolerance(case, "thick_base_pct"), "%")
                   for m, s in (("reduced", red), ("FE", fe))]
    return [sec], results


def step_pivot(case, progress, folder, state):
    sec = Section("Pivot position: a centre foot decouples axial and rocking motion")
    out = []
    with progress.step("pivot check"):
        for model in ("reduced", "fem"):
            for rpm in (0.0, 5000.0):
                out.append(studies.pivot_coupling(case, model, rpm))
    results = {"pivot": out}
    sec.tables.append(Table(["model", "speed [rpm]", "coupling, centre foot", "coupling, case foot"],
                            [[o["model"], f"{o['speed_rpm']:.0f}", f"{o['coupling_centre']:.2e}",
                              f"{o['coupling_case']:.2e}"] for o in out],
                            caption="coupling = largest min(axial, rocking) kinetic-energy share over the modes"))
    sec.text = ("The paper: with the pivot on the plate's symmetry lines the plate slope under the foot vanishes "
                "for the modes that move it, so the axial and rocking motions cannot couple.")
    sec.checks += [Check(f"centre foot decouples ({o['model']}, {o['speed_rpm']:.0f} rpm)",
                         "largest min(axial, rocking) energy share", o["coupling_centre"],
                         tolerance(case, "pivot_coupling")) for o in out]
    return [sec], results


def step_convergence(case, progress, folder, state):
    from diskxval.exact import annulus_frequency
    from .convergence import run_convergence
    sec = Section("Convergence studies")

    def exact(lab):
        return annulus_frequency(case.disk, lab.n, lab.s) if lab.part == "disk" else None

    studies_ = []
    with progress.step("convergence: reduced radial"):
        studies_.append(run_convergence(case, "disk", "reduced", [[f"reduced.radial={s}"] for s in (1, 2, 3, 4, 6, 8)],
                                        n_track=7, exact=exact, progress=progress))
    with progress.step("convergence: reduced plate modes"):
        studies_.append(run_convergence(case, "full", "reduced",
                                        [[f"reduced.plate_modes={p}"] for p in (4, 8, 16, 32, 64)], n_track=8,
                                        progress=progress))
    h0 = case.fem.mesh_size
    with progress.step("convergence: FE mesh (Morley)"):
        studies_.append(run_convergence(case, "disk", "fem",
                                        [["fem.element=morley", f"fem.mesh_size={h0 * f!r}"] for f in (2.0, 1.41, 1.0)],
                                        n_track=7, exact=exact, progress=progress))
    results = {"convergence": [s.to_dict() for s in studies_]}
    for k, s in enumerate(studies_):
        name = f"convergence_{k}_{s.model}_{s.system}.png"
        s.plot(folder / name)
        sec.figures.append((name, f"{s.model} {s.system}: relative error vs DOFs over {s.parameter}"))
        sec.tables.append(Table(["mode", "last [Hz]", "observed order", "extrapolated [Hz]", "error estimate [Hz]",
                                 "exact [Hz]"],
                                [[m.label, _fmt(m.values[-1], ".3f"), _fmt(m.order), _fmt(m.extrapolated, ".3f"),
                                  _fmt(m.error_estimate, ".2e"), _fmt(m.exact, ".3f")] for m in s.modes],
                                caption=f"{s.model} {s.system} over {s.parameter}: DOFs {list(s.dofs)}"))
    morley = studies_[2]
    orders = [m.order for m in morley.modes if math.isfinite(m.order)]
    sec.text = ("Reduced model: radial functions per nodal diameter converge spectrally to the Bessel solution; plate "
                "modes converge with a finite foot. FE: Morley eigenvalues converge at order 2 in h.")
    sec.checks.append(Check("Morley order", "|median observed order - 2| over the tracked disk modes",
                            abs(float(np.median(orders)) - 2) if orders else float("nan"),
                            tolerance(case, "fem_order")))
    return [sec], results


def step_images(case, progress, folder, state):
    from .image_checks import verify_mode_image
    from .images import render_pair
    sec = Section("Mode shapes: reduced (left) and FE (right)")
    if "at_rest" not in state:  # images draw the pairs found at rest
        step_at_rest(case, progress, folder, state)
    at_rest = state["at_rest"]
    checked = []
    with tempfile.TemporaryDirectory() as scratch, progress.step("images"):
        scratch = Path(scratch)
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
                # the plan view is only read back, not published: it lives in a scratch folder
                top = scratch / f"check_{system}_{p.a_index:02d}_{p.b_index:02d}.png"
                render_pair(cmp.modes_a, p.a_index, fe, 0, top, view="top")
                v = verify_mode_image(top, cmp.modes_a, p.a_index, pair=True, column=0, other=fe)
                checked.append({"system": system, "image": name, "label": lab,
                                **{k: (list(x) if isinstance(x, tuple) else x) for k, x in v.items()}})
    results = {"images": checked}
    bad = sum(not c["ok"] for c in checked)
    sec.text = ("Each pair is drawn twice: an oblique view for people and a plan view that the report reads back "
                "(colour -> sign of w) to count nodal diameters and plate half-waves, checked against the label.")
    sec.checks.append(Check("images show the labelled mode", f"images whose read-back count differs from the label "
                            f"(of {len(checked)})", float(bad), tolerance(case, "image_mismatch")))
    return [sec], results


# ----------------------------------------------------------------------------- entry point
STEPS = {"at_rest": step_at_rest, "paper": step_paper_reading, "campbell": step_campbell,
         "thickness": step_thickness, "pivot": step_pivot, "convergence": step_convergence, "images": step_images}
#: with --jobs 2 the second group runs in a worker process; images need the at-rest pairs of their own group
GROUPS = (("at_rest", "images", "paper"), ("campbell", "thickness", "pivot", "convergence"))


def run_steps(case: Case, steps, folder, quiet: bool = False) -> dict:
    """Run ``steps`` in order in this process; returns ``{step: (sections, results, seconds)}``."""
    progress = Progress(quiet)
    state: dict = {}
    out = {}
    for step in steps:
        t0 = time.perf_counter()
        progress.say(f"step {step} ...")
        sections, results = STEPS[step](case, progress, Path(folder), state)
        out[step] = (sections, results, time.perf_counter() - t0)
        progress.say(f"step {step}: {out[step][2]:.1f} s")
    return out


def run_validate(case: Case, out, progress: Progress = SILENT, jobs: int = 1, steps=tuple(STEPS)) -> Report:
    """Run every study for ``case`` and publish the report's files into ``out``, file by file.

    Parameters
    ----------
    case : Case
    out : str or Path
        Output folder: this run's files replace the previous run's (manifest ``.diskxval-validate.json``);
        files it did not write are never touched.  ``timings.json`` holds the step times (kept out of
        ``results.json`` and the report so identical inputs give identical bytes).
    progress : Progress
    jobs : int
        1: everything in this process; 2: the Campbell/thickness/pivot/convergence group runs in a
        second process alongside the at-rest/images/paper group.
    steps : sequence of str
        Which studies to run (all by default), from ``STEPS``.

    Returns
    -------
    Report
        ``report.passed`` decides the exit code.
    """
    from diskxval.case import CaseError
    unknown = [s for s in steps if s not in STEPS]
    if unknown:
        raise CaseError(f"--steps {','.join(unknown)}: expected a subset of {', '.join(STEPS)}")
    if jobs < 1:
        raise CaseError(f"--jobs = {jobs}: expected >= 1")
    report = Report(f"diskxval validation report: case {case.name}",
                    intro=(f"{case.description} Reduced model: n = 0..{case.reduced.diameters}, "
                           f"{case.reduced.radial} radial functions per n, {case.reduced.plate_modes} plate modes. "
                           f"FE model: {case.fem.element}, mesh size {case.fem.mesh_size * 1e3:g} mm. "
                           f"Baseplate edges {case.baseplate.edges} (x=0, y=0, x=La, y=Lb), foot "
                           f"{case.joint.foot * 1e3:g} mm at ({case.joint.xi * 1e3:g}, {case.joint.zeta * 1e3:g}) mm."))
    results: dict = {"case": case.to_dict()}
    groups = [[s for s in g if s in steps] for g in GROUPS]
    with OwnedFolder(out, "validate") as owned:  # replaces only its own files, file by file
        folder = owned.stage
        (folder / "images").mkdir()
        t_all = time.perf_counter()
        done: dict = {}
        if jobs >= 2 and all(groups):
            with ProcessPoolExecutor(max_workers=1) as pool:
                fut = pool.submit(run_steps, case, groups[1], folder, progress.quiet)
                done.update(run_steps(case, groups[0], folder, progress.quiet))
                done.update(fut.result())
        else:
            done.update(run_steps(case, [s for s in STEPS if s in steps], folder, progress.quiet))
        for step in STEPS:
            if step in done:
                sections, res, secs = done[step]
                for sec in sections:
                    report.add(sec)
                results.update(res)
                report.timings[step] = secs
        report.timings["total"] = time.perf_counter() - t_all
        report.results = results
        report.write(folder)
        owned.publish()
    progress.say(f"report: {Path(out) / 'index.html'} ({'PASS' if report.passed else 'FAIL'}, "
                 f"{report.timings['total']:.0f} s)")
    return report
