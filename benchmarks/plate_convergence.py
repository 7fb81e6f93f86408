"""Error against the FE vs plate DOFs for both reduced plate bases, with the observed rates (issue 14).

Usage::

    python benchmarks/plate_convergence.py             # FE references at 1 mm (full) and 0.7 mm (plates), ~6 min
    python benchmarks/plate_convergence.py --fe-mesh 2e-3   # cheaper references (floor ~2e-5)

Studies (case ``paper``, at rest):

* ``full``: the plate-dominated modes, i.e. the two (1,1) rocking modes near 961 / 1045 Hz and the
  (2,1) baseplate mode near 1550 Hz (the reduced mode nearest each FE one);
* ``FCFC`` and ``FFFF`` plates alone (``base``): the three lowest elastic modes.

For each basis and mode: the relative error ``|f_reduced - f_FE| / f_FE`` on a ladder of
``plate_modes`` and two fitted rates over the rungs above ``FLOOR`` (the FE's own uncertainty):
algebraic ``err ~ P^-a`` (slope of log err on log P) and exponential ``err ~ exp(-b sqrt(P))``
(slope on sqrt P, the p-version rate in 2-D); the better fit (smaller residual) is marked.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from diskxval import reduced
from diskxval import load_case

LADDERS = {"legendre": (8, 12, 16, 24, 32, 48, 64, 96, 128, 192, 256),
           "beam": (16, 32, 64, 128, 256, 512, 900)}
FLOOR = 1e-5   # below this the FE reference's own error (1e-6 .. 1e-5) dominates


def _fe(case, system):
    from diskxval import fem
    t0 = time.perf_counter()
    f = fem.build(case, system).solve(0.0, n_modes=20).frequency_hz
    return f, time.perf_counter() - t0


def _reduced(case, system, basis, P):
    c = case.with_overrides([f"reduced.plate_basis={basis}", f"reduced.plate_modes={P}"])
    return np.sort(reduced.build(c, system).eigen(0.0)[0].imag) / (2 * np.pi)


def fits(P, err):
    """Algebraic and exponential rates and which fits better, over the rungs with err > FLOOR."""
    P, err = np.asarray(P, float), np.asarray(err, float)
    keep = err > FLOOR
    if keep.sum() < 3:
        return float("nan"), float("nan"), "-"
    x, y = P[keep], np.log(err[keep])
    (a, ca), ra = np.polyfit(np.log(x), y, 1, full=True)[:2]
    (b, cb), rb = np.polyfit(np.sqrt(x), y, 1, full=True)[:2]
    return -a, -b, "algebraic" if ra[0] < rb[0] else "exponential"


def study(case, system, targets, label):
    """Print the error table of one system for both bases."""
    print(f"\n### {label}  (FE reference: {', '.join(f'{t:.4f}' for t in targets)} Hz)")
    print(f"{'basis':<9} {'P':>5} " + " ".join(f"{'mode ' + str(k + 1):>10}" for k in range(len(targets))))
    for basis, ladder in LADDERS.items():
        errs = []
        for P in ladder:
            f = _reduced(case, system, basis, P)
            f = f[f > 1.0]
            if system == "full":
                e = [abs(f[np.argmin(abs(f - t))] / t - 1) for t in targets]
            else:
                e = [abs(f[k] / t - 1) for k, t in enumerate(targets)]
            errs.append(e)
            print(f"{basis:<9} {P:>5d} " + " ".join(f"{v:>10.2e}" for v in e))
        errs = np.array(errs)
        for k in range(len(targets)):
            a, b, best = fits(ladder, errs[:, k])
            print(f"  {basis} mode {k + 1}: err ~ P^-{a:.2f} or exp(-{b:.3f} sqrt P); better: {best}")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--fe-mesh", type=float, default=None, help="FE mesh size for all references [m]")
    args = p.parse_args(argv)
    full = load_case("paper", [f"fem.mesh_size={args.fe_mesh or 1e-3!r}"])
    g, t = _fe(full, "full")
    print(f"FE full: {full.fem.element} {full.fem.mesh_size * 1e3:g} mm, {t:.0f} s")
    plate_modes = [g[np.argmin(abs(g - x))] for x in (960.7, 1044.6, 1549.5)]
    study(full, "full", plate_modes, "full system, plate-dominated modes")
    for edges in ("FCFC", "FFFF"):
        c = load_case("paper", [f"baseplate.edges={edges}", f"fem.mesh_size={args.fe_mesh or 7e-4!r}"])
        g, t = _fe(c, "base")
        g = g[g > 1.0]
        print(f"\nFE {edges}: {c.fem.element} {c.fem.mesh_size * 1e3:g} mm, {t:.0f} s")
        study(c, "base", list(g[:3]), f"{edges} plate, three lowest elastic modes")


if __name__ == "__main__":
    main()
