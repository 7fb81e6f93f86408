"""``diskxval case``: the resolved case (base, file and ``--set`` merged and validated) as TOML."""
from __future__ import annotations

from ..args import case_from_args


def cmd_case(args) -> int:
    print(case_from_args(args).to_toml(), end="")
    return 0


def register(sub, common) -> None:
    """Add ``case`` to the CLI."""
    p = sub.add_parser("case", help="print the resolved case as TOML", description="Print the resolved case "
                       "(base, file and --set merged and validated) as TOML.")
    common(p)
    p.set_defaults(func=cmd_case)
