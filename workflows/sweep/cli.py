"""``diskxval sweep``: a design sweep with both models and its trust map.

Example
-------
>>> import argparse
>>> sub = argparse.ArgumentParser().add_subparsers()
>>> def common(p, system_default="full"):
...     p.add_argument("--case", default="paper"); p.add_argument("--set", dest="overrides", default=[])
...     p.add_argument("--system", default=system_default); p.add_argument("--quiet", action="store_true")
>>> register(sub, common)
"""
from __future__ import annotations

import sys

from diskxval.errors import NumericalError


def register(sub, common) -> None:
    """Add the ``sweep`` command to the ``diskxval`` sub-parsers."""
    from .embedded import EMBEDDED
    p = sub.add_parser("sweep", help="design sweep: reduced model everywhere, FE where asked, the trust map",
                       description="Sweep case fields (and speed) with both models, on a Dask LocalCluster or an "
                                   "existing cluster; write a resumable Zarr store, sweep.json and a trust map "
                                   "(index.html + PNGs). See docs/sweeps.md.",
                       epilog="examples:\n"
                              "  diskxval sweep --param baseplate.h=log:0.3e-3:3e-3:9 --fe every:2\n"
                              "  diskxval sweep --param disk.h=0.4e-3:1e-3:20 --param speed=0:8000:20 --fe every:4\n"
                              "  diskxval sweep --param rotor.kz=log:1e6:1e8:9 --param rotor.ktheta=log:2:200:9 --fe adaptive:4:6\n"
                              "  diskxval sweep --param rotor.kz=lhs:1e6:1e8 --param joint.l=lhs:2e-3:8e-3 --samples 32\n"
                              "  diskxval sweep --embedded pivot --scheduler tcp://HEAD:8786 --json\n"
                              "re-running the same command resumes: points already in sweep.zarr are not solved again")
    common(p)
    p.add_argument("--param", action="append", default=[], metavar="KEY=SPEC",
                   help="swept field and values: start:stop:count, log:start:stop:count, v1,v2,..., lhs:lo:hi or "
                        "sobol:lo:hi; KEY = section.key, speed [rpm] or joint.diagonal (repeatable)")
    p.add_argument("--embedded", default=None, choices=tuple(EMBEDDED),
                   help="one of the paper's design questions instead of --param")
    p.add_argument("--fe", default=None, help="FE at all points, none, every:K (every K-th value of each "
                                              "dimension) or adaptive:K:N (every:K, then N points where the "
                                              "error changes fastest or crosses --tol); default all")
    p.add_argument("--samples", type=int, default=None, help="points of an lhs/sobol design (default 16)")
    p.add_argument("--seed", type=int, default=None, help="seed of the sampled design (default 0)")
    p.add_argument("--speed", type=float, default=None, help="speed of every point [rpm] when speed is not swept")
    p.add_argument("--modes", type=int, default=None, help="lowest reduced modes recorded (default fem.n_modes; 40 when it is \"auto\")")
    p.add_argument("--fmax", type=float, default=None, help="record modes up to this frequency [Hz]")
    p.add_argument("--tol", type=float, default=1.0, help="trust tolerance on |reduced - FE| / FE [%%]")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--workers", type=int, default=None, help="LocalCluster workers (default: cores; 0 = serial, "
                                                             "no Dask)")
    g.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT", help="use an existing Dask cluster")
    p.add_argument("--skip-invalid", action="store_true", help="record invalid points as failed instead of "
                                                                "refusing the sweep")
    p.add_argument("--netcdf", action="store_true", help="also write sweep.nc (the gridded Dataset)")
    p.add_argument("--recompute", action="store_true", help="a store written by another diskxval model (source "
                                                             "fingerprint) is discarded and its points solved "
                                                             "again, instead of refusing the run")
    p.add_argument("--max-points", type=int, default=None, metavar="N",
                   help="most points of a sweep (default: what half of this machine's memory holds)")
    p.add_argument("--out", default=None, help="output folder (default reports/<case>/sweep)")
    p.add_argument("--json", action="store_true", help="print the summary JSON on stdout")
    p.set_defaults(func=cmd_sweep)


def cmd_sweep(args) -> int:
    from diskxval.io import check_out_dir
    from diskxval.progress import Progress
    from diskxval.workflows.api import sweep
    from diskxval.workflows.args import case_from_args, default_out, print_result
    if args.out is not None:
        check_out_dir(args.out)  # an existing file, or an unwritable place: refused before anything loads
    case = case_from_args(args)
    out = check_out_dir(default_out(args, case, "sweep"))
    try:
        # the case as given (a name or a path): its file's [sweep] table is read there
        res = sweep(args.case, args.system, args.param, embedded=args.embedded, fe=args.fe, samples=args.samples,
                    seed=args.seed, speed_rpm=args.speed, modes=args.modes, fmax=args.fmax, tol_pct=args.tol,
                    workers=args.workers, scheduler=args.scheduler, skip_invalid=args.skip_invalid,
                    netcdf=args.netcdf, recompute=args.recompute, max_points=args.max_points, out=out,
                    overrides=_overrides(args), progress=Progress(args.quiet))
    except KeyboardInterrupt:
        print(f"diskxval: interrupted; finished points are kept in {out / 'sweep.zarr'} (run again to resume)",
              file=sys.stderr)
        return 130
    print_result(args, res, [out / "sweep.zarr"] + res.save(out))
    if res.unfinished():  # not a result: the sweep is incomplete until a run solves them
        raise NumericalError(f"{len(res.unfinished())} of the {len(res.points)} points not finished (not the "
                             f"points' own failure; traceback in {out / 'sweep.log'}): run the same command "
                             f"again to solve them; first: {res.unfinished()[0][1]}")
    if res.points and len(res.failed()) == len(res.points):
        raise NumericalError(f"every one of the {len(res.points)} points failed; first: {res.failed()[0][1]}")
    return 0


def _overrides(args) -> list:
    """``--set`` and ``--max-dofs`` as overrides (the case is loaded once more by the API, from its name)."""
    extra = [] if getattr(args, "max_dofs", None) is None else [f"fem.max_dofs={args.max_dofs}",
                                                               f"reduced.max_dofs={args.max_dofs}"]
    return list(args.overrides) + extra
