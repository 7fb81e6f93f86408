"""How big the FE model of a case will be, known before any mesh is made.

Triangle counts of the generated meshes (``meshes.annulus.standard_annulus``,
``meshes.rectangle.rectangle``) fitted to the paper case at 1-6 mm (within 5 %):

* disk annulus: ``T = 2 A / h^2 + k 2 pi (a + b/2) / h`` (the graded boundary rings add the
  second term; ``k`` = 11.2 Morley, 33.6 Argyris, whose rings are twice as fine),
  ``V = 0.58 T``;
* baseplate grid: ``T = 2.1 La Lb / h^2``, ``V = 0.53 T``; a general plate: its gmsh mesh's own counts
  (meshed here, cached for the build).

DOFs: Morley one per vertex and edge, Argyris six per vertex and one per edge,
with ``E = V + T`` (Euler).  Peak memory (``benchmarks/bench_large.py``: one process per model, 30 modes,
the hdd35-cast case's plate and drive, 50 k to 1.06 M DOFs) is ``BYTES_BASE + BYTES_PER_DOF[element] DOFs``,
plus ``SPIN_BYTES_PER_DOF DOFs`` for a system with the disk (the guard covers its spinning solve, the larger),
plus, for the full system, ``BYTES_PER_FOOT_PAIR n_f^2``: the bearings couple every one of the ``n_f`` DOFs of
the foot patch to every other (the joint's averages, ``L^T k L``), a dense block the system matrices store and
the factorisations fill.  Measured estimate / peak: 1.04-1.09 (base), 1.0-1.1 (full, spinning), up to 1.9 (full
at rest).  A mesh file is counted as read.

Example
-------
>>> from diskxval import load_case
>>> est = estimate(load_case("paper"), "full")
>>> 20e3 < est["dofs"] < 25e3          # measured 21359 DOFs for Argyris at 2 mm
True
"""
from __future__ import annotations

from diskxval.plate_geometry import plate_area

import math

from diskxval.limits import refuse_if_too_big

RING_FACTOR = {"morley": 11.2, "argyris": 33.6}
BYTES_PER_DOF = {"morley": 7e3, "argyris": 20e3}   #: measured 5.4-6.6 kB (Morley), 18-18.2 kB (Argyris), base system
BYTES_BASE = 250e6                                 #: the interpreter with numpy, scipy, scikit-fem, MKL loaded
BYTES_PER_FOOT_PAIR = 120.0                        #: the dense foot block: stored twice (K, M), factored (108-118 B)
SPIN_BYTES_PER_DOF = 24e3                          #: a system with the disk, solved spinning: 18-23 kB more per DOF


def _dofs(element: str, V: float, T: float) -> float:
    E = V + T
    return (V + E) if element == "morley" else (6 * V + E)


def _user_part(case):
    if not case.fem.mesh:
        return None
    from .geometry import user_mesh
    role, p, t = user_mesh(case)
    return role, p.shape[1], t.shape[1]


def estimate(case, system: str) -> dict:
    """Estimated triangles, DOFs and peak memory of the FE model of ``system``.

    Parameters
    ----------
    case : diskxval.Case
    system : str

    Returns
    -------
    dict
        ``dofs``, ``memory`` [bytes], ``disk_cells``, ``base_cells``; ``foot_dofs`` (system ``full``).
    """
    h, el = case.fem.mesh_size, case.fem.element
    d, b = case.disk, case.baseplate
    user = _user_part(case)
    out = {"dofs": 0.0, "disk_cells": 0.0, "base_cells": 0.0}
    if system in ("disk", "rotor", "full"):
        if user and user[0] == "disk":
            V, T = user[1], user[2]
        else:
            T = 2 * math.pi * (d.b**2 - d.a**2) / h**2 + \
                RING_FACTOR[el] * 2 * math.pi * (d.a + d.b / 2) / h
            V = 0.58 * T
        out["disk_cells"] = T
        out["dofs"] += _dofs(el, V, T) + (5 if system != "disk" else 0)
    if system in ("base", "full"):
        if user and user[0] == "base":
            V, T = user[1], user[2]
        elif b.shape != "rectangle":
            # a general plate: its gmsh mesh itself (cached for the build; refined at the foot, screws and circles,
            # which an area formula misses by 3-5x)
            from diskxval.meshes.outline import outline_mesh
            from .geometry import BOUNDARY_REFINE
            if b.shape == "mesh":   # a user's mesh file: counted as read
                from diskxval.meshes.mesh_file import read_mesh_file
                om = read_mesh_file(b.mesh)
            else:
                om = outline_mesh(b, case.joint, h, curve_refine=BOUNDARY_REFINE[el])
            V, T = om.p.shape[1], om.t.shape[1]
            T_foot = _cells_in_foot(om, case.joint)
        else:
            T = 2.1 * plate_area(b) / h**2
            V = 0.53 * T
            T_foot = 2.1 * case.joint.foot**2 / h**2
        out["base_cells"] = T
        out["dofs"] += _dofs(el, V, T)
        if system == "full":   # the bearings' dense block over the foot patch's DOFs
            out["foot_dofs"] = _dofs(el, 0.5 * T_foot, T_foot)
    spin = SPIN_BYTES_PER_DOF if system != "base" else 0.0   # the guard covers a spinning solve
    out["memory"] = (BYTES_BASE + (BYTES_PER_DOF[el] + spin) * out["dofs"]
                     + BYTES_PER_FOOT_PAIR * out.get("foot_dofs", 0.0) ** 2)
    return out


def _cells_in_foot(om, joint) -> float:
    """Cells of a plate mesh whose centroid lies in the square foot patch."""
    c = om.p[:, om.t].mean(axis=1)
    a = joint.foot / 2
    return float(((abs(c[0] - joint.xi) < a) & (abs(c[1] - joint.zeta) < a)).sum())


def check_size(case, system: str) -> dict:
    """Refuse (``CaseError``, exit 2) an FE model too large for the limit, before meshing.

    Parameters
    ----------
    case : diskxval.Case
    system : str

    Returns
    -------
    dict
        The estimate (:func:`estimate`).
    """
    est = estimate(case, system)
    what = (f"fem.mesh_size = {case.fem.mesh_size:g} m ({case.fem.element}, system {system})"
            if not case.fem.mesh else f"fem.mesh = {case.fem.mesh!r}")
    refuse_if_too_big("fem", "fem.max_dofs", est["dofs"], est["memory"], case.fem.max_dofs, what)
    return est
