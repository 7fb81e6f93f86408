"""The baseplate as a modal model read from a file (component mode synthesis, issue 23 part 4; docs/baseplates.md).

``reduced.plate = "modal"``: the plate's generalised coordinates are the modal coordinates ``eta`` of the
file's lowest ``reduced.plate_modes`` modes, so ``M_B = I`` and ``K_B = diag(omega^2)``; the joint sees the
foot averages ``Phi`` (3 x N) of the mass-normalised shapes, as it sees a Ritz basis's.  The modes left out
are not lost: their static share at the foot, the residual flexibility ``G_r = G - Phi diag(omega^-2) Phi^T``
(MacNeal), is a massless compliance in series with the bearings.  Its three foot DOFs ``u_r`` (foot motion
``Phi eta + u_r``, stiffness ``G_r^-1``) carry no inertia and are condensed exactly:

    K_eff = K_aa - J_a^T k J_r G_r (I + J_r^T k J_r G_r)^-1 J_r^T k J_a

(``J`` the bearing relative motions of :func:`reduced.joint.relative_motion`, ``a`` the other DOFs), which needs
no inverse of ``G_r`` (it may be singular).  The dampers act on the modal part only.

``reduced/`` never imports ``fem/``: the file comes from any FE program (``diskxval.fem.modal_export`` writes it
from diskxval's own).

Example
-------
>>> import numpy as np
>>> G = np.diag([1e-5, 1e-2, 1e-2]); k = np.array([1e6, 1e6, 1e6, 10.0, 10.0])
>>> Ja = np.hstack([np.eye(5), np.zeros((5, 1))]); from diskxval.reduced.joint import relative_motion
>>> class J: l = 0.0
>>> Jr = relative_motion(J, np.eye(3))[:, 5:]
>>> dK = residual_stiffness(Ja, Jr, k, G)
>>> bool(dK[0, 0] < 0) and round(1e6 + dK[0, 0]) == round(1 / (1e-6 + 1e-5))   # kz in series with G_r[w, w]
True
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from diskxval.errors import CaseError

from diskxval.plate_geometry import MODAL_FORMAT as FORMAT, MODAL_VERSION as VERSION
MASS_TOL = 1e-6       #: |phi^T M phi - 1| accepted (mass-normalised shapes)
FOOT_TOL = 1e-9       #: the file's foot must be the case's (metres)


@dataclass
class ModalPlate:
    """The kept modes of a modal baseplate file (module docstring): ``size``, ``names``, ``M``, ``K``,
    ``evaluate_on``, ``patch_average`` as the Ritz bases give them, and ``residual`` (3 x 3)."""
    frequency_hz: np.ndarray
    foot: np.ndarray                #: (3, N) foot averages of w, w_x, w_y
    residual: np.ndarray            #: (3, 3) residual flexibility of the modes left out
    grid: tuple                     #: (x, y, w[x, y, mode]) for observation
    source: str = ""
    names: list = field(default_factory=list)
    #: (N,) ``phi^T M r`` per kept mode [sqrt(kg)] (base excitation); None when the file has none
    participation: np.ndarray | None = None

    @property
    def size(self) -> int:
        return self.foot.shape[1]

    @property
    def M(self) -> np.ndarray:
        return np.eye(self.size)

    @property
    def K(self) -> np.ndarray:
        return np.diag((2 * np.pi * self.frequency_hz) ** 2)

    def patch_average(self, xi, zeta, foot) -> np.ndarray:
        """The file's foot averages (checked against the case's foot when read)."""
        return self.foot

    def evaluate_on(self, x, y) -> np.ndarray:
        """``w`` of each kept mode at points (bilinear in the file's grid; 0 outside the grid), (npoints, N).

        The file's grid is NaN off the plate.  A grid node off the plate takes the value of the nearest node on it
        before interpolating, so a point on the plate within a cell of a free edge or hole reads the plate's own
        field (taking those nodes as 0 instead faded ``w`` to 0 over that cell: wrong MAC, labels and pictures at
        every free edge)."""
        return self._interpolator()(np.column_stack([np.ravel(x), np.ravel(y)]))

    def _interpolator(self):
        if getattr(self, "_interp", None) is None:
            from scipy.interpolate import RegularGridInterpolator
            gx, gy, w = self.grid
            self._interp = RegularGridInterpolator((gx, gy), filled_grid(w), bounds_error=False, fill_value=0.0)
        return self._interp


def filled_grid(w: np.ndarray) -> np.ndarray:
    """``w[x, y, mode]`` with every NaN node given the value of the nearest non-NaN node (of mode 0's mask).

    Example
    -------
    >>> w = np.array([[1.0, np.nan], [2.0, 3.0]])[:, :, None]
    >>> filled_grid(w)[:, :, 0].tolist()
    [[1.0, 1.0], [2.0, 3.0]]
    """
    from scipy.ndimage import distance_transform_edt
    bad = np.isnan(w[:, :, 0])
    if not bad.any() or bad.all():
        return np.nan_to_num(w)
    _, (ix, iy) = distance_transform_edt(bad, return_indices=True)
    return np.nan_to_num(w[ix, iy, :])


def read_modal_plate(path, count, joint, residual: bool = True, name: str = "reduced.plate_file",
                     plate=None) -> ModalPlate:
    """Read and check a modal baseplate file; keep its lowest ``count`` modes (``"auto"`` or larger: all).

    Raises
    ------
    CaseError
        A missing or unreadable file, another format or version, unnormalised shapes, fewer modes than
        asked, or a foot other than the case's -- one line naming the file.
    """
    import xarray as xr
    p = Path(path)
    if not p.is_file():
        raise CaseError(f"{name} = {str(path)!r}: no such file (write one with diskxval.fem.modal_export)")
    try:
        with xr.open_dataset(p, engine="scipy") as ds:
            ds = ds.load()
    except Exception as exc:  # noqa: BLE001 - any reader failure is the user's file, one line
        raise CaseError(f"{name} = {str(path)!r}: not a readable NetCDF file ({type(exc).__name__})") from None
    if ds.attrs.get("format") != FORMAT or int(ds.attrs.get("version", -1)) != VERSION:
        raise CaseError(f"{name} = {str(path)!r}: format {ds.attrs.get('format')!r} version "
                        f"{ds.attrs.get('version')!r}; expected {FORMAT!r} version {VERSION}")
    mm = ds["modal_mass"].values
    if np.any(np.abs(mm - 1) > MASS_TOL):
        k = int(np.argmax(np.abs(mm - 1)))
        raise CaseError(f"{name} = {str(path)!r}: mode {k} has modal mass {mm[k]:.6g}; expected mass-normalised "
                        f"shapes (1 within {MASS_TOL:g})")
    have = ds.sizes["mode"]
    n = have if isinstance(count, str) else int(count)
    if n > have:
        raise CaseError(f"reduced.plate_modes = {n}: the file {str(path)!r} holds {have} modes; expected <= {have}")
    for key, val in (("foot_xi", joint.xi), ("foot_zeta", joint.zeta), ("foot_side", joint.foot)):
        if abs(float(ds.attrs.get(key, np.nan)) - val) > FOOT_TOL:
            raise CaseError(f"{name} = {str(path)!r}: written for {key} = {ds.attrs.get(key)!r}, the case has "
                            f"{val!r}; expected the case's foot")
    written = ds.attrs.get("baseplate")
    if plate is not None and written is not None:
        from diskxval.plate_geometry import plate_fingerprint
        if written != plate_fingerprint(plate):
            raise CaseError(f"{name} = {str(path)!r}: written for another [baseplate] (fingerprint {written}, the "
                            f"case's {plate_fingerprint(plate)}); expected the file of this plate (write it again)")
    f = ds["frequency_hz"].values[:n]
    phi = ds["foot_shape"].values[:, :n]
    G = ds["static_flexibility"].values
    res = G - (phi / (2 * np.pi * f) ** 2) @ phi.T if residual else np.zeros((3, 3))
    part = ds["participation"].values[:n] if "participation" in ds else None
    return ModalPlate(f, phi, 0.5 * (res + res.T), (ds["x"].values, ds["y"].values, ds["grid_w"].values[:, :, :n]),
                      str(ds.attrs.get("source", "")), [f"mode {k + 1}" for k in range(n)], part)


def residual_stiffness(Ja, Jr, k, G) -> np.ndarray:
    """The condensed bearing stiffness correction of a residual flexibility ``G`` at the foot (module docstring).

    Parameters
    ----------
    Ja : ndarray, shape (5, m)
        Bearing relative motions on the model's DOFs ``[q_S, eta]``.
    Jr : ndarray, shape (5, 3)
        Their dependence on the residual foot motion ``u_r`` (foot averages ``w, w_x, w_y``).
    k : ndarray, shape (5,)
        Bearing stiffnesses.
    G : ndarray, shape (3, 3)

    Returns
    -------
    ndarray, shape (m, m)
    """
    B = Jr.T @ (k[:, None] * Jr)
    Kar = Ja.T @ (k[:, None] * Jr)               # (m, 3)
    X = G @ np.linalg.solve(np.eye(3) + B @ G, Kar.T)
    return -Kar @ X
