"""``diskxval converge``: convergence studies over mode count (reduced) and mesh size (FE)."""
from __future__ import annotations

import json

from diskxval.io import atomic_write_text, split_timings
from diskxval.progress import Progress

from ..args import POSITIVE_INT, case_from_args, check_sizes, json_text, out_dir


def _plan(case, system: str, models) -> list:
    """``(model, k, name, ladder)`` of every study, each rung's size checked first (a late rung is the largest)."""
    from diskxval.workflows.convergence import default_ladders
    plan = []
    for model in models:
        for k, (name, ladder) in enumerate(default_ladders(case, system, model)):
            for i, rung in enumerate(ladder):
                check_sizes(case.with_overrides(list(rung)), (system,), (model,),
                            where=f"converge ladder {name}, rung {i + 1} ({', '.join(rung)})")
            plan.append((model, k, name, ladder))
    return plan


def cmd_converge(args) -> int:
    from diskxval.exact import annulus_frequency
    from diskxval.workflows.convergence import run_convergence
    case = case_from_args(args)
    out = out_dir(args, case, "converge")
    plan = _plan(case, args.system, ("reduced", "fem") if args.model == "both" else (args.model,))
    progress = Progress(args.quiet)

    def exact(lab):  # the clamped-free annulus is exact only for the disk on a fixed hub
        return annulus_frequency(case.disk, lab.n, lab.s) if args.system == "disk" and lab.part == "disk" else None
    results = []
    for model, k, name, ladder in plan:
        study = run_convergence(case, args.system, model, ladder, n_track=args.modes, exact=exact,
                                parameter=name, progress=progress)
        stem = f"{args.system}_{model}_{k}"
        data, times = split_timings(study.to_dict())  # the study's numbers apart from its wall-clock times
        atomic_write_text(out / f"{stem}.json", json.dumps(data, indent=2) + "\n")
        atomic_write_text(out / f"{stem}_timings.json", json.dumps(times, indent=2) + "\n")
        study.plot(out / f"{stem}_dofs.png", against="dofs")
        study.plot(out / f"{stem}_seconds.png", against="seconds")
        results.append(study.to_dict())
        if not args.json:
            print(study.table())
            print(f"wrote {out}/{stem}.json, {stem}_timings.json, {stem}_dofs.png, {stem}_seconds.png\n")
    if args.json:
        print(json_text(results, args.timings))
    return 0


def register(sub, common) -> None:
    """Add ``converge`` to the CLI."""
    p = sub.add_parser("converge", help="convergence studies over mode count / mesh (tables, JSON, log-log plots)",
                       description="Convergence studies over mode count (reduced) and mesh size (FE).")
    common(p, system_default="disk")
    p.add_argument("--model", default="both", choices=("reduced", "fem", "both"), help="which model(s)")
    p.add_argument("--modes", type=POSITIVE_INT, default=8, help="how many of the lowest modes to follow")
    p.add_argument("--out", default=None, help="output folder (default: reports/<case>/converge)")
    p.add_argument("--json", action="store_true", help="print JSON instead of tables")
    p.add_argument("--timings", action="store_true", help="with --json: include wall-clock times")
    p.set_defaults(func=cmd_converge)
