"""``diskxval modes``: natural frequencies and labelled modes of one model at one speed (``--vtu``: FE shapes)."""
from __future__ import annotations

from diskxval.progress import Progress

from ..args import POSITIVE, POSITIVE_INT, SPEED, case_from_args, print_result
from ..results import DEFAULT_BAND_HZ, default_band_hz, model_notes

__all__ = ["cmd_modes", "register", "DEFAULT_BAND_HZ", "default_band_hz", "model_notes"]


def cmd_modes(args) -> int:
    from ..api import modes
    result = modes(case_from_args(args), args.system, args.model, args.speed, fmax=args.fmax, count=args.count,
                   vtu=args.vtu, progress=Progress(args.quiet))
    print_result(args, result, [result.vtu] if result.vtu else [])
    return 0


def register(sub, common) -> None:
    """Add ``modes`` to the CLI."""
    p = sub.add_parser("modes", help="natural frequencies and labelled modes of one model",
                       description="Natural frequencies and labelled modes of one model at one speed.")
    common(p)
    p.add_argument("--model", default="reduced", choices=("reduced", "fem"), help="which model")
    p.add_argument("--speed", type=SPEED, default=0.0, help="spin speed [rpm]")
    p.add_argument("--fmax", type=POSITIVE, default=None, help="list modes up to this frequency [Hz] (default: the "
                   "case's compare.band_hz, else 10000)")
    p.add_argument("--count", type=POSITIVE_INT, default=30, help="list at most this many modes (JSON lists all)")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.add_argument("--timings", action="store_true", help="with --json: include wall-clock times (t_eigen, ...)")
    p.add_argument("--vtu", default=None, metavar="PATH", help="(FE) write the mode shapes to a .vtu file for "
                   "ParaView (its folder must exist)")
    p.set_defaults(func=cmd_modes)
