"""``diskxval`` command line: build the parser from the command modules, run one command, map its errors.

Every command is a thin wrapper over a library call in a module of its own (:data:`COMMAND_MODULES`,
each with ``register(subparsers, common)``); their shared options and checks are in
:mod:`workflows.args`, so no module imports this one.  One exit-code contract for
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
import signal
import sys
import threading

from diskxval.memory import keep_freed_memory
from diskxval.threads import prefer_sequential_mkl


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
    from diskxval.errors import CaseError, NumericalError
    from diskxval.workflows.args import common
except (KeyboardInterrupt, _Terminated) as _exc:  # pragma: no cover - timing dependent
    if __name__ != "__main__":
        raise
    print(f"diskxval: {'terminated' if isinstance(_exc, _Terminated) else 'interrupted'}", file=sys.stderr)
    raise SystemExit(143 if isinstance(_exc, _Terminated) else 130) from None

EXIT_CODES = ("exit codes: 0 success (all checks pass), 1 a check failed, 2 bad input (one line naming the field,\n"
              "  its value and the allowed range; nothing written), 3 numerical failure (one line), 130 interrupted\n"
              "  (Ctrl-C; 143 on SIGTERM), temporaries removed")

#: one module per command, in the order of ``--help``; each has ``register(subparsers, common)``
COMMAND_MODULES: tuple = tuple(f"diskxval.workflows.{m}" for m in (
    "commands.case", "commands.modes", "commands.campbell", "commands.compare", "commands.converge",
    "commands.shapes", "commands.frf", "commands.unbalance", "commands.shock", "commands.validate", "sweep.cli", "export", "correlate", "fit.cli"))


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


def build_parser() -> argparse.ArgumentParser:
    """The ``diskxval`` parser: each module of :data:`COMMAND_MODULES` registers its command."""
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
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(sub, common)
    return parser


@functools.lru_cache(maxsize=1)
def _parser() -> argparse.ArgumentParser:  # built once per process (main may be called many times)
    return build_parser()


def main(argv=None) -> int:
    """Run one command; returns the exit code of :data:`EXIT_CODES`."""
    keep_freed_memory()  # many models built and solved: reuse freed arrays instead of faulting in new pages
    prefer_sequential_mkl()  # MKL's threading layer: process-wide, so only here, in our own process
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
