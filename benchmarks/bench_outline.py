"""Benchmark of a general baseplate (issue 23): gmsh meshing against the FE build and solve, and the size guard.

Usage::

    python benchmarks/bench_outline.py                    # hdd35-cast's plate at 6, 4 and 2 mm, Morley and Argyris
    python benchmarks/bench_outline.py --sizes 2e-3 1e-3  # other element sizes
    python benchmarks/bench_outline.py --modes 30

Rows: element, element size, DOFs, the guard's DOF estimate (and its ratio to the DOFs built), the gmsh
mesh time, the FE build time (units, supports, coupling), the solve of the lowest ``--modes`` modes at rest,
gmsh's share of the total, and the process's peak resident memory after the row (ru_maxrss, so it only
grows; run one size per process for a clean peak).  The plate is the embedded ``hdd35-cast`` case's
(docs/cases.md: a 101.6 x 146 mm cast floor with a boss, two cut-outs and six screws on springs).
"""
from __future__ import annotations

import argparse
import resource
import time

from diskxval.workflows.process_setup import configure_process
from diskxval import cache, fem, load_case

CASE = "hdd35-cast"   #: the embedded general baseplate (docs/cases.md): boss, two cut-outs, six sprung screws


def row(element: str, h: float, n_modes: int) -> dict:
    from diskxval.fem.estimate import estimate
    from diskxval.fem.geometry import BOUNDARY_REFINE
    from diskxval.meshes.outline import outline_mesh
    case = load_case(CASE, [f"fem.element={element}", f"fem.mesh_size={h!r}"])
    cache.clear()
    t0 = time.perf_counter()
    outline_mesh(case.baseplate, case.joint, h, curve_refine=BOUNDARY_REFINE[element])
    t_mesh = time.perf_counter() - t0
    t0 = time.perf_counter()
    model = fem.build(case, "base")          # meets the cached mesh: the build alone
    t_build = time.perf_counter() - t0
    t0 = time.perf_counter()
    model.solve(0.0, n_modes=n_modes)
    t_solve = time.perf_counter() - t0
    est = estimate(case, "base")["dofs"]
    total = t_mesh + t_build + t_solve
    return dict(element=element, h=h, dofs=model.ndof, est=est, mesh=t_mesh, build=t_build, solve=t_solve,
                share=t_mesh / total, peak=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20)


def main(argv=None):
    configure_process()
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--sizes", type=float, nargs="+", default=[6e-3, 4e-3, 2e-3])
    p.add_argument("--elements", nargs="+", default=["morley", "argyris"])
    p.add_argument("--modes", type=int, default=30)
    args = p.parse_args(argv)
    head = (f"{'element':<8} {'h [mm]':>6} {'DOFs':>8} {'guard est.':>10} {'est/DOFs':>8} {'gmsh [s]':>8} "
            f"{'build [s]':>9} {f'{args.modes} modes [s]':>13} {'gmsh share':>10} {'peak [GB]':>9}")
    print(head)
    print("-" * len(head))
    for el in args.elements:
        for h in args.sizes:
            r = row(el, h, args.modes)
            print(f"{r['element']:<8} {r['h'] * 1e3:>6g} {r['dofs']:>8d} {r['est']:>10.0f} {r['est'] / r['dofs']:>8.2f} "
                  f"{r['mesh']:>8.2f} {r['build']:>9.2f} {r['solve']:>13.2f} {100 * r['share']:>9.1f}% {r['peak']:>9.2f}")
    print("base system (the plate alone); times in seconds on this machine; peak = the process's so far")


if __name__ == "__main__":
    main()
