"""``diskxval validate``: every study of the case with both models, and the validation report."""
from __future__ import annotations

from diskxval.case import SYSTEMS
from diskxval.errors import CaseError
from diskxval.progress import Progress

from ..args import JOBS, case_from_args, case_options, check_input, check_sizes, out_dir


def parse_steps(text):
    """``--steps`` as a tuple of known step names (None: all).

    Example
    -------
    >>> parse_steps("at_rest, images")
    ('at_rest', 'images')
    """
    from diskxval.workflows.validate import STEPS
    if text is None:
        return None
    steps = tuple(s.strip() for s in text.split(","))
    bad = [s for s in steps if s not in STEPS]
    if bad or not steps:
        raise CaseError(f"--steps {text!r}: expected a comma-separated subset of {', '.join(STEPS)}")
    return steps


def cmd_validate(args) -> int:
    from diskxval.workflows.validate import check_steps, run_validate
    from diskxval.workflows.validate_measured import with_test
    check_input(args.test, "--test", "a UFF (.uff, .unv, .uf) or CSV modal test")   # "" is not "no test"
    case = with_test(case_from_args(args), args.test, args.test_system)  # --test: the case's [measured] test
    steps = parse_steps(args.steps)
    check_steps(case, steps)
    check_sizes(case)
    out = out_dir(args, case, "validate")
    kwargs = {"steps": steps} if steps else {}
    report = run_validate(case, out, progress=Progress(args.quiet), jobs=args.jobs, **kwargs)
    failed = [c for c in report.checks if not c.passed]
    print(f"{'PASS' if report.passed else 'FAIL'}: {len(report.checks) - len(failed)}/{len(report.checks)} checks "
          f"pass; report in {out}/index.html")
    for c in failed:
        print(f"  FAIL {c.name}: {c.value:.4g} > {c.tolerance:.4g} {c.unit}")
    return 0 if report.passed else 1


def register(sub, common) -> None:
    """Add ``validate`` to the CLI (no ``--system``: it runs every system)."""
    p = sub.add_parser("validate", help="run every study and write the validation report",
                       description="Run every study of the case with both models and write the validation "
                                   "report\n(index.html, report.md, results.json; step times in timings.json).",
                       epilog="the report's files replace those of the previous run in the same folder (manifest\n"
                              "  .diskxval-validate.json); other files there are left alone.\n"
                              "  the committed example is regenerated on purpose only: --out reports/examples/paper")
    case_options(p)
    p.add_argument("--out", default=None, help="output folder (default: reports/<case>/validate)")
    p.add_argument("--jobs", type=JOBS, default=1,
                   help="1, or 2: the campbell, pivot and convergence steps run in a second process "
                   "beside at_rest, images, paper and thickness (whole steps in parallel; each step stays serial)")
    p.add_argument("--steps", default=None, help="comma-separated subset of: at_rest, paper, campbell, "
                   "thickness, pivot, convergence, images (default: every step that applies to the case; "
                   "paper only for a case whose reference has Ritz rows)")
    p.add_argument("--test", default=None, metavar="FILE", help="modal test (UFF or CSV, geometry TOML beside it) "
                   "correlated with both models at rest: fills the experiment column of its system's table, adds "
                   "its section and checks (default: the case's measured.test; docs/measured.md)")
    p.add_argument("--test-system", default=None, choices=SYSTEMS, help="system the test measured "
                   "(default: the case's measured.system, full)")
    p.set_defaults(func=cmd_validate)
