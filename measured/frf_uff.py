"""FRFs in Universal File Format dataset 58 (issue 24, part 4): model FRFs written for a test lab's software, and
measured FRFs read (the ASCII form and the binary 58b), both through pyuff: :func:`read_frf_uff` as labelled
arrays, :func:`read_frf_test` as a :class:`measured.frf_data.MeasuredFRF` with the node geometry (dataset 15 or
2411) and SI units (dataset 164) for the modal identification (:mod:`measured.frf_ident`).

Each (output, input) pair is one dataset 58: function type 4 (frequency response function), complex double
ordinates, abscissa in Hz (spec type 18), ordinate displacement / velocity / acceleration (8 / 11 / 12) over force
(13), SI units (dataset 164); the stations are nodes of a dataset 15 in the plate's frame (a disk point at
``(xi + r cos theta, zeta + r sin theta, 0)``, the hub at ``(xi, zeta, 0)``), and the direction is the UFF's
(3 = +Z for ``w``; the hub's ``x, y, z, tx, ty`` are 1, 2, 3, 4, 5).  Header dates are fixed, so the same FRFs
give the same bytes.  With ``disk_height`` the disk and hub nodes sit at that height (the test frame of
:mod:`measured.geometry`, where a disk point is at the disk's mid-plane): such a file maps back onto the stations
when it is read as a test (``diskxval correlate``).

Read, refused with one line naming the file, the dataset's FRF and the allowed values: a 58 that is not an FRF
(function type 4), real ordinates (data type 2, 4: an FRF is complex), an ordinate that is not a displacement,
velocity or acceleration (spec types 8, 11, 12) over a force (13), a header point count that disagrees with the
abscissa or ordinate length, datasets on different frequency lines, and (for a test) FRFs of more than one fixed
DOF or a node the geometry lacks.

Example
-------
>>> import numpy as np, os, tempfile, xarray as xr
>>> H = xr.DataArray(np.ones((1, 1, 3)) * (1 + 2j), dims=("output", "input", "frequency"),
...                  coords={"output": ["base:0.02,0.02,z"], "input": ["base:0.06,0.045,z"],
...                          "frequency": [10.0, 20.0, 30.0]}, attrs={"kind": "receptance"})
>>> path = os.path.join(tempfile.mkdtemp(), "frf.uff")
>>> _ = write_frf_uff(path, H, origin=(0.0265, 0.0265))
>>> back = read_frf_uff(path)
>>> back.dims, complex(back.values[0, 0, 1])
(('output', 'input', 'frequency'), (1+2j))
"""
from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from diskxval.errors import CaseError
from diskxval.io import atomic_path
from diskxval.receptance import HUB_DOFS, parse_station

from .data import id_list
from .frf_data import MeasuredFRF, one_fixed_dof, uff_direction
from .uff import FIXED_DATE, FIXED_TIME, pyuff_module
from .units import UFF_CODES, uff_length_factor, uff_units_record

ORDINATE = {"receptance": 8, "mobility": 11, "accelerance": 12}   #: UFF spec data types of the response
KIND_OF = {v: k for k, v in ORDINATE.items()}
HUB_DIRECTION = {"x": 1, "y": 2, "z": 3, "tx": 4, "ty": 5}
#: datasets an FRF test may hold (1858: the 58s' qualifiers, not needed here, ignored)
FRF_DATASETS = {15: "nodes", 2411: "nodes", 58: "FRFs", 151: "header", 164: "units", 1858: "58 qualifiers"}


def _node_table(names, origin, disk_height=None) -> tuple:
    """Station name -> (node, direction), and the nodes' coordinates (plate frame)."""
    xi, zeta = origin
    zd = 0.0 if disk_height is None else float(disk_height)
    coords, nodes, out = [], {}, {}
    for name in names:
        s = parse_station(name, "station")
        if s.part == "hub":
            key, xyz, direction = ("hub",), (xi, zeta, zd), HUB_DIRECTION[s.dof]
        elif s.part == "disk":
            r, t = s.at
            key, xyz, direction = ("disk",) + s.at, (xi + r * math.cos(t), zeta + r * math.sin(t), zd), 3
        else:
            key, xyz, direction = ("base",) + s.at, (s.at[0], s.at[1], 0.0), 3
        if key not in nodes:
            nodes[key] = len(nodes) + 1
            coords.append(xyz)
        out[name] = (nodes[key], direction)
    return out, np.array(coords, float)


def write_frf_uff(path, H, origin=(0.0, 0.0), model_name: str = "diskxval", disk_height=None) -> Path:
    """Write every (output, input) FRF of ``H`` as a dataset 58 (with 151, 164 and 15), atomically.

    Parameters
    ----------
    path : str or Path
    H : xarray.DataArray
        Complex, dims ``(output, input, frequency)``, station names as coordinates (:func:`diskxval.compare.frf.frf`).
    origin : (float, float)
        The spindle axis in the plate's frame (``joint.xi``, ``joint.zeta``) [m].
    model_name : str
    disk_height : float, optional
        Height [m] of the disk and hub nodes (``joint.l`` puts them where :mod:`measured.geometry` looks for the
        disk); default 0, every node in the plate's plane.

    Returns
    -------
    Path
    """
    outs, ins = H.output.values.tolist(), H.input.values.tolist()
    table, coords = _node_table(outs + ins, origin, disk_height)
    f = np.asarray(H.frequency.values, float)
    kind = H.attrs.get("kind", "receptance")
    sets = [{"type": 151, "model_name": model_name[:80], "description": f"{kind} FRFs"[:80], "db_app": "diskxval",
             "program": "diskxval frf", "date_db_created": FIXED_DATE, "time_db_created": FIXED_TIME,
             "date_db_saved": FIXED_DATE, "time_db_saved": FIXED_TIME, "date_file_written": FIXED_DATE,
             "time_file_written": FIXED_TIME},
            uff_units_record("m"),
            {"type": 15, "node_nums": list(range(1, len(coords) + 1)), "x": coords[:, 0].tolist(),
             "y": coords[:, 1].tolist(), "z": coords[:, 2].tolist()}]
    for o in outs:
        for i in ins:
            (rn, rd), (fn, fd) = table[o], table[i]
            sets.append({"type": 58, "binary": 0, "id1": model_name[:80], "id2": f"{o} / {i}"[:80],
                         "id3": H.attrs.get("model", "")[:80] or "NONE", "id4": kind, "id5": "NONE", "func_type": 4,
                         "rsp_node": rn, "rsp_dir": rd, "ref_node": fn, "ref_dir": fd, "ord_data_type": 6,
                         "num_pts": f.size, "abscissa_spacing": 0, "abscissa_min": float(f[0]),
                         "abscissa_inc": float(f[1] - f[0]) if f.size > 1 else 0.0, "x": f,
                         "data": np.asarray(H.sel(output=o, input=i).values, complex),
                         "abscissa_spec_data_type": 18, "ordinate_spec_data_type": ORDINATE.get(kind, 8),
                         "orddenom_spec_data_type": 13, "z_axis_spec_data_type": 0})
    with atomic_path(path) as tmp:
        os.unlink(tmp)  # pyuff appends to an existing file; let it create its own
        pyuff_module().UFF(str(tmp)).write_sets(sets, mode="overwrite")
    return Path(path)


def station_frf(H, origin=(0.0, 0.0), disk_height=None, source: str = "model"):
    """Model FRFs of one input (or one output) as a :class:`MeasuredFRF` on the nodes :func:`write_frf_uff` writes:
    what a hammer test of those stations would hold (for the FRF CSV, :func:`measured.frf_csv.write_frf_csv`).

    Parameters
    ----------
    H : xarray.DataArray
        Dims ``(output, input, frequency)`` with one input (the points are the outputs) or one output (a roving
        hammer: the points are the inputs).
    origin, disk_height
        As :func:`write_frf_uff`.
    source : str

    Returns
    -------
    MeasuredFRF
    """
    outs, ins = H.output.values.tolist(), H.input.values.tolist()
    if len(ins) != 1 and len(outs) != 1:
        raise CaseError(f"{len(outs)} outputs and {len(ins)} inputs: an FRF test has one fixed DOF (give one --input "
                        "or one --output)")
    table, coords = _node_table(outs + ins, origin, disk_height)
    response = len(ins) == 1
    points, fixed = (outs, ins[0]) if response else (ins, outs[0])
    values = np.asarray(H.values, complex)
    Hp = values[:, 0, :] if response else values[0, :, :]
    node = [table[p][0] - 1 for p in points]
    code = [table[p][1] for p in points]
    rot = [k for k, c in enumerate(code) if uff_direction(c) is None]
    if rot:
        raise CaseError(f"station {points[rot[0]]}: a rotation; an FRF test's points are translations")
    return MeasuredFRF(source, np.asarray(H.frequency.values, float), Hp, np.arange(1, len(coords) + 1), coords,
                       np.array(node, int), np.array([uff_direction(c) for c in code]), np.array(code, int),
                       table[fixed][0] - 1, uff_direction(table[fixed][1]), table[fixed][1],
                       "response" if response else "reference", H.attrs.get("kind", "receptance"),
                       {"format": "model", "units": "m", "notes": [], "header": {}})


def uff_set_types(path) -> list:
    """The dataset numbers of a UFF file, in file order.

    Raises
    ------
    CaseError
        No such file, or pyuff cannot split it into datasets (one line).
    """
    path = str(path)
    if not os.path.isfile(path):
        raise CaseError(f"--test {path!r}: no such file (a UFF file with datasets 58)")
    try:
        return [int(t) for t in pyuff_module().UFF(path).get_set_types()]
    except Exception as exc:  # noqa: BLE001 -- pyuff raises bare Exceptions for malformed files
        raise CaseError(f"--test {path!r}: not a readable UFF file ({' '.join(str(exc).split())[:120]})") from None


def _read_all(path: str) -> list:
    uff_set_types(path)
    try:
        sets = pyuff_module().UFF(path).read_sets()
    except Exception as exc:  # noqa: BLE001 -- pyuff raises bare Exceptions for malformed files
        raise CaseError(f"--test {path!r}: not a readable UFF file ({' '.join(str(exc).split())[:120]})") from None
    return [sets] if isinstance(sets, dict) else list(sets)


def _dof(s: dict, side: str) -> tuple:
    return int(s[f"{side}_node"]), int(s[f"{side}_dir"])


def _check_58(path: str, s: dict) -> str:
    """One dataset 58's kind (receptance, mobility, accelerance); CaseError for anything identification cannot use."""
    (rn, rd), (fn, fd) = _dof(s, "rsp"), _dof(s, "ref")
    where = f"--test {path!r}: dataset 58 of FRF {rn}:{rd} / {fn}:{fd}"
    if int(s.get("func_type", 0)) != 4:
        raise CaseError(f"{where}: function type {int(s.get('func_type', 0))}: expected 4 (frequency response "
                        "function)")
    odt = int(s.get("ord_data_type", 0))
    if odt not in (5, 6):
        raise CaseError(f"{where}: ordinate data type {odt}: expected 5 or 6 (complex single or double precision); "
                        "an FRF is complex")
    spec = int(s.get("ordinate_spec_data_type", 0))
    if spec not in KIND_OF:
        raise CaseError(f"{where}: ordinate spec data type {spec}: expected 8 (displacement), 11 (velocity) or 12 "
                        "(acceleration) over a force")
    denom = int(s.get("orddenom_spec_data_type", 13))
    if denom not in (0, 13):
        raise CaseError(f"{where}: ordinate denominator spec data type {denom}: expected 13 (force) or 0 (unknown, "
                        "read as force)")
    n, nx, nd = int(s.get("num_pts", -1)), len(s["x"]), len(s["data"])
    if not n == nx == nd:
        raise CaseError(f"{where}: {nx} abscissa and {nd} ordinate values for num_pts = {n} (record 7): expected "
                        "equal lengths")
    return KIND_OF[spec]


def _frf_sets(path: str, sets: list) -> tuple:
    """The checked datasets 58 of a file, their one kind and frequency axis."""
    frfs = [s for s in sets if s.get("type") == 58]
    if not frfs:
        raise CaseError(f"--test {path!r}: no dataset 58 (function at a nodal DOF) in the file")
    kinds = [_check_58(path, s) for s in frfs]
    if len(set(kinds)) > 1:
        raise CaseError(f"--test {path!r}: datasets 58 of {', '.join(sorted(set(kinds)))}: expected one kind")
    f = np.asarray(frfs[0]["x"], float)
    for s in frfs:
        if len(s["x"]) != f.size or not np.allclose(s["x"], f, rtol=1e-9, atol=0):
            (rn, rd), (fn, fd) = _dof(s, "rsp"), _dof(s, "ref")
            raise CaseError(f"--test {path!r}: the datasets 58 are on different frequency lines: FRF {rn}:{rd} / "
                            f"{fn}:{fd} has {len(s['x'])} lines from {float(s['x'][0]):g} Hz, the first {f.size} lines "
                            f"from {f[0]:g} Hz (expected one axis)")
    return frfs, kinds[0], f


def read_frf_uff(path):
    """Measured (or written) FRFs from every dataset 58 of a UFF file, ASCII or binary (58b).

    Returns
    -------
    xarray.DataArray
        Complex, dims ``(output, input, frequency)``; outputs and inputs named ``node:direction`` (UFF numbering,
        e.g. ``"12:3"`` = node 12, +Z), frequency [Hz]; attrs ``units``, ``kind`` and ``source``.

    Raises
    ------
    CaseError
        No such file, no dataset 58, a 58 that is not a complex FRF of a displacement, velocity or acceleration
        over a force, lengths that disagree, or datasets on different frequency lines (one line naming the file).
    """
    import xarray as xr
    path = str(path)
    frfs, kind, f = _frf_sets(path, _read_all(path))
    name = lambda dof: f"{dof[0]}:{dof[1]}"  # noqa: E731
    outs = [name(d) for d in sorted({_dof(s, "rsp") for s in frfs})]
    ins = [name(d) for d in sorted({_dof(s, "ref") for s in frfs})]
    data = np.full((len(outs), len(ins), f.size), np.nan + 0j)
    for s in frfs:
        data[outs.index(name(_dof(s, "rsp"))), ins.index(name(_dof(s, "ref")))] = np.asarray(s["data"], complex)
    return xr.DataArray(data, dims=("output", "input", "frequency"),
                        coords={"output": outs, "input": ins, "frequency": f},
                        attrs={"source": os.path.basename(path), "kind": kind,
                               "units": "as written in the file (dataset 164)"})


def _units(path: str, sets: list) -> tuple:
    """(unit name, length factor, force factor, note) of the datasets 164: file units per SI unit."""
    units = [s for s in sets if s.get("type") == 164]
    if not units:
        return "m", 1.0, 1.0, "no dataset 164: SI units assumed"
    found = {(int(s["units_code"]), float(s["length"]), float(s["force"])) for s in units}
    if len(found) > 1:
        raise CaseError(f"--test {path!r}: datasets 164 disagree on units: {sorted(found)}")
    code, length, force = found.pop()
    length = uff_length_factor(code, length, path)
    if not (math.isfinite(force) and force > 0):
        raise CaseError(f"--test {path!r}: dataset 164 force factor {force!r}: expected a positive number")
    return UFF_CODES[code][1] or f"user ({length:g} per m)", length, force, ""


def _geometry(path: str, sets: list, length: float) -> tuple:
    """Node ids and coordinates [m] of the datasets 15 and 2411 (a node given twice must sit in one place)."""
    ids, xyz = {}, {}
    for s in sets:
        if s.get("type") in (15, 2411):
            for n, p in zip(s["node_nums"], zip(s["x"], s["y"], s["z"])):
                n = int(round(float(n)))
                if xyz.setdefault(n, p) != p:
                    raise CaseError(f"--test {path!r}: node {n} is defined twice with different coordinates")
                ids.setdefault(n, len(ids))
    if not ids:
        raise CaseError(f"--test {path!r}: no node geometry (dataset 15 or 2411): the test points are unknown")
    return np.array(list(ids), int), np.array([xyz[n] for n in ids], float) / length


def read_frf_test(path, direction=None):
    """A hammer test's FRFs with their geometry, SI units: the input of :func:`measured.frf_ident.identify`.

    Parameters
    ----------
    path : str or Path
        UFF file with datasets 58 (one fixed DOF: the reference, or the response of a roving hammer), 15 or 2411
        (nodes), optionally 151 and 164.
    direction : array_like of 3 floats, optional
        Measurement direction of scalar DOFs (direction code 0; the geometry TOML's ``direction``), default +Z.

    Returns
    -------
    MeasuredFRF
        Checked (:meth:`measured.frf_data.MeasuredFRF.check`).

    Raises
    ------
    CaseError
        Besides :func:`read_frf_uff`'s: a dataset other than 15, 2411, 58, 151, 164, 1858 (datasets 55 too:
        a file holds modes or FRFs), no geometry, a node the geometry lacks, more than one fixed DOF.
    """
    path = str(path)
    sets = _read_all(path)
    other = sorted({int(s.get("type", 0)) for s in sets} - set(FRF_DATASETS))
    if other:
        raise CaseError(f"--test {path!r}: dataset {other[0]} in an FRF file; expected only "
                        f"{', '.join(f'{k} ({v})' for k, v in FRF_DATASETS.items())}"
                        + (" (modes, 55, and FRFs, 58, in one file: give one of them)" if 55 in other else ""))
    frfs, kind, f = _frf_sets(path, sets)
    unit, length, force, note = _units(path, sets)
    node_ids, coords = _geometry(path, sets, length)
    rsp, ref = [_dof(s, "rsp") for s in frfs], [_dof(s, "ref") for s in frfs]
    roving, fixed = one_fixed_dof(path, rsp, ref)
    points = rsp if roving == "response" else ref
    if len(set(points)) < len(points):
        dup = next(p for p in points if points.count(p) > 1)
        raise CaseError(f"--test {path!r}: two datasets 58 for the DOF {dup[0]}:{dup[1]}")
    row = {int(n): i for i, n in enumerate(node_ids)}
    missing = sorted({n for n, _ in points + [fixed] if n not in row})
    if missing:
        raise CaseError(f"--test {path!r}: datasets 58 name nodes {id_list(missing)} that the geometry (datasets "
                        "15/2411) lacks")
    notes = [note] if note else []
    keep = sorted(range(len(points)), key=lambda k: points[k])      # points in node, direction order
    rot = [k for k in keep if uff_direction(points[k][1]) is None]
    if rot:
        notes.append(f"{len(rot)} rotational DOFs (direction codes 4-6) left out")
    keep = [k for k in keep if k not in rot]
    H = np.array([np.asarray(frfs[k]["data"], complex) for k in keep]).reshape(len(keep), f.size) * force / length
    header = next((s for s in sets if s.get("type") == 151), {})
    info = {"format": "uff 58", "units": unit, "notes": notes,
            "header": {k: str(header[k]).strip() for k in ("model_name", "description", "program") if k in header}}
    return MeasuredFRF(path, f, H, node_ids, coords, np.array([row[points[k][0]] for k in keep], int),
                       np.array([uff_direction(points[k][1], direction) for k in keep]).reshape(-1, 3),
                       np.array([points[k][1] for k in keep], int), row[fixed[0]], uff_direction(fixed[1], direction),
                       fixed[1], roving, kind, info).check()


__all__ = ["HUB_DOFS", "read_frf_test", "read_frf_uff", "station_frf", "uff_set_types", "write_frf_uff"]
