"""The size guard: refuse a sweep too large for this machine's memory or disk before any of it exists.

``--param baseplate.h=0.3e-3:1e-3:10000 --param disk.h=0.4e-3:1e-3:10000`` is 1e8 points: the sweep
holds every point's resolved case and record in memory, and writes each twice (log and grid) to the
store, so such a grid used to fill the machine's memory silently until it was killed.  Here its cost is
estimated from the definition alone (:attr:`SweepDefinition.n_points`, no point built) and refused:

* **count**: at most :data:`diskxval.limits.MEMORY_SHARE` of this machine's memory, at the estimated
  bytes a point holds in the calling process -- the deep size of one point, its resolved case and a
  record of ``n_modes`` modes with labels of :data:`LABEL_CHARS` characters, plus its share of the
  gridded arrays; ``--max-points N`` replaces this limit (the user's own judgement of the machine);
* **store**: at most :data:`DISK_SHARE` of the free disk where the store goes, at the record layout's
  uncompressed bytes a point (:func:`store_bytes_per_point`: an upper bound, Zarr compresses).

Example
-------
>>> from diskxval import load_case
>>> from diskxval.workflows.sweep.definition import SweepDefinition
>>> d = SweepDefinition.from_specs(["disk.h=0.4e-3:1e-3:10000", "baseplate.h=0.3e-3:1e-3:10000"], fe="none")
>>> check_size(d, load_case("paper"), 20, None)                           # doctest: +ELLIPSIS
Traceback (most recent call last):
...
diskxval.errors.CaseError: sweep of 100000000 points: about ... TiB in memory; the limit is ... points ...
"""
from __future__ import annotations

import dataclasses
import shutil
import sys
from pathlib import Path

from diskxval.errors import CaseError
from diskxval.limits import MEMORY_SHARE, machine_memory

from .point import PER_MODE, PER_POINT, TIMINGS, empty_record
from .store import BOOL_FIELDS, STRING_FIELDS

DISK_SHARE = 0.5  #: of the free disk at the store's folder, for one sweep's store
LABEL_CHARS = 32  #: characters of a mode label assumed per mode (``(2,1) disk backward`` is 19)
STRING_CHARS = {"reduced_label": LABEL_CHARS, "reduced_part": 9, "status": 6, "message": 0, "key": 24}
VLEN_PREFIX = 4  #: bytes Zarr's variable-length strings store before each one


def store_bytes_per_point(n_modes: int) -> int:
    """Uncompressed bytes one point adds to the store: its log row plus its grid cell.

    From the record layout (:data:`workflows.sweep.point.PER_MODE`, ``PER_POINT``, ``TIMINGS``, the key):
    8 bytes a number, 1 a flag, a string its assumed characters (:data:`STRING_CHARS`) plus
    :data:`VLEN_PREFIX`; per-mode fields ``n_modes`` times.

    Example
    -------
    >>> store_bytes_per_point(20) > 20 * 2 * 8 * 5     # at least the five float fields per mode, twice
    True
    """
    def size(name):
        if name in STRING_FIELDS:
            return STRING_CHARS.get(name, 0) + VLEN_PREFIX
        return 1 if name in BOOL_FIELDS else 8
    row = sum(size(n) * n_modes for n in PER_MODE) + sum(size(n) for n in PER_POINT + TIMINGS + ("key",))
    return 2 * row + 1  # log and grid; the grid's fe_planned flag


def deep_size(obj, seen: set | None = None) -> int:
    """Bytes of an object and everything it holds (dataclasses, dicts, lists, tuples, sets, strings,
    numbers, NumPy arrays), each object counted once: what one sweep point keeps alive."""
    seen = set() if seen is None else seen
    if id(obj) in seen or isinstance(obj, type):
        return 0
    seen.add(id(obj))
    n = sys.getsizeof(obj)
    if hasattr(obj, "nbytes") and hasattr(obj, "dtype"):  # a NumPy array: its buffer is not in getsizeof
        return n + int(obj.nbytes)
    if isinstance(obj, dict):
        return n + sum(deep_size(k, seen) + deep_size(v, seen) for k, v in obj.items())
    if isinstance(obj, (list, tuple, set, frozenset)):
        return n + sum(deep_size(v, seen) for v in obj)
    if dataclasses.is_dataclass(obj):
        return n + sum(deep_size(getattr(obj, f.name), seen) for f in dataclasses.fields(obj)) + \
            (deep_size(vars(obj), seen) if hasattr(obj, "__dict__") else 0)
    return n


def memory_bytes_per_point(definition, case, n_modes: int) -> int:
    """Bytes one point holds in the calling process: its :class:`Point`, resolved case (what it does not
    share with the base case) and record (with full-length labels), and its cells of the gridded arrays
    (:func:`store_bytes_per_point`)."""
    point = next(definition.iter_points())
    seen = set()
    deep_size(case, seen)  # what a resolved case shares with the base case is not the point's own
    try:
        resolved = case.with_overrides(point.overrides(case))
    except CaseError:  # an invalid first point (refused later, naming it): count a whole case instead
        resolved, seen = case, set()
    rec = dict(empty_record(n_modes, "ok", ""), key="k" * STRING_CHARS["key"])
    rec["reduced_label"] = [f"{k:0{LABEL_CHARS}d}" for k in range(n_modes)]  # distinct strings, as solved
    rec["reduced_part"] = [f"{k:09d}" for k in range(n_modes)]
    for name in PER_MODE:  # distinct numbers too (an empty record repeats one NaN object)
        if name not in STRING_FIELDS and name not in BOOL_FIELDS:
            rec[name] = [k + 0.5 for k in range(n_modes)]
    return deep_size((point, resolved, rec), seen) + store_bytes_per_point(n_modes)


def _free_disk(folder) -> int:
    """Free bytes on the file system the folder is (or will be) on: its nearest existing ancestor's."""
    p = Path(folder).resolve()
    while not p.exists() and p != p.parent:
        p = p.parent
    return shutil.disk_usage(p).free


def _bytes(n: float) -> str:
    for unit, scale in (("TiB", 2**40), ("GiB", 2**30), ("MiB", 2**20), ("KiB", 2**10)):
        if n >= scale:
            return f"{n / scale:.3g} {unit}"
    return f"{n:.0f} B"


def check_size(definition, case, n_modes: int, folder, max_points: int | None = None) -> None:
    """Refuse a sweep whose point count or store would exceed this machine's limits (module docstring).

    Parameters
    ----------
    definition : SweepDefinition
    case : diskxval.Case
        The base case (its size stands for every resolved case's).
    n_modes : int
        Modes recorded per point.
    folder : path or None
        Where the store goes (no store, no disk limit, when None).
    max_points : int, optional
        ``--max-points``: the count limit instead of the memory-derived one.

    Raises
    ------
    CaseError
        One line: the count, the estimates and the limit that is passed.
    """
    n = definition.n_points
    per_mem = memory_bytes_per_point(definition, case, n_modes)
    per_disk = store_bytes_per_point(n_modes)
    if max_points is None:
        memory = machine_memory()
        count_limit = int(MEMORY_SHARE * memory // per_mem)
        why = (f"{MEMORY_SHARE:.0%} of this machine's {_bytes(memory)} memory at {_bytes(per_mem)} a point; "
               "--max-points N sets another")
    else:
        count_limit, why = max_points, "--max-points"
    disk_limit = DISK_SHARE * _free_disk(folder) if folder is not None else None
    over = []
    if n > count_limit:
        over.append(f"the limit is {count_limit} points ({why})")
    if disk_limit is not None and n * per_disk > disk_limit:
        over.append(f"the store limit is {_bytes(disk_limit)} ({DISK_SHARE:.0%} of the free disk at {folder})")
    if over:
        store = f" and {_bytes(n * per_disk)} in the store" if folder is not None else ""
        raise CaseError(f"sweep of {n} points: about {_bytes(n * per_mem)} in memory{store}; {'; '.join(over)}; "
                        "sweep fewer values")


def check_max_points(max_points) -> None:
    """``--max-points``: an integer >= 1 (or None: the memory-derived limit)."""
    if max_points is not None and (isinstance(max_points, bool) or not isinstance(max_points, int)
                                   or max_points < 1):
        raise CaseError(f"--max-points = {max_points!r}: expected an integer >= 1")
