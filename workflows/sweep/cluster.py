"""Where a sweep's points solve: in this process, or as Dask tasks on a LocalCluster or an existing cluster.

One Dask task per point (:func:`workflows.sweep.point.attempt`); reduced-only points, which take
milliseconds, go in runs of up to :data:`BATCH_MAX` per task (:func:`batches`), still solved and stored
one by one.  By default a ``dask.distributed.LocalCluster`` with one single-threaded worker process per
core; ``scheduler="tcp://HOST:PORT"`` uses an existing cluster (its workers need the same diskxval
installed: each task returns its worker's model fingerprint, and on an existing cluster a different one
-- another installation -- stops the sweep before its records are stored; a LocalCluster's workers run
this process's installation).

A task never loses its points silently: a point whose solve raised something other than a
:class:`CaseError` / :class:`NumericalError` comes back as a ``"retry"`` record
(:func:`workflows.sweep.point.attempt`), and a task whose worker died (``KilledWorker``) or was
cancelled gives a ``"retry"`` record for each of its points, with the traceback; the engine logs them
and does not store them, so the next run solves them again.

Example
-------
>>> from types import SimpleNamespace
>>> todo = [(SimpleNamespace(flat=i, fe=False), None, f"k{i}") for i in range(10)]
>>> [len(task) for task in batches(todo, {}, n_workers=1)]
[3, 3, 2, 2]
"""
from __future__ import annotations

import hashlib
import logging
import os
import re
import traceback
from contextlib import ExitStack, contextmanager

from diskxval.errors import CaseError
from diskxval.solve_pool import ordered_map

from .definition import SPEED_DIM
from .fingerprint import model_fingerprint, short
from .point import attempt, retry_record

BATCH_MAX = 16  #: most reduced-only points in one task (each ~0.03 s: Dask's per-task cost would dominate)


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


@contextmanager
def executor(workers, scheduler, system, n_modes, fmax):
    """``execute(todo, finished)``: solve here (``workers=0``) or on one Dask client kept for every pass.

    ``todo`` is ``[(point, case, key)]``; ``finished(point, key, record, force=False)`` is called once per
    point, in this process, with a final record or a ``"retry"`` one.
    """
    if workers == 0 and scheduler is None:
        def serial(todo, finished):
            # in this process: on the spare core where validate lends one (diskxval.solve_pool), in order either way
            records = ordered_map(lambda t: attempt(t[1], system, t[0].speed_rpm, t[0].fe, n_modes, fmax), todo)
            for (p, c, key), record in zip(todo, records):
                finished(p, key, record, force=True)
        yield serial
        return
    with ExitStack() as stack:
        holder = {}

        def on_dask(todo, finished):
            if not todo:
                return
            if "client" not in holder:  # the cluster starts only when there is something to solve
                holder["client"] = dask_client(stack, workers, scheduler)
            run_on_dask(holder["client"], todo, system, n_modes, fmax, finished, check_model=scheduler is not None)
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
    # Dask also sets MALLOC_TRIM_THRESHOLD_=65536, which would make keep_freed_memory defer to it as to a
    # user's setting and leave the workers faulting in fresh pages; a user's own setting is inherited instead.
    env = {k: v for k, v in dask.config.get("distributed.nanny.pre-spawn-environ").items()
           if not k.endswith("_NUM_THREADS") and k != "MALLOC_TRIM_THRESHOLD_"}
    stack.enter_context(dask.config.set({"distributed.nanny.pre-spawn-environ": env}))
    # entered first, so left last: the comm-closed and shutdown messages of closing the cluster and the client
    # (after a sweep, or a Ctrl-C during one) are Dask's housekeeping, not the user's business; a task's own
    # failure comes back as its record (workflows.sweep.point.attempt), a lost worker as a retry record
    stack.enter_context(quiet_dask_logs())
    with workers_ignore_sigint():
        # loopback only, any free port for its status page (8787 may be taken by another cluster)
        cluster = stack.enter_context(LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                                   host="127.0.0.1", dashboard_address="127.0.0.1:0",
                                                   silence_logs=logging.CRITICAL))
    client = stack.enter_context(Client(cluster))
    from .worker_setup import ProcessSetup
    client.register_plugin(ProcessSetup())  # our own worker processes: the CLI's process-wide settings
    return client


#: the loggers whose messages a closing cluster floods stderr with (Dask's, its event loop's)
NOISY_LOGGERS = ("distributed", "tornado", "asyncio")


@contextmanager
def quiet_dask_logs(level: int = logging.CRITICAL + 1):
    """Silence :data:`NOISY_LOGGERS` (their levels and their handlers'), restoring both after."""
    saved = []
    for name in NOISY_LOGGERS:
        lg = logging.getLogger(name)
        saved.append((lg, lg.level, [(h, h.level) for h in lg.handlers]))
        lg.setLevel(level)
        for h in lg.handlers:
            h.setLevel(level)
    try:
        yield
    finally:
        for lg, old, handlers in saved:
            lg.setLevel(old)
            for h, hl in handlers:
                h.setLevel(hl)


@contextmanager
def workers_ignore_sigint():
    """Start worker processes with SIGINT ignored (an ignored signal stays ignored in a child; a handled one does
    not): a Ctrl-C at the terminal reaches the whole process group, and each worker then printed its own
    KeyboardInterrupt traceback before this process's one line.  This process stops them when it handles the
    Ctrl-C; a Ctrl-C during the cluster's start is ignored (seconds), the next one is handled."""
    import signal
    import threading
    if threading.current_thread() is not threading.main_thread():   # only there may a handler be changed
        yield
        return
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)


def solve_batch(items, system: str, n_modes: int, fmax):
    """One task: ``{"model": the worker's fingerprint, "records": [...]}`` of ``items`` = ``[(case,
    speed_rpm, fe), ...]``, each point attempted on its own (a failure of one is not the others')."""
    return {"model": model_fingerprint(),
            "records": [attempt(c, system, speed, fe, n_modes, fmax) for c, speed, fe in items]}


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


def task_records(fut, n: int, n_modes: int, model: str | None) -> list:
    """The ``n`` records of a completed task: its results, or a ``"retry"`` record per point when the task
    itself failed (its worker died: ``KilledWorker``; cancelled), with that failure's traceback.

    Raises
    ------
    CaseError
        The worker runs another diskxval (another model fingerprint than ``model``; None: not checked).
    """
    if fut.status != "finished":
        exc = fut.exception() if fut.status == "error" else RuntimeError(f"task {fut.status}")
        tb = fut.traceback() if fut.status == "error" else None
        trace = "".join(traceback.format_exception(type(exc), exc, tb))
        return [retry_record(n_modes, exc, trace) for _ in range(n)]
    out = fut.result()
    if model is not None and out["model"] != model:
        raise CaseError(f"a Dask worker runs diskxval model {short(out['model'])}, this process {short(model)} "
                        "(different source files); install the same diskxval on every worker")
    return out["records"]


def run_on_dask(client, todo, system, n_modes, fmax, finished, check_model: bool = True):
    """Submit the points (:func:`batches`) and hand each record to ``finished`` as its task completes.

    ``check_model``: refuse a worker of another model fingerprint (an existing cluster; a LocalCluster
    runs this installation, and a source file edited while it runs is as much a hazard in a serial run).
    """
    from dask.distributed import as_completed
    addrs = sorted(client.scheduler_info().get("workers", {}))
    home = _homes(todo, addrs)
    model = model_fingerprint() if check_model else None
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
        for (p, _, key), rec in zip(group, task_records(fut, len(group), n_modes, model)):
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
