"""The Examples in compare/'s docstrings run and give what they show (they are the API's documentation)."""
import doctest
import importlib

import pytest

MODULES = ["compare.mac", "compare.observe", "compare.pairing", "compare.tables", "compare.run",
           "compare.events", "compare.tracking", "compare.toys"]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    res = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    # every example runs (attempted > 0) and none fails
    assert res.attempted > 0 and res.failed == 0
