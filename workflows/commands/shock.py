"""``diskxval shock``: a half-sine support shock of one or both models -- relative deflection over time, the modes
that carry its peak, the input's shock response spectrum (CSV, PNG, JSON)."""
from __future__ import annotations

from diskxval.progress import Progress

from ..args import POSITIVE, POSITIVE_INT, SPEED, case_from_args, out_dir, print_result


def cmd_shock(args) -> int:
    from ..api import shock
    case = case_from_args(args)
    out = out_dir(args, case, "shock")
    result = shock(case, args.system, args.model, args.speed, outputs=args.output, amplitude_g=args.amplitude,
                   duration_s=args.duration, damping=args.damping, fmax=args.fmax, n_modes=args.n_modes,
                   residual=not args.no_residual, t_end_s=args.t_end, dt_s=args.dt, progress=Progress(args.quiet))
    print_result(args, result, result.save(out, stem=f"shock_{args.system}_{args.model}"))
    return 0


def register(sub, common) -> None:
    """Add ``shock`` to the CLI."""
    p = sub.add_parser("shock", help="half-sine support shock: relative deflection, modes at its peak, input SRS "
                                     "(CSV + PNG + JSON)",
                       description="Every support moves in z with a half-sine acceleration pulse (the drive on a shock "
                                   "table, or dropped); the relative displacement at each --output by complex-mode "
                                   "superposition (modes to --fmax plus the static residual), both models, and the "
                                   "input's shock response spectrum (docs/shock.md). Stations (SI): disk:r,theta[,z], "
                                   "base:x,y[,z], hub:z|x|y|tx|ty.")
    common(p)
    p.add_argument("--model", default="both", choices=("reduced", "fem", "both"), help="which model(s)")
    p.add_argument("--speed", type=SPEED, default=0.0, help="spin speed [rpm]")
    p.add_argument("--amplitude", type=float, default=300.0, help="peak support acceleration [g]")
    p.add_argument("--duration", type=float, default=1e-3, help="pulse duration [s] (1 ms 300 g; the paper's 2 ms 50 g)")
    p.add_argument("--output", action="append", required=True, help="a response station (repeat for more)")
    p.add_argument("--damping", default="modal:0.01",
                   help="modal:zeta or rayleigh:alpha,beta [1/s, s], added to the bearing dampers, or none")
    p.add_argument("--fmax", type=POSITIVE, default=5000.0, help="keep the modes up to this frequency [Hz]")
    p.add_argument("--n-modes", type=POSITIVE_INT, default=None, help="keep the N lowest modes instead of --fmax's")
    p.add_argument("--no-residual", action="store_true", help="leave out the static share of the modes not kept")
    p.add_argument("--t-end", type=POSITIVE, default=0.02, help="record length [s]")
    p.add_argument("--dt", type=POSITIVE, default=None,
                   help="time step [s] (default: 1/(20 fmax) or duration/20, the smaller; at most 1/(10 fmax))")
    p.add_argument("--out", default=None, help="output folder (default: reports/<case>/shock)")
    p.add_argument("--json", action="store_true", help="print JSON instead of a summary")
    p.set_defaults(func=cmd_shock)
