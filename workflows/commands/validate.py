"""``diskxval validate``: every study of the case with both models, and the validation report."""
from __future__ import annotations

from diskxval.case import SYSTEMS
from diskxval.progress import Progress

from ..args import JOBS, case_from_args, case_options, default_out, print_result


def cmd_validate(args) -> int:
    from ..api import validate
    from ..args import check_input
    check_input(args.test, "--test", "a UFF (.uff, .unv, .uf) or CSV modal test")   # before the case is read
    case = case_from_args(args)
    result = validate(case, default_out(args, case, "validate"), jobs=args.jobs, steps=args.steps, test=args.test,
                      test_system=args.test_system, progress=Progress(args.quiet))
    print_result(args, result, [])
    return 0 if result.passed else 1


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
                   help="1, or 2. 1: the steps on two threads of this process, sharing its models (the same "
                   "numbers); 2: the campbell, frf and pivot steps run in a second process beside at_rest, images, "
                   "paper, thickness, convergence and animations")
    p.add_argument("--steps", default=None, help="comma-separated subset of: at_rest, paper, campbell, frf, "
                   "thickness, pivot, convergence, images, animations (default: every step that applies to the "
                   "case; paper only for a case whose reference has Ritz rows)")
    p.add_argument("--test", default=None, metavar="FILE", help="modal test (UFF or CSV, geometry TOML beside it) "
                   "correlated with both models at rest: fills the experiment column of its system's table, adds "
                   "its section and checks (default: the case's measured.test; docs/measured.md)")
    p.add_argument("--test-system", default=None, choices=SYSTEMS, help="system the test measured "
                   "(default: the case's measured.system, full)")
    p.add_argument("--json", action="store_true", help="print the verdict and every check as JSON instead of a "
                   "summary")
    p.set_defaults(func=cmd_validate)
