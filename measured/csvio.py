"""Plain CSV modal tests: one row per measured DOF and mode.

Columns (header row, any order, extra columns ignored)::

    point,x,y,z,direction,mode,frequency,damping,real,imag

``x, y, z`` node coordinates and ``real, imag`` the response along ``direction`` (``+z``, ``-z``, ``x``,
... or a vector ``"dx dy dz"``), both in the file's length unit; ``frequency`` the damped natural
frequency [Hz], ``damping`` the viscous ratio.  The length unit is SI metres unless a comment line
``# length_unit = mm`` (or the geometry TOML's ``length_unit``) says otherwise.  A DOF missing from a
mode is a zero response, like a left-out UFF record.

Example
-------
>>> import tempfile, os
>>> p = os.path.join(tempfile.mkdtemp(), "t.csv")
>>> _ = open(p, "w").write("# length_unit = mm\\npoint,x,y,z,direction,mode,frequency,damping,real,imag\\n"
...                        "1,10,0,5,+z,1,400,0.01,1.0,0\\n2,20,0,5,-z,1,400,0.01,0.5,0\\n")
>>> d = read_csv(p)
>>> d.coords[:, 0].tolist(), d.shapes[:, 0].real.tolist(), d.dof_dir[1].tolist()
([0.01, 0.02], [0.001, 0.0005], [-0.0, -0.0, -1.0])
"""
from __future__ import annotations

import csv
import io
import math
import re
from pathlib import Path

import numpy as np

from diskxval.errors import CaseError
from diskxval.io import atomic_write_text

from .data import MeasuredData, parse_direction
from .units import length_factor

COLUMNS = ("point", "x", "y", "z", "direction", "mode", "frequency", "damping", "real", "imag")
_UNIT_LINE = re.compile(r"#\s*length_unit\s*[=:]\s*(\S+)")


def read_csv(path, length_unit: str | None = None) -> MeasuredData:
    """Read a CSV modal test.

    Parameters
    ----------
    path : str or Path
    length_unit : str, optional
        Unit of coordinates and responses when the file has no ``# length_unit`` line (default m).

    Returns
    -------
    MeasuredData

    Raises
    ------
    CaseError
        Missing columns, unparsable numbers, inconsistent rows (file, line and column named).
    """
    path = str(path)
    if not Path(path).is_file():
        raise CaseError(f"{path}: no such file")
    text = Path(path).read_text(errors="replace")
    lines = text.splitlines()
    declared = [m.group(1) for ln in lines if (m := _UNIT_LINE.match(ln.strip()))]
    if declared and length_unit and declared[0].lower() != length_unit.lower():
        raise CaseError(f"{path}: '# length_unit = {declared[0]}' disagrees with the geometry's "
                        f"length_unit = {length_unit!r}")
    unit = (declared[0] if declared else length_unit) or "m"
    factor = length_factor(unit, f"{path}: length_unit")
    # comment lines become empty lines, not gaps: the reader's line_num is then the file's own line number
    body = ["" if ln.lstrip().startswith("#") else ln for ln in lines]
    reader = csv.reader(io.StringIO("\n".join(body)))
    rows = ((reader.line_num, row) for row in reader if row)  # line_num: the record's last line, read just now
    lineno, header = next(rows, (0, []))
    head = [h.strip().lower() for h in header]
    missing = [c for c in COLUMNS if c not in head]
    if missing:
        raise CaseError(f"{path}: missing columns {', '.join(missing)}; expected {','.join(COLUMNS)}")
    nodes: dict = {}
    dofs: dict = {}
    modes: dict = {}
    values: dict = {}
    for lineno, cells in rows:
        where = f"{path}: line {lineno}"
        row = dict(zip(head, cells))  # a short row lacks its last columns: "" below, "is not a number"

        def num(col, kind=float):
            raw = (row.get(col) or "").strip()
            try:
                v = float(raw)
            except ValueError:
                raise CaseError(f"{where}: column {col} = {raw!r} is not a number") from None
            if kind is int:  # an id: "3.0" is 3, "3.7" is no id (truncating it would merge two points)
                if not (v.is_integer() and abs(v) < 2**63):  # also what numpy's int64 ids hold
                    raise CaseError(f"{where}: column {col} = {raw!r}: expected an integer id")
                return int(v)
            if col in ("real", "imag") and not math.isfinite(v):
                raise CaseError(f"{where}: column {col} = {raw!r}: NaN or infinite shape value")
            if not math.isfinite(v):
                raise CaseError(f"{where}: column {col} = {raw!r}: expected a finite number")
            return v
        pid, mode = num("point", int), num("mode", int)
        xyz = (num("x") / factor, num("y") / factor, num("z") / factor)
        if nodes.setdefault(pid, xyz) != xyz:
            raise CaseError(f"{where}: point {pid} has coordinates {xyz} here and {nodes[pid]} on an earlier row")
        d = parse_direction(row.get("direction") or "", f"{where}: column direction")
        key = (pid, tuple(np.round(d, 12)))
        dof = dofs.setdefault(key, (len(dofs), d))[0]
        fz = (num("frequency"), num("damping"))
        if modes.setdefault(mode, fz) != fz:
            raise CaseError(f"{where}: mode {mode} has frequency, damping {fz} here and {modes[mode]} on an "
                            "earlier row")
        if (dof, mode) in values:
            raise CaseError(f"{where}: point {pid} direction {row.get('direction')!r} mode {mode} given twice")
        values[(dof, mode)] = complex(num("real"), num("imag")) / factor
    if not modes:
        raise CaseError(f"{path}: no data rows")
    node_ids = np.array(list(nodes), int)
    row_of = {p: i for i, p in enumerate(node_ids)}
    mode_ids = np.array(list(modes), int)
    col_of = {m: j for j, m in enumerate(mode_ids)}
    shapes = np.zeros((len(dofs), len(mode_ids)), complex)
    for (dof, mode), v in values.items():
        shapes[dof, col_of[mode]] = v
    order = sorted(dofs.items(), key=lambda kv: kv[1][0])
    data = MeasuredData(path, node_ids, np.array(list(nodes.values()), float),
                        np.array([row_of[k[0]] for k, _ in order], int), np.array([v[1] for _, v in order]),
                        shapes, np.array([modes[m][0] for m in mode_ids]), np.array([modes[m][1] for m in mode_ids]),
                        mode_ids, {"format": "csv", "units": unit, "length_factor": factor, "notes": [],
                                   "complex": bool(np.any(shapes.imag != 0))})
    return data.check()


def _direction_text(d) -> str:
    for i, axis in enumerate("xyz"):
        e = np.zeros(3)
        e[i] = 1.0
        if np.array_equal(d, e):
            return f"+{axis}"
        if np.array_equal(d, -e):
            return f"-{axis}"
    return " ".join(repr(float(c)) for c in d)


def write_csv(path, data: MeasuredData, units: str = "m", comment: str = "") -> Path:
    """Write ``data`` as CSV (full double precision, ``repr`` of each float), atomically.

    Parameters
    ----------
    path : str or Path
    data : MeasuredData
    units : str
        Length unit of coordinates and responses.
    comment : str
        First comment line (what made the file).

    Returns
    -------
    Path
    """
    f = length_factor(units)
    buf = io.StringIO()
    if comment:
        buf.write(f"# {comment}\n")
    buf.write(f"# length_unit = {units}\n")
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(COLUMNS)
    for j in range(data.nmodes):
        for k in range(data.ndof):
            n = data.dof_node[k]
            x, y, z = (repr(float(c * f)) for c in data.coords[n])
            v = data.shapes[k, j] * f
            w.writerow([int(data.node_ids[n]), x, y, z, _direction_text(data.dof_dir[k]), int(data.mode_ids[j]),
                        repr(float(data.frequency_hz[j])), repr(float(data.damping[j])), repr(float(v.real)),
                        repr(float(v.imag))])
    return atomic_write_text(path, buf.getvalue())
