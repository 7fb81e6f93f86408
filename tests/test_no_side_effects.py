"""Importing diskxval and calling it from Python leaves the caller's process as it was.

A fresh subprocess (so it starts clean) sets a non-Agg matplotlib backend and an unusual umask, then
imports diskxval and calls it as a library user would: both models of ``paper-fit`` (coarse FE: Morley,
6 mm), a compare, an in-process sweep point with its trust map, a convergence study drawn as a figure
and saved, and -- where off-screen rendering works -- a mode-shape image.  Afterwards, compared exactly
(process state has no tolerance):

* ``matplotlib.get_backend()`` is still ``svg``, and pyplot was never imported by diskxval's own
  figures (no global figure list; pyvista, for the image, imports it itself);
* the umask is still 0o027 (and the files written follow it: mode 0640);
* ``os.environ`` equals its full copy taken before the import (no VTK window variable left behind);
* every BLAS thread pool that existed before has the same thread count; MKL, which diskxval loads
  itself, keeps the threading layer and thread count MKL chooses on its own (those of a process that
  merely loads it): not SEQUENTIAL, not one thread;
* glibc's ``mallopt`` was never called (every ``ctypes.CDLL`` is watched from before the import; at the
  end the entry points' ``configure_process()`` is called once to show the watch sees it).
"""
from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

CHILD = r"""
import ctypes, json, os, sys, tempfile
from pathlib import Path

MALLOPT = []
class WatchedCDLL(ctypes.CDLL):  # sees every C-library symbol looked up from here on, e.g. mallopt
    def __getattr__(self, name):
        if name == "mallopt":
            MALLOPT.append(name)
        return super().__getattr__(name)
ctypes.CDLL = WatchedCDLL

import matplotlib
matplotlib.use("svg")
os.umask(0o027)
import numpy, scipy.linalg  # noqa: F401 -- their BLAS pools exist before diskxval, as in a user's session
from threadpoolctl import threadpool_info
env_before = dict(os.environ)
pools_before = {i["filepath"]: i["num_threads"] for i in threadpool_info()}

import diskxval
from diskxval import load_case
from diskxval.compare.models import build_model
from diskxval.compare.run import compare_modes
from diskxval.workflows.convergence import run_convergence
from diskxval.workflows.sweep import SweepDefinition, run_sweep
from diskxval.workflows.sweep.trustmap import write_trust_map

out = Path(tempfile.mkdtemp())
case = load_case("paper-fit", ["fem.element=morley", "fem.mesh_size=6e-3"])
red = build_model(case, "full", "reduced").solve(0.0)
fem = build_model(case, "full", "fem").solve(0.0)
cmp = compare_modes(red, fem, case)
res = run_sweep(case, SweepDefinition.from_specs(["disk.h=0.6e-3"], fe="all"), "disk", workers=0, n_modes=3)
pngs = [p for p in write_trust_map(res, out / "trust") if str(p).endswith(".png")]
study = run_convergence(case, "disk", "reduced", [[f"reduced.radial={s}"] for s in (2, 3, 4)], n_track=3)
fig = study.figure()
study.plot(out / "conv.png")
files = pngs + [out / "conv.png"]
pyplot = "matplotlib.pyplot" in sys.modules  # before rendering: pyvista itself imports pyplot
if sys.argv[1] == "render":
    from diskxval.workflows.images import render_mode
    files.append(render_mode(red, 0, out / "mode.png"))

from diskxval.fem import pardiso
mkl = [i for i in threadpool_info() if i["internal_api"] == "mkl"]
result = {
    "backend": matplotlib.get_backend(), "pyplot": pyplot,
    "umask": os.umask(0o027), "modes": sorted({oct(os.stat(f).st_mode & 0o777) for f in files}),
    "files": [str(f) for f in files], "env_same": dict(os.environ) == env_before,
    "env_diff": sorted(set(os.environ.items()) ^ set(env_before.items())),
    "pools_changed": {p: [n, i["num_threads"]] for i in threadpool_info()
                      for p, n in pools_before.items() if i["filepath"] == p and i["num_threads"] != n},
    "mkl": [(i["threading_layer"], i["num_threads"]) for i in mkl], "pardiso": pardiso.info().get("threading"),
    "mallopt_library": len(MALLOPT), "pairs": len(cmp.pairs), "fem_modes": len(fem.frequency_hz),
}
from diskxval.workflows.process_setup import configure_process
configure_process()  # an entry point's call: the watch must see it (else a zero above proves nothing)
result["mallopt_entry_point"] = len(MALLOPT)
print(json.dumps(result))
"""

PLAIN_MKL = r"""
import json
from diskxval.fem import pardiso
pardiso.load_library()  # the library loaded and initialised, nothing else: MKL's own choice of layer and threads
from threadpoolctl import threadpool_info
print(json.dumps([(i["threading_layer"], i["num_threads"]) for i in threadpool_info() if i["internal_api"] == "mkl"]))
"""


def _env():
    env = {k: v for k, v in os.environ.items()
           if k not in ("DISPLAY", "WAYLAND_DISPLAY", "VTK_DEFAULT_OPENGL_WINDOW", "MKL_THREADING_LAYER")
           and not k.endswith("_NUM_THREADS") and not k.startswith("MALLOC_")}
    env["MPLBACKEND"] = "svg"
    return env


@pytest.fixture(scope="module")
def run():
    from diskxval.workflows.images import rendering_available
    ok, detail = rendering_available()
    res = subprocess.run([sys.executable, "-c", CHILD, "render" if ok else "no-render"], capture_output=True,
                         text=True, env=_env(), timeout=600)
    assert res.returncode == 0, res.stderr[-3000:]
    plain = subprocess.run([sys.executable, "-c", PLAIN_MKL], capture_output=True, text=True, env=_env(),
                           timeout=300, check=True)
    return json.loads(res.stdout.strip().splitlines()[-1]), json.loads(plain.stdout), ok, detail


def test_library_calls_leave_the_callers_process_as_it_was(run):
    out, plain_mkl, _, _ = run
    assert out["pairs"] > 0 and out["fem_modes"] > 0          # the calls did their work
    assert out["backend"] == "svg" and out["pyplot"] is False
    assert out["umask"] == 0o027 and out["modes"] == ["0o640"]  # unchanged; the written files follow it
    assert out["env_same"], out["env_diff"]
    assert out["pools_changed"] == {}                         # numpy's and scipy's OpenBLAS as before
    assert out["mallopt_library"] == 0
    assert out["mallopt_entry_point"] == 2                    # mmap and trim thresholds: the watch works
    if plain_mkl:                                             # MKL loaded: as MKL itself would have it
        assert out["mkl"] == plain_mkl and out["pardiso"] == plain_mkl[0][0]
        assert plain_mkl[0][0] != "sequential"


def test_mode_shape_image_leaves_the_process_as_it_was(run):
    out, _, ok, detail = run
    if not ok:
        if os.environ.get("CI"):  # .ci/run installs Mesa's EGL: there the render must run
            pytest.fail(f"off-screen rendering unavailable in CI: {detail}")
        pytest.skip(f"off-screen rendering unavailable: {detail}")
    # the render ran in the same child before the state above was read: environment (VTK's window
    # variable set only around the window's creation), backend and umask are covered by that test too
    assert out["files"][-1].endswith("mode.png") and os.path.getsize(out["files"][-1]) > 10_000
    assert out["env_same"] and out["backend"] == "svg" and out["umask"] == 0o027


@pytest.mark.parametrize("name", ["diskxval.threads", "diskxval.workflows.figure_agg", "diskxval.workflows.image_backend",
                                  "diskxval.workflows.image_fields", "diskxval.workflows.image_pixels",
                                  "diskxval.workflows.images", "diskxval.workflows.image_checks",
                                  "diskxval.workflows.process_setup"])
def test_docstring_examples_of_the_scoped_modules(name):
    import doctest
    import importlib
    res = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert res.failed == 0 and (res.attempted > 0 or name.endswith("process_setup"))  # its one example is SKIP
