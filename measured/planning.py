"""Pre-test planning: model modes at test points, default point sets, effective-independence sensors.

* :func:`default_points` -- 24 disk points (two rings of 12) and 12 plate points (a 4 x 3 cell-centre
  grid), the set of the synthetic example; :func:`candidate_points` a denser set to choose sensors from.
* :func:`model_data` -- a model's modes as the readings of +z sensors at given points
  (:class:`measured.data.MeasuredData`, model frame), ready for :func:`measured.uff.write_uff` or
  :func:`measured.csvio.write_csv`.
* :func:`effective_independence` -- Kammer's effective independence: drop, one at a time, the candidate
  whose reading contributes least to the Fisher information ``Phi^H Phi`` of the target modes, i.e. the
  smallest diagonal entry of the projector ``Phi (Phi^H Phi)^-1 Phi^H``, until N sensors remain.

Example
-------
>>> import numpy as np
>>> Phi = np.array([[1.0, 0], [0, 1], [1, 1], [1e-3, 0]])
>>> effective_independence(Phi, 2).tolist()    # the weak row goes first, then a tie: the first
[1, 2]
"""
from __future__ import annotations

import math

import numpy as np

from diskxval.compare.mac import find_clusters
from diskxval.case import Case
from diskxval.errors import CaseError

from .data import MeasuredData, id_list
from .geometry import Geometry, disk_height, map_points
from .grid import MeasuredGrid

DISK_RINGS = (0.5, 0.95)     #: ring radii as fractions of (b - a) from the clamp
DISK_PER_RING = 12           #: resolves up to 5 nodal diameters without aliasing
PLATE_GRID = (4, 3)


def _points(case: Case, system: str, rings, per_ring, plate, z_disk=None):
    d, p, j = case.disk, case.baseplate, case.joint
    zd = case.joint.l if z_disk is None else z_disk
    ids, xyz = [], []
    if system in ("disk", "rotor", "full"):
        for q, frac in enumerate(rings):
            r = d.a + frac * (d.b - d.a)
            for k in range(per_ring):
                t = 2 * math.pi * (k + 0.5) / per_ring      # half-step offset: no point on the x axis
                ids.append(100 * (q + 1) + k + 1)
                xyz.append((j.xi + r * math.cos(t), j.zeta + r * math.sin(t), zd))
    if system in ("base", "full"):
        nx, ny = plate
        for a in range(nx):
            for b in range(ny):
                ids.append(900 + a * ny + b + 1)
                xyz.append((p.La * (a + 0.5) / nx, p.Lb * (b + 0.5) / ny, 0.0))
    return np.array(ids, int), np.array(xyz, float).reshape(-1, 3)


def default_points(case: Case, system: str):
    """Default test points: node ids (disk 101.., 201..; plate 901..) and model-frame coordinates [m]."""
    return _points(case, case.check_system(system), DISK_RINGS, DISK_PER_RING, PLATE_GRID)


def candidate_points(case: Case, system: str):
    """Candidate sensor positions: four disk rings of 16 and a 6 x 5 plate grid."""
    return _points(case, case.check_system(system), (0.25, 0.5, 0.75, 0.98), 16, (6, 5))


def model_data(modes, case: Case, node_ids, xyz, direction=(0.0, 0.0, 1.0), geometry: Geometry | None = None,
               source: str = "model") -> tuple:
    """A model's modes as the readings of sensors at given points.

    Parameters
    ----------
    modes : Modes
        Any model's modes (``reduced`` or ``fem``).
    case : Case
    node_ids : array_like of int
    xyz : ndarray (n, 3)
        Model-frame points [m].
    direction : array_like of 3 floats
        Measurement direction of every sensor (model frame).
    geometry : Geometry, optional
        Heights and tolerances for the part mapping.
    source : str
        Name recorded in the data.

    Returns
    -------
    data : MeasuredData
        Points on the system's parts only; shapes = readings of the (mass-normalised) modes.
    dropped : list of int
        Ids of points on no part of the system.
    """
    geometry = geometry or Geometry()
    pm = map_points(case, modes.system, node_ids, xyz, geometry)
    keep = np.flatnonzero(pm.part != "")
    dropped = [int(i) for i in np.asarray(node_ids)[pm.part == ""]]
    if not len(keep):
        raise CaseError(f"{source}: no point lands on a part of system {modes.system!r} (points {id_list(node_ids)})")
    d = np.asarray(direction, float) / np.linalg.norm(direction)
    grid = MeasuredGrid(modes.system, pm.part[keep], pm.r[keep], pm.theta[keep], pm.x[keep], pm.y[keep],
                        np.tile(d, (len(keep), 1)))
    shapes = canonical_pairs(grid.predict(modes), modes.frequency_hz)
    data = MeasuredData(source, np.asarray(node_ids, int)[keep], np.asarray(xyz, float)[keep],
                        np.arange(len(keep)), grid.direction, shapes, np.asarray(modes.frequency_hz, float),
                        np.asarray(modes.damping_ratio, float), np.arange(1, len(modes) + 1),
                        {"format": "model", "units": "m", "notes": [], "model": modes.model,
                         "system": modes.system, "speed_rpm": modes.speed_rpm})
    return data, dropped


#: relative frequency gap of one degenerate group: the paper FE's mesh-split pairs are <= 3.3e-8 apart,
#: its distinct modes >= 1.5e-2
DEGENERATE_GAP = 1e-6


def canonical_pairs(shapes: np.ndarray, freq_hz, gap: float = DEGENERATE_GAP) -> np.ndarray:
    """Readings of each degenerate group (a cos/sin pair) in one basis that does not depend on rounding.

    A solver returns any orthonormal basis of a repeated pair, and a change of 1e-14 in the matrices
    turns it freely, so exported readings would differ from run to run. The group's basis is turned
    (an orthogonal k x k rotation of its mode coefficients, which keeps mass normalisation) so that its
    first mode is the group's largest reading at one sensor: the first whose reading norm is at least
    half the largest (a fixed choice a tiny perturbation cannot flip); the others complete the group.
    Each turned mode's first reading of at least half its largest is then made real and positive.

    Parameters
    ----------
    shapes : ndarray (n_dof, n_modes)
        Readings of the modes.
    freq_hz : array_like (n_modes,)
    gap : float
        Relative frequency gap below which neighbours are one group (:func:`compare.mac.find_clusters`).

    Returns
    -------
    ndarray
        The same shape; columns outside a group are returned unchanged.

    Example
    -------
    >>> import numpy as np
    >>> t = np.linspace(0, 2 * np.pi, 12, endpoint=False)
    >>> a = canonical_pairs(np.c_[np.cos(2 * t + 0.3), np.sin(2 * t + 0.3)], [500.0, 500.0])
    >>> b = canonical_pairs(np.c_[np.cos(2 * t - 0.1), np.sin(2 * t - 0.1)], [500.0, 500.0])
    >>> bool(np.allclose(a, b))
    True
    """
    out = np.array(shapes, copy=True)
    for group in find_clusters(np.abs(np.asarray(freq_hz, float)), gap):
        if len(group) > 1:
            out[:, group] = _turn(out[:, group])
    return out


def _turn(phi: np.ndarray) -> np.ndarray:
    norms = np.linalg.norm(phi, axis=1)
    row = int(np.flatnonzero(norms >= 0.5 * norms.max())[0])
    a = phi[row].conj() / norms[row]
    if np.iscomplexobj(a) and abs(a[0]) > 0:
        a = a * np.exp(-1j * np.angle(a[0]))  # a real first entry: the reflection below then takes e_1 to a
    # orthonormal completion of a: Householder reflection taking e_1 to a (deterministic, no QR signs)
    e = np.zeros_like(a)
    e[0] = 1.0
    v = e - a
    nv = np.vdot(v, v).real
    R = np.eye(len(a), dtype=phi.dtype) - (2.0 / nv) * np.outer(v, v.conj()) if nv > 1e-30 else np.eye(len(a))
    turned = phi @ R
    for c in range(turned.shape[1]):
        mag = np.abs(turned[:, c])
        i = int(np.flatnonzero(mag >= 0.5 * mag.max())[0])  # not argmax: equal peaks of opposite sign tie
        turned[:, c] *= mag[i] / turned[i, c] if np.iscomplexobj(turned) else np.sign(turned[i, c])
    return turned


def effective_independence(phi: np.ndarray, n_sensors: int) -> np.ndarray:
    """Rows of ``phi`` (candidates x target modes) kept by effective-independence elimination.

    Parameters
    ----------
    phi : ndarray (ncand, k), complex allowed
    n_sensors : int
        ``k <= n_sensors <= ncand``.

    Returns
    -------
    ndarray of int
        Kept candidate rows, increasing.
    """
    phi = np.asarray(phi, complex)
    ncand, k = phi.shape
    if not (k <= n_sensors <= ncand):
        raise CaseError(f"sensors = {n_sensors}: expected {k} (target modes) <= sensors <= {ncand} (candidates)")
    keep = np.arange(ncand)
    while len(keep) > n_sensors:
        P = phi[keep]
        F = P.conj().T @ P
        ed = np.real(np.einsum("ij,ji->i", P, np.linalg.solve(F, P.conj().T)))
        keep = np.delete(keep, int(np.argmin(ed)))      # first minimum: deterministic ties
    return keep
