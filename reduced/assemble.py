"""Global matrices of a system (paper eqs. 24-29), assembled once per model.

``q = [q_D, q_S, q_B]`` (eq. 24), keeping only the parts the system has.  The
speed-independent pieces are stored so that, at a speed ``Omega``::

    M,  C,  G = Omega G1,  K = K0 + Omega^2 K2

``K2`` holds the membrane stiffening (eqs. 4-7), the kinetic softening (eq. 14) and the
hub's reaction to the disk's clamp pull (docs/physics.md "Hub reaction");
``G1`` the disk's and hub's gyroscopic terms (eqs. 14-15).

Harmonics ``n >= 2`` of the disk touch neither the hub nor the baseplate (the hub
is rigid and the joint acts on ``z`` and the tilts only), so each forms its own
exactly decoupled *group*; the eigen-solver works group by group.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from diskxval.errors import CaseError

from .plate import build_plate
from .cache import LRU, frozen
from .disk import build_disk
from .joint import joint_matrices
from .spindle import hub_matrices, hub_reaction


DISKS = LRU("disk blocks", 64)
MODAL = LRU("modal baseplate files", 8)   #: (file, count, foot, residual) -> ModalPlate   #: (disk, diameters, radial) -> DiskBlocks (read-only, shared by models)


@dataclass
class Assembly:
    """Speed-independent matrices, DOF layout and decoupled groups of one system."""
    system: str
    M: np.ndarray
    G1: np.ndarray
    K0: np.ndarray
    K2: np.ndarray
    C: np.ndarray
    K2_stress: np.ndarray
    disk: object = None       #: DiskBlocks or None
    plate: object = None      #: PlateBasis or None
    slices: dict = field(default_factory=dict)  #: "disk", "spindle", "base" -> slice
    groups: list = field(default_factory=list)  #: index arrays of decoupled DOF groups
    dof_names: list = field(default_factory=list)

    @property
    def ndof(self) -> int:
        """Number of generalised coordinates."""
        return self.M.shape[0]

    def matrices(self, omega: float):
        """``M, C, G, K`` at spin ``omega`` [rad/s]."""
        return self.M, self.C, omega * self.G1, self.K0 + omega**2 * self.K2


def assemble(case, system: str) -> Assembly:
    """Build the system's matrices from the case.

    Parameters
    ----------
    case : diskxval.Case
    system : str
        ``"disk"``, ``"base"``, ``"rotor"`` or ``"full"`` (already validated).

    Returns
    -------
    Assembly
    """
    has_disk = system in ("disk", "rotor", "full")
    has_spindle = system in ("rotor", "full")
    has_base = system in ("base", "full")
    st = case.reduced
    db = disk_blocks(case.disk, st.diameters, st.radial) if has_disk else None
    pb = plate_model(case, st.plate_modes) if has_base else None
    nd = db.nd if db else 0
    ns = 5 if has_spindle else 0
    P = pb.size if pb else 0
    n = nd + ns + P
    M, G1, K0, K2, C, K2s = (np.zeros((n, n)) for _ in range(6))
    if db is not None:
        sl = slice(0, nd + ns)
        M[sl, sl] += db.M[:nd + ns, :nd + ns]
        G1[sl, sl] += db.G1[:nd + ns, :nd + ns]
        K0[sl, sl] += db.Kb[:nd + ns, :nd + ns]
        K2[sl, sl] += db.K2[:nd + ns, :nd + ns]
        K2s[sl, sl] += db.K2_stress[:nd + ns, :nd + ns]
    if has_spindle:
        sl = slice(nd, nd + 5)
        Mh, Gh = hub_matrices(case.rotor, case.disk)
        M[sl, sl] += Mh
        G1[sl, sl] += Gh
        K2[sl, sl] += hub_reaction(case.disk)  # potential energy: not in K2_stress (the disk's own membrane part)
        avg = pb.patch_average(case.joint.xi, case.joint.zeta, case.joint.foot) if pb else None
        Kj, Cj = joint_matrices(case.rotor, case.joint, avg)
        if getattr(pb, "residual", None) is not None and np.any(pb.residual):
            # the left-out plate modes' static share at the foot, in series with the bearings (reduced/modal_plate.py)
            from .joint import relative_motion
            from .modal_plate import residual_stiffness
            r = case.rotor
            k = np.array([r.kz, r.kr, r.kr, r.k_theta, r.k_theta])
            Kj = Kj + residual_stiffness(relative_motion(case.joint, avg), relative_motion(case.joint, np.eye(3))[:, 5:],
                                         k, pb.residual)
        sj = slice(nd, n)
        K0[sj, sj] += Kj
        C[sj, sj] += Cj
    if pb is not None:
        sl = slice(nd + ns, n)
        M[sl, sl] += pb.M
        K0[sl, sl] += pb.K
    slices = {}
    names = []
    if db:
        slices["disk"] = slice(0, nd)
        names += [f"{'C' if d.trig == 'cos' else 'S'}{d.n},{d.k}" for d in db.dofs]
    if has_spindle:
        slices["spindle"] = slice(nd, nd + 5)
        names += ["z", "x", "y", "theta_x", "theta_y"]
    if pb:
        slices["base"] = slice(nd + ns, n)
        names += list(pb.names)
    groups = _groups(db, nd, n, has_spindle)
    return Assembly(system, M, G1, K0, K2, C, K2s, db, pb, slices, groups, names)


def plate_model(case, count):
    """The baseplate's model: the Ritz basis of ``reduced.plate_basis`` or (``reduced.plate = "modal"``) the
    file's modes (:mod:`diskxval.reduced.modal_plate`), ``count`` of them."""
    st = case.reduced
    if st.plate == "modal":
        if not st.plate_file:
            raise CaseError('reduced.plate = "modal": reduced.plate_file is required (a modal baseplate file, '
                            "written by diskxval.fem.modal_export or another FE program; docs/baseplates.md)")
        from .modal_plate import read_modal_plate
        return MODAL.get((st.plate_file, str(count), case.joint, st.residual, case.baseplate),
                         lambda: read_modal_plate(st.plate_file, count, case.joint, st.residual, plate=case.baseplate))
    return build_plate(case.baseplate, count, st.plate_basis, case.joint)


def disk_blocks(disk, diameters: int, radial: int):
    """:func:`reduced.disk.build_disk`, reused for an equal disk and settings (its only inputs).

    Example
    -------
    >>> from diskxval import load_case
    >>> d = load_case("paper").disk
    >>> disk_blocks(d, 2, 3) is disk_blocks(d, 2, 3)
    True
    """
    def make():
        db = build_disk(disk, diameters, radial)
        frozen(db.M, db.G1, db.Kb, db.K2, db.K2_stress)
        return db
    return DISKS.get((disk, int(diameters), int(radial)), make)


def _groups(db, nd: int, n: int, has_spindle: bool) -> list:
    """Exactly decoupled DOF groups: each disk harmonic, except that n = 0, 1 join the hub and plate."""
    if db is None:
        return [np.arange(n)]
    harm = np.array([d.n for d in db.dofs])
    groups = []
    if has_spindle:
        groups.append(np.concatenate([np.flatnonzero(harm <= 1), np.arange(nd, n)]))
        start = 2
    else:
        start = 0
    for h in range(start, int(harm.max()) + 1 if harm.size else 0):
        groups.append(np.flatnonzero(harm == h))
    return [g for g in groups if g.size]
