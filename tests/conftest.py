"""Suite-wide: ``tempfile`` (and so every docstring example using it) writes inside pytest's own tmp dirs; BLAS
on one thread per xdist worker; the example notebooks' run times in the summary."""
import os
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


#: thread counts of the BLAS/OpenMP/MKL runtimes; read when each library loads, so set before the workers start
THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def pytest_configure(config):
    # with xdist's workers (pyproject's addopts), each worker's BLAS and PARDISO would start a thread per core: two
    # workers on two cores then run four busy threads and every threaded solve waits on the other worker.  The
    # workers inherit this process's environment when they start (after pytest_configure); a variable the user
    # set is kept.  Subprocesses of the tests (the CLI) inherit it too.
    workers = getattr(config.option, "numprocesses", None)
    if workers and not os.environ.get("PYTEST_XDIST_WORKER"):
        for var in THREAD_VARIABLES:
            os.environ.setdefault(var, "1")


def pytest_terminal_summary(terminalreporter):
    # the notebooks' execution times (issue 25: "their run time is printed"), from the reports' user properties,
    # which xdist carries from the workers to this process
    times = [(rep.nodeid.split("[")[-1].rstrip("]"), dict(rep.user_properties)["notebook_seconds"])
             for rep in terminalreporter.stats.get("passed", [])
             if rep.when == "call" and "notebook_seconds" in dict(rep.user_properties)]
    if times:
        terminalreporter.write_sep("-", "example notebooks")
        for name, seconds in sorted(times):
            terminalreporter.write_line(f"{name}: executed in {seconds:.1f} s")
        terminalreporter.write_line(f"all notebooks: {sum(s for _, s in times):.1f} s")
