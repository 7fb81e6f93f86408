"""Hammer tests as plain CSV: a frequency column, then the real and imaginary part of each point's FRF.

Layout (comment lines first, then one header row and one row per frequency line)::

    # length_unit = mm                   optional, default m: coordinates and the response's length
    # kind = receptance                  optional: receptance (default), mobility or accelerance
    # point 1 = 10.0, 0.0, 5.0, +z       a point: x, y, z in the length unit and its DOF's direction
    # point 2 = 20.0, 0.0, 5.0, +z
    # fixed = 1                          the DOF that stays: a point id (declared by a point line)
    # roving = response                  optional: response (default: the columns are the sensors, the force is
    #                                    fixed) or reference (a roving hammer: the columns are where it hit)
    frequency,1 re,1 im,2 re,2 im
    100.0,1.2e-6,-3.4e-7,...

``frequency`` in Hz, equally spaced; the values are the FRF ``kind`` in the file's length unit per newton
(``mm/N`` above), ``/ s`` and ``/ s^2`` for mobility and accelerance; directions as in the modal CSV
(``+z``, ``-x``, ``"0 0 1"``).  Every error names the file, the line and what is expected.

Example
-------
>>> import numpy as np, os, tempfile
>>> p = os.path.join(tempfile.mkdtemp(), "t.csv")
>>> text = "# point 1 = 0.01, 0.02, 0, +z\\n# fixed = 1\\nfrequency,1 re,1 im\\n"
>>> text += "".join(f"{k:.1f},{k * 1e-6:g},0\\n" for k in range(20))
>>> _ = open(p, "w").write(text)
>>> is_frf_csv(p), read_frf_csv(p).H.shape, read_frf_csv(p).coords[0].tolist()
(True, (1, 20), [0.01, 0.02, 0.0])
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

from .data import parse_direction
from .frf_data import KINDS, MeasuredFRF
from .units import length_factor

_KEY = re.compile(r"#\s*(length_unit|kind|fixed|roving|point\s+(-?\d+))\s*=\s*(.*?)\s*$")
FREQUENCY_HEADS = ("frequency", "frequency_hz")


def _rows(path: str) -> tuple:
    """(settings, points, data lines with their line numbers) of a file."""
    settings, points, data = {}, {}, []
    for n, line in enumerate(Path(path).read_text(errors="replace").splitlines(), start=1):
        s = line.strip()
        if not s:
            continue
        if s.startswith("#"):
            m = _KEY.match(s)
            if m and m.group(2) is not None:
                points[int(m.group(2))] = (n, m.group(3))
            elif m:
                settings[m.group(1)] = (n, m.group(3))
            continue
        data.append((n, s))
    return settings, points, data


def is_frf_csv(path) -> bool:
    """Whether a CSV file is an FRF test (its header row opens with ``frequency``), not a modal one."""
    try:
        _, _, data = _rows(str(path))
    except OSError:
        return False
    return bool(data) and next(csv.reader([data[0][1]]))[0].strip().lower() in FREQUENCY_HEADS


def _point(path, n, text, factor):
    cells = [c.strip() for c in text.split(",")]
    where = f"{path}: line {n}"
    try:
        xyz = [float(c) / factor for c in cells[:3]]
    except ValueError:
        xyz = []
    if len(cells) != 4 or len(xyz) != 3 or not all(math.isfinite(v) for v in xyz):
        raise CaseError(f"{where}: point = {text!r}: expected x, y, z (finite numbers), direction")
    return xyz, parse_direction(cells[3], f"{where}: direction")


def _columns(path: str, n: int, header: str, points: dict) -> list:
    """Point ids of the header's ``<id> re, <id> im`` column pairs."""
    cells = [c.strip().lower() for c in next(csv.reader([header]))]
    ids = []
    for k in range(1, len(cells), 2):
        m = re.fullmatch(r"(-?\d+) re", cells[k])
        if not m or k + 1 >= len(cells) or cells[k + 1] != f"{m.group(1)} im":
            raise CaseError(f"{path}: line {n}: column {k + 1} = {cells[k]!r}: expected '<point id> re' followed by "
                            "'<point id> im'")
        if int(m.group(1)) not in points:
            raise CaseError(f"{path}: line {n}: column {cells[k]!r}: point {m.group(1)} has no '# point' line")
        ids.append(int(m.group(1)))
    if not ids:
        raise CaseError(f"{path}: line {n}: no FRF columns; expected frequency,<id> re,<id> im,...")
    return ids


def _values(path: str, data: list, width: int) -> np.ndarray:
    out = np.zeros((len(data) - 1, width))
    for i, (n, line) in enumerate(data[1:]):
        cells = next(csv.reader([line]))
        try:
            row = [float(c) for c in cells]
        except ValueError:
            row = []
        if len(row) != width or not all(math.isfinite(v) for v in row):
            raise CaseError(f"{path}: line {n}: expected {width} finite numbers (frequency, then re, im per point), "
                            f"got {line[:60]!r}")
        out[i] = row
    return out


def read_frf_csv(path, length_unit: str | None = None) -> MeasuredFRF:
    """Read an FRF test in the CSV layout of the module docstring.

    Parameters
    ----------
    path : str or Path
    length_unit : str, optional
        Used when the file has no ``# length_unit`` line (the geometry TOML's); default m.

    Returns
    -------
    MeasuredFRF
        Checked, SI units.
    """
    path = str(path)
    if not Path(path).is_file():
        raise CaseError(f"{path}: no such file")
    settings, points, data = _rows(path)
    unit = settings.get("length_unit", (0, length_unit or "m"))[1]
    factor = length_factor(unit, f"{path}: length_unit")
    kind = settings.get("kind", (0, "receptance"))[1].lower()
    if kind not in KINDS:
        raise CaseError(f"{path}: kind = {kind!r}: expected one of {', '.join(KINDS)}")
    roving = settings.get("roving", (0, "response"))[1].lower()
    if roving not in ("response", "reference"):
        raise CaseError(f"{path}: roving = {roving!r}: expected response or reference")
    fixed_text = settings.get("fixed", (0, ""))[1]
    if not re.fullmatch(r"-?\d+", fixed_text) or int(fixed_text) not in points:
        raise CaseError(f"{path}: fixed = {fixed_text!r}: expected the id of a '# point' line (the fixed DOF)")
    if not data or next(csv.reader([data[0][1]]))[0].strip().lower() not in FREQUENCY_HEADS:
        raise CaseError(f"{path}: no header row 'frequency,<id> re,<id> im,...'")
    ids = _columns(path, data[0][0], data[0][1], points)
    if len(set(ids)) < len(ids):
        raise CaseError(f"{path}: line {data[0][0]}: a point's columns appear twice")
    values = _values(path, data, 1 + 2 * len(ids))
    node_ids = np.array(sorted(points), int)
    geo = {i: _point(path, *points[i], factor) for i in node_ids}
    row = {int(i): k for k, i in enumerate(node_ids)}
    H = (values[:, 1::2] + 1j * values[:, 2::2]).T / factor
    fixed = int(fixed_text)
    return MeasuredFRF(path, values[:, 0], H, node_ids, np.array([geo[i][0] for i in node_ids]),
                       np.array([row[i] for i in ids], int), np.array([geo[i][1] for i in ids]).reshape(-1, 3),
                       np.zeros(len(ids), int), row[fixed], geo[fixed][1], 0, roving, kind,
                       {"format": "csv", "units": unit, "notes": [], "header": {}}).check()


def _direction_text(d) -> str:
    """``+z``, ``-x``, ... for an axis, else ``"dx dy dz"``."""
    for i, axis in enumerate("xyz"):
        for sign in (1, -1):
            if np.array_equal(d, sign * np.eye(3)[i]):
                return f"{'+' if sign > 0 else '-'}{axis}"
    return " ".join(repr(float(c)) for c in d)


def write_frf_csv(path, frf: MeasuredFRF, units: str = "m", comment: str = "") -> Path:
    """Write ``frf`` in the CSV layout (``repr`` of every float: the same numbers give the same bytes), atomically.

    Parameters
    ----------
    path : str or Path
    frf : MeasuredFRF
    units : str
        Length unit of the coordinates and responses.
    comment : str
        First comment line.

    Returns
    -------
    Path
    """
    f = length_factor(units)
    if len(set(frf.point_node.tolist())) < frf.npoints:
        raise CaseError(f"{path}: a CSV FRF test holds one DOF per point, and a node here has several; write UFF")
    lines = [f"# {comment}"] if comment else []
    lines += [f"# length_unit = {units}", f"# kind = {frf.kind}"]
    for k, n in enumerate(frf.node_ids):
        used = np.flatnonzero(frf.point_node == k)
        d = frf.point_dir[used[0]] if len(used) else (frf.fixed_dir if frf.fixed_dir is not None else [0.0, 0, 1])
        x, y, z = (repr(float(c * f)) for c in frf.coords[k])
        lines.append(f"# point {int(n)} = {x}, {y}, {z}, {_direction_text(np.asarray(d, float))}")
    lines += [f"# fixed = {int(frf.node_ids[frf.fixed_node])}", f"# roving = {frf.roving}"]
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    ids = [int(frf.node_ids[n]) for n in frf.point_node]
    w.writerow(["frequency"] + [f"{i} {p}" for i in ids for p in ("re", "im")])
    for j, fr in enumerate(frf.freq_hz):
        w.writerow([repr(float(fr))] + [repr(float(v)) for h in frf.H[:, j] * f for v in (h.real, h.imag)])
    return atomic_write_text(path, "\n".join(lines) + "\n" + buf.getvalue())
