"""``diskxval campbell``: a Campbell diagram over a speed range (CSV, PNG and JSON)."""
from __future__ import annotations

from diskxval.progress import Progress

from ..args import case_from_args, out_dir, print_result


def cmd_campbell(args) -> int:
    from ..api import campbell
    case = case_from_args(args)
    out = out_dir(args, case, "campbell")    # before any work
    result = campbell(case, args.system, args.model, args.speeds, progress=Progress(args.quiet))
    print_result(args, result, result.save(out, stem=f"campbell_{args.system}_{args.model}"))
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
