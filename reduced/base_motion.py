"""Base excitation of the reduced model: the inertial load of a rigid support motion (issue 24).

When every support moves in ``z`` with acceleration ``a(t)`` (the drive on a shaker table, or dropped), the
absolute motion is ``r u_g + q_rel``, with ``r`` the rigid unit ``z``-translation of every part (disk ``W = 1``,
hub ``z = 1``, baseplate ``w = 1``, no slopes): the quasi-static response to a unit support motion, since every
spring (bearings, supports) sees only relative motion.  The relative coordinates obey

    ``M q_rel'' + (C + G) q_rel' + K q_rel = -(M r) a(t)``

(Craig & Kurdila, *Fundamentals of Structural Dynamics*, 2nd ed., §10.4; ``G r = 0`` because a translation has
no ``theta``-derivative).  The plate's basis functions vanish on the supports, so ``r`` is not in its span;
what the equation needs is only the generalised inertial load ``(M r)_i = int rho h phi_i dA`` of every basis
function ``phi_i`` over the parts it moves:

* disk DOFs (the elastic ``w_D`` *relative to the hub*, paper eqs. 19-20): ``rho h int R_nk cos n theta dA`` --
  the disk block's coupling to the hub's ``z`` column (that column's field is ``W = 1``), nonzero for ``n = 0``;
* hub ``z``: the disk's mass plus the hub's own (``reduced.spindle``); the tilts and ``x``, ``y``: 0;
* plate DOFs: ``rho h int phi_j dA`` over the rectangle, by tensor Gauss rules on the segments between the foot
  edges (the Legendre basis's static shapes are piecewise polynomials with knots there: exact; the beam
  functions are smooth: converged to round-off).

The modal baseplate (``reduced.plate = "modal"``) is refused: its file (``diskxval.fem.modal_export``) holds the
modes' foot averages and a grid for plots, not their participation ``int rho h phi_i dA``.

Example
-------
>>> import numpy as np
>>> from diskxval import load_case, reduced
>>> model = reduced.build(load_case("paper", ["baseplate.edges=SSSS", "reduced.plate_basis=beam",
...                                           "reduced.plate_modes=1"]), "base")
>>> p, m11 = model.case.baseplate, model.assembly.M[0, 0]      # the sine (1, 1) and its modal mass
>>> round(float(influence_load(model)[0] ** 2 / m11 / (p.rho * p.h * p.La * p.Lb) * np.pi**4 / 64), 12)
1.0
"""
from __future__ import annotations

import numpy as np

from diskxval.errors import CaseError

from .polynomials import gauss_legendre

GAUSS_POINTS = 48      #: per segment and direction: exact to degree 95 (the Legendre products reach ~40)
CHUNK = 16             #: x-lines of the plate's grid evaluated at once (memory: CHUNK * 144 * size doubles)


def influence_load(model) -> np.ndarray:
    """``M r`` of a reduced model: the generalised inertial load of a unit rigid ``z``-translation of the supports.

    Parameters
    ----------
    model : diskxval.reduced.model.ReducedModel

    Returns
    -------
    ndarray, shape (ndof,)
        [kg]: the load per unit support acceleration is ``-influence_load(model) a(t)``.

    Raises
    ------
    CaseError
        A modal baseplate (``reduced.plate = "modal"``) whose file lacks the modes' participation factors.

    Example
    -------
    >>> from diskxval import load_case, reduced
    >>> model = reduced.build(load_case("paper"), "rotor")
    >>> L = influence_load(model)
    >>> bool(abs(L[model.assembly.slices["spindle"].start] - model.case.rotor.mass) < 1e-12)   # rotor: all of it
    True
    """
    a = model.assembly
    L = np.zeros(a.ndof)
    if "disk" in a.slices:
        nd = a.disk.nd
        L[:nd] = a.disk.M[:nd, nd]      # the hub z column of the disk blocks: int rho h phi_i * 1 dA
    if "spindle" in a.slices:
        s = a.slices["spindle"].start
        L[s] = a.M[s, s]                 # disk mass (W = 1 is the z column's own field) + the hub's
    if "base" in a.slices:
        L[a.slices["base"]] = plate_participation(model.case, a.plate)
    return L


def plate_participation(case, plate_basis) -> np.ndarray:
    """``rho h int phi_j dA`` of every plate basis function [kg], shape (size,).

    Tensor Gauss-Legendre rules (:data:`GAUSS_POINTS` per segment) on the segments ``0, foot edges, L`` of each
    side, so a static foot shape's kinks at the foot edges fall between segments.

    A modal baseplate's are its file's ``participation`` (``phi^T M r`` of each mass-normalised mode, the FE's).

    Raises
    ------
    CaseError
        A modal baseplate whose file has no ``participation``.
    """
    if case.reduced.plate == "modal" or not hasattr(plate_basis, "evaluate"):
        part = getattr(plate_basis, "participation", None)
        if part is None:
            raise CaseError(f'reduced.plate_file = {case.reduced.plate_file!r}: the modal baseplate file holds no '
                            "participation factors (a 'participation' variable, phi^T M r per mode), so the "
                            "base-excitation load cannot be formed; write it again with diskxval export --baseplate-modal "
                            "(or add them), or use the FE model")
        return np.asarray(part, float)
    p, j = case.baseplate, case.joint
    x, wx = _segments_rule(p.La, j.xi, j.foot)
    y, wy = _segments_rule(p.Lb, j.zeta, j.foot)
    out = np.zeros(plate_basis.size)
    for k in range(0, x.size, CHUNK):
        xs = x[k:k + CHUNK]
        X, Y = np.meshgrid(xs, y, indexing="ij")
        w = (wx[k:k + CHUNK, None] * wy[None, :]).ravel()
        out += w @ plate_basis.evaluate(X.ravel(), Y.ravel())
    return p.rho * p.h * out


def _segments_rule(L: float, centre: float, side: float):
    """Gauss points and weights on ``[0, L]`` split at the foot's edges (or its centre, a point foot)."""
    cuts = [centre - 0.5 * side, centre + 0.5 * side] if side > 0 else [centre]
    knots = [0.0] + [c for c in cuts if 1e-9 * L < c < L * (1 - 1e-9)] + [L]
    pts = [gauss_legendre(lo, hi, GAUSS_POINTS) for lo, hi in zip(knots[:-1], knots[1:]) if hi > lo]
    return np.concatenate([q for q, _ in pts]), np.concatenate([w for _, w in pts])


def moving_mass(model) -> float:
    """``r^T M r`` of the continuum [kg]: the mass a rigid support motion carries (disk, hub, baseplate).

    The target of the effective-mass sum rule ``sum_i (phi_i^T M r)^2 -> r^T M r`` (mass-normalised modes): met
    exactly by the rotor on its bearings (``r`` in the span), approached as plate and disk functions are added
    (the supported bases vanish where ``r`` does not).

    Example
    -------
    >>> from diskxval import load_case, reduced
    >>> case = load_case("paper")
    >>> round(moving_mass(reduced.build(case, "rotor")), 9) == round(case.rotor.mass, 9)
    True
    """
    a, case = model.assembly, model.case
    total = 0.0
    if "disk" in a.slices:
        nd = a.disk.nd
        total += float(a.disk.M[nd, nd])              # int rho h dA over the annulus (Gauss: exact)
    if "spindle" in a.slices:
        total += float(case.rotor.hub(case.disk)["mass"])
    if "base" in a.slices:
        p = case.baseplate
        total += p.rho * p.h * p.La * p.Lb
    return total
