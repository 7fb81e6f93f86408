"""Where the test points sit on the case: rigid transform, fit from named points, part mapping.

The geometry TOML beside a test file (``<stem>.toml``; all lengths in metres)::

    length_unit = "mm"            # CSV only: unit of its coordinates and responses
    speed_rpm = 0.0               # spin speed of the test
    direction = "+z"              # UFF only: project every node's vector on this direction
    disk_height = 5e-3            # disk mid-plane above the baseplate (default joint.l)
    plane_tolerance = 2.5e-3      # |z - plane| accepted (default disk_height / 2)
    edge_tolerance = 0.5e-3       # how far outside a part's edge a point may lie
    [transform]                   # model = R test + t
    rotation_deg = [0, 0, 90]     # about x, then y, then z (or rotation = 3x3 matrix)
    translation = [0.0265, 0.0265, 0.0]
    [fit]                         # or: fit R, t from >= 3 named points (test node id = landmark or [x, y, z])
    tolerance = 1e-3
    points = {"1" = "plate_corner_00", "2" = "plate_corner_a0", "3" = [0.0, 0.053, 0.0]}

Frames (``docs/physics.md``): baseplate origin at a corner, ``x`` along ``La``, ``y`` along ``Lb``,
``z`` up; the disk mid-plane at ``z = disk_height``, polar ``(r, theta)`` about the shaft foot
``(xi, zeta)``, ``theta`` from ``+x``.  A point at the disk's height with ``a <= r <= b`` is on the disk,
with ``r < a`` on the spindle (hub), and a point at ``z = 0`` inside ``La x Lb`` on the baseplate.

Example
-------
>>> import numpy as np
>>> from diskxval import load_case
>>> case = load_case("paper")
>>> g = Geometry()
>>> m = map_points(case, "full", np.array([1, 2, 3]), np.array([[0.0365, 0.0265, 0.005],
...                [0.07, 0.01, 0.0], [0.2, 0.2, 0.0]]), g)
>>> m.part.tolist(), m.unmapped.tolist(), round(float(m.r[0]), 6)
(['disk', 'base', ''], [3], 0.01)
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

try:  # Python >= 3.11
    import tomllib
except ModuleNotFoundError:  # pragma: no cover
    import tomli as tomllib

from diskxval.case import Case
from diskxval.errors import CaseError

from .data import id_list, parse_direction

PART_OF_SYSTEM = {"disk": ("disk",), "base": ("base",), "rotor": ("disk", "spindle"),
                  "full": ("disk", "spindle", "base")}
_KEYS = {"length_unit", "speed_rpm", "direction", "disk_height", "plane_tolerance", "edge_tolerance",
         "transform", "fit"}


@dataclass(frozen=True)
class Geometry:
    """Settings of the geometry TOML (defaults: identity transform, heights from the case).

    Attributes
    ----------
    source : str
    rotation : ndarray (3, 3) or None
    translation : ndarray (3,)
    fit_points : dict
        Test node id -> landmark name or model coordinates [m].
    fit_tolerance : float
        Largest distance [m] between a fitted point and its named position.
    length_unit, direction, speed_rpm, disk_height, plane_tolerance, edge_tolerance
        See the module docstring.
    """
    source: str = ""
    rotation: np.ndarray | None = None
    translation: np.ndarray = field(default_factory=lambda: np.zeros(3))
    fit_points: dict = field(default_factory=dict)
    fit_tolerance: float = 1e-3
    length_unit: str | None = None
    direction: np.ndarray | None = None
    speed_rpm: float = 0.0
    disk_height: float | None = None
    plane_tolerance: float | None = None
    edge_tolerance: float = 0.5e-3


def _number(src, key, v, lo=None):
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or (lo is not None and v < lo):
        raise CaseError(f"{src}: {key} = {v!r}: expected a finite number" + (f" >= {lo:g}" if lo is not None else ""))
    return float(v)


def _vector(src, key, v):
    try:
        a = np.array(v, float)
    except (TypeError, ValueError):
        a = np.zeros(0)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise CaseError(f"{src}: {key} = {v!r}: expected [x, y, z] in metres")
    return a


def rotation_from_angles(deg) -> np.ndarray:
    """``R = Rz Ry Rx`` from angles [deg] about x, then y, then z (fixed axes).

    SciPy's ``Rotation.from_euler`` with lower-case (extrinsic, fixed-axis) ``"xyz"``: the first angle is
    applied first, about the fixed x axis.

    Example
    -------
    >>> rotation_from_angles([0, 0, 90]).round(12).tolist()
    [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
    """
    return Rotation.from_euler("xyz", np.asarray(deg, float), degrees=True).as_matrix()


def load_geometry(path) -> Geometry:
    """Read and check a geometry TOML (see the module docstring).

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    Geometry
    """
    src = str(path)
    try:
        data = tomllib.loads(Path(path).read_text())
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise CaseError(f"{src}: not a readable TOML file ({exc})") from None
    extra = sorted(set(data) - _KEYS)
    if extra:
        raise CaseError(f"{src}: unknown keys {', '.join(extra)}; allowed: {', '.join(sorted(_KEYS))}")
    kw = {"source": src}
    if "length_unit" in data:
        from .units import length_factor
        length_factor(data["length_unit"], f"{src}: length_unit")
        kw["length_unit"] = str(data["length_unit"])
    if "direction" in data:
        kw["direction"] = parse_direction(data["direction"], f"{src}: direction")
    kw["speed_rpm"] = _number(src, "speed_rpm", data.get("speed_rpm", 0.0), 0.0)
    for key in ("disk_height", "plane_tolerance", "edge_tolerance"):
        if key in data:
            kw[key] = _number(src, key, data[key], 0.0)
    tr = data.get("transform", {})
    if not isinstance(tr, dict) or set(tr) - {"rotation", "rotation_deg", "translation"}:
        raise CaseError(f"{src}: [transform] takes rotation (3x3) or rotation_deg ([x, y, z] degrees) and "
                        "translation ([x, y, z] m)")
    if "rotation" in tr and "rotation_deg" in tr:
        raise CaseError(f"{src}: transform.rotation and transform.rotation_deg both given; use one")
    if "rotation" in tr:
        try:
            R = np.array(tr["rotation"], float)
        except (TypeError, ValueError):
            R = np.zeros(0)
        if R.shape != (3, 3) or not np.allclose(R @ R.T, np.eye(3), atol=1e-6) or np.linalg.det(R) < 0:
            raise CaseError(f"{src}: transform.rotation = {tr['rotation']!r}: expected a 3x3 rotation matrix "
                            "(orthonormal, det +1)")
        kw["rotation"] = R
    elif "rotation_deg" in tr:
        kw["rotation"] = rotation_from_angles(_vector(src, "transform.rotation_deg", tr["rotation_deg"]))
    if "translation" in tr:
        kw["translation"] = _vector(src, "transform.translation", tr["translation"])
    fit = data.get("fit", {})
    if fit:
        if tr:
            raise CaseError(f"{src}: [transform] and [fit] both given; use one")
        if not isinstance(fit, dict) or set(fit) - {"points", "tolerance"} or not isinstance(fit.get("points"), dict):
            raise CaseError(f"{src}: [fit] takes points = {{node id = landmark or [x, y, z]}} and tolerance [m]")
        pts = {}
        for k, v in fit["points"].items():
            try:
                node = int(k)
            except ValueError:
                raise CaseError(f"{src}: fit.points key {k!r}: expected a test node id") from None
            if isinstance(v, str):
                if v not in LANDMARKS:
                    raise CaseError(f"{src}: fit.points.{k} = {v!r}: unknown landmark; expected one of "
                                    f"{', '.join(LANDMARKS)} or [x, y, z]")
                pts[node] = v
            else:
                pts[node] = _vector(src, f"fit.points.{k}", v)
        if len(pts) < 3:
            raise CaseError(f"{src}: [fit] needs >= 3 points, got {len(pts)}")
        kw["fit_points"] = pts
        kw["fit_tolerance"] = _number(src, "fit.tolerance", fit.get("tolerance", 1e-3), 0.0)
    return Geometry(**kw)


def find_geometry(test_path) -> Geometry:
    """The geometry TOML beside a test file (``<stem>.toml``), or the defaults when there is none."""
    p = Path(test_path).with_suffix(".toml")
    return load_geometry(p) if p.is_file() else Geometry()


#: named positions for [fit] (model frame, from the case)
LANDMARKS = ("plate_corner_00", "plate_corner_a0", "plate_corner_ab", "plate_corner_0b", "foot", "hub",
             "disk_edge_0", "disk_edge_90", "disk_edge_180", "disk_edge_270")


def disk_height(case: Case, geom: Geometry) -> float:
    """Disk mid-plane height above the baseplate [m]: the TOML's, else the lever arm ``joint.l``."""
    return geom.disk_height if geom.disk_height is not None else case.joint.l


def landmark(case: Case, name: str, geom: Geometry) -> np.ndarray:
    """Model-frame position [m] of a named landmark."""
    p, j, zd = case.baseplate, case.joint, disk_height(case, geom)
    if name.startswith("disk_edge_"):
        t = math.radians(float(name.rsplit("_", 1)[1]))
        return np.array([j.xi + case.disk.b * math.cos(t), j.zeta + case.disk.b * math.sin(t), zd])
    return np.array({"plate_corner_00": (0, 0, 0), "plate_corner_a0": (p.La, 0, 0), "plate_corner_ab": (p.La, p.Lb, 0),
                     "plate_corner_0b": (0, p.Lb, 0), "foot": (j.xi, j.zeta, 0), "hub": (j.xi, j.zeta, zd)}[name], float)


def fit_rigid(test_xyz: np.ndarray, model_xyz: np.ndarray):
    """Least-squares rotation and translation with ``model ~ R test + t`` (Kabsch, no reflection).

    Example
    -------
    >>> import numpy as np
    >>> P = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
    >>> R0 = rotation_from_angles([10, 20, 30]); Q = P @ R0.T + [1, 2, 3]
    >>> R, t = fit_rigid(P, Q)
    >>> bool(np.allclose(R, R0) and np.allclose(t, [1, 2, 3]))
    True
    """
    cp, cq = test_xyz.mean(axis=0), model_xyz.mean(axis=0)
    # Rotation.align_vectors(a, b) minimises sum |a_i - R b_i|^2 over proper rotations: Kabsch on the centred
    # points (SVD of their cross-covariance with the det correction, so never a reflection)
    rot = Rotation.align_vectors(model_xyz - cq, test_xyz - cp)[0]
    R = rot.as_matrix()
    return R, cq - R @ cp


def transform(case: Case, node_ids, coords, geom: Geometry, source: str = ""):
    """Rotation, translation and RMS fit residual [m] taking test coordinates to the model frame."""
    if not geom.fit_points:
        R = geom.rotation if geom.rotation is not None else np.eye(3)
        return R, geom.translation, 0.0
    row = {int(n): i for i, n in enumerate(node_ids)}
    missing = [n for n in geom.fit_points if n not in row]
    if missing:
        raise CaseError(f"{geom.source}: fit.points nodes {id_list(missing)} are not in {source}")
    ids = list(geom.fit_points)
    P = coords[[row[n] for n in ids]]
    Q = np.array([landmark(case, v, geom) if isinstance(v, str) else v for v in geom.fit_points.values()])
    sv = np.linalg.svd(P - P.mean(axis=0), compute_uv=False)
    if sv[1] <= 1e-6 * max(sv[0], 1e-300):
        raise CaseError(f"{geom.source}: fit.points {id_list(ids)} are collinear: a rotation cannot be fitted")
    R, t = fit_rigid(P, Q)
    err = np.linalg.norm(P @ R.T + t - Q, axis=1)
    if err.max() > geom.fit_tolerance:
        k = int(np.argmax(err))
        raise CaseError(f"{geom.source}: fit: node {ids[k]} lies {err[k] * 1e3:.3g} mm from its named position "
                        f"after the best rigid fit (fit.tolerance = {geom.fit_tolerance * 1e3:g} mm)")
    return R, t, float(np.sqrt(np.mean(err**2)))


@dataclass(frozen=True)
class PointMap:
    """Test points in the model frame and the part each lands on.

    Attributes
    ----------
    node_ids : ndarray of int
    xyz : ndarray (n, 3)
        Model-frame coordinates [m].
    part : ndarray of str
        ``"disk"``, ``"spindle"``, ``"base"``, or ``""`` (no part of this system).
    r, theta : ndarray
        Polar position about the foot (disk and spindle points; clamped into ``[a, b]`` on the disk).
    x, y : ndarray
        Plate position (clamped into the plate).
    unmapped : ndarray of int
        Ids of points on no part of the system.
    off_system : ndarray of int
        Ids of points on a part the system does not contain (e.g. plate points with system rotor).
    """
    node_ids: np.ndarray
    xyz: np.ndarray
    part: np.ndarray
    r: np.ndarray
    theta: np.ndarray
    x: np.ndarray
    y: np.ndarray
    unmapped: np.ndarray
    off_system: np.ndarray


def map_points(case: Case, system: str, node_ids, xyz, geom: Geometry) -> PointMap:
    """Assign model-frame points to the parts of ``system``.

    Parameters
    ----------
    case : Case
    system : str
    node_ids : array_like of int
    xyz : ndarray (n, 3)
        Model-frame coordinates [m].
    geom : Geometry
        Heights and tolerances.

    Returns
    -------
    PointMap
    """
    d, p, j = case.disk, case.baseplate, case.joint
    xyz = np.asarray(xyz, float).reshape(-1, 3)
    node_ids = np.asarray(node_ids, int)
    zd = disk_height(case, geom)
    tol = geom.plane_tolerance if geom.plane_tolerance is not None else max(zd / 2, 1e-6)
    eps = geom.edge_tolerance
    X, Y, Z = xyz.T
    r = np.hypot(X - j.xi, Y - j.zeta)
    theta = np.mod(np.arctan2(Y - j.zeta, X - j.xi), 2 * np.pi)
    dz_disk, dz_plate = np.abs(Z - zd), np.abs(Z)
    # within the tolerance of both planes (a small disk height): the nearer plane wins, a tie goes to the disk
    at_disk = (dz_disk <= tol) & ((dz_disk <= dz_plate) | (dz_plate > tol))
    at_plate = (dz_plate <= tol) & ~at_disk
    on_disk = at_disk & (r >= d.a - eps) & (r <= d.b + eps)
    on_hub = at_disk & (r < d.a - eps)
    on_plate = at_plate & (X >= -eps) & (X <= p.La + eps) & (Y >= -eps) & (Y <= p.Lb + eps)
    part = np.where(on_disk, "disk", np.where(on_hub, "spindle", np.where(on_plate, "base", ""))).astype(object)
    allowed = PART_OF_SYSTEM[case.check_system(system)]
    off = np.array([q != "" and q not in allowed for q in part])
    unmapped = part == ""
    part[off] = ""
    return PointMap(node_ids, xyz, part.astype(str), np.where(on_disk, np.clip(r, d.a, d.b), r), theta,
                    np.clip(X, 0, p.La), np.clip(Y, 0, p.Lb), node_ids[unmapped], node_ids[off])
