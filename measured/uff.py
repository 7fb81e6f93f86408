"""Universal File Format (UFF) test files through ``pyuff``: read and write.

Read: datasets 15 and 2411 (nodes), 55 (mode shapes: analysis type 2 normal modes with frequency and
viscous damping, 3 or 7 complex modes with the eigenvalue ``lambda`` [rad/s]; data characteristic 2 or 3,
global translation vectors in the test frame, or 1, a scalar per node: the displacement along the
measurement direction, +z without one), 151 (header) and 164 (units, converted to SI).  Any other
dataset, a file without nodes or modes, node ids of 55 that the geometry lacks, NaN values or unknown
units raise :class:`diskxval.errors.CaseError` naming the file and the dataset.

Measured DOFs.  Without a direction, every node gets one DOF per test-frame axis whose component is
non-zero in some mode (a z-only test gives one +z DOF per node); with ``direction`` (from the geometry
TOML) one DOF per node, the projection of the 55 vector on that direction.

Precision.  Dataset 15 writes coordinates and dataset 55 writes values and frequencies as ``E13.5``:
six significant digits.  :func:`quantise` gives the coordinates a writer should evaluate its shapes at,
so the file's shapes belong exactly to the file's points.  Dataset 55 has no double-precision form:
its data types are 2 (real) and 5 (complex) only, records 8 and 10 are ``6E13.5``, and pyuff writes
``%13.5e`` and reads fixed 13-column fields -- at most 7 significant digits fit in 13 columns, and
wider fields are misread without an error (docs/measured.md, "Precision and determinism").

Example
-------
>>> import numpy as np, tempfile, os
>>> from diskxval.measured.data import MeasuredData
>>> d = MeasuredData("m", np.array([1, 2]), np.array([[0.0, 0, 0], [0.01, 0, 0]]), np.array([0, 1]),
...                  np.array([[0.0, 0, 1], [0.0, 0, 1]]), np.array([[1.0], [-0.5]]) * 1e-3,
...                  np.array([100.0]), np.array([0.01]))
>>> path = os.path.join(tempfile.mkdtemp(), "demo.uff")
>>> _ = write_uff(path, d, units="mm")
>>> back = read_uff(path)
>>> back.shapes.real.ravel().tolist(), back.coords[1].tolist(), back.info["units"]
([0.001, -0.0005], [0.01, 0.0, 0.0], 'mm')
"""
from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np

from diskxval.errors import CaseError
from diskxval.io import atomic_path

from .data import MeasuredData, id_list
from .units import UFF_CODES, length_factor, uff_length_factor, uff_units_record

SUPPORTED = {15: "nodes", 2411: "nodes", 55: "mode shapes", 151: "header", 164: "units"}
ANALYSIS = {0: "unknown", 1: "static", 2: "normal mode", 3: "complex eigenvalue first order", 4: "transient",
            5: "frequency response", 6: "buckling", 7: "complex eigenvalue second order"}
#: fixed dates in dataset 151: identical inputs give byte-identical files
FIXED_DATE, FIXED_TIME = "01-Jan-70", "00:00:00"


def pyuff_module():
    """The pyuff module, imported on first use (it is slow to import and only UFF files need it)."""
    import pyuff
    return pyuff


#: a dataset delimiter: ``-1`` right-aligned in columns 1-6, nothing but blanks after it (pyuff's own rule)
_DELIMITER = re.compile(rb"^    -1 *\r?$", re.M)


def _block_type(block: bytes) -> str:
    """The dataset number on the line after a block's opening delimiter ("?" if the file ends first)."""
    lines = block.splitlines()
    return (lines[1][:6].decode("ascii", "replace").strip() or "?") if len(lines) > 1 else "?"


def _check_complete(path: str, raw: bytes) -> None:
    """Refuse a file whose last dataset has no closing delimiter: a copy or download cut off.

    pyuff pairs the delimiters and silently drops an unpaired last one, so the first third of a file
    would read as a complete test with a third of its modes.
    """
    marks = [m.start() for m in _DELIMITER.finditer(raw)]
    if len(marks) % 2 == 0:
        return
    found = [_block_type(raw[a:b]) for a, b in zip(marks[0:-1:2], marks[1::2])]
    counts = ", ".join(f"{found.count(t)} x {t}" for t in dict.fromkeys(found)) or "none"
    raise CaseError(f"{path}: cut off: {len(found)} complete datasets ({counts}), then dataset "
                    f"{_block_type(raw[marks[-1]:])} (block {len(found) + 1}) has no closing -1 delimiter line before "
                    "the end of the file; copy or export the file again")


def _read_sets(path: str):
    """(types, datasets) of a UFF file; CaseError for unreadable, cut-off or unsupported datasets."""
    if not Path(path).is_file():
        raise CaseError(f"{path}: no such file")
    try:
        raw = Path(path).read_bytes()
    except OSError as exc:
        raise CaseError(f"{path}: cannot read ({exc.strerror or exc})") from None
    _check_complete(path, raw)
    try:
        uff = pyuff_module().UFF(path)
        types = [int(t) for t in uff.get_set_types()]
    except Exception as exc:  # pyuff raises bare Exceptions
        raise CaseError(f"{path}: not a readable UFF file ({exc})") from None
    if not types:
        raise CaseError(f"{path}: no UFF datasets found (expected blocks delimited by '    -1' lines)")
    for k, t in enumerate(types):
        if t not in SUPPORTED:
            raise CaseError(f"{path}: dataset {t} (block {k + 1}) is not supported; expected "
                            f"{', '.join(f'{n} ({w})' for n, w in SUPPORTED.items())}")
    sets = []
    offsets = getattr(uff, "_block_ind", None)   # pyuff's own block offsets (private, present since pyuff 1.x)
    for k, t in enumerate(types):
        if t == 55 and offsets is not None:   # pyuff misreads 1 value per node (every 6th) or refuses it (complex)
            si, ei = (int(i) for i in offsets[k])   # the same block pyuff counts as block k
            text = raw[si:ei + 1].decode("utf-8", errors="replace")
            if _values_per_node(text) == 1:
                sets.append(_scalar55(text, f"{path}: dataset 55 (block {k + 1})"))
                continue
        try:
            sets.append(uff.read_sets(k))
        except Exception:
            raise CaseError(f"{path}: dataset {t} (block {k + 1}) could not be read: malformed records") from None
    return types, sets


def _values_per_node(block: str):
    """Record 6 field 6 of a dataset 55 block (NDV: 1 scalar, 3, 6), None if unreadable."""
    lines = block.splitlines()
    try:
        return int(lines[7][50:60])
    except (IndexError, ValueError):
        return None


def _scalar55(block: str, where: str) -> dict:
    """A dataset 55 with one value per node (data characteristic 1), as pyuff's dict with ``r1`` only.

    Records 6-8 are fixed columns (6I10, 4I10, E13.5 fields); each node is a node line (I10) and a value
    line: one real value, or real and imaginary parts (data type 5).
    """
    lines = block.splitlines()
    try:
        r6 = [int(lines[7][10 * i:10 * i + 10]) for i in range(6)]
        r7 = [int(lines[8][10 * i:10 * i + 10]) for i in range(4)]
        r8 = [float(v) for v in (lines[9][13 * i:13 * i + 13] for i in range(6)) if v.strip()]
        body = [ln for ln in lines[10:] if ln.strip()]
        if len(body) % 2:
            raise ValueError("a node line without its value line")
        nodes = np.array([int(ln) for ln in body[0::2]], int)
        cplx = r6[4] == 5
        vals = []
        for ln in body[1::2]:
            v = ln.split()
            if len(v) != 1 + cplx:      # adjacent fields (a 3-digit exponent fills all 13 columns)
                v = [ln[13 * i:13 * i + 13] for i in range(1 + cplx)]
            vals.append(complex(float(v[0]), float(v[1])) if cplx else float(v[0]))
    except (IndexError, ValueError) as exc:
        raise CaseError(f"{where}: scalar records could not be read ({exc})") from None
    if r6[4] not in (2, 5):
        raise CaseError(f"{where}: data type {r6[4]} is not supported; expected 2 (real) or 5 (complex)")
    d = {"type": 55, "scalar_block": True, "model_type": r6[0], "analysis_type": r6[1], "data_ch": r6[2],
         "spec_data_type": r6[3], "data_type": r6[4], "n_data_per_node": r6[5], "load_case": r7[2],
         "mode_n": r7[3], "node_nums": nodes, "r1": np.array(vals, complex if cplx else float)}
    need = {2: 1, 3: 2, 7: 2}.get(r6[1], 0)     # another analysis type is refused, with its name, by _mode
    if len(r8) < need:
        raise CaseError(f"{where}: record 8 holds {len(r8)} values; analysis type {r6[1]} needs {need}")
    if r6[1] == 2:
        d.update(freq=r8[0], modal_damp_vis=r8[2] if len(r8) > 2 else 0.0)
    elif need:
        d["eig"] = complex(r8[0], r8[1])
    return d


def _units(path: str, sets) -> tuple:
    """(unit name, file length units per metre, note) from the datasets 164 (SI when there is none)."""
    units = [s for s in sets if s["type"] == 164]
    if not units:
        return "m", 1.0, "no dataset 164: SI units assumed"
    found = {(int(s["units_code"]), float(s["length"])) for s in units}
    if len(found) > 1:
        raise CaseError(f"{path}: datasets 164 disagree on units: {sorted(found)}")
    code, factor = found.pop()
    factor = uff_length_factor(code, factor, path)
    return (UFF_CODES[code][1] or f"user ({factor:g} per m)"), factor, ""


def _nodes(path: str, sets, factor: float):
    ids, xyz = [], []
    for s in sets:
        if s["type"] in (15, 2411):
            ids += [int(round(float(i))) for i in s["node_nums"]]
            xyz += list(zip(s["x"], s["y"], s["z"]))
    if not ids:
        raise CaseError(f"{path}: no node geometry (dataset 15 or 2411): the test points are unknown")
    ids = np.array(ids, int)
    coords = np.array(xyz, float) / factor
    uniq, first = np.unique(ids, return_index=True)
    if len(uniq) < len(ids):
        dup = [i for i in uniq if np.ptp(coords[ids == i], axis=0).max() > 0]
        if dup:
            raise CaseError(f"{path}: nodes {id_list(dup)} are defined twice with different coordinates")
        keep = np.sort(first)
        ids, coords = ids[keep], coords[keep]
    return ids, coords


def _mode(path: str, k: int, s: dict, direction=None):
    """(mode id, frequency [Hz], damping, node ids, (nnodes, 3) vectors) of one dataset 55.

    A scalar (data characteristic 1) is the displacement along the measurement direction (``direction``,
    else +z): its vector is ``value * direction``.
    """
    where = f"{path}: dataset 55 (block {k + 1})"
    at = int(s.get("analysis_type", -1))
    if at not in (2, 3, 7):
        raise CaseError(f"{where}: analysis type {at} ({ANALYSIS.get(at, 'unknown')}) is not supported; "
                        "expected 2 (normal mode) or 3, 7 (complex eigenvalue)")
    ch = int(s.get("data_ch", -1))
    scalar = int(s.get("n_data_per_node", 3)) == 1
    if ch not in (1, 2, 3) or scalar != (ch == 1):
        raise CaseError(f"{where}: data characteristic {ch} with {s.get('n_data_per_node')} values per node is "
                        "not supported; expected 1 (scalar, 1 value), 2 (3-DOF translation, 3 values) or 3 (6-DOF "
                        "translation and rotation, 6 values)")
    mode = int(s.get("mode_n", k + 1))
    if at == 2:
        f, zeta = float(s["freq"]), float(s.get("modal_damp_vis", 0.0))
    else:
        lam = complex(s["eig"])
        if not np.isfinite(lam) or lam.imag <= 0:
            raise CaseError(f"{where}: mode {mode} eigenvalue {lam!r}: expected Im(lambda) > 0 [rad/s]")
        f, zeta = lam.imag / (2 * np.pi), -lam.real / abs(lam) + 0.0
    if scalar:
        if not s.get("scalar_block"):   # pyuff's own reading of a scalar block: every 6th value, wrong
            raise CaseError(f"{where}: a scalar dataset 55 needs pyuff's block offsets (UFF._block_ind), which "
                            "this pyuff version lacks")
        d = np.array([0.0, 0.0, 1.0]) if direction is None else np.asarray(direction, float)
        vec = np.asarray(s["r1"])[:, None] * d[None, :]
    else:
        vec = np.column_stack([np.asarray(s[c]) for c in ("r1", "r2", "r3")])
    return mode, f, zeta, np.asarray(s["node_nums"], int), vec


def read_uff(path, direction=None) -> MeasuredData:
    """Read a UFF modal test.

    Parameters
    ----------
    path : str or Path
    direction : array_like of 3 floats, optional
        Unit measurement direction (test frame) shared by every node; default: the axes the data use.

    Returns
    -------
    MeasuredData
        SI units, checked (:meth:`MeasuredData.check`).

    Raises
    ------
    CaseError
        One line naming the file, the dataset and the problem.
    """
    path = str(path)
    types, sets = _read_sets(path)
    unit, factor, note = _units(path, sets)
    node_ids, coords = _nodes(path, sets, factor)
    modes = [_mode(path, k, s, direction) for k, s in enumerate(sets) if s["type"] == 55]
    if not modes:
        raise CaseError(f"{path}: no mode shapes (dataset 55)")
    row = {int(n): i for i, n in enumerate(node_ids)}
    field = np.zeros((len(node_ids), 3, len(modes)), complex)  # records left out are 0.0 (UFF note 9)
    for j, (mode, _, _, nodes, vec) in enumerate(modes):
        missing = [n for n in nodes if int(n) not in row]
        if missing:
            raise CaseError(f"{path}: dataset 55 of mode {mode}: nodes {id_list(missing)} are not in the geometry "
                            "(datasets 15/2411)")
        bad = ~np.all(np.isfinite(vec), axis=1)
        if bad.any():
            raise CaseError(f"{path}: dataset 55 of mode {mode}: NaN or infinite shape at nodes {id_list(nodes[bad])}")
        field[[row[int(n)] for n in nodes], :, j] = vec / factor
    if direction is not None:
        d = np.asarray(direction, float)
        live = np.flatnonzero(np.any(np.abs(field) > 0, axis=(1, 2)))
        dof_node, dof_dir = live, np.tile(d, (len(live), 1))
        shapes = np.einsum("nam,a->nm", field[live], d)
    else:
        used = np.any(np.abs(field) > 0, axis=2)        # (nnodes, 3): axes with data
        dof_node, axis = np.nonzero(used)
        dof_dir = np.eye(3)[axis]
        shapes = field[dof_node, axis, :]
    ids = np.array([m[0] for m in modes])
    if len(set(ids.tolist())) < len(ids):
        raise CaseError(f"{path}: dataset 55 mode numbers repeat: {sorted(ids.tolist())}")
    head = next((s for s in sets if s["type"] == 151), {})
    info = {"format": "uff", "units": unit, "length_factor": factor, "notes": [note] if note else [],
            "header": {k: str(head[k]).strip() for k in ("model_name", "description", "program") if k in head},
            "complex": bool(any(s["type"] == 55 and int(s["analysis_type"]) in (3, 7) for s in sets))}
    data = MeasuredData(path, node_ids, coords, dof_node, dof_dir, shapes,
                        np.array([m[1] for m in modes]), np.array([m[2] for m in modes]), ids, info)
    return data.check()


def quantise(values, units: str = "m") -> np.ndarray:
    """SI values as they come back from an ``E13.5`` field written in ``units`` (six significant digits)."""
    f = length_factor(units)
    v = np.asarray(values, float)
    return np.vectorize(lambda x: float(f"{x * f:.5e}") / f, otypes=[float])(v) if v.size else v


def write_uff(path, data: MeasuredData, units: str = "m", header: dict | None = None) -> Path:
    """Write datasets 151, 164, 15 and one 55 per mode (atomically, byte-reproducibly).

    Parameters
    ----------
    path : str or Path
    data : MeasuredData
        Shapes in SI; each node's 55 vector is the sum of its DOFs' ``value * direction``.
    units : str
        Length unit of the file (``m``, ``mm``, ``cm``, ``in``, ``ft``).
    header : dict, optional
        ``model_name``, ``description`` of dataset 151.

    Returns
    -------
    Path
    """
    f = length_factor(units)
    header = header or {}
    nn = len(data.node_ids)
    field = np.zeros((nn, 3, data.nmodes), complex)
    np.add.at(field, data.dof_node, data.dof_dir[:, :, None] * data.shapes[:, None, :])
    # real (normal-mode) datasets unless some imaginary part is above round-off of the largest value
    cplx = bool(np.abs(data.shapes.imag).max(initial=0.0) > 1e-9 * np.abs(data.shapes).max(initial=0.0))
    sets = [{"type": 151, "model_name": str(header.get("model_name", "diskxval"))[:80],
             "description": str(header.get("description", ""))[:80] or "NONE", "db_app": "diskxval",
             "program": "diskxval export", "date_db_created": FIXED_DATE, "time_db_created": FIXED_TIME,
             "date_db_saved": FIXED_DATE, "time_db_saved": FIXED_TIME, "date_file_written": FIXED_DATE,
             "time_file_written": FIXED_TIME},
            uff_units_record(units),
            {"type": 15, "node_nums": [int(i) for i in data.node_ids], "x": (data.coords[:, 0] * f).tolist(),
             "y": (data.coords[:, 1] * f).tolist(), "z": (data.coords[:, 2] * f).tolist()}]
    for j in range(data.nmodes):
        vec = field[:, :, j] * f
        vec = vec if cplx else vec.real
        s = {"type": 55, "id1": str(header.get("model_name", "diskxval"))[:80], "id2": "mode shape",
             "id4": "NONE", "id5": f"mode {int(data.mode_ids[j])}", "model_type": 1, "data_ch": 2,
             "spec_data_type": 8, "load_case": 1, "mode_n": int(data.mode_ids[j]),
             "node_nums": np.asarray(data.node_ids, int), "r1": vec[:, 0], "r2": vec[:, 1], "r3": vec[:, 2]}
        if cplx:
            w = 2 * np.pi * data.frequency_hz[j]
            z = data.damping[j]
            mag = w / np.sqrt(1 - z * z)           # |lambda| from the damped frequency and the ratio
            s.update(analysis_type=3, eig=complex(-z * mag + 0.0, w))   # + 0.0: no '-0.00000e+00'
        else:
            s.update(analysis_type=2, freq=float(data.frequency_hz[j]), modal_m=0.0,
                     modal_damp_vis=float(data.damping[j]), modal_damp_his=0.0)
        sets.append(s)
    with atomic_path(path) as tmp:
        os.unlink(tmp)  # pyuff appends to an existing file; let it create its own
        pyuff_module().UFF(str(tmp)).write_sets(sets, mode="overwrite")
    return Path(path)
