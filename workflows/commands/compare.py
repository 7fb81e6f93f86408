"""``diskxval compare``: pair reduced and FE modes by MAC and tabulate the frequency errors."""
from __future__ import annotations

from diskxval.progress import Progress

from ..args import SPEED, case_from_args, check_sizes, json_text


def cmd_compare(args) -> int:
    from diskxval.compare.models import compare_both
    case = case_from_args(args)
    case.omega(args.speed)
    check_sizes(case, (args.system,))
    cmp, _ = compare_both(case, args.system, args.speed, Progress(args.quiet))
    if args.json:
        out = cmp.to_dict()
        if case.reference_dropped:  # why the table has no reference column
            out["reference_dropped"] = case.reference_dropped
        print(json_text(out))
    else:
        print(cmp.table(fmt=args.format))
    return 0


def register(sub, common) -> None:
    """Add ``compare`` to the CLI."""
    p = sub.add_parser("compare", help="pair reduced and FE modes by MAC and tabulate errors",
                       description="Pair reduced and FE modes by MAC and tabulate the frequency errors.")
    common(p)
    p.add_argument("--speed", type=SPEED, default=0.0, help="spin speed [rpm]")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.add_argument("--format", default="text", choices=("text", "md", "tex", "csv"), help="table format")
    p.set_defaults(func=cmd_compare)
