"""``diskxval export``: a model's modes at test points as UFF 15 + 55 or CSV, for modal-test software.

Points: ``--points FILE`` (a CSV ``point,x,y,z[,direction]`` in metres unless it has a
``# length_unit = mm`` line, or a UFF/CSV test file whose geometry TOML places it), else the default
set of :func:`measured.planning.default_points` (24 disk + 12 plate points).  ``--sensors N`` first picks
the N best of the candidates (``--points`` or :func:`measured.planning.candidate_points`) for the lowest
``--modes`` modes by effective independence and reports their AutoMAC.

Example
-------
>>> from diskxval.workflows.cli import main
>>> import tempfile, os
>>> out = os.path.join(tempfile.mkdtemp(), "disk.csv")
>>> main(["export", "--model", "reduced", "--system", "disk", "--format", "csv", "--out", out, "--quiet"])
... # doctest: +ELLIPSIS
wrote ...disk.csv: 24 points, 20 reduced modes (system disk, 0 rpm, m)
0
"""
from __future__ import annotations

import csv
import io
import json
import sys
from pathlib import Path

import numpy as np

from diskxval.case import CaseError
from diskxval.io import check_out_file
from diskxval.progress import Progress

from .args import POSITIVE_INT, SPEED, case_from_args, check_sizes

FORMATS = ("uff", "csv")
UNITS = ("m", "mm", "cm", "in", "ft")


def read_points(path, case, system):
    """Node ids, model-frame coordinates [m] and directions of a points file (CSV or a test file)."""
    from diskxval.measured.data import parse_direction
    from diskxval.measured.geometry import find_geometry, transform
    from diskxval.measured.source import UFF_SUFFIXES, read_test
    from diskxval.measured.units import length_factor
    path = Path(path)
    if not path.is_file():
        raise CaseError(f"--points {path}: no such file")
    if path.suffix.lower() in UFF_SUFFIXES:
        geom = find_geometry(path)
        data = read_test(path, geom)
        R, t, _ = transform(case, data.node_ids, data.coords, geom, str(path))
        dirs = np.tile([0.0, 0.0, 1.0], (len(data.node_ids), 1))
        return data.node_ids, data.coords @ R.T + t, dirs
    lines = path.read_text(errors="replace").splitlines()
    unit = next((ln.split("=", 1)[1].strip() for ln in lines if ln.strip().startswith("#") and "length_unit" in ln
                 and "=" in ln), "m")
    f = length_factor(unit, f"{path}: length_unit")
    rows = list(csv.DictReader(io.StringIO("\n".join(ln for ln in lines if not ln.lstrip().startswith("#")))))
    head = {h.strip().lower() for h in (rows[0].keys() if rows else [])}
    missing = [c for c in ("point", "x", "y", "z") if c not in head]
    if missing:
        raise CaseError(f"{path}: missing columns {', '.join(missing)}; expected point,x,y,z[,direction]")
    seen, ids, xyz, dirs = set(), [], [], []
    for n, row in enumerate(rows, start=2):
        row = {k.strip().lower(): (v or "").strip() for k, v in row.items() if k}
        try:
            pid = int(float(row["point"]))
            p = [float(row[c]) / f for c in ("x", "y", "z")]
        except ValueError:
            raise CaseError(f"{path}: line {n}: point, x, y, z must be numbers") from None
        if not np.all(np.isfinite(p)):
            raise CaseError(f"{path}: line {n}: coordinates must be finite")
        if pid in seen:      # several directions of one point: the points file lists positions once each
            continue
        seen.add(pid)
        ids.append(pid)
        xyz.append(p)
        dirs.append(parse_direction(row.get("direction") or "+z", f"{path}: line {n}: direction"))
    if not ids:
        raise CaseError(f"{path}: no points")
    return np.array(ids, int), np.array(xyz, float), np.array(dirs, float)


def choose_sensors(modes, case, ids, xyz, n_sensors: int, k: int):
    """Effective-independence choice of ``n_sensors`` of the points for the lowest ``k`` modes.

    Returns
    -------
    keep : ndarray of int
        Rows of ``ids`` chosen.
    automac : ndarray (k, k)
        AutoMAC of the ``k`` modes on the chosen sensors.
    """
    from diskxval.compare.mac import automac
    from diskxval.measured.planning import effective_independence, model_data
    data, _ = model_data(modes.select(np.arange(k)), case, ids, xyz)
    keep_rows = effective_independence(data.shapes, n_sensors)
    chosen = set(data.node_ids[keep_rows].tolist())
    keep = np.array([i for i, n in enumerate(ids) if int(n) in chosen], int)
    return keep, automac(data.shapes[keep_rows])


def run_export(case, model: str, system: str, speed: float, fmt: str, out, points=None, units: str = "m",
               n_modes: int | None = None, sensors: int | None = None, progress: Progress | None = None) -> dict:
    """Solve one model and write its lowest modes at the points; returns a JSON-able summary.

    Parameters
    ----------
    case : Case
    model, system : str
    speed : float
        Spin speed [rpm].
    fmt : str
        ``"uff"`` or ``"csv"``.
    out : path
    points : path, optional
        Points file; default points otherwise.
    units : str
        Length unit written.
    n_modes : int, optional
        Lowest modes written (default ``case.fem.n_modes``; ``"auto"``: every mode in the band; at most all
        computed).
    sensors : int, optional
        Choose this many points by effective independence first.
    progress : Progress, optional

    Returns
    -------
    dict
    """
    from diskxval.compare.models import build_model
    from diskxval.measured.csvio import write_csv
    from diskxval.measured.planning import candidate_points, default_points, model_data
    from diskxval.measured.uff import quantise, write_uff
    progress = progress or Progress(True)
    case.check_system(system)
    case.omega(speed)
    if fmt not in FORMATS:
        raise CaseError(f"--format {fmt!r}: expected one of {', '.join(FORMATS)}")
    if n_modes is not None and n_modes < 1:
        raise CaseError(f"--modes {n_modes}: expected >= 1")
    suffixes = {"uff": (".uff", ".unv", ".uf"), "csv": (".csv",)}[fmt]
    suffix = Path(out).suffix.lower()
    out = check_out_file(out, "--out", suffix if suffix in suffixes else suffixes[0])  # an earlier export: replaced
    check_sizes(case, (system,), (model,))
    if points is not None:
        ids, xyz, dirs = read_points(points, case, system)
    else:
        ids, xyz = (candidate_points if sensors else default_points)(case, system)
        dirs = np.tile([0.0, 0.0, 1.0], (len(ids), 1))
    if sensors is not None:
        _check_sensors(sensors, len(ids), _fewest_modes(case, system, model, n_modes))
    with progress.step(f"{model} {system}: build and solve"):
        modes = build_model(case, system, model, progress, [speed]).solve(speed)
    k = min(len(modes), n_modes or _default_count(case, modes))
    modes = modes.select(np.arange(k))
    if sensors is not None:
        _check_sensors(sensors, len(ids), k)   # the count "auto" gives is known only now
    result = {"model": model, "system": system, "speed_rpm": speed, "modes": k, "format": fmt, "units": units}
    if sensors:
        keep, am = choose_sensors(modes, case, ids, xyz, sensors, k)
        ids, xyz, dirs = ids[keep], xyz[keep], dirs[keep]
        result["sensors"] = [int(i) for i in ids]
        result["automac_max_offdiag"] = float((am - np.diag(np.diag(am))).max(initial=0.0))
    if fmt == "uff":
        xyz = quantise(xyz, units)   # the shapes must belong to the coordinates as the file stores them
    pieces = []
    for d in np.unique(dirs, axis=0):  # one direction per point: evaluate each direction's points together
        sel = np.all(dirs == d, axis=1)
        pieces.append(model_data(modes, case, ids[sel], xyz[sel], d, source=f"{model} model"))
    data = _merge([p[0] for p in pieces])
    result["dropped_points"] = sorted(i for p in pieces for i in p[1])
    result["points"] = int(len(data.node_ids))
    header = {"model_name": f"diskxval {case.name} {model}", "description": f"system {system}, {speed:g} rpm"}
    if fmt == "uff":
        write_uff(out, data, units=units, header=header)
    else:
        write_csv(out, data, units=units, comment=f"diskxval export: case {case.name}, {model} model, "
                                                  f"system {system}, {speed:g} rpm")
    result["out"] = str(out)
    return result


def _default_count(case, modes) -> int:
    """Modes written without ``--modes``: ``fem.n_modes``, or with ``"auto"`` every mode in the band."""
    from diskxval.band import is_auto
    if not is_auto(case.fem.n_modes):
        return case.fem.n_modes
    return max(1, int(np.count_nonzero(np.asarray(modes.frequency_hz) <= case.compare.band_hz)))


def _fewest_modes(case, system: str, model: str, n_modes) -> int:
    """Modes the export writes at least, known before the solve: the reduced model has one per DOF, the FE
    model at least ``fem.n_modes`` (``"auto"``: at least one; the count is checked again after the solve)."""
    from diskxval.reduced.estimate import estimate
    from diskxval.band import is_auto
    fe = 1 if is_auto(case.fem.n_modes) else case.fem.n_modes
    have = estimate(case, system)["dofs"] if model == "reduced" else fe
    return min(have, n_modes or fe)


def _check_sensors(sensors: int, candidates: int, modes: int) -> None:
    """Effective independence keeps ``modes <= sensors <= candidates``: refused before the model is solved."""
    if not (1 <= modes <= sensors <= candidates):
        raise CaseError(f"--sensors = {sensors}: expected {modes} (modes written, --modes) <= sensors <= "
                        f"{candidates} (candidate points)")


def _merge(parts):
    """One MeasuredData from per-direction pieces (same modes), points in id order."""
    from diskxval.measured.data import MeasuredData
    if len(parts) == 1:
        return parts[0]
    ids = np.concatenate([p.node_ids for p in parts])
    order = np.argsort(ids, kind="stable")
    cat = lambda name: np.concatenate([getattr(p, name) for p in parts])[order]  # noqa: E731
    p0 = parts[0]
    return MeasuredData(p0.source, ids[order], cat("coords"), np.arange(len(ids)), cat("dof_dir"),
                        np.vstack([p.shapes for p in parts])[order], p0.frequency_hz, p0.damping, p0.mode_ids,
                        p0.info)


#: modes a --baseplate-modal file holds without --modes
BASEPLATE_MODAL_MODES = 40


def export_baseplate_modal(case, path, n_modes: int | None, progress: Progress) -> dict:
    """Write the baseplate's modal model (``diskxval.fem.modal_export``) for the reduced model's CMS."""
    from diskxval.fem.modal_export import write_baseplate_modal
    from diskxval.io import check_out_file
    out = check_out_file(path, "--baseplate-modal", ".nc")
    n = n_modes or BASEPLATE_MODAL_MODES
    with progress.step(f"fem base: {n} modes and the foot's static flexibility"):
        write_baseplate_modal(case, out, n)
    return {"out": str(out), "modes": n, "format": "diskxval-baseplate-modal"}


def cmd_export(args) -> int:
    case = case_from_args(args)
    if args.baseplate_modal is not None:
        res = export_baseplate_modal(case, args.baseplate_modal, args.modes, Progress(args.quiet))
        print(json.dumps(res, indent=2) if args.json else
              f"wrote {res['out']}: the baseplate's {res['modes']} lowest FE modes, foot averages and static "
              "flexibility (use with reduced.plate = \"modal\", reduced.plate_file)")
        return 0
    missing = [o for o, v in (("--model", args.model), ("--format", args.format), ("--out", args.out)) if v is None]
    if missing:
        raise CaseError(f"{', '.join(missing)}: required (or --baseplate-modal FILE for the baseplate's modal model)")
    res = run_export(case, args.model, args.system, args.speed, args.format, args.out, args.points, args.units,
                     args.modes, args.sensors, Progress(args.quiet))
    if res["dropped_points"]:
        print(f"diskxval: warning: points on no part of system {args.system} were left out: "
              f"{', '.join(map(str, res['dropped_points']))}", file=sys.stderr)
    if args.json:
        print(json.dumps(res, indent=2))
    else:
        print(f"wrote {res['out']}: {res['points']} points, {res['modes']} {args.model} modes "
              f"(system {args.system}, {args.speed:g} rpm, {args.units})")
        if "sensors" in res:
            print(f"effective-independence sensors ({len(res['sensors'])}): {', '.join(map(str, res['sensors']))}; "
                  f"AutoMAC max off-diagonal {res['automac_max_offdiag']:.3f}")
    return 0


def register(sub, common) -> None:
    """Add ``export`` to the CLI."""
    p = sub.add_parser("export", help="a model's modes at test points as UFF 15 + 55 or CSV (pre-test planning)",
                       description="Solve one model and write its lowest modes at test points as UFF (datasets "
                                   "151, 164, 15, 55)\nor CSV, for modal-test software; --sensors first picks the "
                                   "N best points by effective\nindependence (docs/measured.md).",
                       epilog="examples:\n"
                              "  diskxval export --model fem --system full --format uff --out plan.uff --units mm\n"
                              "  diskxval export --model reduced --system disk --format csv --out disk.csv\n"
                              "  diskxval export --model fem --format uff --out best.uff --sensors 24 --modes 12\n"
                              "  diskxval export --baseplate-modal plate.nc --modes 40\n"
                              "the file is replaced if it exists; its folder must exist")
    common(p)
    p.add_argument("--model", default=None, choices=("reduced", "fem"), help="which model's modes are written "
                   "(required unless --baseplate-modal)")
    p.add_argument("--speed", type=SPEED, default=0.0, help="spin speed [rpm]")
    p.add_argument("--points", default=None, metavar="FILE",
                   help="points CSV (point,x,y,z[,direction], metres) or a test file; default 24 disk + 12 plate points")
    p.add_argument("--format", default=None, choices=FORMATS, help="uff (.uff, .unv, .uf) or csv (.csv)")
    p.add_argument("--out", default=None, metavar="FILE", help="file written (suffix of --format; the folder must "
                   "exist)")
    p.add_argument("--baseplate-modal", default=None, metavar="FILE.nc",
                   help="instead: write the baseplate's modal model from the FE (NetCDF: --modes modes, default 40; "
                        "docs/baseplates.md) for reduced.plate = \"modal\"")
    p.add_argument("--units", default="m", choices=UNITS, help="length unit written (default m)")
    p.add_argument("--modes", type=POSITIVE_INT, default=None, help="lowest modes written (default fem.n_modes; \"auto\": every mode in compare.band_hz)")
    p.add_argument("--sensors", type=POSITIVE_INT, default=None, metavar="N",
                   help="choose N of the points (default candidates: a denser set than the default points) by "
                        "effective independence for the written modes; N from the modes written to the candidates")
    p.add_argument("--json", action="store_true", help="print a JSON summary")
    p.set_defaults(func=cmd_export)
