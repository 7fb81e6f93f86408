"""``diskxval campbell``: a Campbell diagram over a speed range (CSV, PNG and JSON)."""
from __future__ import annotations

from diskxval.case import parse_speed_range
from diskxval.progress import Progress

from ..args import case_from_args, check_sizes, out_dir, print_result


def cmd_campbell(args) -> int:
    case = case_from_args(args)
    # "" is a value the user typed, not an absent option: parse_speed_range refuses it (never the default)
    speeds = parse_speed_range(case.speeds.campbell if args.speeds is None else args.speeds,
                               max_rpm=case.speeds.max_rpm)
    out = out_dir(args, case, "campbell")
    check_sizes(case, (args.system,), ("reduced", "fem") if args.model == "both" else (args.model,))
    from diskxval.workflows.campbell import run_campbell  # after the checks: its import alone takes a while
    result = run_campbell(case, args.system, args.model, speeds, progress=Progress(args.quiet))
    paths = result.save(out, stem=f"campbell_{args.system}_{args.model}")
    print_result(args, result, paths)
    return 0


def register(sub, common) -> None:
    """Add ``campbell`` to the CLI."""
    p = sub.add_parser("campbell", help="Campbell diagram over a speed range (CSV + PNG + JSON)",
                       description="Campbell diagram over a speed range; writes CSV, PNG and JSON.")
    common(p)
    p.add_argument("--model", default="reduced", choices=("reduced", "fem", "both"), help="which model(s)")
    p.add_argument("--speeds", default=None, help="start:stop:count [rpm] (default: the case's speeds.campbell)")
    p.add_argument("--out", default=None, help="output folder (default: reports/<case>/campbell)")
    p.add_argument("--json", action="store_true", help="print JSON instead of a summary")
    p.set_defaults(func=cmd_campbell)
