"""``diskxval converge``: convergence studies over mode count (reduced) and mesh size (FE)."""
from __future__ import annotations

from diskxval.progress import Progress

from ..args import POSITIVE_INT, case_from_args, out_dir, print_result


def cmd_converge(args) -> int:
    from ..api import converge
    case = case_from_args(args)
    out = out_dir(args, case, "converge")
    result = converge(case, args.system, args.model, args.modes, progress=Progress(args.quiet))
    print_result(args, result, result.save(out, timings=args.timings))
    return 0


def register(sub, common) -> None:
    """Add ``converge`` to the CLI."""
    p = sub.add_parser("converge", help="convergence studies over mode count / mesh (tables, JSON, log-log plots)",
                       description="Convergence studies over mode count (reduced) and mesh size (FE).")
    common(p, system_default="disk")
    p.add_argument("--model", default="both", choices=("reduced", "fem", "both"), help="which model(s)")
    p.add_argument("--modes", type=POSITIVE_INT, default=8, help="how many of the lowest modes to follow")
    p.add_argument("--out", default=None, help="output folder (default: reports/<case>/converge)")
    p.add_argument("--json", action="store_true", help="print JSON instead of tables")
    p.add_argument("--timings", action="store_true",
                   help="include wall-clock times: in --json, and the error-against-seconds figures (*_seconds.png, "
                        "which differ from run to run)")
    p.set_defaults(func=cmd_converge)
