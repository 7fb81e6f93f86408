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
