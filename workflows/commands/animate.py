"""``diskxval animate``: a mode in the space-fixed frame as a GIF and an MP4, reduced and FE side by side."""
from __future__ import annotations

from diskxval.progress import Progress

from ..args import SPEED, case_from_args, check_sizes, number, out_dir, print_result


def cmd_animate(args) -> int:
    from diskxval.workflows.animate import animate_mode, check_options
    # every option before any work: a bad one is one line, exit 2, nothing written
    check_options(args.frames, args.fps, args.periods, view=args.view)
    if args.mode < 0:
        from diskxval.errors import CaseError
        raise CaseError(f"--mode {args.mode}: expected a mode number >= 0 ('diskxval modes' lists them)")
    case = case_from_args(args)
    case.check_system(args.system)
    case.omega(args.speed)
    if case.baseplate.shape == "mesh" and args.system in ("base", "full"):
        from diskxval import CaseError
        raise CaseError(f"baseplate.shape = 'mesh': animate does not draw a plate from a mesh file yet (system "
                        f"{args.system}); systems disk and rotor draw no baseplate (docs/baseplates.md)")
    out = out_dir(args, case, "animate")
    check_sizes(case, (args.system,), ("reduced", "fem") if args.model == "both" else (args.model,))
    res = animate_mode(case, args.system, args.mode, args.speed, out, model=args.model, frames=args.frames,
                       fps=args.fps, periods=args.periods, view=args.view, progress=Progress(args.quiet))
    print_result(args, res, res.paths)
    return 0 if res.ok else 1


def register(sub, common) -> None:
    """Add ``animate`` to the CLI."""
    from diskxval.workflows.animate import DEFAULT_FPS, DEFAULT_FRAMES, DEFAULT_PERIODS, MAX_FPS, MIN_FRAMES
    p = sub.add_parser(
        "animate", help="a mode in the space-fixed frame as GIF + MP4 (reduced and FE side by side)",
        description="Animate one mode in the space-fixed frame, w(r, theta, t) = Re(phi e^{i omega t}): a forward "
                    "wave turns with the spin (+theta), a backward one against it; the hub and spindle tilt and "
                    "the baseplate moves with the disk. Writes animate_<system>_mode<k>_<rpm>rpm.gif (one period, "
                    "looping) and .mp4 (--periods periods) and checks from the frames that the pattern turns by "
                    "360/n per period in the whirl's sense (exit 1 if not).",
        epilog="example:\n  diskxval animate --system full --mode 3 --speed 5400   # (0,1) disk forward, paper case")
    common(p)
    p.add_argument("--mode", type=int, required=True,
                   help="mode number (0-based, frequency order as 'diskxval modes' lists them; with --model both "
                        "the reduced model's, drawn beside its FE partner by MAC)")
    p.add_argument("--model", default="both", choices=("reduced", "fem", "both"), help="which model(s)")
    p.add_argument("--speed", type=SPEED, default=0.0,
                   help="spin speed [rpm] (default: 0, at rest, where a forward and a backward wave are one "
                        "standing pair)")
    p.add_argument("--frames", type=int, default=DEFAULT_FRAMES,
                   help=f"frames per period, >= {MIN_FRAMES} (default: {DEFAULT_FRAMES})")
    p.add_argument("--fps", type=number(float, 0, MAX_FPS, lo_open=True), default=DEFAULT_FPS,
                   help=f"frames per second, > 0 and <= {MAX_FPS:g} (default: {DEFAULT_FPS:g}: 50 ms, a whole GIF "
                        "frame time)")
    p.add_argument("--periods", type=int, default=DEFAULT_PERIODS,
                   help=f"periods in the MP4; the GIF holds one and loops (default: {DEFAULT_PERIODS})")
    p.add_argument("--view", default="iso", choices=("iso", "top"),
                   help="camera: iso (lit) or top (unlit plan view; its frames are also checked from their pixels)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--out", default=None, help="output folder (default: reports/<case>/animate)")
    p.set_defaults(func=cmd_animate)
