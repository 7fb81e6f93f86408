"""``diskxval validate``: every study for one case, PASS/FAIL per check, one report folder.

Steps (each timed, progress on stderr): the four systems at rest with both
models, with findings about the case's reference values (:mod:`workflows.findings`);
the reading of the reference's Ritz column (only for a case that carries one); a
Campbell sweep of the full system with both models; the head's receptance to a baseplate
force at rest and at the operating speed, reduced vs FE (:mod:`workflows.validate_frf`); the baseplate-thickness sweep
(range and rigid point from the case); the pivot position (a check only for
doubly symmetric supports); convergence studies; mode-shape images.  Output (``index.html``,
``report.md``, ``results.json``, ``timings.json``, figures) is staged, then each
file is renamed into ``out``; files of the previous run not made again are
removed, a user's own files are never touched (:class:`diskxval.io.OwnedFolder`),
and an interrupted run keeps the old report.  Exit code: 0 all checks pass,
1 a check failed, 2 bad input, 3 a numerical failure.
"""
from __future__ import annotations

import time
from contextlib import nullcontext
from pathlib import Path

from diskxval.case import Case
from diskxval.io import OwnedFolder
from diskxval.progress import SILENT, Progress
from diskxval.run_files import run_files
from diskxval.side_process import side_process

from . import studies
from .report import Report, live_figures
from .sweep.cluster import default_workers

from .validate_steps import (campbell_agreement, step_at_rest, step_campbell, step_convergence,  # noqa: F401
                             step_images, step_paper_reading, step_pivot, step_thickness)
from .validate_text import DEFAULT_CHECKS, foot_text, settings_text, tolerance  # noqa: F401
from .validate_animations import step_animations
from .validate_frf import step_frf


def default_steps(case) -> tuple:
    """The steps that apply to ``case``: all but ``paper`` when the case carries no Ritz reference rows.

    Example
    -------
    >>> from diskxval.case import load_case
    >>> "paper" in default_steps(load_case("paper")), "paper" in default_steps(load_case("hdd35"))
    (True, False)
    """
    left = left_out(case)
    return tuple(s for s in STEPS if (s != "paper" or studies.has_reading(case)) and s not in left)


#: steps that run only on some baseplate shapes -> (the shapes, why not on the others)
PLATE_SHAPES = {
    "thickness": (("rectangle", "outline"), "a mesh file's thickness field is not scaled (it lives in the user's file)"),
    "pivot": (("rectangle",), "it checks a theorem of the doubly symmetric rectangle (a foot at its centre cannot "
                              "couple the axial and rocking motions), which a general plate has no counterpart of"),
    "images": (("rectangle", "outline"), "a plate from a mesh file has no drawing mesh yet"),
    "animations": (("rectangle", "outline"), "a plate from a mesh file has no drawing mesh yet"),
}
RECTANGLE_ONLY = tuple(s for s, (shapes, _) in PLATE_SHAPES.items() if shapes == ("rectangle",))


def left_out(case) -> dict:
    """The steps this case's baseplate shape does not run -> why (empty for a rectangle).

    Example
    -------
    >>> from diskxval.case import load_case
    >>> sorted(left_out(load_case("hdd35-cast"))), left_out(load_case("paper"))
    (['pivot'], {})
    """
    shape = case.baseplate.shape
    return {s: why for s, (shapes, why) in PLATE_SHAPES.items() if shape not in shapes}


def check_steps(case, steps=None) -> tuple:
    """``steps`` (None: :func:`default_steps`) checked against the case before any step runs.

    Refused (``CaseError``, exit 2): an unknown step, ``paper`` for a case without Ritz reference rows,
    and leaving out ``at_rest`` when the case carries a modal test (it is correlated there).
    """
    from diskxval.case import CaseError
    steps = default_steps(case) if steps is None else tuple(steps)
    unknown = [s for s in steps if s not in STEPS]
    if unknown:
        raise CaseError(f"--steps {','.join(unknown)}: expected a subset of {', '.join(STEPS)}")
    if "paper" in steps and not studies.has_reading(case):
        raise CaseError(f"--steps paper: case {case.name!r} carries no reference rows in a Ritz column "
                        "(reference.ritz_columns); there is nothing to read")
    left = left_out(case)
    odd = [s for s in steps if s in left]
    if odd:
        raise CaseError(f"--steps {','.join(odd)}: not run on baseplate.shape = {case.baseplate.shape!r} "
                        f"({left[odd[0]]}); this shape runs {', '.join(s for s in STEPS if s not in left)} "
                        "(docs/baseplates.md)")
    if case.measured.test and "at_rest" not in steps:
        raise CaseError(f"--steps {','.join(steps)}: a modal test (measured.test = {case.measured.test!r}) is "
                        "correlated in the at_rest step; add at_rest or leave the test out")
    return steps


# ----------------------------------------------------------------------------- entry point
STEPS = {"at_rest": step_at_rest, "paper": step_paper_reading, "campbell": step_campbell, "frf": step_frf,
         "thickness": step_thickness, "pivot": step_pivot, "convergence": step_convergence, "images": step_images,
         "animations": step_animations}
#: with --jobs 2 the second group runs in a worker process; images need the at-rest pairs of their own group.
#: Balanced by the steps' measured times (docs/validate.md, Benchmark): the Campbell step's process builds the full
#: system's rest basis (3-4 s) that its forced response and pivot share and that the animations, last in the other
#: process, read from the run's scratch file (:mod:`diskxval.run_files`); convergence's finest disk rung shares
#: at_rest's disk model
GROUPS = (("at_rest", "images", "paper", "thickness", "convergence", "animations"), ("campbell", "frf", "pivot"))


#: with --jobs 1 on two cores the steps run on two lanes (threads) of one process: a free lane takes the first step
#: of this list whose needs have finished.  Longest first, so that the last to finish is short (docs/validate.md,
#: Benchmark); the two steps that render with VTK never overlap (animations wait for images), and the Campbell step
#: builds the full system's rest basis that the forced response and the animations then share
LANE_ORDER = ("campbell", "at_rest", "images", "animations", "pivot", "thickness", "frf", "convergence", "paper")
NEEDS = {"images": ("at_rest",), "paper": ("at_rest",), "animations": ("images",)}


def run_steps(case: Case, steps, folder, quiet: bool = False, test=None, bars: bool | None = None,
              threads: int = 1, lanes: int = 1, files=None) -> dict:
    """Run ``steps`` in this process; returns ``{step: (sections, results, seconds)}`` in the order of ``steps``.

    ``test``: a modal test (:func:`workflows.validate_measured.load`) for the at-rest step.  Progress: one bar over
    the steps on a terminal (``bars``: :class:`~diskxval.progress.Progress`'s), else a line as each starts and ends.
    BLAS runs on one thread throughout: the results do not depend on the machine's core count or on ``--jobs``
    (a threaded BLAS sums in another order), and the two processes of ``--jobs 2`` do not wait for each other's
    threads.  ``threads``: a step's independent solves (a Campbell diagram's grid speeds, a study's design points)
    run on up to that many threads (:mod:`diskxval.solve_pool`: the same bits as one after another).  ``lanes``: 1,
    the steps one after another; 2, on two threads in :data:`LANE_ORDER`, each after the steps it :data:`NEEDS`
    (:func:`diskxval.solve_pool.run_in_lanes`): every step's numbers are those it gives alone.  ``files``: the
    run's scratch folder of :func:`diskxval.run_files.run_files` (another process's), read and added to.
    """
    from diskxval.solve_pool import run_in_lanes, solve_threads
    from diskxval.compare.models import shared_models
    from diskxval.threads import single_threaded_blas
    progress = Progress(quiet, bars=bars)
    state: dict = {} if test is None else {"test": test}
    order = sorted(steps, key=LANE_ORDER.index) if lanes > 1 else list(steps)

    # the steps solve one drive: a model and a solve asked for again are the ones made before (same numbers)
    with progress.bar(len(steps), "validate", unit="step") as bar, shared_models(case), single_threaded_blas(), \
            (run_files(files) if files is not None else nullcontext()):
        def run(step):
            t0 = time.perf_counter()
            bar.show(f"step {step} ...")
            with solve_threads(threads):
                sections, results = STEPS[step](case, progress, Path(folder), state)
                for sec in sections:  # its interactive figures drawn here, beside the other lane or process
                    sec.live.update(live_figures(sec.figures, results))
            seconds = time.perf_counter() - t0
            bar.update(f"step {step}: {seconds:.1f} s")
            return sections, results, seconds
        with solve_threads(max(1, lanes)):
            out = run_in_lanes(order, run, NEEDS)
    return {step: out[step] for step in steps}


def run_validate(case: Case, out, progress: Progress = SILENT, jobs: int = 1, steps=None) -> Report:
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
        1: every step in this process, on two lanes (threads) sharing its models (:data:`LANE_ORDER`,
        :data:`NEEDS`; one lane on a 1-core machine), each lane's independent solves on its share of the cores
        (:mod:`diskxval.solve_pool`: the same bits); 2: the Campbell/frf/pivot group runs in a second process
        alongside the at-rest/images/paper/thickness/convergence/animations group, each process on its share of
        the cores, the full system's rest basis passed through the run's scratch file (:mod:`diskxval.run_files`).
    steps : sequence of str, optional
        Which studies to run, from ``STEPS``; default :func:`default_steps` (every step that applies
        to the case: ``paper`` only for a case with Ritz reference rows).

    Returns
    -------
    Report
        ``report.passed`` decides the exit code.
    """
    from diskxval.case import CaseError
    steps = check_steps(case, steps)
    if jobs < 1:
        raise CaseError(f"--jobs = {jobs}: expected >= 1")
    from .validate_measured import load
    test = load(case)  # the case's modal test, if any: read and mapped before any model is built
    report = Report(f"diskxval validation report: case {case.name}",
                    intro=(f"{case.description} Settings: {settings_text(case)}. Every error in this report is (reduced - reference)/reference, the "
                           "reference being the FE model unless the column says otherwise: positive = the cheap "
                           "model over-predicts. Sections that use other settings say so."
                           + "".join(f" Not run on this baseplate: {s}, since {why} (docs/baseplates.md)."
                                     for s, why in left_out(case).items())))
    results: dict = {"case": case.to_dict()}
    groups = [[s for s in g if s in steps] for g in GROUPS]
    with OwnedFolder(out, "validate") as owned:  # replaces only its own files, file by file
        folder = owned.stage
        (folder / "images").mkdir()
        t_all = time.perf_counter()
        done: dict = {}
        if jobs >= 2 and all(groups):
            threads = max(1, default_workers() // 2)  # the cores, shared by the two processes
            # the second process writes lines: one bar per terminal (this process's); the rest basis the Campbell
            # step builds there is read back here (diskxval.run_files: the same bits); an interrupt stops it
            with run_files() as files, side_process(run_steps, case, groups[1], folder, progress.quiet, None, False,
                                                    threads, 1, files) as second:
                done.update(run_steps(case, groups[0], folder, progress.quiet, test, threads=threads, files=files))
                done.update(second())
        else:  # one process: its steps on two lanes (threads), each lane's independent solves on its share of cores
            lanes = min(2, default_workers())
            done.update(run_steps(case, [s for s in STEPS if s in steps], folder, progress.quiet, test,
                                  threads=max(1, default_workers() // lanes), lanes=lanes))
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
