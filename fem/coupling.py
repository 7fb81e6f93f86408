"""Assembling the coupled systems from the parts (docs/physics.md).

Global DOFs, in this order, for the parts present: disk elastic DOFs (the
non-clamped disk DOFs), spindle ``(z, x, y, theta_x, theta_y)``, baseplate
free DOFs.  ``maps[part]`` turns a global vector into the part's full DOF
vector: the disk's is ``W = rigid(z, theta_x, theta_y) + w_D`` (the clamp DOFs
follow the hub), the baseplate's puts zeros on supported DOFs.

Example
-------
>>> import numpy as np
>>> sel = selection(np.array([1, 3]), 4, 0, 2).toarray()
>>> sel.tolist()
[[0.0, 0.0], [1.0, 0.0], [0.0, 0.0], [0.0, 1.0]]
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp

Z, X, Y, TX, TY = range(5)


def selection(rows: np.ndarray, nrows: int, col0: int, ncols: int) -> sp.csr_matrix:
    """Matrix putting global DOFs col0.. col0+len(rows) into part rows ``rows``."""
    return sp.csr_matrix((np.ones(len(rows)), (rows, col0 + np.arange(len(rows)))), shape=(nrows, ncols))


def layout(system: str, disk, base):
    """Global DOF offsets: dict part -> (start, count)."""
    out, n = {}, 0
    if system in ("disk", "rotor", "full"):
        out["disk"] = (0, len(disk.free))
        n = len(disk.free)
    if system in ("rotor", "full"):
        out["spindle"] = (n, 5)
        n += 5
    if system in ("base", "full"):
        out["base"] = (n, len(base.free))
        n += len(base.free)
    return out, n


def part_maps(system: str, disk, base):
    """maps (dict of sparse matrices part vector <- global vector) and ndof."""
    lay, n = layout(system, disk, base)
    maps = {}
    if "disk" in lay:
        T = selection(disk.free, disk.ndof, lay["disk"][0], n)
        if "spindle" in lay:  # W = rigid hub field (z, theta_x, theta_y) + elastic part
            s0 = lay["spindle"][0]
            E = sp.csr_matrix((np.ones(3), ([0, 1, 2], [s0 + Z, s0 + TX, s0 + TY])), shape=(3, n))
            T = T + sp.csr_matrix(disk.rigid) @ E
        maps["disk"] = sp.csr_matrix(T)
    if "spindle" in lay:
        maps["spindle"] = selection(np.arange(5), 5, lay["spindle"][0], n)
    if "base" in lay:
        maps["base"] = selection(base.free, base.ndof, lay["base"][0], n)
    return maps, n, lay


def bearing_operator(maps, foot, l: float, n: int) -> sp.csr_matrix:
    """Relative motions (z - w, x + l w_x, y + l w_y, theta_x - w_y, theta_y + w_x), shape (5, n).

    ``foot`` is the (3, N_base) averaging operator (w, w_x, w_y) or None (rigid base).
    """
    L = maps["spindle"]
    if foot is not None:
        # coefficients of (w_bar, w_bar_x, w_bar_y) in each relative motion (physics.md, U_S)
        W = sp.csr_matrix(np.array([[-1, 0, 0], [0, l, 0], [0, 0, l], [0, 0, -1], [0, 1, 0]], float))
        L = L + W @ (sp.csr_matrix(foot) @ maps["base"])
    return sp.csr_matrix(L)


def spin_terms(system: str, case, disk, maps, n: int, frame: str = "space"):
    """Speed-dependent matrices: G1 (gyroscopic per rad/s) and K2 (stiffness per (rad/s)^2).

    Returns
    -------
    G1, K2 : scipy.sparse.csr_matrix, shape (n, n)
    """
    G1, K2 = sp.csr_matrix((n, n)), sp.csr_matrix((n, n))
    if "disk" in maps:
        T = maps["disk"]
        K2 = K2 + T.T @ (disk.S if frame == "rotating" else disk.S - disk.B) @ T
        if frame == "space":
            G1 = G1 + T.T @ (disk.A - disk.A.T) @ T
    if "spindle" in maps:
        Ip = case.rotor.hub(case.disk)["Ip"]
        skew = sp.csr_matrix(([Ip, -Ip], ([TX, TY], [TY, TX])), shape=(5, 5))
        P = maps["spindle"]
        G1 = G1 + P.T @ skew @ P
    return sp.csr_matrix(G1), sp.csr_matrix(K2)


def assemble(system: str, case, disk, base):
    """Speed-independent matrices of the system.

    Returns
    -------
    dict
        ``M``, ``C``, ``K0``, ``maps``, ``layout``, ``ndof``, ``inertia`` (m_total, It_total).
    """
    maps, n, lay = part_maps(system, disk, base)
    M = sp.csr_matrix((n, n))
    K0, C = M.copy(), M.copy()
    inertia = {}
    if "disk" in lay:
        T = maps["disk"]
        M = M + T.T @ disk.M @ T
        K0 = K0 + T.T @ disk.K @ T
    if "base" in lay:
        T = maps["base"]
        M = M + T.T @ base.M @ T
        K0 = K0 + T.T @ base.K @ T
    if "spindle" in lay:
        hub = case.rotor.hub(case.disk)
        r = case.rotor
        m_d, I_d = disk.mass_total(), disk.tilt_inertia()
        inertia = {"m_total": hub["mass"] + m_d, "It_total": hub["It"] + I_d}
        # z, tilt inertia of the disk come through W; radial translation of the disk is added here
        hub_mass = np.array([hub["mass"], hub["mass"] + m_d, hub["mass"] + m_d, hub["It"], hub["It"]])
        P = maps["spindle"]
        M = M + P.T @ sp.diags(hub_mass) @ P
        L = bearing_operator(maps, base.foot_operator(case.joint) if "base" in lay else None, case.joint.l, n)
        K0 = K0 + L.T @ sp.diags([r.kz, r.kr, r.kr, r.k_theta, r.k_theta]) @ L
        C = C + L.T @ sp.diags([r.cz, r.cr, r.cr, r.ctheta, r.ctheta]) @ L
    clean = {k: sp.csr_matrix(v) for k, v in dict(M=M, C=C, K0=K0).items()}
    for v in clean.values():
        v.eliminate_zeros()
    return dict(clean, maps=maps, layout=lay, ndof=n, inertia=inertia)
