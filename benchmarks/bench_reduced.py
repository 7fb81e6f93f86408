"""Benchmark of the reduced model: sizes and times for ``paper-fit`` and ``paper`` (system ``full``).

Usage::

    python benchmarks/bench_reduced.py            # 201-speed Campbell for both cases
    python benchmarks/bench_reduced.py --quick    # 21 speeds for the labelled sweep of `paper`
    python benchmarks/bench_reduced.py --bases    # both plate bases at equal accuracy (runs the FE once)
    python benchmarks/bench_reduced.py --sweep    # cost of one sweep point, caches cold vs warm (issue 11)
    python benchmarks/bench_reduced.py --auto     # the "auto" sizes per plate support and their cost (issue 22)
    python benchmarks/bench_reduced.py --modal    # the modal baseplate against the Ritz plate at equal DOFs (issue 23)

Rows: ``paper-fit``, ``paper`` (its default Legendre plate basis) and ``paper`` with the beam
basis at the old default (60 plate modes, 137 DOFs), so the new default's cost is measured
against the old one on the same machine.

``--auto``: for SSSS, SCSC, FCFC, CFFF and CCCC (the paper), system ``full``: the sizes chosen from the
5 kHz band, the sizing's own time (caches emptied first, as in a fresh process), the build, one solve and a 201-speed Campbell of the modes
in the band, against the old fixed default of the paper (N = 4, S = 8, P = 40) on the same machine.

``--modal``: the paper drive's full system with its Ritz plate (Legendre, P functions) and with a modal
baseplate of the same plate (N = P modes of diskxval's FE, with residual flexibility): equal DOFs, the same
disk and spindle; build and a 201-speed Campbell of the modes in the band, for P = 40, 78 and 120.

``--bases``: the largest error against the FE (the case's own Argyris 2 mm mesh, one build) over
the paired modes below 2.6 kHz of the full system at rest, for each basis on a ladder of plate DOFs;
the first rung under 0.1 % gives the DOFs and the 201-speed Campbell time "at equal accuracy".

Columns: DOFs (largest coupled group in brackets), assembly [s], one solve
(eigen-solution only / with ``make_modes`` labels) [s], 201-speed sweep of the
eigen-solutions with eigenvectors [s], and the full ``model.campbell`` (eigenvectors,
energy shares and ``make_modes`` labels) [s], split into model and ``make_modes`` time.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from diskxval.workflows.process_setup import configure_process
from diskxval import reduced
from diskxval import load_case
from diskxval.case import parse_speed_range


FMAX = 2500.0  # Hz: twice the default Campbell window of the paper case


def _time(fn, repeat=1):
    t0 = time.perf_counter()
    for _ in range(repeat):
        out = fn()
    return (time.perf_counter() - t0) / repeat, out


def bench(name: str, labelled_speeds: int | None = None, overrides=(), label=None) -> dict:
    """Time one case; ``labelled_speeds`` < 201 extrapolates the labelled sweep linearly."""
    case = load_case(name, list(overrides))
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
    return dict(case=label or name,
                settings=f"N={st.diameters} S={st.radial} P={st.plate_modes} {st.plate_basis} foot={case.joint.foot * 1e3:g}mm",
                dofs=f"{model.ndof} [{max(len(g) for g in model.assembly.groups)}]", asm=t_asm, eig1=t_eig1,
                sol1=t_sol1, sweep=t_sweep, camp=t_camp * scale, band=t_band, labels=(t_camp - t_sweep / scale) * scale,
                est="" if scale == 1 else f" (est. from {len(sub)})")


def main(argv=None):
    configure_process()  # an application's process settings, as the CLI's (glibc thresholds, MKL's layer)
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="label only 21 speeds of `paper` and extrapolate")
    p.add_argument("--bases", action="store_true", help="both plate bases at equal accuracy against the FE")
    p.add_argument("--sweep", action="store_true", help="per-point cost of typical sweeps, caches cold vs warm")
    p.add_argument("--auto", action="store_true", help="the automatic sizes per plate support and their cost")
    p.add_argument("--modal", action="store_true", help="modal baseplate vs Ritz plate at equal DOFs")
    args = p.parse_args(argv)
    if args.modal:
        return modal()
    if args.auto:
        return auto()
    if args.bases:
        return bases()
    if args.sweep:
        return sweep()
    n = 21 if args.quick else None
    rows = [bench("paper-fit"), bench("paper", n),
            bench("paper", n, ["reduced.plate_basis=beam", "reduced.plate_modes=60"], "paper-old")]
    head = (f"{'case':<10} {'settings':<37} {'DOFs':>9} {'assembly':>9} {'solve':>7} {'solve+lab':>9} "
            f"{'201 eig+vec':>11} {'201 campbell':>12} {'of which make_modes':>20} {'201 campbell f<2.5kHz':>22}")
    print(head)
    print("-" * len(head))
    for r in rows:
        print(f"{r['case']:<10} {r['settings']:<37} {r['dofs']:>9} {r['asm']:>9.3f} {r['eig1']:>7.4f} {r['sol1']:>9.3f} "
              f"{r['sweep']:>11.3f} {r['camp']:>12.2f} {r['labels']:>20.2f} {r['band']:>22.3f}{r['est']}")
    print("times in seconds; 'make_modes' = campbell minus the eigen sweep (labels, phase, observation);")
    print(f"'f<2.5kHz': campbell(speeds, fmax={FMAX:g}) labels only the modes below 2.5 kHz (the Campbell band)")


OLD_DEFAULT = ["reduced.diameters=4", "reduced.radial=8", "reduced.plate_modes=40"]   # before issue 22


def _cost(case) -> dict:
    """Sizing (empty caches, as a fresh process), build, one solve and the 201-speed band Campbell of ``case``'s
    full system; the build reuses the plates and disks the sizing built, as in a run."""
    from diskxval import cache
    from diskxval.reduced import choose_sizes
    speeds = parse_speed_range(case.speeds.campbell)
    band = case.compare.band_hz
    cache.clear()
    t_size, sizes = _time(lambda: choose_sizes(case, "full"))
    t_build, model = _time(lambda: reduced.build(case, "full"))
    t_solve, _ = _time(lambda: model.solve(0.0), repeat=2)
    t_camp, _ = _time(lambda: model.campbell(speeds, fmax=band))
    return dict(sizes=f"N={sizes.diameters} S={sizes.radial} P={sizes.plate_modes}", dofs=model.ndof,
                group=max(len(g) for g in model.assembly.groups), size=t_size if sizes.chosen else 0.0,
                build=t_build, solve=t_solve, camp=t_camp, est=sizes.estimate)


def auto():
    """The automatic sizes per plate support, their cost, and the ratio to the old fixed default (CCCC)."""
    old = _cost(load_case("paper", OLD_DEFAULT))
    ref = old["build"] + old["camp"]
    head = (f"{'edges':<6} {'sizes':<20} {'DOFs [group]':>13} {'estimate':>9} {'sizing':>7} {'build':>6} "
            f"{'solve':>6} {'201 campbell':>12} {'total / old':>11}")
    print(head)
    print("-" * len(head))
    rows = [("old", old)] + [(e, _cost(load_case("paper", [f"baseplate.edges={e}"])))
                             for e in ("CCCC", "SSSS", "SCSC", "FCFC", "CFFF")]
    for e, r in rows:
        total = r["size"] + r["build"] + r["camp"]
        est = "fixed" if e == "old" else f"{r['est']:.1e}"
        print(f"{e:<6} {r['sizes']:<20} {r['dofs']:>6} [{r['group']:>4}] {est:>9} {r['size']:>7.2f} {r['build']:>6.2f} "
              f"{r['solve']:>6.3f} {r['camp']:>12.2f} {total / ref:>11.2f}")
    print("old: the paper's fixed sizes before issue 22 (CCCC); seconds; the Campbell labels the modes below the")
    print("5 kHz band at the 201 speeds of speeds.campbell; 'total / old' = (sizing + build + campbell) / old's")


def modal(counts=(40, 78, 120)):
    """201-speed Campbell of the paper drive's full system: Ritz plate of P functions vs a modal plate of N = P modes."""
    import tempfile
    from pathlib import Path
    from diskxval.fem.modal_export import write_baseplate_modal
    fixed = ["reduced.diameters=8", "reduced.radial=8"]
    base = load_case("paper", fixed)
    head = (f"{'plate':<7} {'P or N':>6} {'DOFs [group]':>13} {'build':>6} {'201 campbell':>12} {'modal / ritz':>12}")
    print(head)
    print("-" * len(head))
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "paper_plate.nc"
        write_baseplate_modal(base, path, max(counts))
        for n in counts:
            rows = {}
            for kind, extra in (("ritz", []), ("modal", ["reduced.plate=modal", f"reduced.plate_file={path}"])):
                case = load_case("paper", fixed + [f"reduced.plate_modes={n}"] + extra)
                rows[kind] = _cost(case)
            for kind, r in rows.items():
                ratio = r["camp"] / rows["ritz"]["camp"]
                print(f"{kind:<7} {n:>6} {r['dofs']:>6} [{r['group']:>4}] {r['build']:>6.2f} {r['camp']:>12.2f} "
                      f"{ratio:>12.2f}")
    print("seconds on this machine; the Campbell labels the modes below the 5 kHz band at the 201 speeds of "
          "speeds.campbell; the modal plate's file is diskxval's FE (Argyris 2 mm), written once")


LADDERS = {"legendre": (8, 12, 16, 20, 24, 32, 40, 60), "beam": (60, 100, 150, 200, 300, 400, 600)}
BAND_HZ = 2600.0   # issue 14: every paired mode below 2.6 kHz


def bases():
    """Largest in-band error against the FE per rung, both bases; DOFs and Campbell time at 0.1 %."""
    from diskxval import fem
    from diskxval.compare.run import compare_modes
    case = load_case("paper")
    t0 = time.perf_counter()
    ref = fem.build(case, "full").solve(0.0)
    print(f"FE reference: {case.fem.element} {case.fem.mesh_size * 1e3:g} mm, full at rest, "
          f"{time.perf_counter() - t0:.1f} s")
    speeds = parse_speed_range(case.speeds.campbell)
    print(f"{'basis':<9} {'plate DOFs':>10} {'DOFs':>5} {'max |err| %':>12} {'plate-coupled %':>16} {'201 campbell f<2.5kHz [s]':>26}")
    for basis, ladder in LADDERS.items():
        for P in ladder:
            c = case.with_overrides([f"reduced.plate_basis={basis}", f"reduced.plate_modes={P}"])
            model = reduced.build(c, "full")
            modes = model.solve(0.0)
            cmp = compare_modes(modes, ref, c)
            pairs = [p for p in cmp.pairs if max(p.freq_a, p.freq_b) < BAND_HZ]
            worst = max(abs(p.error_pct) for p in pairs)
            plate = max(abs(p.error_pct) for p in pairs if p.freq_b > 900.0 and "disk" not in
                        modes.labels[p.a_index].part)
            t_camp = ""
            if worst < 0.1:
                t_camp = f"{_time(lambda: model.campbell(speeds, fmax=FMAX))[0]:26.3f}"
            print(f"{basis:<9} {P:>10d} {model.ndof:>5d} {worst:>12.4f} {plate:>16.4f} {t_camp:>26}")
            if worst < 0.1:
                break
    print("max |err|: largest |reduced - FE| / FE over the pairs below 2.6 kHz (compare_modes, MAC pairing);")
    print("plate-coupled: the same over pairs above 900 Hz whose reduced mode is not disk-dominated; each basis")
    print("stops at its first rung under 0.1 % and times the 201-speed Campbell band sweep there")


#: typical design sweeps of the paper case (issue 11): 12 points each; "pivot" moves the foot along the diagonal
SWEEPS = {"baseplate.h": np.linspace(3e-4, 6e-4, 12), "baseplate.E": np.linspace(150e9, 230e9, 12),
          "rotor.kz": np.geomspace(1e6, 1e8, 12), "disk.h": np.linspace(6e-4, 1.2e-3, 12),
          "joint.xi": np.linspace(0.01, 0.06, 12), "pivot": np.linspace(0.01, 0.045, 12),
          "joint.foot": np.linspace(0.004, 0.012, 12)}


def _point(case, fmax=FMAX):
    """One reduced sweep point as the sweep engine runs it: build, solve at rest, label the band.

    Returns (wall, CPU) seconds; inside one single-threaded-BLAS block like a sweep worker's task.
    """
    from diskxval.threads import single_threaded_blas
    t0, c0 = time.perf_counter(), time.process_time()
    with single_threaded_blas():
        reduced.build(case, "full").solve(0.0, fmax=fmax)
    return time.perf_counter() - t0, time.process_time() - c0


def sweep(rounds: int = 3):
    """Median wall / CPU seconds per point of each sweep: every cache cleared before each point (cold: a
    fresh process, what every point cost before the caches) against the sweep in order (warm); the two
    alternate sweep by sweep, ``rounds`` times, so machine load hits both alike.  Then a 20 x 20 (h, xi)
    map, warm, in one process."""
    from diskxval.reduced import cache
    _point(load_case("paper"))                      # imports and first-call costs out of the table
    print(f"{'sweep (paper, full, 0 rpm)':<28} {'points':>6} {'cold wall/CPU s/pt':>19} {'warm wall/CPU s/pt':>19} "
          f"{'cold/warm CPU':>14}")
    for name, values in SWEEPS.items():
        cases = [load_case("paper", [f"joint.xi={v}", f"joint.zeta={v}"] if name == "pivot" else [f"{name}={v}"])
                 for v in values]
        cold, warm = [], []
        for _ in range(rounds):
            cache.clear()
            for c in cases:
                warm.append(_point(c))
            for c in cases:
                cache.clear()
                cold.append(_point(c))
        (wc, cc), (ww, cw) = np.median(cold, axis=0), np.median(warm, axis=0)
        print(f"{name:<28} {len(cases):>6d} {wc:>10.4f}/{cc:<8.4f} {ww:>10.4f}/{cw:<8.4f} {cc / cw:>14.2f}")
    cache.clear()
    hs, xs = np.linspace(3e-4, 6e-4, 20), np.linspace(0.01, 0.06, 20)
    t0, c0 = time.perf_counter(), time.process_time()
    for x in xs:                                     # the plate is rebuilt once per foot position
        for h in hs:
            _point(load_case("paper", [f"joint.xi={x}", f"baseplate.h={h}"]))
    t_map, c_map = time.perf_counter() - t0, time.process_time() - c0
    print(f"20 x 20 map (baseplate.h x joint.xi), one process, warm: {t_map:.1f} s wall, {c_map:.1f} s CPU "
          f"({t_map / 400:.4f} s/pt)")
    print("cold: reduced.cache.clear() before every point; warm: the points in sweep order, caches on;")
    print("median over", rounds, "rounds; each point = reduced.build(case, 'full').solve(0, fmax=2.5 kHz)")


if __name__ == "__main__":
    main()
