"""How big the FE model of a case will be, known before any mesh is made.

Triangle counts of the generated meshes (``meshes.annulus.standard_annulus``,
``meshes.rectangle.rectangle``) fitted to the paper case at 1-6 mm (within 5 %):

* disk annulus: ``T = 2 A / h^2 + k 2 pi (a + b/2) / h`` (the graded boundary rings add the
  second term; ``k`` = 11.2 Morley, 33.6 Argyris, whose rings are twice as fine),
  ``V = 0.58 T``;
* baseplate grid: ``T = 2.1 La Lb / h^2``, ``V = 0.53 T``; a general plate: its gmsh mesh's own counts
  (meshed here, cached for the build).

DOFs: Morley one per vertex and edge, Argyris six per vertex and one per edge,
with ``E = V + T`` (Euler).  Peak memory measured with ``diskxval modes --model fem``
(Argyris, full system, 21 k and 68 k DOFs: 0.51 and 1.54 GB): about 22 kB per DOF
over 60 MB; 30 kB per DOF and 150 MB are used for margin.  A mesh file is counted as read.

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
BYTES_PER_DOF, BYTES_BASE = 30e3, 150e6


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
        ``dofs``, ``memory`` [bytes], ``disk_cells``, ``base_cells``.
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
            om = outline_mesh(b, case.joint, h, curve_refine=BOUNDARY_REFINE[el])
            V, T = om.p.shape[1], om.t.shape[1]
        else:
            T = 2.1 * plate_area(b) / h**2
            V = 0.53 * T
        out["base_cells"] = T
        out["dofs"] += _dofs(el, V, T)
    out["memory"] = BYTES_BASE + BYTES_PER_DOF * out["dofs"]
    return out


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
