"""``diskxval`` command line: parse, build a Case, call the library, print or write.

Every command is a thin wrapper over a library call.  User mistakes (bad case
file, bad ``--set``, bad speed) print one line on stderr and exit with code 2.
"""
from __future__ import annotations

import argparse
import importlib
import json
import sys
from pathlib import Path

from diskxval.case import SYSTEMS, CaseError, embedded_cases, load_case, parse_speed_range
from diskxval.errors import NumericalError
from diskxval.progress import Progress


#: modules with ``register(subparsers, common)`` adding one command each (keeps this file small)
COMMAND_MODULES: tuple = ()


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2, like every other user mistake
        print(f"diskxval: error: {message} (see --help)", file=sys.stderr)
        raise SystemExit(2)


def _common(p: argparse.ArgumentParser, system_default: str = "full") -> None:
    p.add_argument("--case", default="paper", help=f"embedded case ({', '.join(embedded_cases())}) or TOML path")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="SECTION.KEY=VALUE",
                   help="override a case field, e.g. --set baseplate.edges=CCCC (repeatable)")
    p.add_argument("--system", default=system_default, choices=SYSTEMS, help="which system to solve")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")


def _case(args):
    return load_case(args.case, args.overrides)


def cmd_case(args) -> int:
    print(_case(args).to_toml(), end="")
    return 0


def cmd_modes(args) -> int:
    from compare.models import build_model
    case = _case(args)
    case.omega(args.speed)
    if args.vtu and args.model != "fem":
        raise CaseError(f"--vtu {args.vtu}: mode shapes are exported from the FE mesh; use --model fem")
    progress = Progress(args.quiet)
    with progress.step(f"{args.model} {args.system}: build"):
        model = build_model(case, args.system, args.model, progress)
    with progress.step(f"{args.model} {args.system}: solve"):
        modes = model.solve(args.speed)
    if args.json:
        print(json.dumps(modes.to_dict(), indent=2))
    else:
        print(modes.table(fmax=args.fmax, count=args.count))
    if args.vtu:
        from fem.export import write_vtu
        print(f"wrote {write_vtu(modes, args.vtu)}", file=sys.stderr if args.json else sys.stdout)
    return 0


def cmd_campbell(args) -> int:
    from .campbell import run_campbell
    case = _case(args)
    speeds = parse_speed_range(args.speeds or case.speeds.campbell, max_rpm=case.speeds.max_rpm)
    out = Path(args.out or f"reports/{case.name}")
    result = run_campbell(case, args.system, args.model, speeds, progress=Progress(args.quiet))
    paths = result.save(out, stem=f"campbell_{args.system}_{args.model}")
    if args.json:
        print(json.dumps(result.to_dict(), indent=2))
    else:
        print(result.summary())
        for p in paths:
            print(f"wrote {p}")
    return 0


def cmd_compare(args) -> int:
    from compare.models import compare_both
    case = _case(args)
    case.omega(args.speed)
    cmp, _ = compare_both(case, args.system, args.speed, Progress(args.quiet))
    if args.json:
        print(json.dumps(cmp.to_dict(), indent=2))
    else:
        print(cmp.table(fmt=args.format))
    return 0


def cmd_validate(args) -> int:
    from .validate import run_validate
    case = _case(args)
    out = Path(args.out or f"reports/{case.name}")
    steps = tuple(args.steps.split(",")) if args.steps else None
    kwargs = {"steps": steps} if steps else {}
    report = run_validate(case, out, progress=Progress(args.quiet), jobs=args.jobs, **kwargs)
    failed = [c for c in report.checks if not c.passed]
    print(f"{'PASS' if report.passed else 'FAIL'}: {len(report.checks) - len(failed)}/{len(report.checks)} checks "
          f"pass; report in {out}/index.html")
    for c in failed:
        print(f"  FAIL {c.name}: {c.value:.4g} > {c.tolerance:.4g} {c.unit}")
    return 0 if report.passed else 1


def cmd_converge(args) -> int:
    from diskxval.exact import annulus_frequency
    from .convergence import default_ladders, run_convergence
    case = _case(args)
    out = Path(args.out or f"reports/{case.name}/convergence")
    progress = Progress(args.quiet)
    models = ("reduced", "fem") if args.model == "both" else (args.model,)

    def exact(lab):  # the clamped-free annulus is exact only for the disk on a fixed hub
        return annulus_frequency(case.disk, lab.n, lab.s) if args.system == "disk" and lab.part == "disk" else None
    results = []
    for model in models:
        for k, (name, ladder) in enumerate(default_ladders(case, args.system, model)):
            study = run_convergence(case, args.system, model, ladder, n_track=args.modes, exact=exact,
                                    parameter=name, progress=progress)
            stem = f"{args.system}_{model}_{k}"
            study.save(out / f"{stem}.json")
            study.plot(out / f"{stem}_dofs.png", against="dofs")
            study.plot(out / f"{stem}_seconds.png", against="seconds")
            results.append(study.to_dict())
            if not args.json:
                print(study.table())
                print(f"wrote {out}/{stem}.json, {stem}_dofs.png, {stem}_seconds.png\n")
    if args.json:
        print(json.dumps(results, indent=2))
    return 0


def cmd_shapes(args) -> int:
    from .images import render_modes, render_pair
    from compare.models import build_model, compare_both
    case = _case(args)
    case.omega(args.speed)
    out = Path(args.out or f"reports/{case.name}/shapes")
    progress = Progress(args.quiet)
    if args.model == "both":
        cmp, _ = compare_both(case, args.system, args.speed, progress)
        red = cmp.modes_a
        with progress.step(f"rendering {min(args.count, len(cmp.pairs))} pairs"):
            paths = [render_pair(red, p.a_index, cmp.aligned_b(p), 0,
                                 out / f"{args.system}_pair_{p.a_index:02d}_{p.b_index:02d}.png", view=args.view)
                     for p in cmp.pairs[:args.count]]
    else:
        modes = build_model(case, args.system, args.model, progress).solve(args.speed)
        with progress.step(f"rendering {min(args.count, len(modes))} modes"):
            paths = render_modes(modes, out, indices=range(min(args.count, len(modes))), view=args.view,
                                 prefix=f"{args.system}_{args.model}_")
    for p in paths:
        print(f"wrote {p}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="diskxval", formatter_class=argparse.RawDescriptionHelpFormatter,
                     description="Cross-validate a reduced assumed-mode model and an independent scikit-fem "
                                 "Kirchhoff FE model\nof a spinning disk on a spindle on a flexible baseplate "
                                 "(SI units, speeds in rpm).",
                     epilog="examples:\n  diskxval validate                      # the report of the paper case\n"
                            "  diskxval modes --system disk --json\n"
                            "  diskxval compare --system full --format md\n"
                            "  diskxval campbell --model both --speeds 0:10000:51\n"
                            "user mistakes exit with code 2 and one line on stderr")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("case", help="print the resolved case as TOML")
    _common(p)
    p.set_defaults(func=cmd_case)

    p = sub.add_parser("modes", help="natural frequencies and labelled modes of one model")
    _common(p)
    p.add_argument("--model", default="reduced", choices=("reduced", "fem"))
    p.add_argument("--speed", type=float, default=0.0, help="spin speed [rpm]")
    p.add_argument("--fmax", type=float, default=None, help="list modes up to this frequency [Hz]")
    p.add_argument("--count", type=int, default=30, help="list at most this many modes (JSON lists all)")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.add_argument("--vtu", default=None, metavar="PATH", help="(FE) write the mode shapes to a .vtu file for ParaView")
    p.set_defaults(func=cmd_modes)

    p = sub.add_parser("campbell", help="Campbell diagram over a speed range (CSV + PNG)")
    _common(p)
    p.add_argument("--model", default="reduced", choices=("reduced", "fem", "both"))
    p.add_argument("--speeds", default=None, help="start:stop:count [rpm], default from the case")
    p.add_argument("--out", default=None, help="output folder (default reports/<case>)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_campbell)

    p = sub.add_parser("compare", help="pair reduced and FE modes by MAC and tabulate errors")
    _common(p)
    p.add_argument("--speed", type=float, default=0.0, help="spin speed [rpm]")
    p.add_argument("--json", action="store_true")
    p.add_argument("--format", default="text", choices=("text", "md", "tex", "csv"))
    p.set_defaults(func=cmd_compare)

    p = sub.add_parser("converge", help="convergence studies over mode count / mesh (tables, JSON, log-log plots)")
    _common(p, system_default="disk")
    p.add_argument("--model", default="both", choices=("reduced", "fem", "both"))
    p.add_argument("--modes", type=int, default=8, help="how many of the lowest modes to follow")
    p.add_argument("--out", default=None, help="output folder (default reports/<case>/convergence)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_converge)

    p = sub.add_parser("shapes", help="off-screen mode-shape images (pairs side by side with --model both)")
    _common(p)
    p.add_argument("--model", default="both", choices=("reduced", "fem", "both"))
    p.add_argument("--speed", type=float, default=0.0, help="spin speed [rpm]")
    p.add_argument("--count", type=int, default=8, help="how many modes or pairs")
    p.add_argument("--view", default="iso", choices=("iso", "top"))
    p.add_argument("--out", default=None, help="output folder (default reports/<case>/shapes)")
    p.set_defaults(func=cmd_shapes)

    p = sub.add_parser("validate", help="run every study and write the validation report")
    p.add_argument("--case", default="paper", help=f"embedded case ({', '.join(embedded_cases())}) or TOML path")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="SECTION.KEY=VALUE")
    p.add_argument("--out", default=None, help="output folder (default reports/<case>)")
    p.add_argument("--jobs", type=int, default=1, help="worker processes")
    p.add_argument("--steps", default=None, help="comma-separated subset of: at_rest, paper, campbell, "
                   "thickness, pivot, convergence, images")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=cmd_validate)
    for name in COMMAND_MODULES:  # commands that live in their own module register themselves
        importlib.import_module(name).register(sub, _common)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except CaseError as exc:
        print(f"diskxval: error: {exc}", file=sys.stderr)
        return 2
    except NumericalError as exc:
        print(f"diskxval: numerical failure: {exc}", file=sys.stderr)
        return 3
    except BrokenPipeError:  # e.g. piped into head
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
