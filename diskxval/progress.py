"""Progress on stderr for long work: a tqdm bar on a terminal, one line per step elsewhere, nothing when quiet.

:class:`Progress` is what every long function takes (``say``, ``step``, ``quiet``).  Work made of counted
parts (validate's steps, a sweep's points, a convergence ladder's rungs, a fit's starts) opens a
:meth:`Progress.bar`: on a terminal that is one tqdm bar, the latest message shown beside it; when stderr
is a file or a pipe (a log, CI) each part is one ``[diskxval] ...`` line, as before bars existed.

Example
-------
>>> import io
>>> log = io.StringIO()                      # not a terminal: one line per part
>>> p = Progress(stream=log)
>>> with p.bar(2, "study") as bar:
...     bar.update("part 1: 0.1 s")
...     bar.update("part 2: 0.2 s")
>>> print(log.getvalue(), end="")
[diskxval] part 1: 0.1 s
[diskxval] part 2: 0.2 s
>>> Progress(quiet=True, stream=log).say("not shown") is None
True
"""
from __future__ import annotations

import sys
import time
from contextlib import contextmanager


class Progress:
    """Progress messages on stderr.

    Parameters
    ----------
    quiet : bool
        Print nothing.
    stream : file, optional
        Where to print (default ``sys.stderr``).
    bars : bool, optional
        Draw tqdm bars for :meth:`bar` (default: when ``stream`` is a terminal).  False gives the
        line-per-part form everywhere (e.g. a second process writing to the same terminal).
    """

    def __init__(self, quiet: bool = False, stream=None, bars: bool | None = None):
        self.quiet = quiet
        self.stream = stream or sys.stderr
        self.bars = bars
        self.active = None   #: the open terminal bar: messages go beside it instead of breaking its line

    @property
    def tty(self) -> bool:
        """Whether :meth:`bar` draws a bar (a terminal, unless ``bars`` says otherwise)."""
        if self.bars is not None:
            return self.bars
        isatty = getattr(self.stream, "isatty", None)
        try:
            return bool(isatty and isatty())
        except ValueError:   # a closed stream
            return False

    def say(self, text: str) -> None:
        """One message: a ``[diskxval] text`` line, or the open bar's latest message."""
        if self.quiet:
            return
        if self.active is not None:
            self.active.show(text)
            return
        print(f"[diskxval] {text}", file=self.stream, flush=True)

    @contextmanager
    def step(self, text: str):
        """Time a step; report it when it took more than a second."""
        t0 = time.perf_counter()
        yield
        dt = time.perf_counter() - t0
        if dt > 1.0:
            self.say(f"{text}: {dt:.1f} s")

    def bar(self, total: int, desc: str, unit: str = "step") -> "Bar":
        """A counted piece of work of ``total`` parts (a context manager; see :class:`Bar`)."""
        return Bar(self, total, desc, unit)


class Bar:
    """``total`` parts of one piece of work: a tqdm bar on a terminal, else a line per finished part.

    Parameters
    ----------
    progress : Progress
    total : int
    desc : str
        The bar's name (e.g. ``"validate"``).
    unit : str
    """

    def __init__(self, progress: Progress, total: int, desc: str, unit: str = "step"):
        self.progress, self.total, self.desc = progress, total, desc
        self.n = 0
        self.tqdm = None
        if not progress.quiet and progress.tty and progress.active is None:   # one bar at a time
            from tqdm import tqdm   # here: importing diskxval must not import tqdm
            self.tqdm = tqdm(total=total, desc=f"[diskxval] {desc}", unit=unit, file=progress.stream, leave=True,
                             dynamic_ncols=True)
            progress.active = self

    def __enter__(self) -> "Bar":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def update(self, text: str | None = None, n: int = 1) -> None:
        """``n`` more parts done; ``text`` says which (the line without a terminal, the bar's message on one)."""
        self.n += n
        if self.tqdm is not None:
            if text:
                self.tqdm.set_postfix_str(text, refresh=False)
            self.tqdm.update(n)
        elif text and not self.progress.quiet:
            print(f"[diskxval] {text}", file=self.progress.stream, flush=True)

    def show(self, text: str) -> None:
        """What is under way now, without counting a part."""
        if self.tqdm is not None:
            self.tqdm.set_postfix_str(text)
        elif not self.progress.quiet:
            print(f"[diskxval] {text}", file=self.progress.stream, flush=True)

    def close(self) -> None:
        if self.tqdm is not None:
            self.tqdm.close()
            self.tqdm = None
            self.progress.active = None

    def ticker(self) -> Progress:
        """A :class:`Progress` for a callee that says one line per finished part: each ``say`` is an
        :meth:`update` (its ``step`` messages only show)."""
        return Ticker(self)


class Ticker(Progress):
    """The :class:`Progress` of :meth:`Bar.ticker`: ``say`` counts a part of the bar."""

    def __init__(self, bar: Bar):
        super().__init__(bar.progress.quiet, bar.progress.stream, bar.progress.bars)
        self.owner = bar

    def say(self, text: str) -> None:
        self.owner.update(text)

    @contextmanager
    def step(self, text: str):
        t0 = time.perf_counter()
        yield
        if time.perf_counter() - t0 > 1.0:
            self.owner.show(f"{text}: {time.perf_counter() - t0:.1f} s")


SILENT = Progress(quiet=True)
