"""Benchmark of the forced response (issue 24's performance targets), on the paper drive's full system.

Usage::

    python benchmarks/bench_frf.py             # every row
    python benchmarks/bench_frf.py --quick     # 200 lines instead of 2000 for the FE's direct route

Rows (one process, one run each; times are wall-clock on this machine, targets are ratios or absolute as the
issue states them):

* ``fem modal solve``: the FE's modes at rest to the band edge (``model.solve(0)``, the case's Argyris 2 mm mesh);
* ``fem frf fast``: a 2000-line receptance (one input, one output) by the modal route on the projected system
  (rest basis, projection, complex modes, 2000 lines), at rest and at 5400 rpm; target <= 10 x the modal solve;
* ``fem frf direct``: the same by one sparse LU per frequency (200 lines, scaled to 2000), the reference route;
* ``reduced frf``: 2000 lines, direct (one dense LU per line) and modal; target < 1 s;
* ``reduced unbalance``: 200 speeds (the matrices at each speed, one LU each); target < 5 s.
"""
from __future__ import annotations

import argparse
import platform
import time

import numpy as np

from diskxval.workflows.process_setup import configure_process


def _time(fn):
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer direct FE lines")
    args = ap.parse_args()
    configure_process()
    from diskxval import fem, load_case, reduced
    from diskxval.fem.frf import receptance as fem_receptance
    from diskxval.receptance import Damping, parse_station
    from diskxval.reduced.frf import receptance as red_receptance
    from diskxval.reduced.frf import unbalance
    case = load_case("paper")
    ins, outs = [parse_station("base:0.06,0.045")], [parse_station("disk:0.0207,0")]
    f = np.linspace(2.5, 5000.0, 2000)
    d = Damping(zeta=0.01)
    print(f"machine: {platform.processor() or platform.machine()}, {platform.system()}; case paper, system full")
    rows = []
    t_build, model = _time(lambda: fem.build(case, "full"))
    rows.append(("fem build", model.ndof, t_build, ""))
    t_modes, modes = _time(lambda: model.solve(0.0))
    rows.append(("fem modal solve (rest, to the band edge)", model.ndof, t_modes, f"{len(modes)} modes"))
    for rpm in (0.0, 5400.0):
        t, _ = _time(lambda: fem_receptance(model, rpm, ins, outs, f, d, route="modal"))
        rows.append((f"fem frf fast, 2000 lines, {rpm:g} rpm", model.ndof, t,
                     f"{t / t_modes:.1f} x the modal solve (target <= 10)"))
    n_direct = 200 if args.quick else 400
    fd = np.linspace(2.5, 5000.0, n_direct)
    t, _ = _time(lambda: fem_receptance(model, 5400.0, ins, outs, fd, Damping(0.0, 1e-6), route="direct"))
    rows.append((f"fem frf direct, {n_direct} lines (x {2000 / n_direct:g} = 2000)", model.ndof, t * 2000 / n_direct,
                 f"{t * 2000 / n_direct / t_modes:.0f} x the modal solve"))
    rm = reduced.build(case, "full", [0.0, 10000.0])
    for route in ("direct", "modal"):
        t, _ = _time(lambda: red_receptance(rm, 5400.0, ins, outs, f, d if route == "modal" else Damping(0, 1e-6),
                                            route=route))
        rows.append((f"reduced frf {route}, 2000 lines, 5400 rpm", rm.ndof, t, "target < 1 s"))
    speeds = np.linspace(50.0, 10000.0, 200)
    t, _ = _time(lambda: unbalance(rm, speeds, outs, 1e-6, Damping(0, 1e-6)))
    rows.append(("reduced unbalance, 200 speeds", rm.ndof, t, "target < 5 s"))
    w = max(len(r[0]) for r in rows)
    print(f"{'row':<{w}}  {'DOFs':>7}  {'time [s]':>9}  note")
    for name, n, t, note in rows:
        print(f"{name:<{w}}  {n:>7}  {t:>9.2f}  {note}")


if __name__ == "__main__":
    main()
