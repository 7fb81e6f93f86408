"""``diskxval unbalance``: run-out at the head and the hub's orbit over speed for a hub unbalance (CSV, PNG, JSON)."""
from __future__ import annotations

from diskxval.progress import Progress

from ..args import case_from_args, out_dir, print_result


def cmd_unbalance(args) -> int:
    from ..api import unbalance
    case = case_from_args(args)
    out = out_dir(args, case, "unbalance")
    result = unbalance(case, args.system, args.model, args.speeds, outputs=args.output, me=args.me,
                       couple=args.couple, damping=args.damping, progress=Progress(args.quiet))
    print_result(args, result, result.save(out, stem=f"unbalance_{args.system}_{args.model}"))
    return 0


def register(sub, common) -> None:
    """Add ``unbalance`` to the CLI."""
    p = sub.add_parser("unbalance", help="unbalance response over speed: head run-out, hub orbit (CSV + PNG + JSON)",
                       description="Synchronous response to a hub unbalance over a speed range, both models by direct "
                                   "solution, the reduced Campbell's 1X critical speeds marked (docs/forced.md).")
    common(p)
    p.add_argument("--model", default="both", choices=("reduced", "fem", "both"), help="which model(s)")
    p.add_argument("--speeds", default="500:10000:96", help="start:stop:count [rpm]")
    p.add_argument("--output", action="append", required=True, help="a response station (repeat for more)")
    p.add_argument("--me", type=float, default=1e-6, help="static unbalance [kg m]")
    p.add_argument("--couple", type=float, default=0.0, help="couple unbalance [kg m^2]")
    p.add_argument("--damping", default="rayleigh:0,1e-6", help="rayleigh:alpha,beta [1/s, s] or none")
    p.add_argument("--out", default=None, help="output folder (default: reports/<case>/unbalance)")
    p.add_argument("--json", action="store_true", help="print JSON instead of a summary")
    p.set_defaults(func=cmd_unbalance)
