"""Common observation points: both models' shapes on the same physical points.

Two models with different DOFs (assumed-mode amplitudes vs Morley/Argyris
nodal values and derivatives) can only be compared through what they
*predict physically*.  This module evaluates every mode, through
``Modes.disk_w``, ``Modes.base_w`` and ``Modes.spindle_q`` only, on one fixed
set of points:

* disk: a polar midpoint grid over the annulus ``a < r < b``;
* baseplate: a rectangular midpoint (cell-centre) grid over ``La x Lb``;
* spindle: its 5 DOFs ``(z, x, y, theta_x, theta_y)``, tilts multiplied by the
  disk radius ``b`` so every entry is a length.

Each observed value is multiplied by the square root of the mass it stands
for, so that the plain Hermitian product of two observation columns
approximates the kinetic-energy inner product ``v_i^H M v_j`` of the physical
motion.  Without this, a baseplate sampled on 300 points would outvote a
spindle seen through 5 numbers, and a grid refinement would change every MAC.

Weights (``weighting="mass"``, the default):

* disk point: ``sqrt(rho h r dr dtheta)`` (the observed disk field is the
  absolute motion, so it already carries the hub's rigid motion seen by the
  disk);
* baseplate point: ``sqrt(rho_B h_B dx dy)``;
* spindle: ``z`` with the hub mass, ``x, y`` with the whole rotor mass (the
  disk's in-plane rigid motion is not in the transverse field), ``b theta``
  with ``I_t,hub / b^2`` (the hub's transverse inertia as an equivalent mass
  at radius ``b``).

``weighting="area"`` uses the areas alone for disk and baseplate (and the same
spindle weights divided by the disk's areal density), which is what a
geometric, material-blind MAC would use.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from diskxval.case import Case
from diskxval.modes import Modes


@dataclass(frozen=True)
class ObservationGrid:
    """Points and weights on which every mode of every model is observed.

    Attributes
    ----------
    system : str
        The system the grid was made for (decides which blocks exist).
    r, theta : ndarray
        Disk points [m], [rad] (empty when the system has no disk).
    x, y : ndarray
        Baseplate points [m] (empty when the system has no baseplate).
    w_disk, w_base : ndarray
        Square-root weights of the disk and baseplate points.
    w_spindle : ndarray, shape (5,) or (0,)
        Square-root weights of ``(z, x, y, b theta_x, b theta_y)``.
    tilt_scale : float
        Length by which tilts are multiplied (the disk radius ``b``).
    weighting : str
        ``"mass"`` or ``"area"``.

    Example
    -------
    >>> from diskxval import load_case
    >>> g = make_grid(load_case("paper"), "full")
    >>> g.size
    1013
    """
    system: str
    r: np.ndarray = field(repr=False)
    theta: np.ndarray = field(repr=False)
    x: np.ndarray = field(repr=False)
    y: np.ndarray = field(repr=False)
    w_disk: np.ndarray = field(repr=False)
    w_base: np.ndarray = field(repr=False)
    w_spindle: np.ndarray = field(repr=False)
    tilt_scale: float = 1.0
    weighting: str = "mass"

    @property
    def size(self) -> int:
        """Number of rows of an observation matrix."""
        return len(self.r) + len(self.x) + len(self.w_spindle)

    @property
    def slices(self) -> dict:
        """Row ranges of the ``disk``, ``base`` and ``spindle`` blocks."""
        nd, nb = len(self.r), len(self.x)
        return {"disk": slice(0, nd), "base": slice(nd, nd + nb),
                "spindle": slice(nd + nb, nd + nb + len(self.w_spindle))}

    def observe(self, modes: Modes) -> np.ndarray:
        """Weighted observation matrix of all modes.

        Parameters
        ----------
        modes : Modes
            Any model's modes of ``self.system``.

        Returns
        -------
        ndarray of complex, shape (size, len(modes))
            Columns are modes; ``obs[:, i].conj() @ obs[:, j]`` approximates
            the physical inner product of modes ``i`` and ``j``.

        Example
        -------
        >>> obs = grid.observe(modes)      # doctest: +SKIP
        """
        if modes.system != self.system:
            raise ValueError(f"grid made for system {self.system!r}, modes are of {modes.system!r}")
        blocks = []
        if len(self.r):
            blocks.append(modes.disk_w(self.r, self.theta) * self.w_disk[:, None])
        if len(self.x):
            blocks.append(modes.base_w(self.x, self.y) * self.w_base[:, None])
        if len(self.w_spindle):
            q = modes.spindle_q() * np.array([1, 1, 1, self.tilt_scale, self.tilt_scale])[:, None]
            blocks.append(q * self.w_spindle[:, None])
        return np.vstack(blocks).astype(complex) if blocks else np.zeros((0, len(modes)), complex)

    def part_norms(self, obs: np.ndarray) -> np.ndarray:
        """Share of each block in each column's squared norm, shape (nmodes, 3) for disk, base, spindle."""
        tot = np.sum(np.abs(obs) ** 2, axis=0)
        tot = np.where(tot > 0, tot, 1.0)
        return np.stack([np.sum(np.abs(obs[s]) ** 2, axis=0) / tot for s in self.slices.values()], axis=1)

    def to_dict(self) -> dict:
        """Grid description for reports (sizes and weighting, not the points)."""
        return {"system": self.system, "disk_points": int(len(self.r)), "base_points": int(len(self.x)),
                "spindle_dofs": int(len(self.w_spindle)), "tilt_scale": self.tilt_scale,
                "weighting": self.weighting}


def make_grid(case: Case, system: str, nr: int = 12, ntheta: int = 48, nx: int = 24, ny: int = 18,
              weighting: str = "mass") -> ObservationGrid:
    """Observation grid for one system of one case.

    Parameters
    ----------
    case : Case
        Geometry and materials (weights).
    system : str
        ``"disk"``, ``"base"``, ``"rotor"`` or ``"full"``.
    nr, ntheta : int
        Radial and circumferential points on the disk.  ``ntheta = 48``
        resolves up to 23 nodal diameters without aliasing.
    nx, ny : int
        Baseplate cells along ``x`` and ``y``.
    weighting : str
        ``"mass"`` (kinetic-energy weights, default) or ``"area"``.

    Returns
    -------
    ObservationGrid

    Example
    -------
    >>> from diskxval import load_case
    >>> make_grid(load_case("paper"), "rotor").size
    581
    """
    case.check_system(system)
    if weighting not in ("mass", "area"):
        raise ValueError(f"weighting = {weighting!r}: expected 'mass' or 'area'")
    d, p = case.disk, case.baseplate
    has_disk = system in ("disk", "rotor", "full")
    has_base = system in ("base", "full")
    has_spindle = system in ("rotor", "full")
    empty = np.zeros(0)
    r = t = wd = x = y = wb = ws = empty
    disk_density = d.rho * d.h if weighting == "mass" else 1.0
    if has_disk:
        # midpoint rule in r and theta: exact for the area and second-order for smooth fields
        dr = (d.b - d.a) / nr
        rr = d.a + dr * (np.arange(nr) + 0.5)
        tt = 2 * math.pi * np.arange(ntheta) / ntheta
        R, T = np.meshgrid(rr, tt, indexing="ij")
        r, t = R.ravel(), T.ravel()
        wd = np.sqrt(disk_density * r * dr * (2 * math.pi / ntheta))
    if has_base:
        from diskxval.plate_geometry import on_plate, plate_box
        x0, y0, x1, y1 = plate_box(p)
        dx, dy = (x1 - x0) / nx, (y1 - y0) / ny
        X, Y = np.meshgrid(x0 + dx * (np.arange(nx) + 0.5), y0 + dy * (np.arange(ny) + 0.5), indexing="ij")
        x, y = X.ravel(), Y.ravel()
        if p.shape != "rectangle":   # a general plate: the cell midpoints on it (area weights dx dy each)
            keep = on_plate(p, x, y)
            x, y = x[keep], y[keep]
        wb = np.full(x.size, math.sqrt((p.rho * p.h if weighting == "mass" else 1.0) * dx * dy))
    if has_spindle:
        hub = case.rotor.hub(d)
        m_total = case.rotor.mass if case.rotor.includes_disk else case.rotor.mass + d.mass
        masses = np.array([hub["mass"], m_total, m_total, hub["It"] / d.b**2, hub["It"] / d.b**2])
        if weighting == "area":
            # equivalent disk areas, so the spindle keeps its physical share in an area-weighted MAC
            masses = masses / (d.rho * d.h)
        ws = np.sqrt(np.clip(masses, 0, None))
    return ObservationGrid(system, r, t, x, y, wd, wb, ws, tilt_scale=d.b, weighting=weighting)
