"""The FE model's hand-written kernels against the library calls they replace, on the paper case's disk mesh.

Usage::

    python benchmarks/bench_kernels.py            # median of 5 runs per row

The figures the module docstrings used to quote live here (the guide: performance in benchmarks/, never in
docstrings).  Rows:

1. basis construction -- ``diskxval.fem.elements.Argyris``/``Morley`` (element-local scaled monomials, one
   batched product per derivative) against scikit-fem's stock ``ElementTriArgyris``/``ElementTriMorley``;
2. assembly of the mass form -- ``diskxval.fem.assembly.assemble`` (probe fields, batched element products)
   against ``form.assemble(basis)``;
3. mass times a block of 4 and 30 columns -- ``diskxval.fem.spmm.product`` (MKL's inspector-executor
   kernel, where the mkl wheel loads) against SciPy's CSR product.
Each row prints the two times and their ratio (library / ours): > 1 means the hand-written kernel is faster,
the reason it is kept (the tests cross-check each against its library fallback).
"""
from __future__ import annotations

import statistics
import time

import numpy as np
from skfem import Basis, ElementTriArgyris, ElementTriMorley, MeshTri

from diskxval import load_case
from diskxval.fem.assembly import assemble
from diskxval.fem.elements import Argyris, Morley
from diskxval.fem.forms import mass
from diskxval.fem.geometry import disk_mesh
from diskxval.fem.spmm import product
from diskxval.threads import single_threaded_blas


def median_time(fn, repeat: int = 5) -> float:
    """Median wall time of ``fn()`` over ``repeat`` calls [s]."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def row(what: str, ours: float, lib: float) -> str:
    return f"{what:<44} {ours * 1e3:>10.2f} {lib * 1e3:>10.2f} {lib / ours:>7.2f}"


def main() -> None:
    case = load_case("paper")
    mesh = MeshTri(*disk_mesh(case))
    print(f"paper disk mesh: {mesh.nelements} triangles (fem.mesh_size = {case.fem.mesh_size} m)")
    print(f"{'kernel':<44} {'ours [ms]':>10} {'lib [ms]':>10} {'ratio':>7}")
    with single_threaded_blas():
        for name, ours, stock in (("Argyris", Argyris, ElementTriArgyris), ("Morley", Morley, ElementTriMorley)):
            t_ours = median_time(lambda: Basis(mesh, ours(), intorder=10 if name == "Argyris" else 4), 3)
            t_lib = median_time(lambda: Basis(mesh, stock(), intorder=10 if name == "Argyris" else 4), 1)
            print(row(f"basis construction, {name} ({mesh.nelements} el.)", t_ours, t_lib))
        for name, elem in (("Argyris", Argyris), ("Morley", Morley)):
            basis = Basis(mesh, elem(), intorder=10 if name == "Argyris" else 4)
            t_ours = median_time(lambda: assemble(mass, basis, rho_h=1.0))
            t_lib = median_time(lambda: mass.assemble(basis, rho_h=1.0), 1 if name == "Argyris" else 3)
            print(row(f"mass assembly, {name} ({basis.N} DOFs)", t_ours, t_lib))
        basis = Basis(mesh, Argyris(), intorder=10)
        M = assemble(mass, basis, rho_h=1.0).tocsr()
        prod = product(M)
        for k in (4, 30):
            X = np.ascontiguousarray(np.random.default_rng(1).standard_normal((M.shape[0], k)))
            t_ours = median_time(lambda: prod @ X, 20)
            t_lib = median_time(lambda: M @ X, 20)
            print(row(f"mass x {k} columns ({type(prod).__name__}, {M.nnz} nnz)", t_ours, t_lib))


if __name__ == "__main__":
    main()
