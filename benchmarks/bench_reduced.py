"""Benchmark of the reduced model: sizes and times for ``paper-fit`` and ``paper`` (system ``full``).

Usage::

    python benchmarks/bench_reduced.py            # 201-speed Campbell for both cases
    python benchmarks/bench_reduced.py --quick    # 21 speeds for the labelled sweep of `paper`

Columns: DOFs (largest coupled group in brackets), assembly [s], one solve
(eigen-solution only / with ``make_modes`` labels) [s], 201-speed sweep of the
eigen-solutions with eigenvectors [s], and the full ``model.campbell`` (eigenvectors,
energy shares and ``make_modes`` labels) [s], split into model and ``make_modes`` time.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

import reduced
from diskxval import load_case
from diskxval.case import parse_speed_range


FMAX = 2500.0  # Hz: twice the default Campbell window of the paper case


def _time(fn, repeat=1):
    t0 = time.perf_counter()
    for _ in range(repeat):
        out = fn()
    return (time.perf_counter() - t0) / repeat, out


def bench(name: str, labelled_speeds: int | None = None) -> dict:
    """Time one case; ``labelled_speeds`` < 201 extrapolates the labelled sweep linearly."""
    case = load_case(name)
    speeds = parse_speed_range(case.speeds.campbell)
    t_asm, model = _time(lambda: reduced.build(case, "full"))
    t_eig1, _ = _time(lambda: model.eigen(3000.0), repeat=5)
    t_sol1, _ = _time(lambda: model.solve(3000.0), repeat=2)
    t_sweep, _ = _time(lambda: [model.eigen(float(s)) for s in speeds])
    sub = speeds if not labelled_speeds or labelled_speeds >= len(speeds) else np.linspace(
        speeds[0], speeds[-1], labelled_speeds)
    t_camp, _ = _time(lambda: model.campbell(sub))
    t_band, _ = _time(lambda: model.campbell(speeds, fmax=FMAX))  # what `diskxval campbell` asks for
    scale = len(speeds) / len(sub)
    st = case.reduced
    return dict(case=name, settings=f"N={st.diameters} S={st.radial} P={st.plate_modes} foot={case.joint.foot * 1e3:g}mm",
                dofs=f"{model.ndof} [{max(len(g) for g in model.assembly.groups)}]", asm=t_asm, eig1=t_eig1,
                sol1=t_sol1, sweep=t_sweep, camp=t_camp * scale, band=t_band, labels=(t_camp - t_sweep / scale) * scale,
                est="" if scale == 1 else f" (est. from {len(sub)})")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="label only 21 speeds of `paper` and extrapolate")
    args = p.parse_args(argv)
    rows = [bench("paper-fit"), bench("paper", 21 if args.quick else None)]
    head = (f"{'case':<10} {'settings':<28} {'DOFs':>9} {'assembly':>9} {'solve':>7} {'solve+lab':>9} "
            f"{'201 eig+vec':>11} {'201 campbell':>12} {'of which make_modes':>20} {'201 campbell f<2.5kHz':>22}")
    print(head)
    print("-" * len(head))
    for r in rows:
        print(f"{r['case']:<10} {r['settings']:<28} {r['dofs']:>9} {r['asm']:>9.3f} {r['eig1']:>7.4f} {r['sol1']:>9.3f} "
              f"{r['sweep']:>11.3f} {r['camp']:>12.2f} {r['labels']:>20.2f} {r['band']:>22.3f}{r['est']}")
    print("times in seconds; 'make_modes' = campbell minus the eigen sweep (labels, phase, observation);")
    print(f"'f<2.5kHz': campbell(speeds, fmax={FMAX:g}) labels only the modes below 2.5 kHz (the Campbell band)")


if __name__ == "__main__":
    main()
