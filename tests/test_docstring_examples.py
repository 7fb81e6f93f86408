"""Every module's docstring examples run and give what they show (the API's documentation cannot rot).

The modules are found, not listed, in every package of the one namespace: a module split out of another keeps its
examples running.  Modules without examples are counted, not failed (not every helper module has one).
"""
import doctest
import importlib
import pkgutil

import pytest

PACKAGES = ("diskxval", "diskxval.reduced", "diskxval.fem", "diskxval.compare", "diskxval.meshes",
            "diskxval.workflows", "diskxval.measured")
SUB = {p.split(".")[1] for p in PACKAGES[1:]}


def _modules() -> list:
    out = []
    for package in PACKAGES:
        pkg = importlib.import_module(package)
        found = [package] + [m.name for m in pkgutil.walk_packages(pkg.__path__, package + ".")]
        # measured/examples/ holds scripts shipped as data; the root's walk must not re-enter the sub-packages
        out += [n for n in found if ".examples" not in n
                and not (package == "diskxval" and n != "diskxval" and n.split(".")[1] in SUB)]
    return sorted(set(out))


MODULES = _modules()


def test_every_package_is_walked():
    # the discovery itself: a split-out module and a nested package are among the modules run
    assert {"diskxval.compare.tracked", "diskxval.fem.mkl_runtime", "diskxval.workflows.sweep.fingerprint",
            "diskxval.workflows.fit.solve", "diskxval.case_schema"} <= set(MODULES)


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    res = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert res.failed == 0
