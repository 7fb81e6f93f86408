"""The Examples in fem/'s and meshes/'s docstrings run and give what they show."""
import doctest
import importlib

import pytest

MODULES = ["diskxval.fem.elements", "diskxval.fem.forms", "diskxval.fem.plane_stress", "diskxval.fem.disk", "diskxval.fem.baseplate", "diskxval.fem.coupling",
           "diskxval.fem.eigen", "diskxval.fem.lanczos", "diskxval.fem.pardiso", "diskxval.fem.pattern", "diskxval.fem.spmm", "diskxval.fem.shapes", "diskxval.fem.export", "diskxval.fem.model", "diskxval.fem.geometry", "diskxval.fem.extrapolate",
           "diskxval.meshes.annulus", "diskxval.meshes.rectangle", "diskxval.meshes.check", "diskxval.meshes.ladder"]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    res = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    # every example runs (attempted > 0) and none fails
    assert res.attempted > 0 and res.failed == 0
