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
import re
import signal
import sys
import threading
import warnings

# Only the standard library above: the console script imports this module before main() can catch a Ctrl-C, so
# everything else (NumPy, the case, the commands) is imported inside main(), once its handlers are in place.


class _Interrupted(KeyboardInterrupt):
    """Ctrl-C.  A subclass, because Python kills itself with SIGINT at exit (exit status -2, not 130) once
    a bare KeyboardInterrupt has escaped an embedded ``exec`` -- which a Ctrl-C during an import can do."""


class _Terminated(BaseException):
    """SIGTERM, raised like Ctrl-C so that every ``finally`` (temporaries, staging folders) runs."""


def _on_sigint(signum, frame):
    raise _Interrupted


def _on_sigterm(signum, frame):
    raise _Terminated


if __name__ == "__main__":  # python -m diskxval.workflows.cli: a Ctrl-C before main() is handled too
    signal.signal(signal.SIGINT, _on_sigint)
    signal.signal(signal.SIGTERM, _on_sigterm)

EXIT_CODES = ("exit codes: 0 success (all checks pass), 1 a check failed, 2 bad input (one line naming the field,\n"
              "  its value and the allowed range; nothing written), 3 numerical failure (one line), 130 interrupted\n"
              "  (Ctrl-C; 143 on SIGTERM), temporaries removed")

#: one module per command, in the order of ``--help``; each has ``register(subparsers, common)``
COMMAND_MODULES: tuple = tuple(f"diskxval.workflows.{m}" for m in (
    "commands.case", "commands.modes", "commands.campbell", "commands.compare", "commands.converge",
    "commands.shapes", "commands.animate", "commands.frf", "commands.unbalance", "commands.shock", "commands.validate", "sweep.cli", "export", "correlate", "fit.cli"))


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
    from diskxval import version
    from diskxval.workflows.args import common
    parser.add_argument("--version", action="version", version=f"diskxval {version()}",
                        help="print the installed version (package metadata) and exit")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(sub, common)
    return parser


@functools.lru_cache(maxsize=1)
def _parser() -> argparse.ArgumentParser:  # built once per process (main may be called many times)
    return build_parser()


def main(argv=None) -> int:
    """Run one command; returns the exit code of :data:`EXIT_CODES`."""
    previous = None
    if threading.current_thread() is threading.main_thread():  # handlers only where Python allows them
        previous = (signal.signal(signal.SIGINT, _on_sigint), signal.signal(signal.SIGTERM, _on_sigterm))
    try:
        return _run(sys.argv[1:] if argv is None else list(argv))
    except _Terminated:
        print("diskxval: terminated", file=sys.stderr)
        return 143
    except KeyboardInterrupt:   # also during the imports: one line, whenever it comes
        print("diskxval: interrupted", file=sys.stderr)
        return 130
    finally:
        if previous is not None:
            signal.signal(signal.SIGINT, previous[0])
            signal.signal(signal.SIGTERM, previous[1])


#: a value that starts with "-" and a digit (``--speeds -1000:1000:5``, ``--speed -5e3``): argparse would read it
#: as an option and say "expected one argument" instead of the option's own range error
_NEGATIVE = re.compile(r"^-\.?\d")


def with_negative_values(argv: list) -> list:
    """``["--speeds", "-1000:1000:5"]`` -> ``["--speeds=-1000:1000:5"]``, so the option's own check judges it.

    Example
    -------
    >>> with_negative_values(["campbell", "--speeds", "-1000:1000:5", "--quiet"])
    ['campbell', '--speeds=-1000:1000:5', '--quiet']
    """
    out, i = [], 0
    while i < len(argv):
        a = argv[i]
        if a.startswith("--") and "=" not in a and i + 1 < len(argv) and _NEGATIVE.match(argv[i + 1]):
            out.append(f"{a}={argv[i + 1]}")
            i += 2
            continue
        out.append(a)
        i += 1
    return out


def _warning_printer():
    """``warnings.showwarning`` for a command: a Python warning as one ``diskxval: warning: ...`` line (no file
    path, no source line), each text once (the same warning from several models or solves is one line)."""
    seen = set()

    def show(message, category, filename, lineno, file=None, line=None):
        text = " ".join(str(message).split())
        if text not in seen:
            seen.add(text)
            print(f"diskxval: warning: {text}", file=sys.stderr)
    return show


def _run(argv: list) -> int:
    """Parse and run, mapping the library's errors to one line and an exit code."""
    from diskxval.errors import CaseError, NumericalError
    from diskxval.workflows.process_setup import configure_process
    # many models built and solved: freed arrays reused; MKL's threading layer (process-wide: only here)
    configure_process()
    try:
        args = _parser().parse_args(with_negative_values(argv))
        with warnings.catch_warnings():   # restored after: main() may run inside a caller's process
            if getattr(args, "quiet", False):
                warnings.simplefilter("ignore")
            else:
                warnings.showwarning = _warning_printer()
            return args.func(args)
    except SystemExit as exc:  # argparse: --help, --version (0) or a usage error (2, already one line)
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
    except BrokenPipeError:  # e.g. piped into head
        return 0
    except OSError as exc:  # writing an output failed after the checks (disk full, removed folder, ...)
        where = f" {exc.filename}" if exc.filename else ""
        print(f"diskxval: error: cannot write{where}: {exc.strerror or exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
