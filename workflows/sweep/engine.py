"""Run a sweep: resolve and check every point, skip the stored ones, solve the rest on Dask, store as they finish.

One Dask task per point (:func:`workflows.sweep.point.solve_point`); reduced-only points, which take
milliseconds, go in runs of up to 16 per task (:func:`batches`), still solved and stored one by one.  By default a
``dask.distributed.LocalCluster`` with one single-threaded worker process per core; ``scheduler=
"tcp://HOST:PORT"`` uses an existing cluster (its workers need diskxval installed); ``workers=0`` solves
in this process, one point after the other (no Dask; what validate and the tests use for small sweeps).

Example
-------
>>> from diskxval import load_case
>>> from diskxval.workflows.sweep.definition import SweepDefinition
>>> case = load_case("paper", ["fem.element=morley", "fem.mesh_size=4e-3"])
>>> d = SweepDefinition.from_specs(["disk.E=2e9,3e9"], fe="none")
>>> res = run_sweep(case, d, "disk", workers=0, n_modes=3)
>>> [p["status"] for p in res.to_dict()["points"]]
['ok', 'ok']
"""
from __future__ import annotations

import dataclasses
import hashlib
import logging
import math
import os
import re
import sys
import time
from contextlib import ExitStack, contextmanager
from pathlib import Path

import diskxval
from diskxval.case import CaseError

from . import store
from .adaptive import pick_extra
from .definition import SPEED_DIM, adaptive_spec
from .point import RECORD_VERSION, empty_record, point_key, solve_point
from .result import SweepResult

FLUSH_SECONDS = 1.0  #: finished points reach the store at least this often (what a kill can lose)
MAX_MODES = 500  #: most modes a point records (``--modes``); a study wanting every mode asks for this many


def check_dask_args(workers, scheduler) -> None:
    """``--workers`` / ``--scheduler`` of any workflow that runs on the engine (exit 2 before any work)."""
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 0):
        raise CaseError(f"--workers = {workers!r}: expected an integer >= 0")
    if scheduler is not None and not re.fullmatch(r"(tcp|tls|ws|wss|ucx)://[^\s/]+:\d+", str(scheduler)):
        raise CaseError(f"--scheduler = {scheduler!r}: expected an address like tcp://HOST:PORT")


def default_workers() -> int:
    """Cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


class Eta:
    """``[diskxval] sweep: 12/40 points (1 failed), 3.1 points/s, ETA 9 s`` on stderr, at most once a second."""

    def __init__(self, total: int, quiet: bool = False, stream=None):
        self.total, self.quiet, self.stream = total, quiet, stream or sys.stderr
        self.done = self.failed = 0
        self.t0 = self._last = time.perf_counter()

    def tick(self, failed: bool) -> None:
        self.done += 1
        self.failed += failed
        now = time.perf_counter()
        if self.quiet or (now - self._last < 1.0 and self.done < self.total):
            return
        self._last = now
        rate = self.done / max(now - self.t0, 1e-9)
        eta = (self.total - self.done) / rate if rate > 0 else math.inf
        print(f"[diskxval] sweep: {self.done}/{self.total} points ({self.failed} failed), {rate:.2f} points/s, "
              f"ETA {_hms(eta)}", file=self.stream, flush=True)


def _hms(s: float) -> str:
    if not math.isfinite(s):
        return "?"
    s = int(round(s))
    return f"{s // 3600}h{s % 3600 // 60:02d}m" if s >= 3600 else (f"{s // 60}m{s % 60:02d}s" if s >= 60 else f"{s} s")


def resolve(case, definition, skip_invalid: bool = False):
    """Each point's resolved case, or the refusal; refuse the whole sweep unless ``skip_invalid``.

    Returns
    -------
    list of (Point, Case or None, str)
        The refusal message where the point is invalid (then the case is None).

    Raises
    ------
    CaseError
        ``sweep point 3 (baseplate.h=0.02): baseplate.h = 0.02: expected < ...`` -- the first bad point.
    """
    out = []
    for p in definition.points():
        try:
            c = case.with_overrides(p.overrides(case))
            c.omega(p.speed_rpm)
            out.append((p, c, ""))
        except CaseError as exc:
            msg = f"sweep point {p.flat} ({p.describe()}): {exc}"
            if not skip_invalid:
                raise CaseError(msg) from None
            out.append((p, None, f"refused: {exc}"))
    return out


def run_sweep(case, definition, system: str = "full", *, out=None, n_modes: int | None = None,
              fmax: float | None = None, workers: int | None = None, scheduler: str | None = None,
              skip_invalid: bool = False, tol_pct: float = 1.0, netcdf: bool = False, quiet: bool = True,
              on_point=None) -> SweepResult:
    """Run (or resume) a sweep and return its results.

    Parameters
    ----------
    case : diskxval.Case
        The base case every point overrides.
    definition : workflows.sweep.definition.SweepDefinition
    system : str
        ``disk``, ``base``, ``rotor`` or ``full``.
    out : path, optional
        Folder of the store ``sweep.zarr`` (resumed if it exists); no store when None.
    n_modes : int, optional
        Lowest reduced modes recorded per point (default ``case.fem.n_modes``).
    fmax : float, optional
        Record modes up to this frequency [Hz] only.
    workers : int, optional
        LocalCluster worker processes (default: the cores); 0 = solve here, serially.
    scheduler : str, optional
        ``tcp://HOST:PORT`` of an existing Dask scheduler (``workers`` is then ignored).
    skip_invalid : bool
        Record invalid points as failed instead of refusing the sweep.
    tol_pct : float
        Trust tolerance on |error| [%] for the trust map and its words.
    netcdf : bool
        Also write ``sweep.nc`` (the gridded Dataset) in ``out``.
    quiet : bool
        No progress on stderr.
    on_point : callable, optional
        ``on_point(point, record)`` after each finished point is stored.

    Returns
    -------
    SweepResult
    """
    case.check_system(system)
    n_modes = case.fem.n_modes if n_modes is None else n_modes
    if isinstance(n_modes, bool) or not isinstance(n_modes, int) or not 1 <= n_modes <= MAX_MODES:
        raise CaseError(f"--modes = {n_modes!r}: expected an integer 1 <= modes <= {MAX_MODES}")
    if fmax is not None and not (math.isfinite(fmax) and fmax > 0):
        raise CaseError(f"--fmax = {fmax!r}: expected a frequency > 0 Hz")
    if not (math.isfinite(tol_pct) and tol_pct > 0):
        raise CaseError(f"--tol = {tol_pct!r}: expected a tolerance > 0 %")
    check_dask_args(workers, scheduler)
    resolved = resolve(case, definition, skip_invalid)
    path = Path(out) / "sweep.zarr" if out is not None else None
    attrs = {"case_toml": case.to_toml(), "definition": definition.to_json(), "system": system,
             "n_modes": n_modes, "fmax": fmax if fmax is not None else "none",
             "diskxval_version": diskxval.__version__, "record_version": RECORD_VERSION}
    if path is not None:
        store.check_layout(path)
    log = store.read_log(path) if path is not None else {}
    records, pending = {}, []
    points = [p for p, _, _ in resolved]
    cases = {p.flat: c for p, c, _ in resolved}
    for p, c, refusal in resolved:
        if c is None:
            key = "refused-" + hashlib.sha256(p.describe().encode()).hexdigest()[:16]
            records[p.flat] = dict(empty_record(n_modes, "failed", refusal), key=key)
    last = [time.perf_counter()]
    counts = {"computed": 0}
    from_log = set()  # points whose final record is the stored one

    def plan(pts):
        """Take stored points from the log; return ``(point, case, key)`` of the ones to solve."""
        todo = []
        for p in pts:
            c = cases[p.flat]
            if c is None:
                continue
            key = point_key(c, system, p.speed_rpm, p.fe, n_modes, fmax)
            if key in log:
                records[p.flat] = log[key]
                from_log.add(p.flat)
            else:
                todo.append((p, c, key))
                from_log.discard(p.flat)
        counts["computed"] += len(todo)
        return todo

    def reporter(n_todo):
        """``finished(point, key, record, force=False)`` for one pass of ``n_todo`` points."""
        eta = Eta(n_todo, quiet)
        return lambda p, key, rec, force=False: finished(p, key, rec, eta, force)

    def finished(p, key, rec, eta, force=False):
        rec = dict(rec, key=key)
        records[p.flat] = rec
        pending.append(rec)
        eta.tick(rec["status"] != "ok")
        if path is not None and (force or time.perf_counter() - last[0] >= FLUSH_SECONDS):
            store.append(path, pending, attrs)
            pending.clear()
            last[0] = time.perf_counter()
        if on_point is not None:
            on_point(p, rec)

    t0 = time.perf_counter()
    adaptive = adaptive_spec(definition.fe)
    try:
        with _executor(workers, scheduler, system, n_modes, fmax) as execute:
            todo = plan(points)
            execute(todo, reporter(len(todo)))
            if adaptive is not None:  # second pass: FE where the first pass says the error changes or crosses
                before = {p.flat for p in points if p.fe}
                points = _with_extra_fe(points, records, adaptive, tol_pct)
                todo = plan([p for p in points if p.fe and p.flat not in before])
                execute(todo, reporter(len(todo)))
    finally:  # what finished is kept, even on Ctrl-C
        if path is not None:
            store.append(path, pending, attrs)
    wall = time.perf_counter() - t0
    if path is not None and (path / "zarr.json").exists():
        store.update_attrs(path, attrs)  # the store records the latest definition it was run with
    result = SweepResult(case, definition, system, points, records, n_modes, tol_pct, store=path, attrs=attrs,
                         computed=counts["computed"], reused=len(from_log), seconds=wall)
    if path is not None:
        store.write_grid(path, result.dataset)
        if netcdf:
            store.write_netcdf(Path(out) / "sweep.nc", result.dataset)
    return result


def solve_points(case, definition, system: str = "full", *, n_modes: int = MAX_MODES, fmax: float | None = None,
                 workers: int | None = 0, scheduler: str | None = None, quiet: bool = True) -> list:
    """Every point's record, in memory and in the definition's order: :func:`run_sweep` without a store.

    What a study that runs many points uses (validate's thickness and pivot steps): the per-point work is
    :func:`workflows.sweep.point.solve_point`, here (``workers=0``, the default: no cluster) or on Dask.
    Unlike a sweep, a failed point is not a result here: it raises.

    Parameters
    ----------
    case, definition, system, n_modes, fmax, workers, scheduler, quiet
        As in :func:`run_sweep` (``n_modes`` defaults to :data:`MAX_MODES`, i.e. every mode of a model
        with fewer).

    Returns
    -------
    list of (Point, dict)
        Each point with its record (:mod:`workflows.sweep.point`).

    Raises
    ------
    NumericalError
        ``sweep point 1 (baseplate.h=0.0004): <the point's message>`` -- the first failed point.

    Example
    -------
    >>> from diskxval import load_case
    >>> from diskxval.workflows.sweep.definition import SweepDefinition
    >>> case = load_case("paper", ["fem.element=morley", "fem.mesh_size=4e-3"])
    >>> rows = solve_points(case, SweepDefinition.from_values({"disk.E": [2e9, 3e9]}, fe="none"), "disk")
    >>> [(p.values["disk.E"], rec["status"]) for p, rec in rows]
    [(2000000000.0, 'ok'), (3000000000.0, 'ok')]
    """
    from diskxval.errors import NumericalError
    res = run_sweep(case, definition, system, n_modes=n_modes, fmax=fmax, workers=workers, scheduler=scheduler,
                    quiet=quiet)
    for p, msg in res.failed():
        raise NumericalError(f"sweep point {p.flat} ({p.describe()}): {msg}")
    return [(p, res.records[p.flat]) for p in res.points]


def _with_extra_fe(points, records, adaptive, tol_pct):
    """The points with the adaptive pass's extra FE points switched on."""
    step, n_extra = adaptive
    worst = {p.flat: records[p.flat]["max_abs_error_pct"] for p in points
             if p.fe and records[p.flat]["status"] == "ok" and records[p.flat]["fe"]}
    worst = {f: (math.inf if records[f]["n_unpaired_reduced"] > 0 else v) for f, v in worst.items()}
    broken = {p.flat for p in points if records[p.flat]["status"] != "ok"}
    extra = set(pick_extra(points, worst, broken, n_extra, tol_pct, step))
    return [dataclasses.replace(p, fe=True) if p.flat in extra else p for p in points]


@contextmanager
def _executor(workers, scheduler, system, n_modes, fmax):
    """``execute(todo, finished)``: solve here (``workers=0``) or on one Dask client kept for every pass."""
    if workers == 0 and scheduler is None:
        def serial(todo, finished):
            for p, c, key in todo:
                finished(p, key, solve_point(c, system, p.speed_rpm, p.fe, n_modes, fmax), force=True)
        yield serial
        return
    with ExitStack() as stack:
        holder = {}

        def on_dask(todo, finished):
            if not todo:
                return
            if "client" not in holder:  # the cluster starts only when there is something to solve
                holder["client"] = dask_client(stack, workers, scheduler)
            _run_dask(holder["client"], todo, system, n_modes, fmax, finished)
        yield on_dask


def dask_client(stack, workers, scheduler):
    """A Dask client of ``scheduler``, or of a new LocalCluster closed with ``stack`` (the one way any
    workflow gets a cluster: sweeps, validate's studies and fit's multi-start)."""
    import dask
    from dask.distributed import Client, LocalCluster
    if scheduler is not None:
        try:
            return stack.enter_context(Client(scheduler, timeout="10s"))
        except (OSError, TimeoutError) as exc:
            raise CaseError(f"--scheduler = {scheduler!r}: no Dask scheduler answers there ({exc})") from None
    n = default_workers() if workers is None else workers
    # Dask starts workers with OPENBLAS/OMP/MKL_NUM_THREADS=1; OpenBLAS initialised that way rounds
    # differently (1e-14) from this process, which goes single-threaded at run time
    # (diskxval.threads). Workers inherit this process's environment instead, so a LocalCluster run
    # is identical to the serial one; each task still runs BLAS on one thread.
    env = {k: v for k, v in dask.config.get("distributed.nanny.pre-spawn-environ").items()
           if not k.endswith("_NUM_THREADS")}
    stack.enter_context(dask.config.set({"distributed.nanny.pre-spawn-environ": env}))
    # loopback only, any free port for its status page (8787 may be taken by another cluster)
    cluster = stack.enter_context(LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                               host="127.0.0.1", dashboard_address="127.0.0.1:0",
                                               silence_logs=logging.ERROR))
    return stack.enter_context(Client(cluster))


BATCH_MAX = 16  #: most reduced-only points in one task (each ~0.03 s: Dask's per-task cost would dominate)


def solve_batch(items, system: str, n_modes: int, fmax):
    """Records of several points in one task: ``items`` = ``[(case, speed_rpm, fe), ...]``."""
    return [solve_point(c, system, speed, fe, n_modes, fmax) for c, speed, fe in items]


def batches(todo, home: dict, n_workers: int) -> list:
    """``todo`` cut into tasks: an FE point alone (seconds each); reduced-only points, which cost
    milliseconds, in runs of up to :data:`BATCH_MAX` with the same preferred worker; the number of runs a
    multiple of the workers (at least four each) and their lengths differing by at most one, so that the
    workers finish together (200 points: 14 runs of 14-15, not 13 of 16 of which one worker takes 7); tasks
    in the sweep's order. Each point is still solved, stored and failed on its own."""
    cheap = sum(1 for p, _, _ in todo if not p.fe)
    w = max(n_workers, 1)
    runs = w * max(4, -(-cheap // (w * BATCH_MAX)))
    q, r = divmod(cheap, runs)
    sizes = iter([q + 1] * r + [q] * (runs - r)) if q else iter(())
    size = next(sizes, 1)
    out, run = [], []
    for item in todo:
        p = item[0]
        if run and (p.fe or len(run) == size or home.get(run[0][0].flat) != home.get(p.flat)):
            out.append(run)
            run = []
            if not p.fe:
                size = next(sizes, size)
        if p.fe or size <= 1:
            out.append([item])
        else:
            run.append(item)
    if run:
        out.append(run)
    return out


def _run_dask(client, todo, system, n_modes, fmax, finished):
    """Submit the points (:func:`batches`) and store each as its task completes (any order)."""
    from dask.distributed import as_completed
    addrs = sorted(client.scheduler_info().get("workers", {}))
    home = _homes(todo, addrs)
    futures, where = [], {}
    for group in batches(todo, home, len(addrs)):
        first = group[0][0]
        kw = {"workers": [home[first.flat]], "allow_other_workers": True} if first.flat in home else {}
        key = group[0][2] if len(group) == 1 else hashlib.sha256("".join(k for _, _, k in group).encode()).hexdigest()
        fut = client.submit(solve_batch, [(c, p.speed_rpm, p.fe) for p, c, _ in group], system, n_modes, fmax,
                            key=f"diskxval-{key}", pure=False, **kw)
        futures.append(fut)
        where[fut.key] = group
    for fut in as_completed(futures):
        group = where[fut.key]
        if fut.status == "error":  # the worker itself failed (e.g. killed): its points are failures
            exc = fut.exception()
            msg = f"{type(exc).__name__}: {' '.join(str(exc).split())}"
            recs = [empty_record(n_modes, "failed", msg) for _ in group]
        else:
            recs = fut.result()
        for (p, _, key), rec in zip(group, recs):
            finished(p, key, rec)


def _homes(todo, addrs) -> dict:
    """``{flat: worker address}``: the speeds of one design on one worker, whose model cache then builds it
    once (a loose preference: idle workers may still take them). Only when there are at least as many
    designs as workers, so that no worker is left without work."""
    groups = {}
    for p, _, _ in todo:  # one design = the point's values but speed (cheaper than comparing case TOMLs)
        design = tuple(sorted((k, repr(v)) for k, v in p.values.items() if k != SPEED_DIM))
        groups.setdefault((design, p.fe), []).append(p.flat)
    if len(groups) == len(todo) or len(groups) < len(addrs) or len(addrs) < 2:
        return {}
    return {flat: addrs[g % len(addrs)] for g, flats in enumerate(groups.values()) for flat in flats}

