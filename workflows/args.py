"""What every command's ``register()`` shares: option types, the case options, and the checks of outputs.

This module sits *below* the command line (:mod:`workflows.cli` only builds the parser and maps
errors to exit codes), so the command modules import from here and never from the CLI.  Every
check here runs before any computation; each raises :class:`~diskxval.errors.CaseError` (exit 2)
with one line naming the option, the value and what is expected.

Example
-------
>>> POSITIVE_INT("3"), JOBS("2")
(3, 2)
>>> JOBS("3")
Traceback (most recent call last):
...
argparse.ArgumentTypeError: '3': expected an integer >= 1 and <= 2
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from diskxval.case import SYSTEMS, embedded_cases, load_case
from diskxval.errors import CaseError
from diskxval.io import check_out_dir, remove_stale


def number(kind, lo, hi=None, *, lo_open=False):
    """argparse type: a finite number of ``kind`` above ``lo`` (and at most ``hi``); the message names both.

    Parameters
    ----------
    kind : type
        ``int`` or ``float``.
    lo : float
    hi : float, optional
    lo_open : bool
        ``> lo`` instead of ``>= lo``.

    Returns
    -------
    callable
    """
    what = "an integer" if kind is int else "a finite number"
    bounds = f"{'>' if lo_open else '>='} {lo:g}" + (f" and <= {hi:g}" if hi is not None else "")

    def parse(text):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r}: expected {'an integer' if kind is int else 'a number'} "
                                             f"{bounds}") from None
        if not math.isfinite(value) or (value <= lo if lo_open else value < lo) or (hi is not None and value > hi):
            raise argparse.ArgumentTypeError(f"{text!r}: expected {what} {bounds}")
        return value
    parse.__name__ = kind.__name__
    return parse


POSITIVE_INT = number(int, 1)
POSITIVE = number(float, 0, lo_open=True)
SPEED = number(float, 0)
#: ``validate --jobs``: one process, or two (the step groups of ``workflows.validate.GROUPS``)
JOBS = number(int, 1, 2)


def case_options(p: argparse.ArgumentParser) -> None:
    """``--case``, ``--set``, ``--max-dofs``, ``--quiet``: every command that loads a case."""
    p.add_argument("--case", default="paper", help=f"embedded case ({', '.join(embedded_cases())}) or TOML path")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="SECTION.KEY=VALUE",
                   help="override a case field, e.g. --set baseplate.edges=CCCC or --set fem.mesh_size=3e-3 "
                        "(values are TOML literals or bare strings; repeatable; see docs/cases.md)")
    p.add_argument("--max-dofs", type=POSITIVE_INT, default=None, metavar="N",
                   help="refuse to build a model above N degrees of freedom (default: fem.max_dofs, "
                        "reduced.max_dofs, or a limit from this machine's memory)")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")


def common(p: argparse.ArgumentParser, system_default: str = "full") -> None:
    """:func:`case_options` and ``--system``: the ``common`` every ``register(sub, common)`` receives."""
    case_options(p)
    p.add_argument("--system", default=system_default, choices=SYSTEMS, help="which system to solve")


def case_from_args(args):
    """The validated case of ``--case``, ``--set`` and ``--max-dofs``.

    A ``[reference]`` the case's drive no longer matches is dropped; that is said once, on stderr.
    """
    overrides = list(args.overrides)
    if getattr(args, "max_dofs", None) is not None:
        overrides += [f"fem.max_dofs={args.max_dofs}", f"reduced.max_dofs={args.max_dofs}"]
    case = load_case(args.case, overrides)
    if case.reference_dropped:  # not progress: shown under --quiet too, as the numbers it hides would mislead
        print(case.reference_dropped, file=sys.stderr)
    return case


def check_input(path, option: str, what: str):
    """An input file the user named: an existing regular file (None passes: the option was not given).

    Parameters
    ----------
    path : str or Path or None
    option : str
    what : str
        What the file is, for the message (e.g. ``"a UFF or CSV modal test"``).

    Returns
    -------
    Path or None

    Raises
    ------
    CaseError
        Empty, a folder, or no such file.
    """
    if path is None:
        return None
    text = str(path)
    file = Path(text).expanduser()
    if not text.strip():
        raise CaseError(f"{option} {text!r}: expected {what}")
    if file.is_dir():
        raise CaseError(f"{option} {text!r}: is a folder, expected {what}")
    if not file.is_file():
        raise CaseError(f"{option} {text!r}: no such file ({what})")
    return file


def default_out(args, case, command: str):
    """``--out`` as typed (``check_out_dir`` judges the text: ``""`` is no folder, not ``"."``), or the command's
    own folder ``reports/<case>/<command>``; not checked here."""
    return args.out if args.out is not None else Path("reports") / case.name / command


def out_dir(args, case, command: str) -> Path:
    """``--out`` or ``reports/<case>/<command>``, checked before any work; stale temporaries removed."""
    out = check_out_dir(default_out(args, case, command))
    remove_stale(out)
    return out


def print_wrote(args, paths) -> None:
    """A ``wrote <path>`` line per file: on stdout, or with ``--json`` on stderr (stdout holds the JSON alone),
    where ``--quiet`` silences them."""
    json_mode = getattr(args, "json", False)
    if json_mode and getattr(args, "quiet", False):
        return
    for p in paths:
        print(f"wrote {p}", file=sys.stderr if json_mode else sys.stdout)


def print_result(args, result, paths) -> None:
    """What a command prints: with ``--json`` the result's JSON alone (``result.to_json()``, the text the Python
    API returns), else its ``summary()``; then :func:`print_wrote` of the files."""
    if getattr(args, "json", False):
        timings = getattr(args, "timings", False)
        if hasattr(result, "to_json"):
            sys.stdout.write(result.to_json(timings))
        else:   # a result with to_dict() only: the same text to_json() would give
            from .notebook import json_text
            sys.stdout.write(json_text(result.to_dict(), timings) + "\n")
        sys.stdout.flush()
    else:
        print(result.summary())
    print_wrote(args, paths)


def check_sizes(case, systems=SYSTEMS, models=("reduced", "fem"), where: str = "") -> None:
    """The size guards of ``models`` for ``systems`` at the case's settings, before any model is built.

    Parameters
    ----------
    case : Case
    systems, models : sequence of str
    where : str
        Prefix of the message (e.g. which ladder rung), "" for the case itself.

    Raises
    ------
    CaseError
        A model above ``fem.max_dofs`` / ``reduced.max_dofs`` (``--max-dofs``) or this machine's memory.
    """
    import importlib
    # only the guards asked for: importing the FE package (scikit-fem, SciPy's sparse stack) for a reduced-only
    # command cost more than the command itself
    guards = {m: importlib.import_module(f"diskxval.{m}.estimate").check_size for m in models}
    try:
        for system in systems:
            for model in models:
                guards[model](case, system)
    except CaseError as exc:
        if not where:
            raise
        raise CaseError(f"{where}: {exc}") from None
