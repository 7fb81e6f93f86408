"""Benchmark: a Campbell sweep through critical speeds against the same sweep without one.

Usage::

    python benchmarks/bench_campbell.py            # reduced and FE (Argyris 3 mm), system disk, 21 speeds
    python benchmarks/bench_campbell.py --quick    # 11 speeds, FE at 4 mm

The two sweeps have the same length (15000 rpm) and the same number of speeds: ``below`` runs over
5000-20000 rpm, where no backward wave reaches 0 Hz; ``through`` over 20000-35000 rpm, which holds the
paper disk's n = 2, 3 and 4 critical speeds (25217, 26521, 32285 rpm).  Each time is the whole of
``workflows.campbell.run_campbell``: solves, tracking (with its refinement and verification solves),
critical-speed root-finding (Brent on the stiffness eigenvalue, stiffness inertia counts) and the
instability scan.  The brief: ``through`` costs at most 2x ``below``.

Columns: model, sweep, speeds in the result (with refinement), model solves made, critical speeds
found, wall time [s], ratio through / below.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from diskxval.workflows.process_setup import configure_process
from diskxval import load_case
from diskxval.threads import single_threaded_blas


def _count_solves(model):
    """Wrap ``model.solve`` (and ``campbell``) to count solves."""
    calls = {"n": 0}
    solve = model.solve

    def counted(*a, **k):
        calls["n"] += 1
        return solve(*a, **k)
    model.solve = counted
    if hasattr(model, "campbell"):
        camp = model.campbell

        def counted_campbell(speeds, **k):
            calls["n"] += len(speeds)
            return camp(speeds, **k)
        model.campbell = counted_campbell
    return calls


def run(model_name: str, speeds, case):
    """Wall time and counts of one ``run_campbell`` (a fresh model: no cache shared between sweeps)."""
    import diskxval.workflows.campbell as wc
    from diskxval.compare.models import build_model
    built = {}

    def build(case_, system, name, progress=None):
        m = build_model(case_, system, name)
        built["calls"] = _count_solves(m)
        return m
    original = wc.build_model
    wc.build_model = build
    try:
        t0 = time.perf_counter()
        res = wc.run_campbell(case, "disk", model_name, speeds, n_branches=8)
        dt = time.perf_counter() - t0
    finally:
        wc.build_model = original
    return dt, len(res.tracked[0].speeds), built["calls"]["n"], len(res.critical)


def main(argv=None):
    configure_process()  # an application's process settings, as the CLI's (glibc thresholds, MKL's layer)
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="11 speeds, FE at 4 mm")
    args = ap.parse_args(argv)
    count = 11 if args.quick else 21
    mesh = "4e-3" if args.quick else "3e-3"
    case = load_case("paper", [f"fem.mesh_size={mesh}", "fem.n_modes=12"])
    sweeps = {"below": np.linspace(5000, 20000, count), "through": np.linspace(20000, 35000, count)}
    print(f"system disk, {count} speeds per sweep, FE Argyris {float(mesh) * 1e3:g} mm, n_branches 8")
    print(f"{'model':<8} {'sweep':<8} {'speeds':>6} {'solves':>6} {'critical':>8} {'time [s]':>9} {'ratio':>6}")
    with single_threaded_blas():
        for name in ("reduced", "fem"):
            times = {}
            for label, sp in sweeps.items():
                dt, ns, solves, ncrit = run(name, sp, case)
                times[label] = dt
                ratio = f"{dt / times['below']:.2f}" if label == "through" else ""
                print(f"{name:<8} {label:<8} {ns:>6} {solves:>6} {ncrit:>8} {dt:>9.2f} {ratio:>6}")


if __name__ == "__main__":
    main()
