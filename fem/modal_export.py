"""A baseplate's modal model from the FE, for the reduced model's component mode synthesis (issue 23, part 4).

The file holds what the reduced model's joint needs of a baseplate, and nothing of the FE:

* ``frequency_hz`` (mode): natural frequencies of the baseplate alone (its supports, no rotor);
* ``foot_shape`` (dof, mode): the mass-normalised shapes' foot-patch averages of ``w``, ``w_x``, ``w_y``
  (the rows of the joint, :meth:`diskxval.fem.baseplate.BasePart.foot_operator`), units ``1/sqrt(kg)``,
  ``1/(m sqrt(kg))``;
* ``modal_mass`` (mode): ``phi^T M phi`` of the shapes as written (1: checked by the reader);
* ``static_flexibility`` (dof, dof_load): the foot's static compliance ``G = L K^-1 L^T`` [m/N, 1/N, ...];
  the reader subtracts the kept modes' share ``sum phi phi^T / omega^2`` to get the residual flexibility
  (MacNeal's correction of the truncation);
* ``grid_w`` (x, y, mode): each shape's ``w`` on a grid over the plate's bounding box (NaN off the plate),
  for plots and the MAC;
* ``participation`` (mode, optional for a reader): ``phi^T M r``, each shape's participation in a rigid ``z``
  translation of the supports [sqrt(kg)] (:func:`diskxval.fem.base_motion.influence_load`), for base excitation
  and shock (its square is the mode's effective mass).

Attributes: ``format = "diskxval-baseplate-modal"``, ``version``, ``source``, the foot, and the FE settings.
NetCDF through xarray (SciPy's NetCDF-3 writer, no extra library). docs/baseplates.md describes how to write
the same file from ANSYS or NASTRAN output.

Example
-------
>>> from diskxval import load_case
>>> ds = baseplate_modal(load_case("paper", ["fem.mesh_size=6e-3", "fem.element=morley"]), 4, grid=8)
>>> ds.attrs["format"], ds.sizes["mode"], ds["foot_shape"].shape
('diskxval-baseplate-modal', 4, (3, 4))
"""
from __future__ import annotations

import numpy as np
import scipy.sparse.linalg as spla

from diskxval.errors import CaseError

from diskxval.plate_geometry import MODAL_FORMAT as FORMAT, MODAL_VERSION as VERSION
FOOT_DOFS = ("w", "w_x", "w_y")


def baseplate_modal(case, n_modes: int, grid: int = 60):
    """The baseplate's modal model (module docstring) as an ``xarray.Dataset``.

    Parameters
    ----------
    case : diskxval.Case
        Its baseplate (any shape), joint (the foot) and FE settings.
    n_modes : int
        Modes written (the lowest).
    grid : int
        Points per side of the ``grid_w`` grid.

    Returns
    -------
    xarray.Dataset

    Raises
    ------
    CaseError
        A plate without supports (its static flexibility does not exist: rigid-body modes).
    """
    import xarray as xr
    from .model import build
    from diskxval.plate_geometry import on_plate, plate_box, plate_fingerprint
    model = build(case, "base")
    if model.base.floating:
        raise CaseError("baseplate: no supports, so no static flexibility at the foot (rigid-body modes); a modal "
                        "baseplate needs a supported plate")
    modes = model.solve(0.0, n_modes=n_modes)
    k = min(n_modes, len(modes))
    V = np.real(modes.vectors[:, :k])
    M, _, _, K = model.matrices(0.0)
    L = (model.base.foot_operator(case.joint) @ model.maps["base"]).toarray()   # (3, n): foot averages
    phi = L @ V
    mm = np.einsum("ij,ij->j", V, M @ V)
    from .base_motion import influence_load
    part = V.T @ influence_load(model)
    G = L @ spla.splu(K.tocsc()).solve(np.ascontiguousarray(L.T))
    x0, y0, x1, y1 = plate_box(case.baseplate)
    gx, gy = np.linspace(x0, x1, grid), np.linspace(y0, y1, grid)
    X, Y = np.meshgrid(gx, gy, indexing="ij")
    w = np.full((grid * grid, k), np.nan)
    keep = on_plate(case.baseplate, X.ravel(), Y.ravel())
    w[keep] = np.real(modes.base_w(X.ravel()[keep], Y.ravel()[keep])[:, :k])
    j = case.joint
    return xr.Dataset(
        {"frequency_hz": ("mode", np.asarray(modes.frequency_hz[:k], float), {"units": "Hz"}),
         "foot_shape": (("dof", "mode"), phi, {"units": "1/sqrt(kg), 1/(m sqrt(kg)), 1/(m sqrt(kg))"}),
         "modal_mass": ("mode", mm, {"units": "1 (mass-normalised)"}),
         "static_flexibility": (("dof", "dof_load"), 0.5 * (G + G.T), {"units": "m/N; rad/N; m/(N m); rad/(N m)"}),
         "grid_w": (("x", "y", "mode"), w.reshape(grid, grid, k), {"units": "1/sqrt(kg)"}),
         "participation": ("mode", part, {"units": "sqrt(kg)"})},
        coords={"mode": np.arange(k), "dof": list(FOOT_DOFS), "dof_load": list(FOOT_DOFS),
                "x": ("x", gx, {"units": "m"}), "y": ("y", gy, {"units": "m"})},
        attrs={"format": FORMAT, "version": VERSION, "source": f"diskxval FE ({case.fem.element}, "
               f"{case.fem.mesh_size * 1e3:g} mm)", "foot_xi": j.xi, "foot_zeta": j.zeta, "foot_side": j.foot,
               "baseplate": plate_fingerprint(case.baseplate),
               "description": "baseplate alone (its supports, no rotor): modes, foot-patch averages of the "
                              "mass-normalised shapes, static flexibility at the foot (docs/baseplates.md)"})


def write_baseplate_modal(case, path, n_modes: int, grid: int = 60) -> str:
    """Write :func:`baseplate_modal` to ``path`` (NetCDF) atomically; returns the path."""
    from diskxval.io import atomic_path
    ds = baseplate_modal(case, n_modes, grid)
    with atomic_path(path) as tmp:
        ds.to_netcdf(tmp, engine="scipy")
    return str(path)
