"""Run a sweep: resolve and check every point, skip the stored ones, solve the rest, store as they finish.

:func:`run_sweep` is the entry point; a :class:`SweepRun` is one run of it: **plan** (the size guard,
then every point resolved and checked), **resume** (the store's layout and model fingerprint checked,
its points taken by key), **submit** (the rest solved here or on Dask, :mod:`workflows.sweep.cluster`)
and **collect** (each record stored as it finishes), then **summarise** (the :class:`SweepResult`).

What is stored is final: a point's result, or its failure when the failure is the point's own (a
:class:`CaseError` or :class:`NumericalError`).  A point whose solve failed for another reason (a lost
worker, a bug, memory) is logged with its traceback in ``<out>/sweep.log``, reported on stderr and not
stored, so the next run solves it again.  A store written by another model (another fingerprint of the
source files, :mod:`workflows.sweep.fingerprint`) is refused unless ``recompute``, which discards it.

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
import math
import sys
import time
from pathlib import Path

import diskxval
from diskxval.errors import CaseError, NumericalError
from diskxval.progress import Progress

from . import store
from .adaptive import pick_extra
from .cluster import (BATCH_MAX, batches, check_dask_args, dask_client, default_workers,  # noqa: F401
                      executor, solve_batch)
from .definition import adaptive_spec
from .fingerprint import model_fingerprint, short
from .point import RECORD_VERSION, RETRY, empty_record, point_key
from .result import SweepResult
from .sizing import check_max_points, check_size

FLUSH_SECONDS = 1.0  #: finished points reach the store at least this often (what a kill can lose)
MAX_MODES = 500  #: most modes a point records (``--modes``); a study wanting every mode asks for this many


class Eta:
    """A sweep pass's progress on stderr: a tqdm bar on a terminal (points, rate, ETA, failures); elsewhere
    ``[diskxval] sweep: 12/40 points (1 failed), 3.1 points/s, ETA 9 s`` at most once a second."""

    def __init__(self, total: int, quiet: bool = False, stream=None, desc: str = "sweep"):
        self.total, self.quiet, self.stream = total, quiet, stream or sys.stderr
        self.done = self.failed = 0
        self.t0 = self._last = time.perf_counter()
        self.bar = None
        progress = Progress(quiet, self.stream)
        if not quiet and progress.tty:
            self.bar = progress.bar(total, desc, unit="point")

    def tick(self, failed: bool) -> None:
        self.done += 1
        self.failed += failed
        if self.bar is not None:
            self.bar.update(f"{self.failed} failed" if self.failed else None)
            return
        now = time.perf_counter()
        if self.quiet or (now - self._last < 1.0 and self.done < self.total):
            return
        self._last = now
        rate = self.done / max(now - self.t0, 1e-9)
        eta = (self.total - self.done) / rate if rate > 0 else math.inf
        print(f"[diskxval] sweep: {self.done}/{self.total} points ({self.failed} failed), {rate:.2f} points/s, "
              f"ETA {_hms(eta)}", file=self.stream, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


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
    for p in definition.iter_points():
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


#: modes recorded per point when ``fem.n_modes = "auto"`` (the store's width is fixed before any solve)
AUTO_RECORDED = 40


def recorded_modes(case) -> int:
    """Lowest modes recorded per point: ``fem.n_modes``, or :data:`AUTO_RECORDED` when it is ``"auto"``."""
    from diskxval.band import is_auto
    return AUTO_RECORDED if is_auto(case.fem.n_modes) else case.fem.n_modes


def check_run_args(n_modes, fmax, tol_pct) -> None:
    """``--modes``, ``--fmax``, ``--tol``: one line naming the option, the value and the range."""
    if isinstance(n_modes, bool) or not isinstance(n_modes, int) or not 1 <= n_modes <= MAX_MODES:
        raise CaseError(f"--modes = {n_modes!r}: expected an integer 1 <= modes <= {MAX_MODES}")
    if fmax is not None and not (math.isfinite(fmax) and fmax > 0):
        raise CaseError(f"--fmax = {fmax!r}: expected a frequency > 0 Hz")
    if not (math.isfinite(tol_pct) and tol_pct > 0):
        raise CaseError(f"--tol = {tol_pct!r}: expected a tolerance > 0 %")


class SweepRun:
    """One run (or resume) of a sweep: plan, resume, submit, collect, summarise (:func:`run_sweep`).

    Parameters are those of :func:`run_sweep`.  The attributes hold the run's state between its steps:
    ``points`` and ``cases`` (the plan), ``log`` (the stored records by key), ``records`` (every point's
    record so far), and the sets of flat indices ``solved`` (a final record computed by this run),
    ``refined`` (solved again with the FE by the adaptive pass), ``from_log`` and ``stale`` (held by a
    store of another model that ``recompute`` discarded).
    """

    def __init__(self, case, definition, system: str = "full", *, out=None, n_modes: int | None = None,
                 fmax: float | None = None, workers: int | None = None, scheduler: str | None = None,
                 skip_invalid: bool = False, tol_pct: float = 1.0, netcdf: bool = False, quiet: bool = True,
                 on_point=None, recompute: bool = False, max_points: int | None = None):
        self.case, self.definition, self.system = case, definition, system
        self.n_modes = recorded_modes(case) if n_modes is None else n_modes
        self.fmax, self.workers, self.scheduler, self.skip_invalid = fmax, workers, scheduler, skip_invalid
        self.tol_pct, self.netcdf, self.quiet, self.on_point = tol_pct, netcdf, quiet, on_point
        self.recompute, self.max_points = recompute, max_points
        self.folder = Path(out) if out is not None else None
        self.path = self.folder / "sweep.zarr" if self.folder is not None else None
        self.model = model_fingerprint()
        self.points, self.cases, self.log, self.records, self.pending = [], {}, {}, {}, []
        self.solved, self.refined, self.from_log, self.stale = set(), set(), set(), set()
        self.stale_model, self.tracebacks, self.attrs = None, {}, {}
        self._last = time.perf_counter()

    def _key(self, p, c, model: str | None = None) -> str:
        return point_key(c, self.system, p.speed_rpm, p.fe, self.n_modes, self.fmax, model)

    def plan(self) -> None:
        """Check the arguments and the size (before any point exists), then resolve every point."""
        self.case.check_system(self.system)
        check_run_args(self.n_modes, self.fmax, self.tol_pct)
        check_dask_args(self.workers, self.scheduler)
        check_max_points(self.max_points)
        check_size(self.definition, self.case, self.n_modes, self.folder, self.max_points)
        resolved = resolve(self.case, self.definition, self.skip_invalid)
        self.points = [p for p, _, _ in resolved]
        self.cases = {p.flat: c for p, c, _ in resolved}
        for p, c, refusal in resolved:
            if c is None:  # --skip-invalid: a failed record, never solved (and never stored: no key to find it)
                key = "refused-" + hashlib.sha256(p.describe().encode()).hexdigest()[:16]
                self.records[p.flat] = dict(empty_record(self.n_modes, "failed", refusal), key=key)
        self.attrs = {"case_toml": self.case.to_toml(), "definition": self.definition.to_json(),
                      "system": self.system, "n_modes": self.n_modes,
                      "fmax": self.fmax if self.fmax is not None else "none",
                      "diskxval_version": diskxval.__version__, "record_version": RECORD_VERSION,
                      "model_fingerprint": self.model}

    def resume(self) -> None:
        """Read the store's log, if there is one of this layout and this model; else refuse or discard it."""
        if self.path is None:
            return
        try:
            attrs = store.check_layout(self.path)
        except CaseError:
            if not (self.recompute and store.is_store(self.path)):
                raise
            self._discard(None, None)  # another record layout: an older diskxval, its rows unreadable here
            return
        if not attrs:  # no store yet
            return
        stored = attrs.get("model_fingerprint")
        if stored == self.model:
            self.log = store.read_log(self.path)
        elif not self.recompute:
            raise CaseError(f"{self.path}: written by diskxval model {short(stored)}, this is {short(self.model)} "
                            "(the source files differ); run with --recompute to recompute its points, or "
                            "choose another --out")
        else:
            self._discard(stored, store.read_log(self.path))

    def _discard(self, stored, old_log) -> None:
        """``recompute``: note which of this sweep's points the stale store held, then remove the store."""
        if stored is not None:  # their keys under the old fingerprint: the same design, another model
            self.stale = {p.flat for p in self.points
                          if self.cases[p.flat] is not None and self._key(p, self.cases[p.flat], stored) in old_log}
        self.stale_model = short(stored)
        store.discard(self.path)
        held = f"its {len(old_log)} points" if old_log is not None else "it (another record layout)"
        ours = f"; {len(self.stale)} of them are points of this sweep, solved again" if stored is not None else ""
        text = (f"--recompute: {self.path} was written by diskxval model {short(stored)}, this is "
                f"{short(self.model)}: discarded {held}{ours}")
        store.log_event(self.folder, text)
        if not self.quiet:
            print(f"[diskxval] sweep: {text}", file=sys.stderr, flush=True)

    def todo(self, points) -> list:
        """Take the stored points from the log; return ``(point, case, key)`` of the ones to solve."""
        out = []
        for p in points:
            c = self.cases[p.flat]
            if c is None:
                continue
            key = self._key(p, c)
            if key in self.log:
                self.records[p.flat] = self.log[key]
                self.from_log.add(p.flat)
            else:
                out.append((p, c, key))
        return out

    def submit(self, execute, todo, refined: bool = False) -> None:
        """Solve ``todo`` (one pass) and collect each point as it finishes."""
        eta = Eta(len(todo), self.quiet, desc="sweep (adaptive FE)" if refined else "sweep")
        try:
            execute(todo, lambda p, key, rec, force=False: self.collect(p, key, rec, eta, force, refined))
        finally:
            eta.close()

    def collect(self, p, key, rec, eta, force: bool = False, refined: bool = False) -> None:
        """One finished point: a final record is stored; a ``"retry"`` one is logged and reported, not stored."""
        rec = dict(rec, key=key)
        if rec["status"] == RETRY:
            self._report_retry(p, key, rec["message"], rec.pop("traceback", ""))
        else:
            self.pending.append(rec)
            self.solved.add(p.flat)
            if refined:
                self.refined.add(p.flat)
        self.records[p.flat] = rec
        eta.tick(rec["status"] != "ok")
        if force or time.perf_counter() - self._last >= FLUSH_SECONDS:
            self.flush()
        if self.on_point is not None:
            self.on_point(p, rec)

    def _report_retry(self, p, key: str, message: str, trace: str) -> None:
        """The traceback in the sweep's log, one line on stderr (whatever ``quiet``: it is not progress)."""
        self.tracebacks[p.flat] = trace
        where = store.log_event(self.folder, f"point {p.flat} ({p.describe()}), key {key}: {message}; not stored, "
                                             f"solved again on the next run\n{trace}")
        tail = f" (traceback in {where})" if where is not None else ""
        print(f"[diskxval] sweep: point {p.flat} ({p.describe()}): {message}; not stored: solved again on the "
              f"next run{tail}", file=sys.stderr, flush=True)

    def flush(self) -> None:
        """Append the finished points to the store's log."""
        if self.path is not None and self.pending:
            store.append(self.path, self.pending, self.attrs)
        self.pending.clear()
        self._last = time.perf_counter()

    def run(self) -> SweepResult:
        """Plan, resume, solve (a second, adaptive pass when ``fe`` is ``adaptive:K:N``) and summarise."""
        self.plan()
        self.resume()
        t0 = time.perf_counter()
        adaptive = adaptive_spec(self.definition.fe)
        try:
            with executor(self.workers, self.scheduler, self.system, self.n_modes, self.fmax) as execute:
                self.submit(execute, self.todo(self.points))
                if adaptive is not None:  # second pass: FE where the first pass says the error changes or crosses
                    before = {p.flat for p in self.points if p.fe}
                    self.points = _with_extra_fe(self.points, self.records, adaptive, self.tol_pct)
                    extra = [p for p in self.points if p.fe and p.flat not in before]
                    self.submit(execute, self.todo(extra), refined=True)
        finally:  # what finished is kept, even on Ctrl-C
            self.flush()
        return self.summarise(time.perf_counter() - t0)

    def summarise(self, seconds: float) -> SweepResult:
        """The :class:`SweepResult`; the grid (and NetCDF) written beside the log."""
        logged = self.path is not None and (self.path / "zarr.json").exists()
        if logged:
            store.update_attrs(self.path, self.attrs)  # the store records the latest definition it was run with
        result = SweepResult(self.case, self.definition, self.system, self.points, self.records, self.n_modes,
                             self.tol_pct, store=self.path, attrs=self.attrs, computed=len(self.solved),
                             reused=len(self.from_log - self.solved), seconds=seconds, refined=len(self.refined),
                             recomputed=len(self.stale & self.solved), stale_model=self.stale_model,
                             tracebacks=self.tracebacks)
        if logged:  # no log, no grid: a grid alone would make the folder look like a store of another layout
            store.write_grid(self.path, result.dataset)
        if self.folder is not None and self.netcdf:
            store.write_netcdf(self.folder / "sweep.nc", result.dataset)
        return result


def run_sweep(case, definition, system: str = "full", *, out=None, n_modes: int | None = None,
              fmax: float | None = None, workers: int | None = None, scheduler: str | None = None,
              skip_invalid: bool = False, tol_pct: float = 1.0, netcdf: bool = False, quiet: bool = True,
              on_point=None, recompute: bool = False, max_points: int | None = None) -> SweepResult:
    """Run (or resume) a sweep and return its results (a :class:`SweepRun`).

    Parameters
    ----------
    case : diskxval.Case
        The base case every point overrides.
    definition : workflows.sweep.definition.SweepDefinition
    system : str
        ``disk``, ``base``, ``rotor`` or ``full``.
    out : path, optional
        Folder of the store ``sweep.zarr`` (resumed if it exists) and its log ``sweep.log``; no store when None.
    n_modes : int, optional
        Lowest reduced modes recorded per point (default :func:`recorded_modes`).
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
        No progress on stderr (a point left to retry is still reported).
    on_point : callable, optional
        ``on_point(point, record)`` after each finished point is collected.
    recompute : bool
        A store written by another model (fingerprint) or record layout is discarded and its points of
        this sweep solved again, instead of refusing the run.
    max_points : int, optional
        The size guard's count limit instead of the memory-derived one (:mod:`workflows.sweep.sizing`).

    Returns
    -------
    SweepResult

    Raises
    ------
    CaseError
        Bad arguments, a sweep too large for this machine, an invalid point (unless ``skip_invalid``), or a
        store of another model or layout (unless ``recompute``): before anything is solved or written.
    """
    return SweepRun(case, definition, system, out=out, n_modes=n_modes, fmax=fmax, workers=workers,
                    scheduler=scheduler, skip_invalid=skip_invalid, tol_pct=tol_pct, netcdf=netcdf, quiet=quiet,
                    on_point=on_point, recompute=recompute, max_points=max_points).run()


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
    res = run_sweep(case, definition, system, n_modes=n_modes, fmax=fmax, workers=workers, scheduler=scheduler,
                    quiet=quiet)
    for p, msg in res.failed() + res.unfinished():  # neither a failed point nor one left to retry is a result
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
