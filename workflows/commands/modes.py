"""``diskxval modes``: natural frequencies and labelled modes of one model at one speed (``--vtu``: FE shapes)."""
from __future__ import annotations

import sys

from diskxval.errors import CaseError
from diskxval.io import check_out_file, remove_stale
from diskxval.progress import Progress

from ..sizes_text import size_lines
from ..args import POSITIVE, POSITIVE_INT, SPEED, case_from_args, check_sizes, json_text

#: ``modes`` lists this band by default [Hz] when the case sets no ``compare.band_hz``
DEFAULT_BAND_HZ = 10000.0


def default_band_hz(case) -> float:
    """The band ``modes`` lists by default: the case's band of interest, else 10 kHz."""
    return case.compare.band_hz if case.compare.band_hz > 0 else DEFAULT_BAND_HZ


def model_notes(modes, fmax: float, default: bool) -> list:
    """Plain-words notes under a mode table: the band cut, the sizes used (and why), what the basis cannot show."""
    notes = [f"note: modes listed up to {fmax:g} Hz" + (" (default band; --fmax to change)" if default else "")]
    notes += size_lines(modes.info, modes.model, modes.system, why=True)
    if modes.model == "reduced" and modes.system != "base":
        st = modes.info["settings"]
        d = st["diameters"]
        notes.append(f"note: the reduced disk basis holds n = 0..{d} nodal diameters with {st['radial']} "
                     f"radial functions each: disk modes with n > {d} are not represented (reduced.diameters)")
    return notes


def cmd_modes(args) -> int:
    from diskxval.compare.models import build_model
    case = case_from_args(args)
    case.omega(args.speed)
    if args.vtu is not None:
        if args.model != "fem":
            raise CaseError(f"--vtu {args.vtu}: mode shapes are exported from the FE mesh; use --model fem")
        remove_stale(check_out_file(args.vtu, "--vtu", ".vtu").parent)
    check_sizes(case, (args.system,), (args.model,))
    progress = Progress(args.quiet)
    with progress.step(f"{args.model} {args.system}: build"):
        model = build_model(case, args.system, args.model, progress, [args.speed])
    with progress.step(f"{args.model} {args.system}: solve"):
        modes = model.solve(args.speed)
    if args.json:
        print(json_text(modes.to_dict(), args.timings))
    else:
        fmax = args.fmax if args.fmax is not None else default_band_hz(case)
        print(modes.table(fmax=fmax, count=args.count))
        for line in model_notes(modes, fmax, args.fmax is None):
            print(line)
    if args.vtu:
        from diskxval.fem.export import write_vtu
        print(f"wrote {write_vtu(modes, args.vtu)}", file=sys.stderr if args.json else sys.stdout)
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
