"""diskxval.solve_pool: a step's independent solves on two threads give the bits of one after another.

validate --jobs 1 lends the second core to a Campbell sweep's FE grid speeds, the two sweeps of its Campbell step,
the at-rest systems, the thickness and pivot studies' design points and the convergence ladders.  Each result must
not depend on what ran beside it: the FE model's lazily built parts (spin terms, rest basis, Sturm counts) are made
once under its lock, every cache is keyed on what its value depends on, and BLAS runs on one thread per task.
Exact equality throughout: a thread that changed an order of summation would show as a bit.
"""
import threading
import time

import numpy as np
import pytest

from diskxval import cache, fem
from diskxval.case import load_case
from diskxval.compare.models import SharedModel, build_model, sharing, shared_models
from diskxval.solve_pool import ordered_map, solve_threads, threads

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


def test_an_interrupt_leaves_at_once_and_a_failure_waits_for_the_running_tasks():
    import signal
    release, finished = threading.Event(), threading.Event()

    def long_task(k):
        if k == 0:
            release.wait(10.0)
            finished.set()
        return k

    def interrupt(signum, frame):
        raise _Interrupt
    previous = signal.signal(signal.SIGALRM, interrupt)
    try:
        signal.setitimer(signal.ITIMER_REAL, 0.1)
        with solve_threads(2), pytest.raises(_Interrupt):
            list(ordered_map(long_task, range(2)))
        # left while task 0 still runs: an interrupted validate exits at once (its daemon thread is abandoned)
        assert not finished.is_set()
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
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
