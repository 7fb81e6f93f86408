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

from diskxval.cache import LRU, memo, pattern_key

from .pattern import UnionPattern
from .units import combine

UNIONS_KEPT = 2  #: system patterns kept per layout (one per bearing/foot pattern met lately)
SHARED = ("M1", "K_lap", "K_twist")  #: a part's units stored on one pattern (every build sums them)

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
        nb = base.n_reduced if base.free is None else len(base.free)   # a general plate: its reduction's columns
        out["base"] = (n, nb)
        n += nb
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
        if base.free is None:   # q_base = R q_r (fem.plate_supports): R's columns placed at the plate's offset
            R = sp.csr_matrix(base.R)
            maps["base"] = sp.csr_matrix((R.data, R.indices + lay["base"][0], R.indptr), shape=(base.ndof, n))
        else:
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


class Projection:
    """The DOF maps of one system layout and the parts' unit matrices on the global DOFs, ``T^T X_1 T``.

    A function of the geometry alone (meshes, clamp, supports), so it is kept per layout
    (:func:`projection`) and every build on the same geometry scales these instead of projecting again.
    """

    def __init__(self, system: str, disk, base):
        self.maps, self.n, self.layout = part_maps(system, disk, base)
        self._units = {"disk": disk.units if disk is not None else None, "base": base.units if base is not None else None}
        self._done = {}
        self._unions = {}  # extra-term patterns -> UnionPattern (diskxval.cache.memo)
        self.observed = {}  # (part, point-set key) -> observation map (fem.shapes.FemObserver)

    def unit(self, part: str, name: str, nu: float | None = None, disk=None) -> sp.csr_matrix:
        """``T^T X T`` for the part's unit matrix ``name``: K_lap, K_twist, M1, A1 (as A1 - A1^T), B1, S1.

        The part's stiffness and mass units (:data:`SHARED`) are stored on one pattern, the union of
        theirs (stored zeros where a product cancelled exactly), so their sums are value-vector sums."""
        key = (part, name, nu, None if disk is None else (disk.a, disk.b))
        if key not in self._done:
            if name in SHARED:
                units = [self._project(part, n) for n in SHARED]
                common = UnionPattern(units)
                for n, P in zip(SHARED, units):
                    data = np.zeros(common.nnz)
                    data[common.positions(P)] = P.data
                    self._done[(part, n, None, None)] = common.matrix(data)
            else:
                self._done[key] = self._project(part, name, disk)
        return self._done[key]

    def _project(self, part: str, name: str, disk=None) -> sp.csr_matrix:
        u, T = self._units[part], self.maps[part]
        X = {"K_lap": lambda: u.K_lap, "K_twist": lambda: u.K_twist, "M1": lambda: u.M1,
             "A1": lambda: u.spin_units()[0] - u.spin_units()[0].T, "B1": lambda: u.spin_units()[1],
             "S1": lambda: u.prestress_unit(disk)}[name]()
        P = sp.csr_matrix(T.T @ X @ T)
        P.sum_duplicates()  # canonical (sorted, no duplicates): what UnionPattern positions need
        return P

    def union(self, extra=()) -> UnionPattern:
        """The layout's stored system pattern: its parts' projected stiffness and mass units plus the
        ``extra`` terms (spindle hub and bearing blocks, small), kept for the last few ``extra`` patterns."""
        key = tuple(pattern_key(E) for E in extra)

        def make():
            units = [self.unit(part, name) for part in ("disk", "base") if part in self.layout for name in SHARED]
            union = UnionPattern(units + list(extra))
            for U in units:
                union.keep(U)
            return union
        return memo(self._unions, key, make, UNIONS_KEPT)

    def bending(self, part: str, scale: dict) -> sp.csr_matrix:
        """The part's bending stiffness on the global DOFs, ``D [K_lap - (1 - nu) K_twist]`` projected."""
        return combine(self.unit(part, "K_lap"), scale["D"], self.unit(part, "K_twist"), -scale["D"] * (1 - scale["nu"]))


PROJECTIONS_KEPT = 2  #: layouts kept per process (a sweep worker alternates between few geometries)
_PROJECTIONS = LRU("fem projections", PROJECTIONS_KEPT)


def projection(system: str, disk, base) -> Projection:
    """The cached :class:`Projection` of this system on these parts' geometry."""
    key = (system, disk.geometry_key if disk is not None else None, base.geometry_key if base is not None else None)
    return _PROJECTIONS.get(key, lambda: Projection(system, disk, base))


def spin_terms(system: str, case, disk, base, frame: str = "space"):
    """Speed-dependent matrices: G1 (gyroscopic per rad/s) and K2 (stiffness per (rad/s)^2).

    Returns
    -------
    G1, K2 : scipy.sparse.csr_matrix, shape (n, n)
    """
    proj = projection(system, disk, base)
    maps, n = proj.maps, proj.n
    G1, K2 = sp.csr_matrix((n, n)), sp.csr_matrix((n, n))
    if "disk" in maps:
        rho_h = disk.scale["rho_h"]
        S1 = proj.unit("disk", "S1", nu=disk.disk.nu, disk=disk.disk)
        K2 = K2 + (combine(S1, rho_h) if frame == "rotating" else combine(S1, rho_h, proj.unit("disk", "B1"), -rho_h))
        if frame == "space":
            G1 = G1 + combine(proj.unit("disk", "A1"), rho_h)
    if "spindle" in maps:
        Ip = case.rotor.hub(case.disk)["Ip"]
        skew = sp.csr_matrix(([Ip, -Ip], ([TX, TY], [TY, TX])), shape=(5, 5))
        P = maps["spindle"]
        G1 = G1 + P.T @ skew @ P
        # the hub's reaction to the disk's clamp pull (physics.md "Hub reaction"): a potential, both frames
        H = disk.scale["rho_h"] * disk.units.hub_reaction_unit(disk.disk)
        hub = sp.csr_matrix((H.ravel(), ([TX, TX, TY, TY], [TX, TY, TX, TY])), shape=(5, 5))
        K2 = K2 + P.T @ hub @ P
    return sp.csr_matrix(G1), sp.csr_matrix(K2)


def assemble(system: str, case, disk, base):
    """Speed-independent matrices of the system.

    ``M`` and ``K0`` are filled on the layout's one stored pattern (:meth:`Projection.union`): value-vector
    operations, the same values as summing the sparse terms, and one pattern for both (stored zeros where
    only the other matrix has an entry), so the solvers' ``K - sigma M`` needs no sparse sum either.

    Returns
    -------
    dict
        ``M``, ``C``, ``K0``, ``maps``, ``layout``, ``ndof``, ``inertia`` (m_total, It_total).
    """
    proj = projection(system, disk, base)  # geometry only: projected unit matrices, reused between builds
    maps, n, lay = dict(proj.maps), proj.n, proj.layout
    m_terms, k_terms, extra = [], [], []
    for name, part in (("disk", disk), ("base", base)):
        if name in lay:  # T^T (D K_1) T = D T^T K_1 T: the part's scalings applied to its projected units
            sc = part.scale
            m_terms.append((proj.unit(name, "M1"), sc["rho_h"]))
            k_terms += [(proj.unit(name, "K_lap"), sc["D"]), (proj.unit(name, "K_twist"), -sc["D"] * (1 - sc["nu"]))]
    C = sp.csr_matrix((n, n))
    inertia = {}
    if "base" in lay and getattr(base, "springs", None):   # a general plate's point springs (screws on posts)
        P = maps["base"]
        S = sp.csr_matrix(P.T @ base.spring_matrix() @ P)
        k_terms.append((S, 1.0))
        extra.append(S)
    if "spindle" in lay:
        hub = case.rotor.hub(case.disk)
        r = case.rotor
        m_d, I_d = disk.mass_total(), disk.tilt_inertia()
        inertia = {"m_total": hub["mass"] + m_d, "It_total": hub["It"] + I_d}
        # z, tilt inertia of the disk come through W; radial translation of the disk is added here
        hub_mass = np.array([hub["mass"], hub["mass"] + m_d, hub["mass"] + m_d, hub["It"], hub["It"]])
        P = maps["spindle"]
        H = sp.csr_matrix(P.T @ sp.diags(hub_mass) @ P)
        L = bearing_operator(maps, base.foot_operator(case.joint) if "base" in lay else None, case.joint.l, n)
        B = sp.csr_matrix(L.T @ sp.diags([r.kz, r.kr, r.kr, r.k_theta, r.k_theta]) @ L)
        m_terms.append((H, 1.0))
        k_terms.append((B, 1.0))
        extra += [H, B]
        C = sp.csr_matrix(L.T @ sp.diags([r.cz, r.cr, r.cr, r.ctheta, r.ctheta]) @ L)
        C.eliminate_zeros()
    union = proj.union(extra)
    return dict(M=union.fill(m_terms), C=C, K0=union.fill(k_terms), maps=maps, layout=lay, ndof=n,
                inertia=inertia)
