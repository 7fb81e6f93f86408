"""Import cost of the package and of the CLI, and which heavy libraries each import pulls in.

Usage::

    python benchmarks/bench_import.py            # 7 fresh interpreters per row, median and spread

Each row imports one module in a fresh ``python -c`` (so nothing is cached in the process; the OS file cache
is warm after the first run) and reports the median wall time of the import itself, the whole interpreter's
run (start-up included: what ``diskxval --help`` costs), and the heavy libraries loaded by it.  The heavy
parts (pyvista/VTK rendering, Dask, Zarr/xarray, pyuff, matplotlib, scikit-fem) are imported inside the
functions that use them, so ``import diskxval`` and the CLI's parser stay cheap; tests/test_packaging.py
checks the heavy list, this script measures the times.
"""
from __future__ import annotations

import json
import statistics
import subprocess
import sys
import time

HEAVY = ("pyvista", "vtk", "dask", "distributed", "zarr", "xarray", "pyuff", "matplotlib", "skfem", "scipy",
         "meshio", "mkl")
MODULES = ("diskxval", "diskxval.workflows.cli", "diskxval.compare", "diskxval.measured", "diskxval.reduced",
           "diskxval.fem", "diskxval.workflows.sweep")
CODE = ("import sys, time, json; t = time.perf_counter(); import {m}; dt = time.perf_counter() - t; "
        "print(json.dumps([dt, [h for h in {heavy!r} if h in sys.modules]]))")


def measure(module: str, repeat: int = 7):
    """Median import time, median interpreter wall time and the heavy libraries loaded."""
    imp, wall, heavy = [], [], []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = subprocess.run([sys.executable, "-c", CODE.format(m=module, heavy=HEAVY)], check=True,
                             capture_output=True, text=True).stdout
        wall.append(time.perf_counter() - t0)
        dt, heavy = json.loads(out)
        imp.append(dt)
    return statistics.median(imp), min(imp), max(imp), statistics.median(wall), heavy


def main() -> None:
    print(f"{'module':<26} {'import [s]':>10} {'min-max [s]':>13} {'process [s]':>11}  heavy libraries loaded")
    for m in MODULES:
        med, lo, hi, wall, heavy = measure(m)
        print(f"{m:<26} {med:>10.3f} {lo:>6.3f}-{hi:<6.3f} {wall:>11.3f}  {', '.join(heavy) or '-'}")
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "diskxval.workflows.cli", "--help"], check=True, capture_output=True)
    print(f"{'diskxval --help':<26} {'':>10} {'':>13} {time.perf_counter() - t0:>11.3f}")


if __name__ == "__main__":
    main()
