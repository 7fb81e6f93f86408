"""Benchmark of design sweeps (``workflows.sweep``): throughput, FE point cost, memory, a 20 x 20 map.

Run ``python benchmarks/bench_sweep.py`` (several minutes on 2 cores) or ``--quick`` (smaller sweeps,
coarse FE).  Tables printed:

1. throughput -- points/s of reduced-only and reduced+FE sweeps of the ``full`` system over baseplate
   thickness, on 1 and 2 LocalCluster workers (steady state: both clusters are started and warmed up before
   the clock starts; their runs alternate, best of ``--repeats``), and the 2-worker speed-up; then the
   machine's ceiling: the same points solved by two plain processes at once (no Dask) against one alone;
2. FE point cost (printed first, before any cluster runs) -- build + solve of one FE point (``seconds_fem`` of its record: build, block Lanczos, the
   spectrum count) against one factorisation of its shifted stiffness ``K - SHIFT M`` (DOFs scaled by
   ``1/sqrt(diag K)``, one thread): SuperLU from scratch (MMD ordering included, the reference of earlier
   sessions), PARDISO from scratch (analysis + numeric) and PARDISO numeric alone (the analysis cached, what
   the point pays for each of its two factorisations); ``--cost-only`` runs just this;
3. memory -- peak resident memory of each worker after the sweeps;
4. the 20 x 20 reduced map (baseplate.h x joint.diagonal) with FE on the 5 x 5 sub-grid (``--fe every:4``),
   2 workers, wall time including the cluster start.

The load average is printed too: on a shared machine other work slows every number.
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from diskxval.workflows.process_setup import configure_process  # noqa: E402
from diskxval import load_case  # noqa: E402
from diskxval.workflows.sweep import SweepDefinition, run_sweep  # noqa: E402


def _peak_rss_mb() -> float:
    import resource
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _cluster(n: int):
    from dask.distributed import Client, LocalCluster
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, host="127.0.0.1",
                           dashboard_address="127.0.0.1:0")
    return cluster, Client(cluster)


def throughput(case, n_red: int, n_fe: int, repeats: int) -> tuple:
    """Table 1 rows (best of ``repeats``, the 1- and 2-worker runs interleaved so that a shared
    machine's changing load hits both alike) and the memory table (peak RSS per worker)."""
    import numpy as np
    clusters = {w: _cluster(w) for w in (1, 2)}
    best, mem = {}, []
    try:
        for w, (cluster, _) in clusters.items():
            warm = SweepDefinition.from_specs([f"baseplate.h=0.5e-3:0.6e-3:{2 * w}"], fe="all")
            run_sweep(case, warm, "full", scheduler=cluster.scheduler_address, n_modes=12)  # imports, first builds
        for rep in range(repeats):
            for label, count, fe in (("reduced only", n_red, "none"), ("reduced + FE", n_fe, "all")):
                # a fresh grid each repeat: no worker has built these models before
                d = SweepDefinition.from_specs([f"baseplate.h=0.3e-3:{2e-3 + 1e-5 * rep!r}:{count}"], fe=fe)
                for w, (cluster, _) in clusters.items():
                    t0 = time.perf_counter()
                    res = run_sweep(case, d, "full", scheduler=cluster.scheduler_address, n_modes=12)
                    wall = time.perf_counter() - t0
                    ds = res.dataset
                    task = np.nanmedian(ds["seconds_reduced"].values + np.nan_to_num(ds["seconds_fem"].values))
                    row = (label, w, count, wall, count / wall, float(task), len(res.failed()))
                    if (label, w) not in best or row[4] > best[label, w][4]:
                        best[label, w] = row
        for w, (cluster, client) in clusters.items():
            mem += [(w, addr, v) for addr, v in sorted(client.run(_peak_rss_mb).items())]
    finally:
        for cluster, client in clusters.values():
            client.close()
            cluster.close()
    return [best[k] for k in sorted(best, key=lambda k: (k[0] != "reduced only", k[1]))], mem


def _timed_points(case, fe: bool, n: int, offset: float, out):
    """Per-point seconds of ``n`` sweep points solved in this process (after two warm-up points)."""
    from diskxval.threads import single_threaded_blas
    from diskxval.workflows.sweep.point import solve_point
    with single_threaded_blas():
        for k in range(2):
            solve_point(case.with_overrides([f"baseplate.h={0.4e-3 + 1e-5 * k!r}"]), "full", 0.0, fe, 12)
        t0 = time.perf_counter()
        for k in range(n):
            solve_point(case.with_overrides([f"baseplate.h={0.5e-3 + offset + 1e-5 * k!r}"]), "full", 0.0, fe, 12)
    out.put((time.perf_counter() - t0) / n)


def ceiling(case, fe: bool, n: int) -> tuple:
    """(per-point seconds of one process alone, mean of two processes running at once): what two cores give
    two independent solvers here (shared memory bandwidth and caches), the ceiling of any 2-worker speed-up."""
    import multiprocessing as mp
    ctx = mp.get_context("spawn")
    times = []
    for count in (1, 2):
        q = ctx.Queue()
        procs = [ctx.Process(target=_timed_points, args=(case, fe, n, 0.3e-3 * i, q)) for i in range(count)]
        for pr in procs:
            pr.start()
        res = [q.get() for _ in procs]
        for pr in procs:
            pr.join()
        times.append(sum(res) / len(res))
    return times[0], times[1]


def fe_cost(case, points: int = 3) -> tuple:
    """(median seconds of one FE point, {reference: median seconds of one factorisation}, DOFs).

    The points are a baseplate-thickness sweep (new h each point, as a sweep worker sees them) after one
    warm-up point; each point is bracketed by factorisations of its own shifted stiffness ``K - SHIFT M``
    (DOFs scaled by ``1/sqrt(diag K)``, one thread), so a shared machine's load hits both alike.  The
    references: "SuperLU from scratch" (``splu`` with MMD_AT_PLUS_A, ordering included: the reference of
    earlier sessions), "PARDISO from scratch" (analysis of a new pattern + numeric factorisation: what one
    solve with this matrix costs when nothing is reused), "PARDISO numeric" (the pattern's analysis cached:
    what the point pays per factorisation; it makes two, the Lanczos shift and the Sturm count)."""
    import numpy as np
    import scipy.sparse.linalg as sla
    from diskxval import fem
    from diskxval.threads import single_threaded_blas
    from diskxval.fem import eigen
    from diskxval.workflows.sweep.point import solve_point
    solve_point(case.with_overrides(["baseplate.h=0.5e-3"]), "full", 0.0, True, 12)  # imports, first calls
    t_point, refs = [], {"SuperLU from scratch": [], "PARDISO from scratch": [], "PARDISO numeric": []}
    for k in range(points):
        c = case.with_overrides([f"baseplate.h={0.7e-3 + 0.2e-3 * k!r}"])
        rec = solve_point(c, "full", 0.0, True, 12)
        t_point.append(rec["seconds_fem"])
        model = fem.build(c, "full")
        M, _, _, K = model.matrices(0.0)
        s = eigen._scale_factors(K)  # as solve_symmetric factorises it: DOFs scaled by 1/sqrt(diag K) first
        A = (eigen.scaled(K, s) - eigen.SHIFT * eigen.scaled(M, s)).tocsc()
        with single_threaded_blas():
            t0 = time.perf_counter()
            sla.splu(A, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.1, options=dict(SymmetricMode=True))
            refs["SuperLU from scratch"].append(time.perf_counter() - t0)
            if eigen._pardiso() is not None:
                from diskxval.cache import disabled
                from diskxval.fem import pardiso
                with disabled():  # no cached analysis: ordering + symbolic + numeric
                    t0 = time.perf_counter()
                    pardiso.SymmetricFactor(A).close()
                    refs["PARDISO from scratch"].append(time.perf_counter() - t0)
                t0 = time.perf_counter()
                pardiso.SymmetricFactor(A).close()  # the pattern analysed by the point itself
                refs["PARDISO numeric"].append(time.perf_counter() - t0)
    return (float(np.median(t_point)), {k: float(np.median(v)) for k, v in refs.items() if v}, model.ndof, points)


def big_map(case, n: int, every: int) -> tuple:
    d = SweepDefinition.from_specs([f"baseplate.h=0.3e-3:2e-3:{n}", f"joint.diagonal=0:0.8:{n}"],
                                   fe=f"every:{every}")
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        res = run_sweep(case, d, "full", workers=2, n_modes=12, out=tmp)
        wall = time.perf_counter() - t0
        t1 = time.perf_counter()
        res.plot(tmp)
        t_plot = time.perf_counter() - t1
    n_fe = sum(p.fe for p in res.points)
    return wall, t_plot, len(res.points), n_fe, len(res.failed()), res


def _print_cost(t_fe: float, refs: dict, ndof: int, points: int) -> None:
    from diskxval.fem import eigen
    print(f"Table 2: FE point cost (baseplate-thickness points, medians of {points}; build + block Lanczos + spectrum "
          f"count; backend {eigen._backend(None)}), {ndof} DOFs: FE point {t_fe:.3f} s")
    print(f"{'one factorisation of K - SHIFT M':<34} {'[s]':>7} {'point / it':>10}")
    for name, t in refs.items():
        note = "   (target <= 3)" if name.endswith("from scratch") else ""
        print(f"{name:<34} {t:>7.3f} {t_fe / t:>10.1f}{note}")


def main(argv=None) -> int:
    configure_process()  # an application's process settings, as the CLI's (glibc thresholds, MKL's layer)
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small sweeps, coarse FE (Morley 3 mm)")
    ap.add_argument("--repeats", type=int, default=2, help="interleaved repetitions of table 1 (best kept)")
    ap.add_argument("--skip-map", action="store_true", help="leave out table 4 (the 20 x 20 map)")
    ap.add_argument("--cost-only", action="store_true", help="only table 2 (no cluster)")
    args = ap.parse_args(argv)
    case = load_case("paper", ["fem.element=morley", "fem.mesh_size=3e-3"] if args.quick else [])
    if args.cost_only:
        _print_cost(*fe_cost(case, points=5))
        print(f"load average {os.getloadavg()[0]:.1f}")
        return 0
    n_red, n_fe = (12, 4) if args.quick else (200, 8)  # 200 cheap points: the steady state, not the start-up
    print(f"case paper{' (quick: Morley 3 mm)' if args.quick else ''}, system full; cores {os.cpu_count()}, "
          f"load average {os.getloadavg()[0]:.1f} at start")

    _print_cost(*fe_cost(case, points=5))  # first, in a quiet process: no cluster started or closing yet
    print()
    rows, mem = throughput(case, n_red, n_fe, repeats=args.repeats)
    print(f"\nTable 1: throughput (steady state, warm workers, best of {args.repeats} interleaved runs; "
          "task = median in-task seconds per point)")
    print(f"{'sweep':<14} {'workers':>7} {'points':>6} {'wall [s]':>9} {'points/s':>9} {'task [s]':>8} {'failed':>6}")
    for r in rows:
        print(f"{r[0]:<14} {r[1]:>7} {r[2]:>6} {r[3]:>9.1f} {r[4]:>9.3f} {r[5]:>8.2f} {r[6]:>6}")
    for label in ("reduced only", "reduced + FE"):
        one = next(r[4] for r in rows if r[0] == label and r[1] == 1)
        two = next(r[4] for r in rows if r[0] == label and r[1] == 2)
        print(f"speed-up on 2 workers, {label}: {two / one:.2f}x (target >= 1.7x)")
    print("ceiling of this machine (the same points in two plain processes at once, no Dask; per-point seconds):")
    for label, fe, n in (("reduced only", False, 3 * n_red // 10), ("reduced + FE", True, n_fe // 2)):
        alone, both = ceiling(case, fe, n)
        print(f"  {label}: {alone:.3f} s alone, {both:.3f} s with two -> at most {2 * alone / both:.2f}x")

    print("\nTable 3: memory per worker (peak resident)")
    print(f"{'cluster':>7} {'worker':<24} {'peak [MB]':>9}")
    for workers, addr, v in mem:
        print(f"{workers:>7} {addr:<24} {v:>9.0f}")

    if args.skip_map:
        return 0
    n, every = (20, 4)
    wall, t_plot, npts, n_fe_pts, failed, res = big_map(case, n, every)
    print(f"\nTable 4: {n} x {n} reduced map, FE on the {n // every} x {n // every} sub-grid, 2 workers")
    print(f"{'points':>6} {'FE points':>9} {'failed':>6} {'wall [s]':>9} {'trust map [s]':>13}")
    print(f"{npts:>6} {n_fe_pts:>9} {failed:>6} {wall:>9.1f} {t_plot:>13.1f}   (target < 300 s)")
    for line in res.summary().splitlines()[1:4]:
        print(line)
    print(f"\nload average {os.getloadavg()[0]:.1f} at the end")
    return 0


if __name__ == "__main__":
    sys.exit(main())
