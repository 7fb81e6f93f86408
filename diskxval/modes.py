"""``Modes``: the one result type both models return.

A model hands :func:`make_modes` its eigenvalues, its mass-normalised
displacement eigenvectors, an *observer* that maps its DOF vectors to
physical displacements, and the kinetic energy each part carries.  This module
then does, identically for every model:

* sorting by frequency;
* phase/sign normalisation on the *observed* field (the largest value on a fixed
  subset of the label grid made real positive), so two models are normalised by
  the same physical rule;
* labels read off the observed field: nodal diameters ``n`` (dominant
  circumferential harmonic), nodal circles ``s`` (sign changes of its radial
  profile), whirl (forward/backward travelling-wave content) and the dominant
  part (largest kinetic-energy share).

Observed quantities (SI): disk ``w(r, theta)`` = absolute transverse
displacement of the disk mid-plane in the space-fixed frame (rigid hub motion
included); baseplate ``w(x, y)``; spindle ``(z, x, y, theta_x, theta_y)``.
"""
from __future__ import annotations

import json
import math
import re
import warnings
import weakref
from functools import lru_cache
from dataclasses import dataclass, field
from typing import Any, Mapping, Optional, Protocol

import numpy as np

from .case import Case
from .io import atomic_write_text, jsonable

PARTS = ("disk", "rocking", "axial", "baseplate")
SPINDLE_DOFS = ("z", "x", "y", "theta_x", "theta_y")
#: whirl of a backward wave past its critical speed: its space-frame frequency f_rot - n Omega / 2 pi went
#: through 0 Hz, so the solver reports |f| and the pattern turns forward in space (docs/compare.md)
REFLECTED = "backward (reflected)"


def reflected_text(text: str) -> str:
    """Label text of a backward wave past its critical speed, from the text of the mode a solver reports.

    The one definition behind the ``Modes`` labels (:data:`REFLECTED`) and the tracked branch names
    (``compare.tracking``, for a branch whose signed frequency went through 0 Hz): the reported mode's forward whirl becomes
    ``backward (reflected)``, a text already reflected is kept, anything else gets `` (reflected)``.

    Example
    -------
    >>> reflected_text("(0,3) disk forward #2"), reflected_text("(0,3) disk backward (reflected)")
    ('(0,3) disk backward (reflected) #2', '(0,3) disk backward (reflected)')
    """
    if REFLECTED in text:
        return text
    if " forward" in text:
        return text.replace(" forward", " " + REFLECTED, 1)
    return text + " (reflected)"


class Observer(Protocol):
    """Maps a model's DOF vectors to physical displacements (linear maps).

    Each method returns a dense array or scipy sparse matrix of shape
    ``(npoints, ndof)``, or ``None`` when the system has no such part.
    """

    ndof: int

    def disk(self, r: np.ndarray, theta: np.ndarray): ...

    def base(self, x: np.ndarray, y: np.ndarray): ...

    def spindle(self): ...


@dataclass(frozen=True)
class ModeLabel:
    """What a person reads in the paper's Table 4 rows.

    ``text`` is unique within one system and speed: a degenerate pair (both members within
    ``case.compare.cluster_tol``) shares its family's text, a *different* mode with the same text
    gets ``#2``, ``#3``, ... in frequency order (``index``).  Where no part carries at least
    :data:`MIX_DOMINANT` of the kinetic energy the two largest are shown, e.g. ``rocking+disk``.
    Rigid-body modes of an unsupported (FFFF) plate read ``rigid-body``.  A disk wave past its
    critical speed whose space-frame whirl reads forward below ``n Omega / 2 pi`` is a backward
    wave reflected through 0 Hz: whirl :data:`REFLECTED`, e.g. ``(0,3) disk backward (reflected)``
    (the rule and where it applies: :func:`_labels`).
    """
    n: int            #: nodal diameters of the disk's response
    s: int            #: nodal circles of the disk's response
    whirl: str        #: "forward", "backward", "standing" or REFLECTED ("backward (reflected)")
    part: str         #: dominant part by kinetic energy: disk, rocking, axial, baseplate
    plate_mn: Optional[tuple] = None  #: baseplate half-wave counts (m, n) along (x, y)
    mix: Optional[str] = None         #: "rocking+disk" where no part dominates
    index: int = 1                    #: 2, 3, ... for a repeated text at a distinct frequency
    rigid: bool = False               #: a rigid-body mode (0 Hz) of an unsupported structure

    @property
    def text(self) -> str:
        who = self.mix or self.part
        if self.rigid:
            t = "rigid-body"
        elif self.part == "baseplate" and self.plate_mn is not None:
            t = f"({self.plate_mn[0]},{self.plate_mn[1]}) {who}"
        elif self.n == 0:
            t = f"({self.s},{self.n}) {who}"
        else:
            t = f"({self.s},{self.n}) {who} {self.whirl}"
        return t if self.index == 1 else f"{t} #{self.index}"

    @property
    def reflected(self) -> bool:
        """A backward wave seen past its critical speed (its space-frame frequency went through 0 Hz)."""
        return self.whirl == REFLECTED

    def to_dict(self) -> dict:
        return {"n": self.n, "s": self.s, "whirl": self.whirl, "part": self.part,
                "plate_mn": list(self.plate_mn) if self.plate_mn else None, "mix": self.mix, "index": self.index,
                "rigid": self.rigid, "label": self.text}


#: relative tolerance on the part's edges (mesh nodes computed by hypot sit within round-off of them)
EDGE_TOL = 1e-9


#: ``(s,n) part[+second]`` as :attr:`ModeLabel.text` writes it
_LABEL_TEXT = re.compile(r"\((\d+),(\d+)\) (\w+)(\+\w+)?")


def label_fields(text: str):
    """``(s, n, part, mixed)`` read back from a label text (:attr:`ModeLabel.text`), or ``None``.

    What tracked branches carry is their label texts; this is the one reader of them (critical
    speeds take ``n, s``, veering rules the part). ``part`` is the dominant one of a mix; for a
    baseplate label ``(s, n)`` are its half-wave counts. ``None`` for ``rigid-body`` or no label.

    Example
    -------
    >>> label_fields("(0,3) disk backward (reflected) #2"), label_fields("(1,1) rocking+disk standing")
    ((0, 3, 'disk', False), (1, 1, 'rocking', True))
    >>> label_fields("rigid-body") is None
    True
    """
    m = _LABEL_TEXT.search(text or "")
    return (int(m.group(1)), int(m.group(2)), m.group(3), m.group(4) is not None) if m else None


def _observed_or(zeros, mat, vectors):
    """The observer's field, or ``zeros`` where the system has no such part."""
    out = _apply(mat, vectors)
    return zeros if out is None else out


def _apply(mat, vectors):
    if mat is None:
        return None
    if isinstance(mat, np.ndarray) and not np.iscomplexobj(mat) and np.iscomplexobj(vectors):
        # real map, complex vectors: two real products are ~2x cheaper than promoting the map to complex
        return mat @ vectors.real + 1j * (mat @ vectors.imag)
    return np.asarray(mat @ vectors)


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
        DOFs, settings and timings from the model.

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
        La, Lb = self.case.baseplate.La, self.case.baseplate.Lb
        tol_x, tol_y = EDGE_TOL * La, EDGE_TOL * Lb
        bad = ~(np.isfinite(x) & np.isfinite(y)) | (x < -tol_x) | (x > La + tol_x) | (y < -tol_y) | (y > Lb + tol_y)
        if bad.any():
            k = int(np.flatnonzero(bad)[0])
            raise ValueError(f"base_w: {int(bad.sum())} point(s) off the baseplate, e.g. (x, y) = "
                             f"({float(x[k])!r}, {float(y[k])!r}): expected finite 0 <= x <= La = {La:g} m, "
                             f"0 <= y <= Lb = {Lb:g} m")
        return _observed_or(out, self.observer.base(x, y), self.vectors)

    def spindle_q(self) -> np.ndarray:
        """Spindle ``(z, x, y, theta_x, theta_y)``, shape (5, nmodes)."""
        out = _apply(self.observer.spindle(), self.vectors)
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
        """One mode as the JSON item used by the CLI (``modes`` list)."""
        lab = self.labels[i]
        d = {"index": i, "frequency_hz": float(self.frequency_hz[i]),
             "damping_ratio": float(self.damping_ratio[i])}
        d.update(lab.to_dict())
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


# ----------------------------------------------------------------------------
# construction: sorting, normalisation and labels shared by every model
# ----------------------------------------------------------------------------
LABEL_NR, LABEL_NT, PLATE_GRID = 12, 64, 25


def label_grid(case: Case):
    """Standard observation points used for phase normalisation and labels."""
    a, b = case.disk.a, case.disk.b
    r = a + (b - a) * np.arange(1, LABEL_NR + 1) / LABEL_NR
    t = 2 * np.pi * np.arange(LABEL_NT) / LABEL_NT
    R, T = np.meshgrid(r, t, indexing="ij")
    p = case.baseplate
    x = np.linspace(0, p.La, PLATE_GRID)
    y = np.linspace(0, p.Lb, PLATE_GRID)
    X, Y = np.meshgrid(x, y, indexing="ij")
    return R, T, X, Y


#: rows of the label grid used for the phase rule (a fixed subset: cheap, and the same for every model):
#: disk radii 4, 8, 12, 16 of 16 at every other angle; plate every third point in x and y
_PHASE_DISK = (np.arange(3, LABEL_NR, 4)[:, None] * LABEL_NT + np.arange(0, LABEL_NT, 2)[None, :]).ravel()
_PHASE_BASE = (np.arange(0, PLATE_GRID, 3)[:, None] * PLATE_GRID + np.arange(0, PLATE_GRID, 3)[None, :]).ravel()
PLATE_WAVES = 8
_DENSE_LIMIT = 4000  # DOFs up to which dense observation maps are precomposed with the FFT / projections


@lru_cache(maxsize=16)
def _sine_tables(La: float, Lb: float):
    """sin(m pi x / La) on the label grid's x (rows m-1) and likewise for y: projections are two products."""
    x = np.linspace(0, La, PLATE_GRID)
    y = np.linspace(0, Lb, PLATE_GRID)
    k = np.arange(1, PLATE_WAVES + 1)[:, None]
    return np.sin(k * np.pi * x / La), np.sin(k * np.pi * y / Lb)


def _project_plate(W, La: float, Lb: float):
    """Sine-product projections of plate fields (npoints, cols) -> (PLATE_WAVES^2, cols), (m, n) row order."""
    sx, sy = _sine_tables(La, Lb)
    return np.einsum("ax,by,xyj->abj", sx, sy, W.reshape(PLATE_GRID, PLATE_GRID, -1),
                     optimize=True).reshape(PLATE_WAVES**2, -1)


@dataclass
class _LabelMaps:
    """Linear maps from DOFs to what the labels need, built once per observer."""
    disk: Any = None          #: (nr*nt, ndof) observation
    base: Any = None          #: (nplate, ndof) observation
    spindle: Any = None       #: (5, ndof), tilts scaled by the disk radius
    harmonics: Any = None     #: theta-FFT of ``disk`` (small dense models only)
    projections: Any = None   #: sine-product projections of ``base`` (small dense models only)
    lengths: tuple = ()       #: (La, Lb)


def _label_matrices(observer, system: str, case: Case) -> _LabelMaps:
    """Observation maps on the label grid, cached per observer (a sweep reuses one observer).

    For small dense models the theta-FFT and the plate projections are composed with the maps once,
    so each sweep step costs one product per quantity; large (sparse) models observe, then transform.
    Both orders compute the same quantities.
    """
    p = case.baseplate
    key = (system, case.disk.a, case.disk.b, p.La, p.Lb)
    try:
        cached = _LABEL_CACHE.get(observer)
    except TypeError:  # observer not weak-referenceable/hashable: no cache
        cached = None
    if cached is not None and cached[0] == key:
        return cached[1]
    R, T, X, Y = label_grid(case)
    maps = _LabelMaps(lengths=(p.La, p.Lb))
    if system in ("disk", "rotor", "full"):
        maps.disk = observer.disk(R.ravel(), T.ravel())
        if isinstance(maps.disk, np.ndarray) and maps.disk.shape[1] <= _DENSE_LIMIT:
            maps.harmonics = disk_harmonics(maps.disk.reshape(LABEL_NR, LABEL_NT, -1)).reshape(LABEL_NR * LABEL_NT, -1)
    if system in ("base", "full"):
        maps.base = observer.base(X.ravel(), Y.ravel())
        if isinstance(maps.base, np.ndarray) and maps.base.shape[1] <= _DENSE_LIMIT:
            maps.projections = _project_plate(maps.base, p.La, p.Lb)
    if system in ("rotor", "full"):
        Ms = observer.spindle()
        Ms = Ms.toarray() if hasattr(Ms, "toarray") else np.asarray(Ms)
        maps.spindle = Ms * np.array([1, 1, 1, case.disk.b, case.disk.b])[:, None]  # all entries lengths
    try:
        _LABEL_CACHE[observer] = (key, maps)
    except TypeError:
        pass
    return maps


_LABEL_CACHE: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def _observe_for_labels(maps: _LabelMaps, vec: np.ndarray):
    """Disk harmonics (nr, nt, m), |plate projections| (m, PLATE_WAVES^2) and the phase-rule blocks."""
    m = vec.shape[1]
    c = proj = None
    blocks = []
    if maps.disk is not None:
        if maps.harmonics is not None:
            c = (maps.harmonics @ vec).reshape(LABEL_NR, LABEL_NT, m)
            blocks.append(_apply(maps.disk[_PHASE_DISK], vec))
        else:
            W = _apply(maps.disk, vec)
            c = disk_harmonics(W.reshape(LABEL_NR, LABEL_NT, m))
            blocks.append(W[_PHASE_DISK])
    if maps.base is not None:
        if maps.projections is not None:
            proj = maps.projections @ vec
            blocks.append(_apply(maps.base[_PHASE_BASE], vec))
        else:
            Wb = _apply(maps.base, vec)
            proj = _project_plate(Wb, *maps.lengths)
            blocks.append(Wb[_PHASE_BASE])
        proj = np.abs(proj).T
    if maps.spindle is not None:
        blocks.append(_apply(maps.spindle, vec))
    return c, proj, blocks


def make_modes(model: str, system: str, case: Case, speed_rpm: float, eigenvalues, vectors, observer,
               kinetic, frame: str = "space", info: Mapping | None = None) -> Modes:
    """Assemble a :class:`Modes` from a model's raw eigen-solution.

    Parameters
    ----------
    model, system : str
        Model and system names.
    case : Case
        The case both models read.
    speed_rpm : float
        Spin speed [rpm].
    eigenvalues : array_like of complex, shape (m,)
        ``lambda`` with ``Im(lambda) >= 0`` [rad/s].
    vectors : array_like, shape (ndof, m)
        Displacement parts of the eigenvectors, scaled so ``v^H M v = 1``.
    observer : Observer
        The model's map from DOFs to physical displacements.
    kinetic : array_like, shape (m, 4)
        Kinetic energy (any common scale) of disk elastic motion, rocking,
        axial motion and baseplate, per mode.
    frame : str
        ``"space"`` or ``"rotating"``.
    info : mapping, optional
        Model details (DOFs, timings); stored as given.

    Returns
    -------
    Modes
    """
    return make_modes_many(model, system, case, [speed_rpm], [eigenvalues], [vectors], observer, [kinetic],
                           frame, [info])[0]


def make_modes_many(model: str, system: str, case: Case, speeds_rpm, eigenvalues, vectors, observer, kinetic,
                    frame: str = "space", infos=None) -> list:
    """:func:`make_modes` for many speeds of one model at once (one observation product, one labelling pass).

    Parameters are those of :func:`make_modes`, each given as a list with one entry per speed
    (``infos`` optional). Returns a list of :class:`Modes`, one per speed.
    """
    lams, vecs, energies = [], [], []
    for lam, vec, kin in zip(eigenvalues, vectors, kinetic):
        lam = np.asarray(lam, complex)
        kin = np.clip(np.asarray(kin, float).reshape(len(lam), 4), 0, None)
        order = np.lexsort((np.round(lam.real, 9), np.round(lam.imag, 6)))
        total = kin[order].sum(1, keepdims=True)
        lams.append(lam[order])
        vecs.append(np.asarray(vec)[:, order])  # a copy: the caller's array is never changed
        energies.append(kin[order] / np.where(total > 0, total, 1.0))
    lam, energy = np.concatenate(lams), np.vstack(energies)
    vec = vecs[0] if len(vecs) == 1 else np.hstack(vecs)

    maps = _label_matrices(observer, system, case)
    c, proj, blocks = _observe_for_labels(maps, vec)  # real vectors (a symmetric solve) observed as real: half the work
    vec = vec.astype(complex, copy=False)
    vec /= _phases(blocks)
    spin = blocks[-1] if maps.spindle is not None else None
    floating = system in ("base", "full") and set(case.baseplate.edges) == {"F"}
    # labels are invariant to each column's phase; the spin frequency of each mode's speed reads reflected waves
    spin_hz = (np.concatenate([np.full(len(l), float(s) / 60.0) for s, l in zip(speeds_rpm, lams)])
               if frame == "space" and len(lam) else None)
    labels = _labels(c, proj, energy, lam, spin=spin, floating=floating, spin_hz=spin_hz)
    if floating and any(l.rigid for l in labels):
        warnings.warn(f"baseplate.edges = {case.baseplate.edges!r}: the plate is unsupported; its rigid-body modes "
                      "(0 Hz) are labelled 'rigid-body'", UnsupportedPlateWarning, stacklevel=3)
    out, start = [], 0
    infos = infos if infos is not None else [None] * len(lams)
    for speed, l, info in zip(speeds_rpm, lams, infos):
        sl = slice(start, start + len(l))
        labs = unique_labels(labels[sl], l.imag / (2 * math.pi), case.compare.cluster_tol)
        out.append(Modes(model, system, float(speed), lam[sl], vec[:, sl], observer, energy[sl], labs, case,
                         frame, dict(info or {})))
        start += len(l)
    return out


def _phases(blocks) -> np.ndarray:
    """Per column: the phase of the first observed value within 1e-6 of the column's largest (blocks in order)."""
    mags = [np.abs(b) for b in blocks]
    top = np.max([m.max(axis=0) for m in mags], axis=0)
    phase = np.ones(len(top), complex)
    todo = top > 0
    for b, m in zip(blocks, mags):
        hit = (m >= (1 - 1e-6) * top) & todo
        cols = np.flatnonzero(hit.any(axis=0))
        if len(cols):
            rows = np.argmax(hit[:, cols], axis=0)
            phase[cols] = b[rows, cols] / m[rows, cols]
            todo[cols] = False
    return phase


def disk_harmonics(W: np.ndarray) -> np.ndarray:
    """Fourier coefficients over theta (axis 1): ``W = sum_k c_k e^{i k theta}``."""
    return np.fft.fft(W, axis=1) / W.shape[1]


#: a part "dominates" a mode with at least this kinetic-energy share; else the label shows the two largest
MIX_DOMINANT = 0.6
MIX_SECOND = 0.2
#: |rho| (forward minus backward travelling amplitude, normalised) above which a mode whirls: an elliptical
#: whirl on an asymmetric support is still forward or backward (its sense), only a real shape is standing
WHIRL_MIN = 0.05
RIGID_HZ = 1e-2   #: below this |f| a mode of an unsupported structure is a rigid-body mode


class UnsupportedPlateWarning(UserWarning):
    """The baseplate has no support (FFFF): rigid-body modes at 0 Hz."""


def _labels(c, proj, energy, lam, spin=None, floating: bool = False, spin_hz=None) -> tuple:
    """Labels of all modes at once from disk harmonics ``c``, plate projections and spindle motion.

    Whirl of a mode dominated by the rocking part is read from the spindle (tilt and radial
    translation: forward when ``q_x + i q_y`` outweighs ``q_x - i q_y``), whose motion *is* the
    whirl, and it is a one-diameter motion (n = 1); other modes read it from the disk field.

    **Reflected waves** (``spin_hz``: ``Omega / 2 pi`` of each mode's speed, space frame only).  A disk
    wave ``e^{i(w t - n theta)}`` seen from the disk (``theta = phi + Omega t``) has the rotating-frame
    frequency ``f - n Omega / 2 pi``: a kinematic identity, true in any model.  The forward wave has
    ``f = f_rot + n Omega / 2 pi > n Omega / 2 pi``; a backward wave past its critical speed
    (``f_rot < n Omega / 2 pi``) is reported at ``|f| = n Omega / 2 pi - f_rot`` with a forward-reading
    whirl.  So a forward-reading disk wave with ``|f| < n Omega / 2 pi`` has a negative rotating-frame
    frequency: it is whirl :data:`REFLECTED`, and the true forward wave of the same (s, n) keeps its
    plain text (no ``#2``).  The rule names the *disk's* wave, so it is applied only where the disk
    carries at least :data:`MIX_DOMINANT` of the kinetic energy (every mode of system ``disk``; the
    n >= 2 waves of every system, which the hub cannot feel).  Not to rocking-dominated modes: their
    whirl is the spindle's, a space-frame motion of bearings fixed in space, and a forward whirl
    below 1X is a real forward whirl (the order-1 critical speed), not a reflection; not to mixed or
    plate-dominated modes, which have no single disk wave whose frame frequency could be read; not
    in the rotating frame, where no frequency passes through 0 Hz.
    """
    m = len(lam)
    order = np.argsort(-energy, axis=1) if m else np.zeros((0, 4), int)
    parts = order[:, 0] if m else np.zeros(0, int)
    n = np.zeros(m, int)
    s = np.zeros(m, int)
    whirl = np.array(["standing"] * m, dtype=object)
    rocking = parts == PARTS.index("rocking")
    spins = np.abs(lam.imag) > 0
    if c is not None and m:
        kmax = LABEL_NT // 2 - 1
        r = np.arange(1.0, LABEL_NR + 1)                      # area weight ~ r
        p = np.tensordot(r, c.real**2 + c.imag**2, axes=(0, 0))  # (nt, m)
        power = p[:kmax].copy()
        power[1:] += p[:-kmax:-1]                              # harmonics -1 .. -(kmax-1)
        n = np.argmax(power, axis=0)
        if spin is not None:
            n = np.where(rocking, 1, n)                        # rigid tilt / radial translation: one diameter
        cols = np.arange(m)
        fwd = c[:, (-n) % LABEL_NT, cols]                      # e^{i(wt - n theta)}: forward wave
        bwd = c[:, n, cols]
        af, ab = np.linalg.norm(fwd, axis=0), np.linalg.norm(bwd, axis=0)
        rho = np.where(af + ab > 0, (af - ab) / np.where(af + ab > 0, af + ab, 1), 0.0)
        if spin is not None:
            q = np.asarray(spin)
            sf = np.sqrt(np.abs(q[1] + 1j * q[2]) ** 2 + np.abs(q[3] + 1j * q[4]) ** 2)
            sb = np.sqrt(np.abs(q[1] - 1j * q[2]) ** 2 + np.abs(q[3] - 1j * q[4]) ** 2)
            rho_s = np.where(sf + sb > 0, (sf - sb) / np.where(sf + sb > 0, sf + sb, 1), 0.0)
            rho = np.where(rocking, rho_s, rho)
        moving = (n > 0) & spins & (np.abs(rho) > WHIRL_MIN)
        whirl[moving & (rho > 0)] = "forward"
        whirl[moving & (rho < 0)] = "backward"
        if spin_hz is not None:  # f - n Omega / 2 pi < 0 on a disk wave reading forward: a reflected backward wave
            disk_wave = energy[:, PARTS.index("disk")] >= MIX_DOMINANT
            below = np.abs(lam.imag) / (2 * math.pi) < n * np.asarray(spin_hz, float)
            whirl[moving & (rho > 0) & disk_wave & below & ~rocking] = REFLECTED
        prof = np.where((n == 0) | (af >= ab), fwd, bwd)       # n = 0: fwd is c_0
        s = _sign_changes(prof)
        if spin is not None:  # radial translation moves the disk in its plane: no transverse profile to read
            q = np.asarray(spin)
            trans = np.abs(q[1]) ** 2 + np.abs(q[2]) ** 2 > np.abs(q[3]) ** 2 + np.abs(q[4]) ** 2
            s = np.where(rocking & trans, 0, s)
        live = power.max(axis=0) > 0
        n, s = np.where(live | rocking, n, 0), np.where(live, s, 0)
    elif spin is not None and m:                               # no disk observed: rocking is still n = 1
        n = np.where(rocking, 1, 0)
    plate_mn = [None] * m
    if proj is not None and m:
        best = np.argmax(proj, axis=1)  # first maximum in (m, n) order
        live = proj.max(axis=1) > 0
        plate_mn = [(int(b // PLATE_WAVES) + 1, int(b % PLATE_WAVES) + 1) if live[j] else None
                    for j, b in enumerate(best)]
    share = np.take_along_axis(energy, order, axis=1) if m else np.zeros((0, 4))
    mix = [f"{PARTS[order[j, 0]]}+{PARTS[order[j, 1]]}"
           if share[j, 0] < MIX_DOMINANT and share[j, 1] >= MIX_SECOND else None for j in range(m)]
    rigid = floating & (np.abs(lam) < 2 * math.pi * RIGID_HZ) if m else np.zeros(0, bool)
    return tuple(_mode_label(int(n[j]), int(s[j]), str(whirl[j]), PARTS[int(parts[j])], plate_mn[j], mix[j], 1,
                             bool(rigid[j])) for j in range(m))


@lru_cache(maxsize=4096)
def _mode_label(n, s, whirl, part, plate_mn, mix=None, index=1, rigid=False) -> ModeLabel:
    """Shared immutable labels: a sweep repeats a few dozen distinct ones thousands of times."""
    return ModeLabel(n=n, s=s, whirl=whirl, part=part, plate_mn=plate_mn, mix=mix, index=index, rigid=rigid)


def unique_labels(labels, freq_hz, cluster_tol: float) -> tuple:
    """Make label texts unique within one speed: a repeated text at a distinct frequency gets ``#2``, ``#3``.

    Members of one degenerate group (neighbours in frequency closer than ``cluster_tol``, a cos/sin
    pair or an FE pair split by the mesh) are one family and share its text.

    Parameters
    ----------
    labels : sequence of ModeLabel
        One speed's labels, modes sorted by frequency.
    freq_hz : array_like
        Their frequencies.
    cluster_tol : float
        Relative gap of a degenerate group.

    Returns
    -------
    tuple of ModeLabel

    Example
    -------
    >>> lab = ModeLabel(1, 0, "standing", "rocking")
    >>> [l.text for l in unique_labels([lab, lab, lab], [400.0, 400.1, 5600.0], 0.02)]
    ['(0,1) rocking standing', '(0,1) rocking standing', '(0,1) rocking standing #2']
    """
    f = np.abs(np.asarray(freq_hz, float))
    out = list(labels)
    groups: dict = {}
    for j, lab in enumerate(labels):
        groups.setdefault(lab.text, []).append(j)
    for text, idx in groups.items():
        if len(idx) < 2:
            continue
        k, prev = 1, idx[0]
        for j in idx[1:]:
            gap = abs(f[j] - f[prev]) / max(f[j], f[prev], 1e-9)
            if gap >= cluster_tol and not (labels[j].rigid and labels[prev].rigid):
                k += 1
            prev = j
            if k > 1:
                l = labels[j]
                out[j] = _mode_label(l.n, l.s, l.whirl, l.part, l.plate_mn, l.mix, k, l.rigid)
    return tuple(out)


def _sign_changes(prof: np.ndarray) -> np.ndarray:
    """Sign changes down each column of a complex (nr, m) profile after its best real rotation.

    Values below 2 % of the column's largest are skipped (they carry no sign), vectorised by carrying
    the last kept sign forward.
    """
    phi = 0.5 * np.angle(np.sum(prof**2, axis=0))
    q = (prof * np.exp(-1j * phi)).real
    sign = np.where(np.abs(q) > 0.02 * np.abs(q).max(axis=0), np.sign(q), 0.0)
    idx = np.where(sign != 0, np.arange(len(q))[:, None], 0)
    np.maximum.accumulate(idx, axis=0, out=idx)                # row of the last kept value so far
    carried = np.take_along_axis(sign, idx, axis=0)
    changes = (carried[1:] * carried[:-1] < 0) & (sign[1:] != 0)
    return changes.sum(axis=0).astype(int)


def mass_normalise(vectors: np.ndarray, M) -> np.ndarray:
    """Scale columns so ``v^H M v = 1`` (helper for models)."""
    vec = np.asarray(vectors, complex)
    norms = np.sqrt(np.abs(np.einsum("ij,ij->j", vec.conj(), np.asarray(M @ vec))))
    return vec / np.where(norms > 0, norms, 1.0)
