"""Measured and model FRFs at the test's points: the overlay, FRAC per point, CSAC and CSF per line.

A test DOF (a point on a part and a unit direction ``d``, model frame) reads what
:meth:`measured.grid.MeasuredGrid.predict` says it reads, a linear combination of the models' FRF stations
(:func:`diskxval.receptance.parse_station`): on the disk ``d_z disk:r,theta + d_x hub:x + d_y hub:y``, on the
plate ``d_z base:x,y``, on the hub ``d_z (hub:z + r sin(theta) hub:tx - r cos(theta) hub:ty) + d_x hub:x +
d_y hub:y``.  A force along ``d`` does its virtual work through the same combination, so the model's FRF of a
(response DOF, force DOF) pair is ``c_out^T H_stations c_in`` (:func:`dof_stations`).  Each model's FRFs come
from :func:`diskxval.compare.frf.frf` on the identification band's lines (thinned to at most ``max_lines``), in
the test's kind (receptance, mobility, accelerance) and SI units, so magnitudes compare as they are.

Metrics are :mod:`diskxval.compare.frf_metrics`' (``a`` = the test, ``b`` = the model): FRAC per point over the
lines, CSAC and CSF per line over the points.

Example
-------
>>> import numpy as np
>>> from diskxval.measured.grid import MeasuredGrid
>>> g = MeasuredGrid("full", np.array(["base", "spindle"]), np.array([0.0, 0.004]), np.array([0.0, np.pi / 2]),
...                  np.array([0.03, 0.0]), np.array([0.02, 0.0]), np.array([[0.0, 0, 1], [0.0, 0, 1]]))
>>> st, C = dof_stations(g, spindle=True)
>>> [s.name for s in st], C.round(6).tolist()
(['base:0.03,0.02,z', 'hub:z', 'hub:tx'], [[1.0, 0.0, 0.0], [0.0, 1.0, 0.004]])
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from diskxval.errors import CaseError
from diskxval.receptance import KINDS, Station

#: model FRFs are computed on at most this many of the band's lines by default (the FE: one factorisation each)
MAX_LINES = 400


def dof_stations(grid, spindle: bool) -> tuple:
    """The model stations a grid's DOFs read and the combination of each DOF.

    Parameters
    ----------
    grid : measured.grid.MeasuredGrid
    spindle : bool
        The system has a spindle (rotor, full): the hub's DOFs exist.

    Returns
    -------
    stations : list of diskxval.receptance.Station
    C : ndarray (ndof, nstations)
        Row ``k``: DOF ``k`` reads ``sum_j C[k, j] station_j``.
    """
    index, rows = {}, []

    def add(row, key, c):
        if abs(c) <= 1e-15 or (key[0] == "hub" and not spindle):   # no hub DOFs without a spindle
            return
        j = index.setdefault(key, len(index))
        row[j] = row.get(j, 0.0) + c

    for k in range(grid.size):
        d, row = grid.direction[k], {}
        if grid.part[k] == "disk":
            add(row, ("disk", (float(grid.r[k]), float(grid.theta[k]))), d[2])
        elif grid.part[k] == "base":
            add(row, ("base", (float(grid.x[k]), float(grid.y[k]))), d[2])
        else:
            r, t = float(grid.r[k]), float(grid.theta[k])
            for dof, c in (("z", 1.0), ("tx", r * np.sin(t)), ("ty", -r * np.cos(t))):
                add(row, ("hub", dof), d[2] * c)
        if grid.part[k] in ("disk", "spindle"):   # the spindle's rigid translation moves disk and hub points in-plane
            add(row, ("hub", "x"), d[0])
            add(row, ("hub", "y"), d[1])
        rows.append(row)
    stations = [Station("hub", (), key[1]) if key[0] == "hub" else Station(key[0], key[1], "z") for key in index]
    C = np.zeros((grid.size, len(stations)))
    for k, row in enumerate(rows):
        for j, c in row.items():
            C[k, j] = c
    return stations, C


def overlay_lines(lines_hz, max_lines: int = MAX_LINES) -> np.ndarray:
    """Indices of at most ``max_lines`` of the lines, evenly spread, the first and last kept.

    Example
    -------
    >>> overlay_lines(np.arange(10.0), 4).tolist()
    [0, 3, 6, 9]
    """
    n = len(lines_hz)
    if max_lines < 2:
        raise CaseError(f"--overlay-lines = {max_lines}: expected >= 2")
    return np.unique(np.round(np.linspace(0, n - 1, min(n, max_lines))).astype(int))


@dataclass(frozen=True)
class Overlay:
    """The test's FRFs and each model's at the test's DOFs.

    Attributes
    ----------
    lines_hz : ndarray (nlines,)
    names : list of str
        The test DOFs (``node:direction``).
    fixed : str
        The fixed DOF's name.
    measured : ndarray of complex (ndof, nlines)
    models : dict
        Model name -> ndarray of complex (ndof, nlines).
    damping : dict
        Model name -> the damping its FRFs were computed with (text).
    kind : str
    """
    lines_hz: np.ndarray = field(repr=False)
    names: list
    fixed: str
    measured: np.ndarray = field(repr=False)
    models: dict = field(repr=False)
    damping: dict
    kind: str = "receptance"

    @property
    def units(self) -> str:
        return KINDS[self.kind][1]

    def metrics(self, name: str) -> dict:
        """FRAC per point, CSAC and CSF per line of one model against the test."""
        from diskxval.compare.frf_metrics import csac, csf, frac
        a, b = self.measured, self.models[name]
        return {"frac": frac(a, b), "csac": csac(a, b), "csf": csf(a, b)}

    def to_dict(self) -> dict:
        """JSON-able: per model the FRAC of every point, the lowest and median CSAC and CSF, and the damping."""
        out = {"kind": self.kind, "units": self.units, "fixed_dof": self.fixed, "lines": int(self.lines_hz.size),
               "band_hz": [float(self.lines_hz[0]), float(self.lines_hz[-1])], "models": {}}
        for name in self.models:
            m = self.metrics(name)
            out["models"][name] = {"damping": self.damping[name], "frac_min": float(np.nanmin(m["frac"])),
                                   "frac": {p: float(v) for p, v in zip(self.names, m["frac"])},
                                   "csac_min": float(np.nanmin(m["csac"])),
                                   "csac_median": float(np.nanmedian(m["csac"])),
                                   "csf_min": float(np.nanmin(m["csf"])), "csf_median": float(np.nanmedian(m["csf"]))}
        return out


def model_frf(case, test, model: str, lines_hz, damping, built=None) -> np.ndarray:
    """One model's FRFs at the test's DOFs against its fixed DOF, shape (ndof, nlines).

    Parameters
    ----------
    case : Case
    test : measured.source.TestSet
        A test of FRFs (``test.frf`` with a mapped fixed DOF).
    model : str
    lines_hz : ndarray
    damping : diskxval.receptance.Damping
    built : object, optional
        The model already built (:func:`diskxval.compare.models.build_model`).
    """
    from diskxval.compare.frf import frf
    system, extra = test.grid.system, test.frf
    spindle = system in ("rotor", "full")
    pts, C = dof_stations(test.grid, spindle)
    fix, c = dof_stations(extra.fixed, spindle)
    if not fix:
        raise CaseError(f"{test.data.source}: the fixed DOF {extra.measured.fixed_name} reads no station of system "
                        f"{system!r}")
    response = extra.measured.roving == "response"
    ins, outs = (fix, pts) if response else (pts, fix)
    H = frf(case, system, model, test.modes.speed_rpm, ins, outs, lines_hz, damping, extra.measured.kind,
            built=built).values                                          # (outputs, inputs, lines)
    if response:
        return np.einsum("oa,abf,b->of", C, H, c[0])
    return np.einsum("a,abf,ib->if", c[0], H, C)


def run_overlay(case, test, damping: dict, built: dict | None = None, max_lines: int = MAX_LINES) -> Overlay:
    """The overlay of the test's FRFs with each model's (:func:`model_frf`).

    Parameters
    ----------
    case : Case
    test : measured.source.TestSet
        A test of FRFs whose fixed DOF lands on the system (``test.frf.fixed`` not None).
    damping : dict
        Model name -> :class:`diskxval.receptance.Damping` its FRFs are computed with.
    built : dict, optional
        Model name -> the built model.
    max_lines : int

    Returns
    -------
    Overlay
    """
    extra = test.frf
    if extra is None or extra.fixed is None:
        raise CaseError(f"{test.data.source}: no overlay: the fixed DOF is a rotation or on no part of the system")
    ident = extra.identification
    keep = overlay_lines(ident.lines_hz, max_lines)
    lines = ident.lines_hz[keep]
    measured = ident.measured[extra.rows][:, keep]
    models = {m: model_frf(case, test, m, lines, d, (built or {}).get(m)) for m, d in damping.items()}
    names = [extra.measured.point_names[k] for k in extra.rows]
    return Overlay(lines, names, extra.measured.fixed_name, measured, models,
                   {m: d.text for m, d in damping.items()}, extra.measured.kind)
