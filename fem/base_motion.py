"""Base excitation of the FE model: the inertial load of a rigid support motion (issue 24).

Every support moving in ``z`` with acceleration ``a(t)`` makes the absolute motion ``r_full u_g + T q_rel``: ``T``
the coupling's maps from the free (global) DOFs to each part's full DOF vector (:mod:`diskxval.fem.coupling`:
the disk's clamp DOFs follow the hub, the plate's supported DOFs are zero or, for a general plate, the
reduction ``R``), and ``r_full`` the rigid unit translation -- 1 on every transverse-displacement DOF ``u`` of
the disk and the baseplate, 0 on the slopes, curvatures (Argyris) and facet normal slopes (Morley), the hub's
``z`` = 1.  It is the quasi-static response to a unit support motion (every spring and support sees relative
motion only), so the relative DOFs obey

    ``M q_rel'' + (C + G) q_rel' + K q_rel = -T^T M_full r_full a(t)``

(Craig & Kurdila, *Fundamentals of Structural Dynamics*, 2nd ed., §10.4).  ``M_full`` is each part's consistent
mass on its full DOFs (``rho h M_1``) plus the hub's own mass on ``z``; the disk's mass reaches the hub's ``z``
through its map (``W = z + ...``), as it does in the assembled ``M``.

Example
-------
>>> import numpy as np
>>> from diskxval import fem, load_case
>>> model = fem.build(load_case("paper", ["fem.mesh_size=8e-3", "fem.element=morley"]), "rotor")
>>> L = influence_load(model)
>>> z = model.layout["spindle"][0]
>>> bool(abs(L[z] - moving_mass(model)) < 1e-12 * L[z])      # the rotor's z carries all its mass
True
"""
from __future__ import annotations

import numpy as np


def _translation(part) -> np.ndarray:
    """``r_full`` of one plate part: 1 on its nodal ``u`` DOFs, 0 on every derivative DOF."""
    r = np.zeros(part.basis.N)
    r[part.basis.nodal_dofs[0]] = 1.0
    return r


def _part_loads(model):
    """``(map, M_full r_full)`` of each plate part of the system."""
    for name, part in (("disk", model.disk), ("base", model.base)):
        if part is not None and name in model.maps:
            yield model.maps[name], part.scale["rho_h"] * (part.units.M1 @ _translation(part))


def influence_load(model) -> np.ndarray:
    """``T^T M_full r_full`` of an FE model on its free DOFs [kg] (module docstring).

    Parameters
    ----------
    model : diskxval.fem.model.FEModel

    Returns
    -------
    ndarray, shape (ndof,)
        The load per unit support acceleration is ``-influence_load(model) a(t)``.
    """
    L = np.zeros(model.ndof)
    for T, Mr in _part_loads(model):
        L += T.T @ Mr
    if "spindle" in model.maps:
        hub = model.case.rotor.hub(model.case.disk)["mass"]
        L += hub * np.asarray(model.maps["spindle"][0].toarray()).ravel()   # the hub's own mass on z
    return L


def moving_mass(model) -> float:
    """``r_full^T M_full r_full`` [kg]: the FE mass a rigid support motion carries (its polygonal disk and plate,
    the hub), the target of the effective-mass sum rule.  The sum over *all* the free DOFs' modes is
    ``L^T M^-1 L``, short of this by the consistent mass the supports hold (a share that vanishes with the mesh).

    Example
    -------
    >>> from diskxval import fem, load_case
    >>> model = fem.build(load_case("paper", ["fem.mesh_size=8e-3", "fem.element=morley"]), "base")
    >>> p = model.case.baseplate
    >>> round(moving_mass(model) / (p.rho * p.h * p.La * p.Lb), 12)    # the rectangle's mass, exactly
    1.0
    """
    total = 0.0
    for name, part in (("disk", model.disk), ("base", model.base)):
        if part is not None and name in model.maps:
            r = _translation(part)
            total += float(part.scale["rho_h"] * (r @ (part.units.M1 @ r)))
    if "spindle" in model.maps:
        total += float(model.case.rotor.hub(model.case.disk)["mass"])
    return total
