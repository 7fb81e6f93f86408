"""The two kinds of failure a user can meet, and their CLI exit codes.

* :class:`CaseError` (exit 2) -- bad input: one line naming the field, the value and the allowed range;
* :class:`NumericalError` (exit 3) -- the numerics failed (a solver did not converge, a spectrum-completeness
  check found a missing mode): one line with the reason and the numbers.

A failed *check* (models disagree beyond a tolerance) is neither: it is a result, exit 1.
:class:`SizingRangeWarning` warns of a result whose accuracy nobody checked (a reduced model solved above the
speed range its automatic sizes were chosen for).
"""
from __future__ import annotations


def _one_line(message) -> str:
    """The message on one line (a key or value the user typed may hold line breaks)."""
    return " ".join(str(message).splitlines())


class CaseError(ValueError):
    """A user mistake in a case file, an override or a command-line option (CLI exit code 2)."""

    def __init__(self, message=""):
        super().__init__(_one_line(message))


class NumericalError(RuntimeError):
    """A numerical failure with a one-line reason (CLI exit code 3)."""

    def __init__(self, message=""):
        super().__init__(_one_line(message))


class SizingRangeWarning(UserWarning):
    """A reduced model solved above the speed range its automatic sizes were chosen for (their accuracy is known
    only inside it); build the model for that speed (``reduced.build(case, system, speeds_rpm=[...])``)."""
