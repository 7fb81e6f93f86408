"""``diskxval shapes``: off-screen mode-shape images (reduced and FE side by side with ``--model both``)."""
from __future__ import annotations

from diskxval.progress import Progress

from ..args import POSITIVE_INT, SPEED, case_from_args, check_sizes, out_dir


def cmd_shapes(args) -> int:
    from diskxval.compare.models import build_model, compare_both
    from diskxval.workflows.images import render_modes, render_pair
    case = case_from_args(args)
    case.omega(args.speed)
    if case.baseplate.shape == "mesh" and args.system in ("base", "full"):
        # the images draw a general plate on its gmsh mesh (workflows.image_fields.plate_draw_mesh): a mesh file's
        # plate has none yet, so refuse before any work rather than fail in the drawing
        from diskxval import CaseError
        raise CaseError(f"baseplate.shape = 'mesh': shapes does not draw a plate from a mesh file yet (system "
                        f"{args.system}); systems disk and rotor draw no baseplate (docs/baseplates.md)")
    out = out_dir(args, case, "shapes")
    check_sizes(case, (args.system,), ("reduced", "fem") if args.model == "both" else (args.model,))
    progress = Progress(args.quiet)
    if args.model == "both":
        cmp, _ = compare_both(case, args.system, args.speed, progress)
        red = cmp.modes_a
        with progress.step(f"rendering {min(args.count, len(cmp.pairs))} pairs"):
            paths = [render_pair(red, p.a_index, cmp.aligned_b(p), 0,
                                 out / f"{args.system}_pair_{p.a_index:02d}_{p.b_index:02d}.png", view=args.view)
                     for p in cmp.pairs[:args.count]]
    else:
        modes = build_model(case, args.system, args.model, progress, [args.speed]).solve(args.speed)
        with progress.step(f"rendering {min(args.count, len(modes))} modes"):
            paths = render_modes(modes, out, indices=range(min(args.count, len(modes))), view=args.view,
                                 prefix=f"{args.system}_")
    for p in paths:
        print(f"wrote {p}")
    return 0


def register(sub, common) -> None:
    """Add ``shapes`` to the CLI."""
    p = sub.add_parser("shapes", help="off-screen mode-shape images (pairs side by side with --model both)",
                       description="Off-screen mode-shape images (reduced and FE side by side with --model both).")
    common(p)
    p.add_argument("--model", default="both", choices=("reduced", "fem", "both"), help="which model(s)")
    p.add_argument("--speed", type=SPEED, default=0.0, help="spin speed [rpm]")
    p.add_argument("--count", type=POSITIVE_INT, default=8, help="how many modes or pairs")
    p.add_argument("--view", default="iso", choices=("iso", "top"), help="camera")
    p.add_argument("--out", default=None, help="output folder (default: reports/<case>/shapes)")
    p.set_defaults(func=cmd_shapes)
