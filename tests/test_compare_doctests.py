"""The test fixtures' examples run (the package modules' own: tests/test_docstring_examples.py)."""
import doctest

import toys


def test_test_fixture_examples():
    # the analytic fixtures (tests/toys.py, not shipped) document themselves the same way
    res = doctest.testmod(toys, optionflags=doctest.ELLIPSIS)
    assert res.attempted > 0 and res.failed == 0
