"""Progress on stderr for long work; silent when quiet."""
from __future__ import annotations

import sys
import time
from contextlib import contextmanager


class Progress:
    """Prints ``[diskxval] step ... 1.23 s`` lines on stderr.

    Parameters
    ----------
    quiet : bool
        Print nothing.
    stream : file, optional
        Where to print (default ``sys.stderr``).
    """

    def __init__(self, quiet: bool = False, stream=None):
        self.quiet = quiet
        self.stream = stream or sys.stderr

    def say(self, text: str) -> None:
        if not self.quiet:
            print(f"[diskxval] {text}", file=self.stream, flush=True)

    @contextmanager
    def step(self, text: str):
        """Time a step; report it when it took more than a second."""
        t0 = time.perf_counter()
        yield
        dt = time.perf_counter() - t0
        if dt > 1.0:
            self.say(f"{text}: {dt:.1f} s")


SILENT = Progress(quiet=True)
