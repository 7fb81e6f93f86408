"""Benchmark of large FE models of a general baseplate (issue 23's 1,000,000-DOF targets) and the size guard.

Usage::

    python benchmarks/bench_large.py                                  # the issue's two 1M-DOF rows
    python benchmarks/bench_large.py --rows base:morley:0:1e6 full:morley:10000:1e6 base:argyris:0:3e5
    python benchmarks/bench_large.py --modes 30

A row is ``system:element:speed_rpm:target_dofs`` on the embedded ``hdd35-cast`` case (docs/cases.md).  The
element size giving about ``target_dofs`` is found from a coarse mesh (DOFs grow as ``1/h^2``).  Each row runs
in a fresh Python process, so its peak resident memory (``ru_maxrss``) is its own.  Printed per row: DOFs,
the element size, gmsh's mesh time, the FE build, the solve of the lowest ``--modes`` modes, the total,
gmsh's share of it, the peak memory, the size guard's memory estimate and estimate / peak (issue 23 asks for
an estimate within 1.5x of the peak).
"""
from __future__ import annotations

import argparse
import json
import platform
import subprocess
import sys

CASE = "hdd35-cast"
ISSUE_ROWS = ["base:morley:0:1e6", "full:morley:10000:1e6"]


def _child(system: str, element: str, speed: float, target: float, n_modes: int) -> dict:
    import resource
    import time

    from diskxval.workflows.process_setup import configure_process
    configure_process()
    from diskxval import fem, load_case
    from diskxval.fem.estimate import estimate
    from diskxval.fem.geometry import BOUNDARY_REFINE
    from diskxval.meshes.outline import outline_mesh

    def case_at(h):
        return load_case(CASE, [f"fem.element={element}", f"fem.mesh_size={h!r}", "fem.max_dofs=50000000"])
    h0 = 4e-3
    h = h0 * (estimate(case_at(h0), system)["dofs"] / target) ** 0.5
    case = case_at(float(f"{h:.3g}"))
    h = case.fem.mesh_size
    t0 = time.perf_counter()
    if system in ("base", "full"):
        outline_mesh(case.baseplate, case.joint, h, curve_refine=BOUNDARY_REFINE[element])
    t_mesh = time.perf_counter() - t0
    est = estimate(case, system)   # meets the cached mesh
    t0 = time.perf_counter()
    model = fem.build(case, system)
    t_build = time.perf_counter() - t0
    t0 = time.perf_counter()
    model.solve(speed, n_modes=n_modes)
    t_solve = time.perf_counter() - t0
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024.0
    return dict(system=system, element=element, speed=speed, h=h, dofs=model.ndof, mesh=t_mesh, build=t_build,
                solve=t_solve, peak=peak, est=est["memory"], est_dofs=est["dofs"])


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--rows", nargs="+", default=ISSUE_ROWS)
    p.add_argument("--modes", type=int, default=30)
    p.add_argument("--child", help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.child:
        s, e, v, n = args.child.split(":")
        print(json.dumps(_child(s, e, float(v), float(n), args.modes)))
        return
    print(f"machine: {platform.processor() or platform.machine()}, {platform.system()}, python {platform.python_version()}")
    head = (f"{'system':<6} {'element':<8} {'rpm':>6} {'DOFs':>9} {'h [mm]':>6} {'gmsh [s]':>8} {'build [s]':>9} "
            f"{f'{args.modes} modes [s]':>13} {'total [s]':>9} {'gmsh share':>10} {'peak [GB]':>9} {'guard [GB]':>10} "
            f"{'guard/peak':>10}")
    print(head)
    print("-" * len(head))
    for row in args.rows:
        out = subprocess.run([sys.executable, __file__, "--child", row, "--modes", str(args.modes)],
                             capture_output=True, text=True)
        if out.returncode:
            print(f"{row}: failed\n{out.stderr[-2000:]}")
            continue
        r = json.loads(out.stdout.strip().splitlines()[-1])
        total = r["mesh"] + r["build"] + r["solve"]
        print(f"{r['system']:<6} {r['element']:<8} {r['speed']:>6.0f} {r['dofs']:>9d} {r['h'] * 1e3:>6.3g} "
              f"{r['mesh']:>8.2f} {r['build']:>9.2f} {r['solve']:>13.2f} {total:>9.2f} {100 * r['mesh'] / total:>9.1f}% "
              f"{r['peak'] / 1e9:>9.2f} {r['est'] / 1e9:>10.2f} {r['est'] / r['peak']:>10.2f}", flush=True)
    print("times in seconds on this machine, one run each; peak = the row's process (ru_maxrss); "
          "guard = fem.estimate's memory, the figure the size guard compares with its limit")


if __name__ == "__main__":
    main()
