"""The example notebooks are run, not just stored (issue 25, part 2): each executes top to bottom in a fresh kernel
(nbclient), and the committed files are the stripped ones examples/make_notebooks.py writes."""
import time
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
NAMES = ("01_quick_start.ipynb", "02_your_own_drive.ipynb", "03_sweep_and_fit.ipynb")
pytestmark = pytest.mark.skipif(not EXAMPLES.is_dir(), reason="the examples folder is not installed with the wheel")


def test_committed_notebooks_are_the_generated_stripped_ones(tmp_path, monkeypatch):
    # the notebooks' source is examples/make_notebooks.py: regenerating must give the committed bytes, with no
    # outputs or execution counts in git (a notebook run and saved by hand would show here)
    import importlib.util
    import nbformat
    spec = importlib.util.spec_from_file_location("make_notebooks", EXAMPLES / "make_notebooks.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    for name in NAMES:
        nb = nbformat.read(str(EXAMPLES / name), as_version=4)
        assert all(c.get("outputs", []) == [] and c.get("execution_count") is None for c in nb.cells), name
        path = tmp_path / name
        nbformat.write(mod.notebook(mod.NOTEBOOKS[name]), str(path))
        assert path.read_bytes() == (EXAMPLES / name).read_bytes(), name


@pytest.mark.parametrize("name", NAMES)
def test_notebook_runs(name, record_property):
    # every cell runs without an error (the cells hold their own asserts on the numbers); its time is printed
    import nbformat
    from nbclient import NotebookClient
    nb = nbformat.read(str(EXAMPLES / name), as_version=4)
    t0 = time.perf_counter()
    NotebookClient(nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(EXAMPLES)}}).execute()
    # printed in the suite's summary (tests/conftest.py), also when the test ran in an xdist worker
    record_property("notebook_seconds", round(time.perf_counter() - t0, 1))
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs if o.output_type == "error"]
    assert not errors
    shown = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs if o.output_type == "execute_result"]
    assert any("text/html" in o.get("data", {}) for o in shown)   # results render as HTML in the notebook
