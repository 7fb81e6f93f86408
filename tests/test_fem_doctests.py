"""The Examples in fem/'s and meshes/'s docstrings run and give what they show."""
import doctest
import importlib

import pytest

MODULES = ["fem.elements", "fem.forms", "fem.plane_stress", "fem.disk", "fem.baseplate", "fem.coupling",
           "fem.eigen", "fem.lanczos", "fem.pardiso", "fem.pattern", "fem.spmm", "fem.shapes", "fem.export", "fem.model", "fem.geometry", "fem.extrapolate",
           "meshes.annulus", "meshes.rectangle", "meshes.check", "meshes.ladder"]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    res = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    # every example runs (attempted > 0) and none fails
    assert res.attempted > 0 and res.failed == 0
