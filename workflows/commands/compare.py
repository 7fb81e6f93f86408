"""``diskxval compare``: pair reduced and FE modes by MAC and tabulate the frequency errors."""
from __future__ import annotations

import sys

from diskxval.progress import Progress

from ..args import SPEED, case_from_args


def cmd_compare(args) -> int:
    from ..api import compare
    result = compare(case_from_args(args), args.system, args.speed, progress=Progress(args.quiet))
    sys.stdout.write(result.to_json() if args.json else result.summary(args.format) + "\n")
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
