"""Meshes for the FE model: generated at ``case.fem.mesh_size`` or read from ``case.fem.mesh``.

A mesh file is used for the part whose boundary it matches: an annulus
a <= r <= b centred at the origin is the disk, the rectangle
[0, La] x [0, Lb] is the baseplate; the other part is generated.

Example
-------
>>> from diskxval import load_case
>>> p, t = disk_mesh(load_case("paper", ["fem.mesh_size=3e-3"]))
>>> p.shape[0]
2
"""
from __future__ import annotations

import numpy as np

from diskxval import CaseError
from diskxval.cache import LRU, frozen
from diskxval.meshes.annulus import standard_annulus
from diskxval.meshes.check import check_annulus, check_rectangle, read_mesh, snap_to_circles
from diskxval.meshes.rectangle import foot_cells, rectangle


# interior size / clamp-ring spacing: Argyris's error is nearly all polygon geometry (docs/fem.md)
BOUNDARY_REFINE = {"morley": 4.0, "argyris": 8.0}
_DISK_MESHES = LRU("fem disk meshes", 4)  # (a, b, mesh size, refine) -> read-only (p, t)


def user_mesh(case):
    """(role, p, t) of case.fem.mesh, role 'disk' or 'base'; None if unset."""
    path = case.fem.mesh
    if not path:
        return None
    p, t = read_mesh(path)
    d, b = case.disk, case.baseplate
    try:
        check_annulus(p, t, d.a, d.b, path)
        return "disk", snap_to_circles(p, t, d.a, d.b), t
    except CaseError as disk_err:
        if np.hypot(*p).min() < 0.5 * d.a and p.min() > -1e-4 * b.La:  # looks like a plate, not a disk
            check_rectangle(p, t, b.La, b.Lb, path)
            return "base", p, t
        raise disk_err


def disk_mesh(case):
    """Disk mesh (p, t) centred at the origin.

    Parameters
    ----------
    case : diskxval.Case

    Returns
    -------
    p : ndarray, shape (2, npoints)
    t : ndarray, shape (3, ncells)
    """
    user = user_mesh(case)
    if user is not None and user[0] == "disk":
        return user[1], user[2]
    args = (case.disk.a, case.disk.b, case.fem.mesh_size, BOUNDARY_REFINE[case.fem.element])
    # a sweep over anything but the disk radii and mesh size meets the same mesh again: generated once
    return _DISK_MESHES.get(args, lambda: frozen(*standard_annulus(*args)))


def base_mesh(case):
    """Baseplate mesh (p, t) with the foot patch resolved.

    Parameters
    ----------
    case : diskxval.Case

    Returns
    -------
    p, t : ndarray

    Raises
    ------
    CaseError
        A mesh file that does not resolve the foot patch.
    """
    user = user_mesh(case)
    b, j = case.baseplate, case.joint
    if user is not None and user[0] == "base":
        p, t = user[1], user[2]
        if j.foot > 0:
            c = foot_cells(p, t, j.xi, j.zeta, j.foot)
            e1, e2 = p[:, t[1, c]] - p[:, t[0, c]], p[:, t[2, c]] - p[:, t[0, c]]
            area = 0.5 * np.abs(e1[0] * e2[1] - e1[1] * e2[0]).sum()
            if abs(area - j.foot**2) > 1e-3 * j.foot**2:
                raise CaseError(f"mesh {case.fem.mesh}: does not resolve the foot patch (side joint.foot = "
                                f"{j.foot:g} m at ({j.xi:g}, {j.zeta:g})): covered area {area:.4g} m^2, "
                                f"expected {j.foot ** 2:.4g}")
        return p, t
    return rectangle(b.La, b.Lb, case.fem.mesh_size, foot=(j.xi, j.zeta, j.foot))
