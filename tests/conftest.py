"""Suite-wide: ``tempfile`` (and so every docstring example using it) writes inside pytest's own tmp dirs."""
import tempfile

import pytest


@pytest.fixture(autouse=True, scope="session")
def _tempfile_in_pytest_dirs(tmp_path_factory):
    # doctests call tempfile.mkdtemp() and cannot take tmp_path; pytest rotates its base temp, /tmp it does not
    old = tempfile.tempdir
    tempfile.tempdir = str(tmp_path_factory.mktemp("tempfile"))
    yield
    tempfile.tempdir = old


#: test files that make the fast subset CI also runs against the built wheel in a clean venv (``-m wheel``):
#: every package's doctests (so every module imports from the wheel), the case and exact references, the CLI
#: as a subprocess, and the packaging checks themselves
WHEEL_SUBSET = {"test_packaging.py", "test_docstring_examples.py", "test_package_map.py", "test_case.py",
                "test_exact.py", "test_cli.py"}


def pytest_collection_modifyitems(config, items):
    for item in items:
        if item.path.name in WHEEL_SUBSET:
            item.add_marker(pytest.mark.wheel)
