"""A modal test as the third ``Modes`` source (model ``"test"``) on its own observation grid.

:func:`load_test` reads a UFF or CSV file -- measured modes (UFF dataset 55, the modal CSV), or a hammer test's
FRFs (UFF dataset 58, the FRF CSV of :mod:`measured.frf_csv`), whose modes it first identifies
(:mod:`measured.frf_ident`) --, applies the geometry TOML beside it (rigid transform or a fit
from named points, measurement direction, part heights), maps every point onto the case's parts, drops
and reports points that land on no part, and returns a :class:`TestSet`: the measured modes as
:class:`diskxval.modes.Modes` (frequency-sorted; vectors = the sensors' readings [m], unscaled),
the :class:`measured.grid.MeasuredGrid` of the test DOFs, and what was dropped.

Labels of test modes are estimated from the points alone: nodal diameters ``n`` from a least-squares
circumferential fit on each ring of disk points (harmonics up to what the ring resolves), nodal circles
``s`` from sign changes of the dominant harmonic across rings, plate half-waves from a least-squares
fit of ``sin(m pi x / La) sin(n pi y / Lb)``, the part from the mass-weighted squared readings.

An FRF test's points are its roving DOFs (the responses, or the hammer's points of a roving-hammer test), mapped
like a dataset 55's nodes: the UFF 15 node's coordinates through the geometry TOML, the 58's direction code as the
DOF's direction.  Its :class:`FRFTest` (``TestSet.frf``) keeps the FRFs, the identification and the fixed DOF
mapped the same way, for the overlay with the models (:mod:`measured.frf_overlay`).

Example
-------
>>> from diskxval import load_case
>>> from diskxval.measured import SYNTHETIC
>>> t = load_test(SYNTHETIC, load_case("paper"), "full")
>>> t.modes.model, len(t.modes) > 5, t.grid.size, t.frf is None
('test', True, 36, True)
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from diskxval.case import Case
from diskxval.errors import CaseError
from diskxval.modes import ModeLabel, Modes

from .csvio import read_csv
from .data import MeasuredData, id_list
from .frf_csv import is_frf_csv, read_frf_csv
from .frf_data import MeasuredFRF
from .frf_ident import IdentSettings, Identification, identify
from .frf_uff import read_frf_test, uff_set_types
from .geometry import Geometry, PointMap, find_geometry, load_geometry, map_points, transform
from .grid import MeasuredGrid, TestObserver, mass_weights
from .uff import read_uff

UFF_SUFFIXES = (".uff", ".unv", ".uf")


@dataclass(frozen=True)
class FRFTest:
    """What a test of FRFs keeps beside its identified modes.

    Attributes
    ----------
    measured : MeasuredFRF
        The FRFs as read (SI, test frame).
    identification : Identification
    rows : ndarray of int
        The row of ``measured.H`` of each DOF of the test's grid (points on no part are left out of both).
    fixed : MeasuredGrid or None
        The fixed DOF (the force, or the roving hammer's sensor) as a one-DOF grid in the model frame; None when
        it is a rotation or lands on no part of the system (no model FRF can then be computed for it).
    """
    __test__ = False

    measured: MeasuredFRF = field(repr=False)
    identification: Identification = field(repr=False)
    rows: np.ndarray = field(repr=False)
    fixed: MeasuredGrid | None = field(repr=False)


@dataclass(frozen=True)
class TestSet:
    """A test mapped onto a case.

    Attributes
    ----------
    data : MeasuredData
        As read (test frame).
    modes : Modes
        Model ``"test"``, sorted by frequency; ``info["mode_ids"]`` are the file's mode numbers.
    grid : MeasuredGrid
        The kept DOFs, model frame.
    points : PointMap
        Every node of the file in the model frame with its part.
    unmapped, off_system : list of int
        Measured nodes on no part / on a part the system lacks (dropped).
    fit_rms : float
        RMS residual [m] of the named-point fit (0 without a fit).
    geometry : Geometry
    frf : FRFTest or None
        A test of FRFs: the FRFs and their identification (None for measured modes).
    """
    __test__ = False

    data: MeasuredData = field(repr=False)
    modes: Modes = field(repr=False)
    grid: MeasuredGrid = field(repr=False)
    points: PointMap = field(repr=False)
    unmapped: list
    off_system: list
    fit_rms: float
    geometry: Geometry = field(repr=False)
    frf: FRFTest | None = field(default=None, repr=False)

    def summary(self) -> dict:
        """File, format, units, counts, dropped points and the mode list (JSON-able)."""
        d = self.data
        return {"file": d.source, "format": d.info.get("format"), "units": d.info.get("units"),
                "notes": list(d.info.get("notes", [])), "nodes": int(len(d.node_ids)), "dofs": int(self.grid.size),
                "dofs_by_part": {k: int(len(v)) for k, v in self.grid.slices.items()},
                "unmapped_points": [int(i) for i in self.unmapped],
                "off_system_points": [int(i) for i in self.off_system], "fit_rms_m": self.fit_rms,
                "speed_rpm": self.modes.speed_rpm,
                "modes": [{"index": i, "mode_id": int(self.modes.info["mode_ids"][i]),
                           "frequency_hz": float(self.modes.frequency_hz[i]),
                           "damping_ratio": float(self.modes.damping_ratio[i]), "label": self.modes.labels[i].text}
                          for i in range(len(self.modes))],
                **({"identification": self.frf.identification.to_dict()} if self.frf is not None else {})}


def read_test(path, geometry: Geometry | None = None) -> MeasuredData:
    """Read a UFF (``.uff``, ``.unv``, ``.uf``) or CSV test file with the geometry's unit/direction."""
    geometry = geometry or Geometry()
    suffix = Path(path).suffix.lower()
    if suffix in UFF_SUFFIXES:
        return read_uff(path, direction=geometry.direction)
    if suffix == ".csv":
        return read_csv(path, length_unit=geometry.length_unit)
    raise CaseError(f"{path}: unknown test file type {suffix!r}; expected {', '.join(UFF_SUFFIXES)} or .csv")


def read_frf(path, geometry: Geometry | None = None) -> MeasuredFRF | None:
    """The FRFs of a hammer-test file, or None when the file holds modes (a dataset 55, a modal CSV) or is missing.

    Raises
    ------
    CaseError
        A UFF file with neither modes (55) nor FRFs (58), or a bad FRF file (:func:`measured.frf_uff.read_frf_test`,
        :func:`measured.frf_csv.read_frf_csv`).
    """
    geometry = geometry or Geometry()
    p = Path(path)
    if not p.is_file():
        return None
    if p.suffix.lower() in UFF_SUFFIXES:
        types = set(uff_set_types(p))
        if not types:
            raise CaseError(f"{path}: no UFF datasets found (expected blocks delimited by '    -1' lines)")
        if 55 in types:         # modes: read as before (a 58 beside them is refused there, naming it)
            return None
        if 58 not in types:
            raise CaseError(f"{path}: no mode shapes (dataset 55) and no FRFs (dataset 58): nothing to correlate")
        return read_frf_test(p, geometry.direction)
    if p.suffix.lower() == ".csv" and is_frf_csv(p):
        return read_frf_csv(p, geometry.length_unit)
    return None


def load_test(path, case: Case, system: str, geometry=None, weighting: str = "unit",
              identification: IdentSettings | None = None) -> TestSet:
    """Read a test, map it onto ``case``'s ``system`` and build its ``Modes``.

    Parameters
    ----------
    path : str or Path
        UFF or CSV file.
    case : Case
        The case the test is compared with (geometry of the parts).
    system : str
        ``"disk"``, ``"base"``, ``"rotor"`` or ``"full"``.
    geometry : Geometry or path, optional
        Default: ``<stem>.toml`` beside the file, else identity transform.
    weighting : str
        ``"unit"`` or ``"mass"`` (see :mod:`measured.grid`).
    identification : IdentSettings, optional
        How a test of FRFs is identified (band, highest order); default :class:`IdentSettings()`.

    Returns
    -------
    TestSet

    Raises
    ------
    CaseError
        Bad file, bad geometry, no measured point on the system, or an identification that finds no mode.
    """
    case.check_system(system)
    if weighting not in ("unit", "mass"):
        raise CaseError(f"weighting = {weighting!r}: expected unit or mass")
    if geometry is None:
        geometry = find_geometry(path)
    elif not isinstance(geometry, Geometry):
        geometry = load_geometry(geometry)
    frf = read_frf(path, geometry)
    ident = identify(frf, identification or IdentSettings()) if frf is not None else None
    data = ident.measured_data() if ident is not None else read_test(path, geometry)
    R, t, rms = transform(case, data.node_ids, data.coords, geometry, str(path))
    pm = map_points(case, system, data.node_ids, data.coords @ R.T + t, geometry)
    measured = np.zeros(len(data.node_ids), bool)
    measured[data.dof_node] = True
    no_part, other_part = set(pm.unmapped.tolist()), set(pm.off_system.tolist())
    unmapped = [int(i) for i, m in zip(data.node_ids, measured) if m and i in no_part]
    off = [int(i) for i, m in zip(data.node_ids, measured) if m and i in other_part]
    keep = np.flatnonzero(pm.part[data.dof_node] != "")
    if not len(keep):
        raise CaseError(f"{path}: no measured point lands on a part of system {system!r} "
                        f"(on no part: {id_list(unmapped) or 'none'}; on other parts: {id_list(off) or 'none'})")
    n = data.dof_node[keep]
    part = pm.part[n]
    w = mass_weights(case, part)
    grid = MeasuredGrid(system, part, pm.r[n], pm.theta[n], pm.x[n], pm.y[n], data.dof_dir[keep] @ R.T,
                        w if weighting == "mass" else None, weighting)
    order = np.argsort(data.frequency_hz, kind="stable")
    vec = data.shapes[keep][:, order]
    f, zeta = data.frequency_hz[order], data.damping[order]
    omega = 2 * np.pi * f
    lam = -zeta * omega / np.sqrt(1 - zeta**2) + 1j * omega   # Im = damped frequency, -Re/|lambda| = zeta
    energy = _energy(grid, vec, mass_weights(case, part))
    labels = estimate_labels(case, grid, vec, energy, lam, geometry.speed_rpm)
    info = {"source": str(path), "mode_ids": [int(m) for m in data.mode_ids[order]],
            "units": data.info.get("units"), "format": data.info.get("format"), "dofs": int(grid.size),
            "unmapped_points": unmapped, "off_system_points": off}
    modes = Modes("test", system, geometry.speed_rpm, lam, vec, TestObserver(grid), energy, labels, case,
                  "space", info)
    extra = None
    if ident is not None:
        extra = FRFTest(frf, ident, keep, fixed_grid(system, frf, pm, R))
    return TestSet(data, modes, grid, pm, unmapped, off, rms, geometry, extra)


def fixed_grid(system: str, frf: MeasuredFRF, pm: PointMap, R) -> MeasuredGrid | None:
    """The fixed DOF of an FRF test as a one-DOF grid (model frame), or None (a rotation, or on no part)."""
    n = frf.fixed_node
    if frf.fixed_dir is None or pm.part[n] == "":
        return None
    part = pm.part[[n]]
    return MeasuredGrid(system, part, pm.r[[n]], pm.theta[[n]], pm.x[[n]], pm.y[[n]],
                        (np.asarray(frf.fixed_dir, float) @ R.T)[None, :])


def _energy(grid: MeasuredGrid, vec, w) -> np.ndarray:
    """Mass-weighted squared-reading shares (disk, spindle -> rocking, 0, baseplate), rows sum to 1."""
    e = np.abs(vec * w[:, None]) ** 2
    out = np.zeros((vec.shape[1], 4))
    out[:, 0] = e[grid.part == "disk"].sum(axis=0)
    out[:, 1] = e[grid.part == "spindle"].sum(axis=0)
    out[:, 3] = e[grid.part == "base"].sum(axis=0)
    tot = out.sum(axis=1, keepdims=True)
    return out / np.where(tot > 0, tot, 1.0)


def _rings(r: np.ndarray, tol: float = 0.5e-3) -> list:
    """Index groups of points with radii within ``tol`` of their neighbour (sorted by radius)."""
    order = np.argsort(r, kind="stable")
    groups, cur = [], [order[0]] if len(order) else []
    for a, b in zip(order[:-1], order[1:]):
        if r[b] - r[a] > tol:
            groups.append(np.array(cur))
            cur = []
        cur.append(b)
    if cur:
        groups.append(np.array(cur))
    return groups


def _disk_harmonics(grid: MeasuredGrid, vec):
    """Per ring: (radius, coefficients c_k for k = -K..K, K) of the transverse disk readings."""
    g = grid
    k = np.flatnonzero((g.part == "disk") & (np.abs(g.direction[:, 2]) > 0.5))
    out = []
    for ring in _rings(g.r[k]):
        idx = k[ring]
        K = min(8, (len(idx) - 1) // 2)
        ks = np.arange(-K, K + 1)
        A = np.exp(1j * np.outer(g.theta[idx], ks))
        w = vec[idx] / g.direction[idx, 2, None]       # transverse displacement w from the reading
        c = np.linalg.lstsq(A, w, rcond=None)[0]          # (2K+1, m)
        out.append((float(np.mean(g.r[idx])), c, K))
    return out


def estimate_labels(case: Case, grid: MeasuredGrid, vec, energy, lam, speed_rpm: float = 0.0) -> tuple:
    """Labels (n, s, whirl, part, plate_mn) read off the test points (see the module docstring).

    A test at speed gets the models' reflected-wave rule (:func:`diskxval.mode_labels.label_modes`): a disk wave
    (the disk carrying :data:`~diskxval.mode_labels.MIX_DOMINANT` of the energy) reading forward below
    ``n Omega / 2 pi`` is a backward wave past its critical speed, whirl ``backward (reflected)``.
    """
    from diskxval.mode_labels import MIX_DOMINANT, REFLECTED
    from diskxval.modes import PARTS
    m = vec.shape[1]
    n = np.zeros(m, int)
    s = np.zeros(m, int)
    whirl = ["standing"] * m
    rings = _disk_harmonics(grid, vec)
    if rings:
        K = max(K for _, _, K in rings)
        power = np.zeros((K + 1, m))
        for r, c, k in rings:
            p = np.abs(c) ** 2 * r
            power[0] += p[k]
            for q in range(1, k + 1):
                power[q] += p[k + q] + p[k - q]
        n = np.argmax(power, axis=0)
        for j in range(m):
            live = [(c[k - n[j], j], c[k + n[j], j]) for r, c, k in rings if n[j] <= k]  # e^{-i n theta}: forward
            cf, cb = np.array([v[0] for v in live]), np.array([v[1] for v in live])
            fw, bw = float(np.sum(np.abs(cf) ** 2)), float(np.sum(np.abs(cb) ** 2))
            s[j] = _sign_changes(cf if fw >= bw else cb)        # one wave for every ring: a consistent phase
            rho = (np.sqrt(fw) - np.sqrt(bw)) / max(np.sqrt(fw) + np.sqrt(bw), 1e-300)
            if n[j] > 0 and abs(rho) > 0.3 and np.any(np.abs(vec[:, j].imag) > 1e-6 * np.abs(vec[:, j]).max()):
                whirl[j] = "forward" if rho > 0 else "backward"
    plate = _plate_waves(case, grid, vec)
    spin_hz = float(speed_rpm) / 60.0
    share = np.asarray(energy, float) / np.maximum(np.sum(energy, axis=1, keepdims=True), 1e-300)
    labels = []
    for j in range(m):
        part = PARTS[int(np.argmax(energy[j]))]
        if (whirl[j] == "forward" and n[j] > 0 and share[j, 0] >= MIX_DOMINANT
                and abs(lam[j].imag) / (2 * np.pi) < n[j] * spin_hz):
            whirl[j] = REFLECTED       # its rotating-frame frequency f - n Omega / 2 pi is negative
        labels.append(ModeLabel(int(n[j]), int(s[j]), whirl[j], part, plate[j]))
    return tuple(labels)


def _sign_changes(prof: np.ndarray) -> int:
    """Sign changes of a complex radial profile after its best real rotation (values < 2 % skipped)."""
    if len(prof) < 2:
        return 0
    q = (prof * np.exp(-0.5j * np.angle(np.sum(prof**2)))).real
    q = q[np.abs(q) > 0.02 * np.abs(q).max()]
    return int(np.sum(np.sign(q[1:]) != np.sign(q[:-1])))


def _plate_waves(case: Case, grid: MeasuredGrid, vec) -> list:
    """Dominant (m, n) of a least-squares sine-product fit on the plate points (None without them)."""
    k = np.flatnonzero((grid.part == "base") & (np.abs(grid.direction[:, 2]) > 0.5))
    if len(k) < 4:
        return [None] * vec.shape[1]
    p = case.baseplate
    top = 3 if len(k) >= 9 else 2
    mn = [(a, b) for a in range(1, top + 1) for b in range(1, top + 1)]
    A = np.column_stack([np.sin(a * np.pi * grid.x[k] / p.La) * np.sin(b * np.pi * grid.y[k] / p.Lb) for a, b in mn])
    c = np.linalg.lstsq(A, vec[k] / grid.direction[k, 2, None], rcond=None)[0]
    return [mn[int(np.argmax(np.abs(c[:, j])))] for j in range(vec.shape[1])]
