"""diskxval.side_process: validate --jobs 2's second process, its value or its failure, and stopped at once by an
interrupt (a ProcessPoolExecutor waited for its running task: 22.8 s after a SIGINT sent to validate alone)."""
import os
import signal
import time

import pytest

from diskxval.errors import NumericalError
from diskxval.side_process import side_process


def _square(x):
    return x * x, os.getpid()


def _fails():
    raise NumericalError("FE spectrum incomplete: 3 of 4")


def _sleeps(seconds):
    time.sleep(seconds)
    return "late"


def _dies():
    os._exit(7)


def _unpicklable():
    return lambda: None   # a lambda cannot be pickled back to the parent


def test_the_value_comes_from_another_process():
    with side_process(_square, 12) as result:
        value, pid = result()
    assert value == 144 and pid != os.getpid()


def test_its_failure_is_raised_here_with_its_type_and_text():
    with side_process(_fails) as result, pytest.raises(NumericalError, match="3 of 4"):
        result()


def test_a_child_that_dies_without_a_result_is_an_error_naming_its_exit_code():
    with side_process(_dies) as result, pytest.raises(RuntimeError, match="exit code 7"):
        result()


def test_a_value_that_cannot_be_sent_back_is_an_error_naming_it():
    with side_process(_unpicklable) as result, pytest.raises(RuntimeError, match="in the second process"):
        result()


class _Interrupt(BaseException):
    """What the CLI raises on Ctrl-C and SIGTERM: not an Exception."""


def test_an_interrupt_here_stops_the_child_at_once():
    def interrupt(signum, frame):
        raise _Interrupt
    previous = signal.signal(signal.SIGALRM, interrupt)
    t0 = time.perf_counter()
    try:
        signal.setitimer(signal.ITIMER_REAL, 0.3)
        with pytest.raises(_Interrupt):
            with side_process(_sleeps, 30.0) as result:
                result()
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
    assert time.perf_counter() - t0 < 10.0   # measured ~0.3 s; waiting for the child would take 30 s
