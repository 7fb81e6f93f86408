"""The Examples in compare/'s docstrings run and give what they show (they are the API's documentation)."""
import doctest
import importlib

import pytest

import toys

MODULES = ["diskxval.compare.mac", "diskxval.compare.observe", "diskxval.compare.pairing", "diskxval.compare.tables", "diskxval.compare.run",
           "diskxval.compare.events", "diskxval.compare.tracking"]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    res = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    # every example runs (attempted > 0) and none fails
    assert res.attempted > 0 and res.failed == 0


def test_test_fixture_examples():
    # the analytic fixtures (tests/toys.py, not shipped) document themselves the same way
    res = doctest.testmod(toys, optionflags=doctest.ELLIPSIS)
    assert res.attempted > 0 and res.failed == 0
