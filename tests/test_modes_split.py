"""``diskxval.modes`` split into its ideas (container, labels, construction) keeps every name its importers use."""
import ast
import doctest
import importlib
from pathlib import Path

import pytest

import diskxval
from diskxval import mode_container, mode_labels, mode_normalise, modes

ROOT = Path(__file__).resolve().parents[1]
PARTS = (mode_container, mode_labels, mode_normalise)


def _imported_from_modes() -> set:
    """Every name any source file of the project imports from ``diskxval.modes`` (or ``.modes`` in diskxval/)."""
    names = set()
    for path in ROOT.rglob("*.py"):
        if any(p.startswith(".") or p in ("build", "reports") for p in path.relative_to(ROOT).parts[:-1]):
            continue
        try:
            tree = ast.parse(path.read_text())
        except (SyntaxError, UnicodeDecodeError):
            continue
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and (node.module == "diskxval.modes" or
                                                     (node.module == "modes" and node.level == 1)):
                names |= {a.name for a in node.names}
    return names


def test_every_name_importers_use_is_still_in_diskxval_modes():
    names = _imported_from_modes()
    # the grep of the split: the public names plus what fem, compare, workflows and tests take from it (the package's
    # own re-exports, Modes ... make_modes_many, are now loaded by name on first use: the facade test below)
    assert {"Modes", "ModeLabel", "make_modes", "PARTS", "mass_normalise", "label_fields",
            "reflected_text", "disk_harmonics", "REFLECTED", "unique_labels", "UnsupportedPlateWarning",
            "PHASE_POINTS_DISK", "label_grid"} <= names
    missing = [n for n in sorted(names) if not hasattr(modes, n)]
    assert not missing, missing


def test_the_facade_re_exports_the_implementations_themselves():
    # the same objects, not copies: isinstance checks and lru caches see one class / one function
    assert modes.Modes is mode_container.Modes is diskxval.Modes
    assert modes.ModeLabel is mode_labels.ModeLabel is diskxval.ModeLabel
    assert modes.make_modes is mode_normalise.make_modes is diskxval.make_modes
    assert modes.make_modes_many is mode_normalise.make_modes_many is diskxval.make_modes_many
    assert modes.PARTS is mode_container.PARTS is diskxval.PARTS
    assert all(getattr(modes, n) is not None for n in modes.__all__)


@pytest.mark.parametrize("mod", PARTS + (modes,), ids=lambda m: m.__name__)
def test_each_module_is_at_most_500_lines(mod):
    assert len(Path(mod.__file__).read_text().splitlines()) <= 500  # the project's module size limit


@pytest.mark.parametrize("name", ["diskxval.mode_labels", "diskxval.mode_normalise", "diskxval.mode_container",
                                  "diskxval.modes"])
def test_docstring_examples_still_run(name):
    res = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert res.failed == 0
    if name in ("diskxval.mode_labels", "diskxval.modes"):  # the label examples moved with the labels
        assert res.attempted >= 3 if name == "diskxval.mode_labels" else res.attempted >= 1
