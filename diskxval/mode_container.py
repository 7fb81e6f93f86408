"""``Modes``: the one result type both models return (the container; built by :mod:`diskxval.mode_normalise`).

Observed quantities (SI): disk ``w(r, theta)`` = absolute transverse displacement of the disk
mid-plane in the space-fixed frame (rigid hub motion included); baseplate ``w(x, y)``; spindle
``(z, x, y, theta_x, theta_y)``.  Shapes are read only through the model's :class:`Observer`,
never from raw DOFs.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import Any, Mapping, Optional, Protocol

import numpy as np
import scipy.sparse as sp

from .case import Case
from .io import atomic_write_text, jsonable

PARTS = ("disk", "rocking", "axial", "baseplate")
SPINDLE_DOFS = ("z", "x", "y", "theta_x", "theta_y")


class Observer(Protocol):
    """Maps a model's DOF vectors to physical displacements (linear maps).

    Each method returns a dense array or scipy sparse matrix of shape
    ``(npoints, ndof)``, or ``None`` when the system has no such part.
    """

    ndof: int

    def disk(self, r: np.ndarray, theta: np.ndarray): ...

    def base(self, x: np.ndarray, y: np.ndarray): ...

    def spindle(self): ...


#: relative tolerance on the part's edges (mesh nodes computed by hypot sit within round-off of them)
EDGE_TOL = 1e-9


def _observed_or(zeros, mat, vectors):
    """The observer's field, or ``zeros`` where the system has no such part."""
    out = apply_matrix(mat, vectors)
    return zeros if out is None else out


def apply_matrix(mat, vectors):
    if mat is None:
        return None
    if isinstance(mat, np.ndarray) and not np.iscomplexobj(mat) and np.iscomplexobj(vectors):
        # real map, complex vectors: two real products, written into the result's parts, are ~2-4x cheaper than
        # promoting the map to complex (the FE's projected modes Q Y: a 90 MB copy of Q on the paper drive)
        out = np.empty((mat.shape[0],) + vectors.shape[1:], complex)
        out.real = mat @ np.ascontiguousarray(vectors.real)
        out.imag = mat @ np.ascontiguousarray(vectors.imag)
        return out
    return sparse_product(mat, vectors)


def sparse_product(A, X) -> np.ndarray:
    """``A @ X``; a real sparse ``A`` times a complex block ``X`` as one real product on ``X``'s interleaved parts.

    SciPy would first copy ``A`` to complex; ``(a + 0i)(x + iy) = ax + i ay`` exactly, so the result is the same
    numbers (bitwise) without the copy (measured: docs/fem.md, "Complete spectra").

    Example
    -------
    >>> import scipy.sparse as sp
    >>> sparse_product(sp.csr_matrix([[2.0, 0.0], [1.0, 1.0]]), np.array([[1j], [1.0]])).tolist()
    [[2j], [(1+1j)]]
    """
    if getattr(X, "ndim", 0) == 2 and np.iscomplexobj(X) and sp.issparse(A) and not np.iscomplexobj(A.data):
        Xc = np.ascontiguousarray(X, np.complex128)
        return np.asarray(A @ Xc.view(np.float64)).view(np.complex128)
    return np.asarray(A @ X)


@dataclass(frozen=True)
class Modes:
    """Eigen-solution of one system at one speed, from one model.

    Attributes
    ----------
    model : str
        ``"reduced"`` or ``"fem"``.
    system : str
        ``"disk"``, ``"base"``, ``"rotor"`` or ``"full"``.
    speed_rpm : float
        Spin speed [rpm].
    eigenvalues : ndarray of complex
        ``lambda = -sigma + i omega`` [rad/s], ``omega >= 0``, sorted by ``omega``.
    vectors : ndarray of complex, shape (ndof, nmodes)
        Displacement eigenvectors, ``v^H M v = 1``, phase-normalised.
    energy : ndarray, shape (nmodes, 4)
        Kinetic-energy shares of disk (elastic), rocking (tilt and radial),
        axial and baseplate; rows sum to 1.
    labels : tuple of ModeLabel
    frame : str
        ``"space"`` (default) or ``"rotating"``.
    info : dict
        DOFs and settings from the model; its wall-clock times only under ``info["timings"]``
        (``{"assembly_s", "solve_s"}`` reduced, ``{"assembly_s", "eigen_s"}`` FE), the one key
        :func:`diskxval.io.split_timings` moves out of results.

    Example
    -------
    >>> modes.frequency_hz[:4]          # doctest: +SKIP
    >>> modes.disk_w(r, theta)          # doctest: +SKIP
    """
    model: str
    system: str
    speed_rpm: float
    eigenvalues: np.ndarray
    vectors: np.ndarray
    observer: Any = field(repr=False)
    energy: np.ndarray = field(repr=False)
    labels: tuple = ()
    case: Optional[Case] = field(default=None, repr=False)
    frame: str = "space"
    info: Mapping = field(default_factory=dict)

    # -- numbers -------------------------------------------------------------
    def __len__(self) -> int:
        return len(self.eigenvalues)

    @property
    def omega(self) -> np.ndarray:
        """Damped natural frequencies [rad/s]."""
        return self.eigenvalues.imag

    @property
    def frequency_hz(self) -> np.ndarray:
        """Damped natural frequencies [Hz]."""
        return self.eigenvalues.imag / (2 * math.pi)

    @property
    def damping_ratio(self) -> np.ndarray:
        """Modal damping ratios ``-Re(lambda)/|lambda|``."""
        mag = np.abs(self.eigenvalues)
        return np.where(mag > 0, -self.eigenvalues.real / np.where(mag > 0, mag, 1), 0.0) + 0.0  # no -0

    # -- shapes through the observer (never raw DOFs) --------------------------
    def disk_w(self, r, theta) -> np.ndarray:
        """Absolute transverse displacement ``W`` at points ``(r, theta)`` of the disk and its hub.

        Parameters
        ----------
        r, theta : array_like
            Polar coordinates [m, rad] about the shaft (broadcast together, flattened).

        Returns
        -------
        ndarray of complex, shape (npoints, nmodes)
            ``a <= r <= b``: the model's disk field (``docs/physics.md``).  ``0 <= r < a``: the
            clamped hub, which is rigid and moves with the spindle, so
            ``W = z + r sin(theta) theta_x - r cos(theta) theta_y``; exactly 0 where the hub is
            fixed (system ``disk``).  All zeros for a system without a disk.

        Raises
        ------
        ValueError
            A point off the disk (``r > b``, ``r < 0``) or a NaN/inf coordinate: a shape is not
            extrapolated.

        Example
        -------
        >>> modes.disk_w([3e-3, 23e-3], [0.0, 0.0]).shape   # doctest: +SKIP
        (2, 30)
        """
        r, theta = np.broadcast_arrays(np.asarray(r, float).ravel(), np.asarray(theta, float).ravel())
        out = np.zeros((len(r), len(self)), complex)
        if self.case is None:  # no geometry to check against: the observer's field as it is
            return _observed_or(out, self.observer.disk(r, theta), self.vectors)
        if not self.has_part("disk"):
            return out
        a, b = self.case.disk.a, self.case.disk.b
        bad = ~(np.isfinite(r) & np.isfinite(theta)) | (r < 0) | (r > b * (1 + EDGE_TOL))
        if bad.any():
            k = int(np.flatnonzero(bad)[0])
            raise ValueError(f"disk_w: {int(bad.sum())} point(s) off the disk, e.g. (r, theta) = "
                             f"({float(r[k])!r}, {float(theta[k])!r}): expected finite 0 <= r <= disk.b = {b:g} m")
        hub = r < a * (1 - EDGE_TOL)  # mesh nodes on the clamp circle stay with the disk field
        on = ~hub
        if on.any():
            out[on] = _observed_or(out[on], self.observer.disk(r[on], theta[on]), self.vectors)
        if hub.any() and self.has_part("spindle"):  # rigid hub: the spindle's heave and tilt, no elastic part
            q = self.spindle_q()
            rh, th = r[hub][:, None], theta[hub][:, None]
            out[hub] = q[0] + rh * np.sin(th) * q[3] - rh * np.cos(th) * q[4]
        return out

    def base_w(self, x, y) -> np.ndarray:
        """Baseplate transverse displacement at points ``(x, y)``.

        Parameters
        ----------
        x, y : array_like
            Plate coordinates [m], origin at a corner (broadcast together, flattened).

        Returns
        -------
        ndarray of complex, shape (npoints, nmodes)
            All zeros for a system without a baseplate (a rigid base does not move).

        Raises
        ------
        ValueError
            A point outside ``[0, La] x [0, Lb]`` or a NaN/inf coordinate.

        Example
        -------
        >>> modes.base_w([0.0, 0.074], [0.0, 0.053]).shape   # doctest: +SKIP
        (2, 30)
        """
        x, y = np.broadcast_arrays(np.asarray(x, float).ravel(), np.asarray(y, float).ravel())
        out = np.zeros((len(x), len(self)), complex)
        if self.case is None:  # no geometry to check against: the observer's field as it is
            return _observed_or(out, self.observer.base(x, y), self.vectors)
        if not self.has_part("base"):
            return out
        from .plate_geometry import on_plate, plate_box
        p = self.case.baseplate
        x0, y0, x1, y1 = plate_box(p)
        bad = ~on_plate(p, x, y, EDGE_TOL * max(x1 - x0, y1 - y0))
        if bad.any():
            k = int(np.flatnonzero(bad)[0])
            where = (f"finite 0 <= x <= La = {p.La:g} m, 0 <= y <= Lb = {p.Lb:g} m" if p.shape == "rectangle" else
                     "a point on a triangle of baseplate.mesh" if p.shape == "mesh" else
                     "a point inside baseplate.outline and outside every hole")
            raise ValueError(f"base_w: {int(bad.sum())} point(s) off the baseplate, e.g. (x, y) = "
                             f"({float(x[k])!r}, {float(y[k])!r}): expected {where}")
        return _observed_or(out, self.observer.base(x, y), self.vectors)

    def spindle_q(self) -> np.ndarray:
        """Spindle ``(z, x, y, theta_x, theta_y)``, shape (5, nmodes)."""
        out = apply_matrix(self.observer.spindle(), self.vectors)
        return np.zeros((5, len(self)), complex) if out is None else out

    def has_part(self, part: str) -> bool:
        """Whether the system contains ``"disk"``, ``"base"`` or ``"spindle"``."""
        return {"disk": self.system in ("disk", "rotor", "full"), "base": self.system in ("base", "full"),
                "spindle": self.system in ("rotor", "full")}[part]

    # -- selection and output ------------------------------------------------
    def select(self, index) -> "Modes":
        """A new ``Modes`` holding only the given mode indices (order kept)."""
        idx = np.atleast_1d(np.arange(len(self))[index])
        return Modes(self.model, self.system, self.speed_rpm, self.eigenvalues[idx], self.vectors[:, idx],
                     self.observer, self.energy[idx], tuple(self.labels[i] for i in idx), self.case,
                     self.frame, self.info)

    def mode_dict(self, i: int) -> dict:
        """One mode as the JSON item used by the CLI (``modes`` list).

        ``index`` is the mode number ``i`` (frequency order, 0-based); the label's repeat counter
        (``#2``, ``#3``) is ``label_repeat``.
        """
        d = {"index": int(i), "frequency_hz": float(self.frequency_hz[i]),
             "damping_ratio": float(self.damping_ratio[i])}
        lab = self.labels[i].to_dict()
        clash = d.keys() & lab.keys()
        if clash:  # a label field must never overwrite a mode field (it once replaced ``index``)
            raise ValueError(f"mode_dict: label fields {sorted(clash)} clash with the mode's own fields")
        d.update(lab)
        d["energy"] = {p: float(e) for p, e in zip(PARTS, self.energy[i])}
        return d

    def to_dict(self) -> dict:
        """Everything except the eigenvectors and the observer (JSON-able)."""
        return {"model": self.model, "system": self.system, "speed_rpm": float(self.speed_rpm),
                "frame": self.frame, "case": self.case.name if self.case else None,
                "info": jsonable(self.info), "modes": [self.mode_dict(i) for i in range(len(self))]}

    def save(self, path) -> None:
        """Write :meth:`to_dict` as JSON (atomically)."""
        atomic_write_text(path, json.dumps(self.to_dict(), indent=2))

    def table(self, fmax: float | None = None, count: int | None = None) -> str:
        """A readable text table of the modes up to ``fmax`` [Hz] and at most ``count`` rows."""
        head = f"{self.model} model, system {self.system}, {self.speed_rpm:g} rpm ({self.frame} frame)"
        lines = [head, f"{'':>3} {'':>11} {'damping':>9}  {'':<28} {'kinetic-energy share [-]':>23}",
                 f"{'#':>3} {'f [Hz]':>11} {'ratio [-]':>9}  {'label':<28} {'disk':>5} {'rock':>5} "
                 f"{'axial':>5} {'base':>5}"]
        shown = 0
        for i in range(len(self)):
            if (fmax is not None and self.frequency_hz[i] > fmax) or (count is not None and shown >= count):
                break
            e = self.energy[i]
            lines.append(f"{i:>3} {self.frequency_hz[i]:>11.3f} {self.damping_ratio[i]:>9.2e}  "
                         f"{self.labels[i].text:<28} {e[0]:>5.2f} {e[1]:>5.2f} {e[2]:>5.2f} {e[3]:>5.2f}")
            shown += 1
        if shown < len(self):
            lines.append(f"({len(self) - shown} more modes above {self.frequency_hz[shown]:.1f} Hz)")
        return "\n".join(lines)

