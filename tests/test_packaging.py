"""The install is the one namespace ``diskxval.*``, discovered, and whole in the wheel.

These tests read setup.py's discovery, build a wheel from this tree and look inside it, and check that no bare
``fem``/``compare``/... is importable.  ``.ci/run`` also runs the ``wheel``-marked subset of the suite against
that wheel installed non-editable in a clean venv (``DISKXVAL_EXPECT_WHEEL=1``): the regular install that a
hand-written package list broke (``workflows.fit`` was missing, so every command failed) is tested there.
"""
import os
import runpy
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
import setuptools

import diskxval

pytestmark = pytest.mark.wheel
ROOT = Path(__file__).resolve().parents[1]
SUBPACKAGES = ("reduced", "fem", "compare", "meshes", "workflows", "measured")


def _setup_kwargs(monkeypatch):
    """What setup.py passes to ``setup()`` (run with ``setup`` captured, from the repository root)."""
    seen = {}
    monkeypatch.setattr(setuptools, "setup", lambda **kw: seen.update(kw))
    monkeypatch.chdir(ROOT)
    runpy.run_path(str(ROOT / "setup.py"))
    return seen


def _source_packages() -> set:
    """Every folder with an ``__init__.py`` under diskxval/ and the mapped folders, as its installed name."""
    out = set()
    for top in ("diskxval", *SUBPACKAGES):
        for init in (ROOT / top).rglob("__init__.py"):
            rel = init.parent.relative_to(ROOT).parts
            out.add(".".join(rel if top == "diskxval" else ("diskxval", *rel)))
    return out


@pytest.mark.skipif(not (ROOT / "setup.py").exists(), reason="needs the source tree")
def test_setup_discovers_every_package_under_one_namespace(monkeypatch):
    kw = _setup_kwargs(monkeypatch)
    assert set(kw["packages"]) == _source_packages()
    assert all(p == "diskxval" or p.startswith("diskxval.") for p in kw["packages"])
    assert kw["package_dir"] == {"diskxval": "diskxval", **{f"diskxval.{s}": s for s in SUBPACKAGES}}


@pytest.fixture(scope="module")
def wheel(tmp_path_factory):
    """The wheel built from this tree (pip's isolated build: the setuptools pyproject.toml asks for)."""
    if os.environ.get("DISKXVAL_WHEEL"):  # .ci/run hands over the one it built
        return Path(os.environ["DISKXVAL_WHEEL"])
    out = tmp_path_factory.mktemp("wheel")
    # built from a copy: setuptools writes build/ and *.egg-info/ beside the sources, and the checkout is not ours
    src = out / "src"
    shutil.copytree(ROOT, src, ignore=shutil.ignore_patterns(".git", "reports", "build", "*.egg-info", "__pycache__",
                                                              ".pytest_cache", ".hypothesis"))
    subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w", str(out), str(src)],
                   check=True, capture_output=True, cwd=out)
    return next(out.glob("diskxval-*.whl"))


@pytest.mark.skipif(not (ROOT / "setup.py").exists(), reason="needs the source tree")
def test_wheel_holds_every_module_and_data_file_under_diskxval_only(wheel):
    names = set(zipfile.ZipFile(wheel).namelist())
    tops = {n.split("/")[0] for n in names}
    assert {t for t in tops if not t.endswith(".dist-info")} == {"diskxval"}  # no bare fem/, compare/, ...
    for top in ("diskxval", *SUBPACKAGES):
        for f in (ROOT / top).rglob("*"):
            if f.is_file() and "__pycache__" not in f.parts and f.suffix in (".py", ".toml", ".vtu", ".uff"):
                rel = f.relative_to(ROOT).as_posix()
                assert (rel if top == "diskxval" else f"diskxval/{rel}") in names, rel
    entry = next(n for n in names if n.endswith("entry_points.txt"))
    assert "diskxval = diskxval.workflows.cli:main" in zipfile.ZipFile(wheel).read(entry).decode()


def test_bare_top_level_names_are_not_ours(tmp_path):
    # from a folder outside the repository (the cwd is on sys.path with -c)
    code = ("import importlib.util, sys\n"
            f"for name in {SUBPACKAGES!r}:\n"
            "    spec = importlib.util.find_spec(name)\n"
            "    assert spec is None or 'diskxval' not in str(spec.origin), (name, spec.origin)\n"
            "import diskxval.fem, diskxval.workflows.fit.cli, diskxval.meshes.ladder\n"
            "print(diskxval.fem.__file__)\n")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert Path(res.stdout.strip()).parent.name == "fem"


@pytest.mark.skipif(os.environ.get("DISKXVAL_EXPECT_WHEEL") != "1", reason="only in .ci/run's wheel venv")
def test_the_suite_runs_against_the_installed_wheel():
    # not the source tree: a file missing from the wheel would otherwise be found in the checkout
    assert ROOT not in Path(diskxval.__file__).resolve().parents
    assert "site-packages" in Path(diskxval.__file__).resolve().parts


@pytest.mark.parametrize("module", ["diskxval", "diskxval.workflows.cli", "diskxval.compare", "diskxval.measured",
                                    "diskxval.workflows.sweep"])
def test_heavy_libraries_are_imported_only_where_used(module, tmp_path):
    # `import diskxval` and the CLI's parser load none of the rendering, cluster, storage or plotting stacks
    # (benchmarks/bench_import.py measures the times); a module-level `import pyvista` anywhere on the path fails
    heavy = ("pyvista", "vtk", "dask", "distributed", "zarr", "xarray", "pyuff", "matplotlib", "skfem", "mkl")
    code = f"import sys, {module}; print(','.join(h for h in {heavy!r} if h in sys.modules))"
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip() == ""


@pytest.mark.skipif(not (ROOT / "setup.py").exists(), reason="needs the source tree")
def test_a_checkout_first_on_sys_path_finds_its_own_subpackages():
    # `python -m ...` inside the checkout puts its diskxval/ first on sys.path, shadowing any installed copy; its
    # sub-packages (folders beside it) must still import, and from the checkout, without an editable finder
    code = ("import sys\n"
            "sys.meta_path[:] = [f for f in sys.meta_path if 'editable' not in repr(f).lower()]\n"
            "import diskxval.fem, diskxval.workflows.fit.cli\n"
            "print(diskxval.__file__, diskxval.fem.__file__, sep='\\n')\n")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert res.returncode == 0, res.stderr
    assert [Path(p) for p in res.stdout.split()] == [ROOT / "diskxval/__init__.py", ROOT / "fem/__init__.py"]
