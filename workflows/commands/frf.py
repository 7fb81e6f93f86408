"""``diskxval frf``: frequency response functions of one or both models (CSV, NetCDF, a Bode plot, JSON)."""
from __future__ import annotations

from diskxval.progress import Progress

from ..args import SPEED, case_from_args, out_dir, print_result


def cmd_frf(args) -> int:
    from ..api import frf
    case = case_from_args(args)
    if args.damping != "case":   # a bad --damping is refused before the output folder is chosen
        from diskxval.receptance import parse_damping
        parse_damping(args.damping)
    out = out_dir(args, case, "frf")
    result = frf(case, args.system, args.model, args.speed, inputs=args.input, outputs=args.output, freqs=args.freqs,
                 damping=args.damping, route=args.route, response=args.response, kind=args.kind,
                 progress=Progress(args.quiet))
    paths = result.save(out, stem=f"frf_{args.system}_{args.model}")
    if args.uff:   # UFF 58 per model, for a test lab's software (docs/forced.md)
        paths += result.save_uff(out, case, stem=f"frf_{args.system}")
    print_result(args, result, paths)
    return 0


def register(sub, common) -> None:
    """Add ``frf`` to the CLI."""
    p = sub.add_parser("frf", help="frequency response functions (CSV + NetCDF + Bode plot + JSON)",
                       description="Frequency response functions of one or both models, every "
                                   "--output against every --input (docs/forced.md). Stations (SI): disk:r,theta[,z] "
                                   "(m, rad, space-fixed), base:x,y[,z] (m), hub:z|x|y|tx|ty; an input support:z is base excitation "
                                   "(every support moving in z, per unit acceleration).")
    common(p)
    p.add_argument("--model", default="both", choices=("reduced", "fem", "both"), help="which model(s)")
    p.add_argument("--speed", type=SPEED, default=0.0, help="spin speed [rpm]")
    p.add_argument("--input", action="append", required=True, help="a force station (repeat for more)")
    p.add_argument("--output", action="append", required=True, help="a response station (repeat for more)")
    p.add_argument("--freqs", default="10:5000:500", help="start:stop:count [Hz]")
    p.add_argument("--damping", default="case",
                   help="case (the case's [damping]: modal 1 %% on every mode unless it says otherwise), "
                        "rayleigh:alpha,beta [1/s, s], modal:zeta[,FAMILY=zeta...] (FAMILY: disk, base, spindle, "
                        "disk:S/N), or none; added to the bearing dampers (default: %(default)s)")
    p.add_argument("--route", default="auto", choices=("auto", "direct", "modal"),
                   help="direct solution (one factorisation per frequency), or complex-mode superposition (the "
                        "reduced model's every mode; the FE's projected system); auto: modal with a modal damping "
                        "ratio, else direct (default: %(default)s)")
    p.add_argument("--response", default="relative", choices=("relative", "absolute"),
                   help="with --input support:z (base excitation: the supports move in z, per m/s^2): the response "
                        "relative to the supports or absolute (as accelerance: the transmissibility) "
                        "(default: %(default)s)")
    p.add_argument("--kind", default="receptance", choices=("receptance", "mobility", "accelerance"),
                   help="what is written")
    p.add_argument("--out", default=None, help="output folder (default: reports/<case>/frf)")
    p.add_argument("--uff", action="store_true", help="also write each model's FRFs as UFF datasets 58")
    p.add_argument("--json", action="store_true", help="print JSON instead of a summary")
    p.set_defaults(func=cmd_frf)
