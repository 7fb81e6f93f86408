"""diskxval.solve_pool: a step's independent solves on two threads give the bits of one after another.

validate --jobs 1 lends the second core to a Campbell sweep's FE grid speeds, the two sweeps of its Campbell step,
the at-rest systems, the thickness and pivot studies' design points and the convergence ladders.  Each result must
not depend on what ran beside it: the FE model's lazily built parts (spin terms, rest basis, Sturm counts) are made
once under its lock, every cache is keyed on what its value depends on, and BLAS runs on one thread per task.
Exact equality throughout: a thread that changed an order of summation would show as a bit.
"""
import contextlib
import threading
import time

import numpy as np
import pytest

from diskxval import cache, fem
from diskxval.case import load_case
from diskxval.compare.models import SharedModel, build_model, sharing, shared_models
from diskxval.solve_pool import ordered_map, run_in_lanes, solve_threads, threads

#: a coarse Morley mesh: the property is exact equality, which any mesh shows
COARSE = ["fem.element=morley", "fem.mesh_size=6e-3"]


@pytest.fixture(scope="module")
def case():
    return load_case("paper", COARSE)


def test_results_come_in_input_order_whatever_finishes_first():
    # the first item sleeps longest: a map in completion order would yield it last
    def slow(k):
        time.sleep(0.05 * (3 - k))
        return k, threading.get_ident()
    with solve_threads(2):
        out = list(ordered_map(slow, range(3)))
    assert [k for k, _ in out] == [0, 1, 2]
    assert len({tid for _, tid in out}) == 2 and threading.get_ident() not in {tid for _, tid in out}
    assert threads() == 1   # restored after the block: a library caller's process is left as it was


def test_the_first_failure_in_input_order_is_raised_and_no_new_task_starts():
    started = []

    def task(k):
        started.append(k)
        if k in (1, 2):
            time.sleep(0.02 if k == 1 else 0.0)   # item 2 fails first in time; item 1 comes first in order
            raise ValueError(f"item {k}")
        time.sleep(0.05)
        return k
    with solve_threads(2), pytest.raises(ValueError, match="item 1"):
        list(ordered_map(task, range(12)))
    assert len(started) < 12   # the queue was cancelled


def test_one_thread_maps_in_the_callers_thread():
    with solve_threads(1):
        assert list(ordered_map(lambda _: threading.get_ident(), range(3))) == [threading.get_ident()] * 3
    with pytest.raises(ValueError, match="threads = 0"):
        with solve_threads(0):
            pass


def test_tasks_share_the_callers_models_and_see_its_disabled_caches(case):
    # the tasks run in a copy of the caller's context: the shared_models block and cache.disabled hold there too
    with shared_models(case), solve_threads(2):
        a = build_model(case, "rotor", "reduced")
        seen = list(ordered_map(lambda _: (build_model(case, "rotor", "reduced"), sharing()), range(2)))
        assert all(m is a and shared for m, shared in seen)
        probe = cache.LRU("solve_pool test", 2)
        with cache.disabled():
            list(ordered_map(lambda _: probe.get("k", lambda: 1), range(2)))
        assert len(probe) == 0 and probe.misses == 0
    assert isinstance(a, SharedModel) and not sharing()


def test_fe_solves_on_two_threads_equal_serial_solves_on_a_fresh_model(case):
    # four speeds of one model on two threads, the rest basis and the counts built by whichever thread comes first,
    # against a fresh model solving them one after another: the same bits, certified alike
    speeds = [1000.0, 2500.0, 4000.0, 5400.0]
    shared = fem.build(case, "full")
    with solve_threads(2):
        both = list(ordered_map(shared.solve, speeds))
    fresh = fem.build(case, "full")
    for rpm, modes in zip(speeds, both):
        ref = fresh.solve(rpm)
        assert np.array_equal(ref.frequency_hz, modes.frequency_hz), rpm
        assert np.array_equal(ref.vectors, modes.vectors), rpm
        assert modes.info["certified"] and len(shared._bases) == 1


def test_a_campbell_sweep_with_two_threads_equals_one_thread(case):
    from diskxval.workflows.campbell import run_campbell
    speeds = np.linspace(0.0, 6000.0, 4)

    def sweep(n):
        with solve_threads(n):
            return run_campbell(case, "rotor", "both", speeds, n_branches=4)
    one, two = sweep(1), sweep(2)
    assert one.to_json() == two.to_json()


class _Interrupt(BaseException):
    """What the CLI raises on Ctrl-C and SIGTERM: not an Exception."""


@contextlib.contextmanager
def _interrupt_after(seconds: float):
    """Inside the block an :class:`_Interrupt` arrives on the main thread after ``seconds`` (as Ctrl-C would)."""
    import signal

    def interrupt(signum, frame):
        raise _Interrupt
    previous = signal.signal(signal.SIGALRM, interrupt)
    try:
        signal.setitimer(signal.ITIMER_REAL, seconds)
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def test_an_interrupt_leaves_at_once_and_a_failure_waits_for_the_running_tasks():
    release, finished = threading.Event(), threading.Event()

    def long_task(k):
        if k == 0:
            release.wait(10.0)
            finished.set()
        return k

    try:
        with _interrupt_after(0.1), solve_threads(2), pytest.raises(_Interrupt):
            list(ordered_map(long_task, range(2)))
        # left while task 0 still runs: an interrupted validate exits at once (its daemon thread is abandoned)
        assert not finished.is_set()
    finally:
        release.set()
    finished.wait(10.0)

    # an ordinary failure (the first item's): the other running task has finished by the time the caller sees it
    done = threading.Event()

    def failing(k):
        if k == 0:
            raise ValueError("bad point")
        time.sleep(0.2)
        done.set()
    with solve_threads(2), pytest.raises(ValueError, match="bad point"):
        list(ordered_map(failing, [0, 1]))
    assert done.is_set()


# -- run_in_lanes: validate --jobs 1's steps on two lanes -------------------------------------------------------------

def _timed(log, seconds):
    """A task recording (name, start, end, thread) that sleeps ``seconds[name]``."""
    def run(name):
        t0 = time.perf_counter()
        time.sleep(seconds.get(name, 0.0))
        log.append((name, t0, time.perf_counter(), threading.get_ident()))
        return name.upper()
    return run


def test_lanes_run_each_name_once_after_its_needs_first_free_lane_takes_the_first_ready():
    # "long" occupies one lane; "a" then "b" (needing "a") then "c" go to the other in priority order: a need that
    # is still running holds its dependant back, and a later name that is ready goes first
    log = []
    seconds = {"long": 0.3, "a": 0.1, "b": 0.02, "c": 0.02}
    with solve_threads(2):
        out = run_in_lanes(["long", "b", "a", "c"], _timed(log, seconds), needs={"b": ["a"], "c": ["zzz"]})
    assert out == {"long": "LONG", "b": "B", "a": "A", "c": "C"}   # in the order of the names, whatever ran first
    assert sorted(n for n, *_ in log) == ["a", "b", "c", "long"]  # each once; a need not among the names is met
    at = {n: (t0, t1, tid) for n, t0, t1, tid in log}
    assert at["b"][0] >= at["a"][1]                                   # b started after a had finished
    assert at["a"][0] < at["long"][1] and at["a"][2] != at["long"][2]  # a ran beside long, on the other lane
    assert len({tid for *_, tid in log}) == 2


def test_one_lane_runs_in_priority_order_with_needs_and_a_cycle_is_an_error():
    log = []
    with solve_threads(1):
        run_in_lanes(["b", "a", "c"], _timed(log, {}), needs={"b": ["a"]})
    assert [n for n, *_ in log] == ["a", "b", "c"]   # b waits for a; on one lane nothing runs beside it
    assert {tid for *_, tid in log} == {threading.get_ident()}
    for n in (1, 2):
        with solve_threads(n), pytest.raises(ValueError, match="need each other"):
            run_in_lanes(["x", "y"], str, needs={"x": ["y"], "y": ["x"]})


def test_lanes_raise_the_first_failure_in_name_order_and_start_nothing_after_one():
    started = []

    def task(name):
        started.append(name)
        if name in ("first", "second"):
            time.sleep(0.1 if name == "first" else 0.0)   # "second" fails first in time, "first" first in order
            raise ValueError(name)
        return name
    with solve_threads(2), pytest.raises(ValueError, match="^first$"):
        run_in_lanes(["first", "second", "later"], task)
    assert "later" not in started   # both lanes had failed by the time it could start


def test_each_lane_keeps_its_own_thread_count():
    # solve_threads is a context variable: a lane's step setting its count does not change the other lane's
    def task(n):
        with solve_threads(n):
            time.sleep(0.05)
            return threads()
    with solve_threads(2):
        assert run_in_lanes([1, 3], task) == {1: 1, 3: 3}
        assert threads() == 2


def test_after_an_interrupt_the_lanes_start_no_other_name():
    started, release = [], threading.Event()

    def task(name):
        started.append(name)
        if name == "a":
            release.wait(10.0)
        return name

    try:
        with _interrupt_after(0.1), solve_threads(2), pytest.raises(_Interrupt):
            run_in_lanes(["a", "b", "c", "d"], task, needs={"b": ["a"], "c": ["a"], "d": ["a"]})
    finally:
        release.set()
    time.sleep(0.2)   # the lane running "a" has finished it by now
    assert started == ["a"]   # b, c and d were waiting for a: none started after the caller had left
