"""``diskxval`` command line: parse, build a Case, call the library, print or write.

Every command is a thin wrapper over a library call.  One exit-code contract for
every command (:data:`EXIT_CODES`, also in each ``--help``): 0 success, 1 a check
failed, 2 bad input (one line naming the field, the value and the allowed
range; nothing written), 3 a numerical failure (one line), 130 interrupted.
Output paths are checked before any work; each writing command has its own
default folder ``reports/<case>/<command>/`` and replaces only files of its own.
"""
from __future__ import annotations

import argparse
import functools
import importlib
import json
import math
import signal
import sys
import threading
from pathlib import Path

from diskxval.memory import keep_freed_memory


class _Interrupted(KeyboardInterrupt):
    """Ctrl-C.  A subclass, because Python kills itself with SIGINT at exit (exit status -2, not 130) once
    a bare KeyboardInterrupt has escaped an embedded ``exec`` -- which a Ctrl-C during an import can do."""


class _Terminated(BaseException):
    """SIGTERM, raised like Ctrl-C so that every ``finally`` (temporaries, staging folders) runs."""


def _on_sigint(signum, frame):
    raise _Interrupted


def _on_sigterm(signum, frame):
    raise _Terminated


if __name__ == "__main__":  # python -m diskxval.workflows.cli: a Ctrl-C during the imports below is handled too
    signal.signal(signal.SIGINT, _on_sigint)
    signal.signal(signal.SIGTERM, _on_sigterm)
try:
    from diskxval.case import SYSTEMS, CaseError, embedded_cases, load_case, parse_speed_range
    from diskxval.errors import NumericalError
    from diskxval.io import atomic_write_text, check_out_dir, check_out_file, remove_stale, split_timings
    from diskxval.progress import Progress
except (KeyboardInterrupt, _Terminated) as _exc:  # pragma: no cover - timing dependent
    if __name__ != "__main__":
        raise
    print(f"diskxval: {'terminated' if isinstance(_exc, _Terminated) else 'interrupted'}", file=sys.stderr)
    raise SystemExit(143 if isinstance(_exc, _Terminated) else 130) from None

EXIT_CODES = ("exit codes: 0 success (all checks pass), 1 a check failed, 2 bad input (one line naming the field,\n"
              "  its value and the allowed range; nothing written), 3 numerical failure (one line), 130 interrupted\n"
              "  (Ctrl-C; 143 on SIGTERM), temporaries removed")



#: modules with ``register(subparsers, common)`` adding one command each (keeps this file small)
COMMAND_MODULES: tuple = ("diskxval.workflows.sweep.cli", "diskxval.workflows.export", "diskxval.workflows.correlate", "diskxval.workflows.fit.cli")


class _Formatter(argparse.ArgumentDefaultsHelpFormatter, argparse.RawDescriptionHelpFormatter):
    """Shows each option's default (unless its help states it) and keeps the epilog's line breaks."""

    def _get_help_string(self, action):
        text = action.help or ""
        if "default" in text or action.default in (None, False, [], argparse.SUPPRESS):
            return text
        return super()._get_help_string(action)


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):  # every (sub)command: defaults shown, the exit-code contract in --help
        kwargs.setdefault("formatter_class", _Formatter)
        epilog = kwargs.get("epilog")
        kwargs["epilog"] = f"{epilog}\n{EXIT_CODES}" if epilog else EXIT_CODES
        super().__init__(*args, **kwargs)

    def error(self, message):  # one line, exit 2, like every other user mistake
        print(f"diskxval: error: {' '.join(message.split())} (see --help)", file=sys.stderr)
        raise SystemExit(2)


def _number(kind, lo, *, lo_open=False):
    """argparse type: a finite number of ``kind`` above ``lo`` (the message names value and range)."""
    def parse(text):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r}: expected {'an integer' if kind is int else 'a number'} "
                                             f"{'>' if lo_open else '>='} {lo:g}") from None
        if not math.isfinite(value) or (value <= lo if lo_open else value < lo):
            raise argparse.ArgumentTypeError(f"{text!r}: expected {'an integer' if kind is int else 'a finite number'} "
                                             f"{'>' if lo_open else '>='} {lo:g}")
        return value
    parse.__name__ = kind.__name__
    return parse


POSITIVE_INT = _number(int, 1)
POSITIVE = _number(float, 0, lo_open=True)
SPEED = _number(float, 0)


def _case_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--case", default="paper", help=f"embedded case ({', '.join(embedded_cases())}) or TOML path")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="SECTION.KEY=VALUE",
                   help="override a case field, e.g. --set baseplate.edges=CCCC or --set fem.mesh_size=3e-3 "
                        "(values are TOML literals or bare strings; repeatable; see docs/cases.md)")
    p.add_argument("--max-dofs", type=POSITIVE_INT, default=None, metavar="N",
                   help="refuse to build a model above N degrees of freedom (default: fem.max_dofs, "
                        "reduced.max_dofs, or a limit from this machine's memory)")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")


def _common(p: argparse.ArgumentParser, system_default: str = "full") -> None:
    _case_options(p)
    p.add_argument("--system", default=system_default, choices=SYSTEMS, help="which system to solve")


def _case(args):
    overrides = list(args.overrides)
    if getattr(args, "max_dofs", None) is not None:
        overrides += [f"fem.max_dofs={args.max_dofs}", f"reduced.max_dofs={args.max_dofs}"]
    return load_case(args.case, overrides)


def _out_dir(args, case, command: str) -> Path:
    """``--out`` or ``reports/<case>/<command>``, checked before any work; stale temporaries removed."""
    out = check_out_dir(args.out if args.out is not None else Path("reports") / case.name / command)
    remove_stale(out)
    return out


def _json(data: dict, timings: bool = False) -> str:
    """JSON text; wall-clock times left out unless asked for (identical inputs, identical bytes)."""
    return json.dumps(data if timings else split_timings(data)[0], indent=2)


def cmd_case(args) -> int:
    print(_case(args).to_toml(), end="")
    return 0


#: ``modes`` lists this band by default [Hz] when the case sets no ``compare.band_hz``
DEFAULT_BAND_HZ = 10000.0


def default_band_hz(case) -> float:
    """The band ``modes`` lists by default: the case's band of interest, else 10 kHz."""
    return case.compare.band_hz if case.compare.band_hz > 0 else DEFAULT_BAND_HZ


def model_notes(case, system: str, model: str, fmax: float, default: bool) -> list:
    """Plain-words notes under a mode table: the band cut, and what the reduced basis cannot show."""
    notes = [f"note: modes listed up to {fmax:g} Hz" + (" (default band; --fmax to change)" if default else "")]
    if model == "reduced" and system != "base":
        d = case.reduced.diameters
        notes.append(f"note: the reduced disk basis holds n = 0..{d} nodal diameters with {case.reduced.radial} "
                     f"radial functions each: disk modes with n > {d} are not represented (reduced.diameters)")
    return notes


def cmd_modes(args) -> int:
    from diskxval.compare.models import build_model
    case = _case(args)
    case.omega(args.speed)
    if args.vtu is not None:
        if args.model != "fem":
            raise CaseError(f"--vtu {args.vtu}: mode shapes are exported from the FE mesh; use --model fem")
        remove_stale(check_out_file(args.vtu, "--vtu", ".vtu").parent)
    progress = Progress(args.quiet)
    with progress.step(f"{args.model} {args.system}: build"):
        model = build_model(case, args.system, args.model, progress)
    with progress.step(f"{args.model} {args.system}: solve"):
        modes = model.solve(args.speed)
    if args.json:
        print(_json(modes.to_dict(), args.timings))
    else:
        fmax = args.fmax if args.fmax is not None else default_band_hz(case)
        print(modes.table(fmax=fmax, count=args.count))
        for line in model_notes(case, args.system, args.model, fmax, args.fmax is None):
            print(line)
    if args.vtu:
        from diskxval.fem.export import write_vtu
        print(f"wrote {write_vtu(modes, args.vtu)}", file=sys.stderr if args.json else sys.stdout)
    return 0


def cmd_campbell(args) -> int:
    from .campbell import run_campbell
    case = _case(args)
    speeds = parse_speed_range(args.speeds or case.speeds.campbell, max_rpm=case.speeds.max_rpm)
    out = _out_dir(args, case, "campbell")
    result = run_campbell(case, args.system, args.model, speeds, progress=Progress(args.quiet))
    paths = result.save(out, stem=f"campbell_{args.system}_{args.model}")
    if args.json:
        print(_json(result.to_dict()))
    else:
        print(result.summary())
        for p in paths:
            print(f"wrote {p}")
    return 0


def cmd_compare(args) -> int:
    from diskxval.compare.models import compare_both
    case = _case(args)
    case.omega(args.speed)
    cmp, _ = compare_both(case, args.system, args.speed, Progress(args.quiet))
    if args.json:
        print(_json(cmp.to_dict()))
    else:
        print(cmp.table(fmt=args.format))
    return 0


def _steps(text):
    """``--steps`` as a tuple of known step names (None: all)."""
    from .validate import STEPS
    if text is None:
        return None
    steps = tuple(s.strip() for s in text.split(","))
    bad = [s for s in steps if s not in STEPS]
    if bad or not steps:
        raise CaseError(f"--steps {text!r}: expected a comma-separated subset of {', '.join(STEPS)}")
    return steps


def _check_sizes(case) -> None:
    """Both models' size guards for every system at the case's settings, before a long run starts."""
    from diskxval.fem.estimate import check_size as fem_size
    from diskxval.reduced.estimate import check_size as reduced_size
    for system in SYSTEMS:
        reduced_size(case, system)
        fem_size(case, system)


def cmd_validate(args) -> int:
    from .validate import run_validate
    from .validate_measured import with_test
    case = with_test(_case(args), args.test, args.test_system)  # --test: the case's [measured] test
    steps = _steps(args.steps)
    _check_sizes(case)
    out = _out_dir(args, case, "validate")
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
    out = _out_dir(args, case, "converge")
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
        print(_json(results, args.timings))
    return 0


def cmd_shapes(args) -> int:
    from .images import render_modes, render_pair
    from diskxval.compare.models import build_model, compare_both
    case = _case(args)
    case.omega(args.speed)
    out = _out_dir(args, case, "shapes")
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
                                 prefix=f"{args.system}_")
    for p in paths:
        print(f"wrote {p}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="diskxval",
                     description="Cross-validate a reduced assumed-mode model and an independent scikit-fem "
                                 "Kirchhoff FE model\nof a spinning disk on a spindle on a flexible baseplate "
                                 "(SI units, speeds in rpm).",
                     epilog="examples:\n  diskxval validate                      # report in reports/paper/validate/\n"
                            "  diskxval modes --system disk --json\n"
                            "  diskxval compare --system full --format md\n"
                            "  diskxval campbell --model both --speeds 0:10000:51\n"
                            "  diskxval case --case paper > mine.toml   # start a case of your own\n"
                            "outputs: each writing command has its own folder reports/<case>/<command>/ (--out to\n"
                            "  change it); it replaces only files it wrote itself")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("case", help="print the resolved case as TOML", description="Print the resolved case "
                       "(base, file and --set merged and validated) as TOML.")
    _common(p)
    p.set_defaults(func=cmd_case)

    p = sub.add_parser("modes", help="natural frequencies and labelled modes of one model",
                       description="Natural frequencies and labelled modes of one model at one speed.")
    _common(p)
    p.add_argument("--model", default="reduced", choices=("reduced", "fem"), help="which model")
    p.add_argument("--speed", type=SPEED, default=0.0, help="spin speed [rpm]")
    p.add_argument("--fmax", type=POSITIVE, default=None, help="list modes up to this frequency [Hz] (default: the case's compare.band_hz, else 10000)")
    p.add_argument("--count", type=POSITIVE_INT, default=30, help="list at most this many modes (JSON lists all)")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.add_argument("--timings", action="store_true", help="with --json: include wall-clock times (t_eigen, ...)")
    p.add_argument("--vtu", default=None, metavar="PATH", help="(FE) write the mode shapes to a .vtu file for ParaView")
    p.set_defaults(func=cmd_modes)

    p = sub.add_parser("campbell", help="Campbell diagram over a speed range (CSV + PNG + JSON)",
                       description="Campbell diagram over a speed range; writes CSV, PNG and JSON.")
    _common(p)
    p.add_argument("--model", default="reduced", choices=("reduced", "fem", "both"), help="which model(s)")
    p.add_argument("--speeds", default=None, help="start:stop:count [rpm] (default: the case's speeds.campbell)")
    p.add_argument("--out", default=None, help="output folder (default: reports/<case>/campbell)")
    p.add_argument("--json", action="store_true", help="print JSON instead of a summary")
    p.set_defaults(func=cmd_campbell)

    p = sub.add_parser("compare", help="pair reduced and FE modes by MAC and tabulate errors",
                       description="Pair reduced and FE modes by MAC and tabulate the frequency errors.")
    _common(p)
    p.add_argument("--speed", type=SPEED, default=0.0, help="spin speed [rpm]")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.add_argument("--format", default="text", choices=("text", "md", "tex", "csv"), help="table format")
    p.set_defaults(func=cmd_compare)

    p = sub.add_parser("converge", help="convergence studies over mode count / mesh (tables, JSON, log-log plots)",
                       description="Convergence studies over mode count (reduced) and mesh size (FE).")
    _common(p, system_default="disk")
    p.add_argument("--model", default="both", choices=("reduced", "fem", "both"), help="which model(s)")
    p.add_argument("--modes", type=POSITIVE_INT, default=8, help="how many of the lowest modes to follow")
    p.add_argument("--out", default=None, help="output folder (default: reports/<case>/converge)")
    p.add_argument("--json", action="store_true", help="print JSON instead of tables")
    p.add_argument("--timings", action="store_true", help="with --json: include wall-clock times")
    p.set_defaults(func=cmd_converge)

    p = sub.add_parser("shapes", help="off-screen mode-shape images (pairs side by side with --model both)",
                       description="Off-screen mode-shape images (reduced and FE side by side with --model both).")
    _common(p)
    p.add_argument("--model", default="both", choices=("reduced", "fem", "both"), help="which model(s)")
    p.add_argument("--speed", type=SPEED, default=0.0, help="spin speed [rpm]")
    p.add_argument("--count", type=POSITIVE_INT, default=8, help="how many modes or pairs")
    p.add_argument("--view", default="iso", choices=("iso", "top"), help="camera")
    p.add_argument("--out", default=None, help="output folder (default: reports/<case>/shapes)")
    p.set_defaults(func=cmd_shapes)

    p = sub.add_parser("validate", help="run every study and write the validation report",
                       description="Run every study of the case with both models and write the validation "
                                   "report\n(index.html, report.md, results.json; step times in timings.json).",
                       epilog="the report's files replace those of the previous run in the same folder (manifest\n"
                              "  .diskxval-validate.json); other files there are left alone.\n"
                              "  the committed example is regenerated on purpose only: --out reports/examples/paper")
    _case_options(p)
    p.add_argument("--out", default=None, help="output folder (default: reports/<case>/validate)")
    p.add_argument("--jobs", type=POSITIVE_INT, default=1,
                   help="1, or 2: the campbell, pivot and convergence steps run in a second process "
                   "beside at_rest, images, paper and thickness (whole steps in parallel; each step stays serial)")
    p.add_argument("--steps", default=None, help="comma-separated subset of: at_rest, paper, campbell, "
                   "thickness, pivot, convergence, images (default: every step that applies to the case; "
                   "paper only for a case whose reference has Ritz rows)")
    p.add_argument("--test", default=None, metavar="FILE", help="modal test (UFF or CSV, geometry TOML beside it) "
                   "correlated with both models at rest: fills the experiment column of its system's table, adds "
                   "its section and checks (default: the case's measured.test; docs/measured.md)")
    p.add_argument("--test-system", default=None, choices=SYSTEMS, help="system the test measured "
                   "(default: the case's measured.system, full)")
    p.set_defaults(func=cmd_validate)
    for name in COMMAND_MODULES:  # commands that live in their own module register themselves
        importlib.import_module(name).register(sub, _common)
    return parser


@functools.lru_cache(maxsize=1)
def _parser() -> argparse.ArgumentParser:  # built once per process (main may be called many times)
    return build_parser()


def main(argv=None) -> int:
    """Run one command; returns the exit code of :data:`EXIT_CODES`."""
    keep_freed_memory()  # many models built and solved: reuse freed arrays instead of faulting in new pages
    previous = None
    if threading.current_thread() is threading.main_thread():  # handlers only where Python allows them
        previous = (signal.signal(signal.SIGINT, _on_sigint), signal.signal(signal.SIGTERM, _on_sigterm))
    try:
        args = _parser().parse_args(argv)
        return args.func(args)
    except _Terminated:
        print("diskxval: terminated", file=sys.stderr)
        return 143
    except SystemExit as exc:  # argparse: --help (0) or a usage error (2, already one line)
        return exc.code if isinstance(exc.code, int) else 2
    except CaseError as exc:
        print(f"diskxval: error: {' '.join(str(exc).split())}", file=sys.stderr)
        return 2
    except NumericalError as exc:
        print(f"diskxval: numerical failure: {' '.join(str(exc).split())}", file=sys.stderr)
        return 3
    except MemoryError:
        print("diskxval: numerical failure: out of memory (lower the model size: fem.mesh_size, reduced.*)",
              file=sys.stderr)
        return 3
    except KeyboardInterrupt:
        print("diskxval: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. piped into head
        return 0
    except OSError as exc:  # writing an output failed after the checks (disk full, removed folder, ...)
        where = f" {exc.filename}" if exc.filename else ""
        print(f"diskxval: error: cannot write{where}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    finally:
        if previous is not None:
            signal.signal(signal.SIGINT, previous[0])
            signal.signal(signal.SIGTERM, previous[1])


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
