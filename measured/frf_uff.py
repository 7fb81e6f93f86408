"""FRFs in Universal File Format dataset 58 (issue 24, part 4): model FRFs written for a test lab's software, and
measured FRFs read (the ASCII form and the binary 58b), both through pyuff.

Each (output, input) pair is one dataset 58: function type 4 (frequency response function), complex double
ordinates, abscissa in Hz (spec type 18), ordinate displacement / velocity / acceleration (8 / 11 / 12) over force
(13), SI units (dataset 164); the stations are nodes of a dataset 15 in the plate's frame (a disk point at
``(xi + r cos theta, zeta + r sin theta, 0)``, the hub at ``(xi, zeta, 0)``), and the direction is the UFF's
(3 = +Z for ``w``; the hub's ``x, y, z, tx, ty`` are 1, 2, 3, 4, 5).  Header dates are fixed, so the same FRFs
give the same bytes.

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

from .uff import FIXED_DATE, FIXED_TIME, pyuff_module
from .units import uff_units_record

ORDINATE = {"receptance": 8, "mobility": 11, "accelerance": 12}   #: UFF spec data types of the response
HUB_DIRECTION = {"x": 1, "y": 2, "z": 3, "tx": 4, "ty": 5}


def _node_table(names, origin) -> tuple:
    """Station name -> (node, direction), and the nodes' coordinates (plate frame)."""
    xi, zeta = origin
    coords, nodes, out = [], {}, {}
    for name in names:
        s = parse_station(name, "station")
        if s.part == "hub":
            key, xyz, direction = ("hub",), (xi, zeta, 0.0), HUB_DIRECTION[s.dof]
        elif s.part == "disk":
            r, t = s.at
            key, xyz, direction = ("disk",) + s.at, (xi + r * math.cos(t), zeta + r * math.sin(t), 0.0), 3
        else:
            key, xyz, direction = ("base",) + s.at, (s.at[0], s.at[1], 0.0), 3
        if key not in nodes:
            nodes[key] = len(nodes) + 1
            coords.append(xyz)
        out[name] = (nodes[key], direction)
    return out, np.array(coords, float)


def write_frf_uff(path, H, origin=(0.0, 0.0), model_name: str = "diskxval") -> Path:
    """Write every (output, input) FRF of ``H`` as a dataset 58 (with 151, 164 and 15), atomically.

    Parameters
    ----------
    path : str or Path
    H : xarray.DataArray
        Complex, dims ``(output, input, frequency)``, station names as coordinates (:func:`diskxval.compare.frf.frf`).
    origin : (float, float)
        The spindle axis in the plate's frame (``joint.xi``, ``joint.zeta``) [m].
    model_name : str

    Returns
    -------
    Path
    """
    outs, ins = H.output.values.tolist(), H.input.values.tolist()
    table, coords = _node_table(outs + ins, origin)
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


def read_frf_uff(path):
    """Measured (or written) FRFs from every dataset 58 of a UFF file, ASCII or binary (58b).

    Returns
    -------
    xarray.DataArray
        Complex, dims ``(output, input, frequency)``; outputs and inputs named ``node:direction`` (UFF numbering,
        e.g. ``"12:3"`` = node 12, +Z), frequency [Hz]; attrs ``units`` and ``source``.

    Raises
    ------
    CaseError
        No such file, no dataset 58, a 58 that is not an FRF (function type 4), or datasets on different
        frequency lines (one line naming the file).
    """
    import xarray as xr
    path = str(path)
    if not os.path.isfile(path):
        raise CaseError(f"--test {path!r}: no such file (a UFF file with datasets 58)")
    try:
        sets = pyuff_module().UFF(path).read_sets()
    except Exception as exc:  # noqa: BLE001 -- pyuff raises bare Exceptions for malformed files
        raise CaseError(f"--test {path!r}: not a readable UFF file ({' '.join(str(exc).split())[:120]})") from None
    sets = [sets] if isinstance(sets, dict) else list(sets)
    frfs = [s for s in sets if s.get("type") == 58]
    if not frfs:
        raise CaseError(f"--test {path!r}: no dataset 58 (function at a nodal DOF) in the file")
    bad = [s for s in frfs if int(s.get("func_type", 0)) != 4]
    if bad:
        raise CaseError(f"--test {path!r}: a dataset 58 of function type {int(bad[0].get('func_type', 0))}; expected 4 "
                        "(frequency response function)")
    f = np.asarray(frfs[0]["x"], float)
    if any(len(s["x"]) != f.size or not np.allclose(s["x"], f, rtol=1e-9, atol=0) for s in frfs):
        raise CaseError(f"--test {path!r}: the datasets 58 are on different frequency lines")
    outs = sorted({f"{int(s['rsp_node'])}:{int(s['rsp_dir'])}" for s in frfs}, key=lambda t: tuple(map(int, t.split(":"))))
    ins = sorted({f"{int(s['ref_node'])}:{int(s['ref_dir'])}" for s in frfs}, key=lambda t: tuple(map(int, t.split(":"))))
    data = np.full((len(outs), len(ins), f.size), np.nan + 0j)
    for s in frfs:
        data[outs.index(f"{int(s['rsp_node'])}:{int(s['rsp_dir'])}"),
             ins.index(f"{int(s['ref_node'])}:{int(s['ref_dir'])}")] = np.asarray(s["data"], complex)
    return xr.DataArray(data, dims=("output", "input", "frequency"),
                        coords={"output": outs, "input": ins, "frequency": f},
                        attrs={"source": os.path.basename(path), "units": "as written in the file (dataset 164)"})


__all__ = ["HUB_DOFS", "read_frf_uff", "write_frf_uff"]
