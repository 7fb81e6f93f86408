"""``Modes``: the one result type both models return.

A model hands :func:`make_modes` its eigenvalues, its mass-normalised
displacement eigenvectors, an *observer* that maps its DOF vectors to
physical displacements, and the kinetic energy each part carries.  This module
then does, identically for every model:

* sorting by frequency;
* phase/sign normalisation on the *observed* field (largest observed value made
  real positive), so two models are normalised by the same physical rule;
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
import weakref
from functools import lru_cache
from dataclasses import dataclass, field
from typing import Any, Mapping, Optional, Protocol, Sequence

import numpy as np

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


@dataclass(frozen=True)
class ModeLabel:
    """What a person reads in the paper's Table 4 rows."""
    n: int            #: nodal diameters of the disk's response
    s: int            #: nodal circles of the disk's response
    whirl: str        #: "forward", "backward" or "standing"
    part: str         #: dominant part by kinetic energy: disk, rocking, axial, baseplate
    plate_mn: Optional[tuple] = None  #: baseplate half-wave counts (m, n) along (x, y)

    @property
    def text(self) -> str:
        if self.part == "baseplate" and self.plate_mn is not None:
            return f"({self.plate_mn[0]},{self.plate_mn[1]}) baseplate"
        if self.n == 0:
            return f"({self.s},{self.n}) {self.part}"
        return f"({self.s},{self.n}) {self.part} {self.whirl}"

    def to_dict(self) -> dict:
        return {"n": self.n, "s": self.s, "whirl": self.whirl, "part": self.part,
                "plate_mn": list(self.plate_mn) if self.plate_mn else None, "label": self.text}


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
    >>> modes.disk_w(r, theta)          # (npoints, nmodes) complex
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
        """Disk transverse displacement at points ``(r, theta)``, shape (npoints, nmodes)."""
        r, theta = np.broadcast_arrays(np.asarray(r, float).ravel(), np.asarray(theta, float).ravel())
        out = _apply(self.observer.disk(r, theta), self.vectors)
        return np.zeros((len(r), len(self)), complex) if out is None else out

    def base_w(self, x, y) -> np.ndarray:
        """Baseplate transverse displacement at points ``(x, y)``, shape (npoints, nmodes)."""
        x, y = np.broadcast_arrays(np.asarray(x, float).ravel(), np.asarray(y, float).ravel())
        out = _apply(self.observer.base(x, y), self.vectors)
        return np.zeros((len(x), len(self)), complex) if out is None else out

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
        lines = [head, f"{'#':>3} {'f [Hz]':>11} {'zeta':>8}  {'label':<28} {'disk':>5} {'rock':>5} "
                       f"{'axial':>5} {'base':>5}"]
        shown = 0
        for i in range(len(self)):
            if (fmax is not None and self.frequency_hz[i] > fmax) or (count is not None and shown >= count):
                break
            e = self.energy[i]
            lines.append(f"{i:>3} {self.frequency_hz[i]:>11.3f} {self.damping_ratio[i]:>8.2e}  "
                         f"{self.labels[i].text:<28} {e[0]:>5.2f} {e[1]:>5.2f} {e[2]:>5.2f} {e[3]:>5.2f}")
            shown += 1
        if shown < len(self):
            lines.append(f"({len(self) - shown} more modes above {self.frequency_hz[shown]:.1f} Hz)")
        return "\n".join(lines)


# ----------------------------------------------------------------------------
# construction: sorting, normalisation and labels shared by every model
# ----------------------------------------------------------------------------
LABEL_NR, LABEL_NT, PLATE_GRID = 16, 64, 25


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


def _label_matrices(observer, system: str, case: Case):
    """Observation matrices on the label grid, cached per observer (a sweep reuses one observer)."""
    key = (system, case.disk.a, case.disk.b, case.baseplate.La, case.baseplate.Lb)
    try:
        cached = _LABEL_CACHE.get(observer)
    except TypeError:  # observer not weak-referenceable/hashable: no cache
        cached = None
    if cached is not None and cached[0] == key:
        return cached[1]
    R, T, X, Y = label_grid(case)
    mats = (observer.disk(R.ravel(), T.ravel()) if system in ("disk", "rotor", "full") else None,
            observer.base(X.ravel(), Y.ravel()) if system in ("base", "full") else None,
            observer.spindle() if system in ("rotor", "full") else None)
    try:
        _LABEL_CACHE[observer] = (key, mats)
    except TypeError:
        pass
    return mats


_LABEL_CACHE: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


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
        vec = np.array(vec, complex)
        kin = np.clip(np.asarray(kin, float).reshape(len(lam), 4), 0, None)
        order = np.lexsort((np.round(lam.real, 9), np.round(lam.imag, 6)))
        total = kin[order].sum(1, keepdims=True)
        lams.append(lam[order])
        vecs.append(vec[:, order])
        energies.append(kin[order] / np.where(total > 0, total, 1.0))
    lam, vec, energy = np.concatenate(lams), np.hstack(vecs), np.vstack(energies)

    Md, Mb, Ms = _label_matrices(observer, system, case)
    Wd, Wb, Qs = _apply(Md, vec), _apply(Mb, vec), _apply(Ms, vec)
    if Qs is not None:  # scale tilts by the disk radius so all entries are lengths
        Qs = Qs * np.array([1, 1, 1, case.disk.b, case.disk.b])[:, None]
    vec /= _phases([w for w in (Wd, Wb, Qs) if w is not None])
    # labels are invariant to each column's phase, so the observed fields need no rescaling
    labels = _labels(Wd, Wb, energy, lam, case)
    out, start = [], 0
    infos = infos if infos is not None else [None] * len(lams)
    for speed, l, info in zip(speeds_rpm, lams, infos):
        sl = slice(start, start + len(l))
        out.append(Modes(model, system, float(speed), lam[sl], vec[:, sl], observer, energy[sl], labels[sl], case,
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


def _labels(Wd, Wb, energy, lam, case) -> tuple:
    """Labels of all modes at once (vectorised over modes: a sweep labels thousands)."""
    m = len(lam)
    parts = np.argmax(energy, axis=1) if m else np.zeros(0, int)
    n = np.zeros(m, int)
    s = np.zeros(m, int)
    whirl = np.array(["standing"] * m, dtype=object)
    if Wd is not None and m:
        W = Wd.reshape(LABEL_NR, LABEL_NT, m)
        c = disk_harmonics(W)                                  # (nr, nt, m)
        kmax = LABEL_NT // 2 - 1
        r = np.arange(1, LABEL_NR + 1)[:, None, None]          # area weight ~ r
        p = np.sum(r * np.abs(c) ** 2, axis=0)                 # (nt, m)
        power = p[:kmax].copy()
        power[1:] += p[:-kmax:-1]                              # harmonics -1 .. -(kmax-1)
        n = np.argmax(power, axis=0)
        cols = np.arange(m)
        fwd = c[:, (-n) % LABEL_NT, cols]                      # e^{i(wt - n theta)}: forward wave
        bwd = c[:, n, cols]
        af, ab = np.linalg.norm(fwd, axis=0), np.linalg.norm(bwd, axis=0)
        rho = np.where(af + ab > 0, (af - ab) / np.where(af + ab > 0, af + ab, 1), 0.0)
        moving = (n > 0) & (np.abs(lam.imag) > 0) & (np.abs(rho) > 0.3)
        whirl[moving & (rho > 0)] = "forward"
        whirl[moving & (rho < 0)] = "backward"
        prof = np.where((n == 0) | (af >= ab), fwd, bwd)       # n = 0: fwd is c_0
        s = _sign_changes(prof)
        live = np.abs(W).reshape(-1, m).max(axis=0) > 0
        n, s = np.where(live, n, 0), np.where(live, s, 0)
    plate_mn = [None] * m
    if Wb is not None and m:
        plate_mn = _plate_mn(Wb, case)
    return tuple(ModeLabel(n=int(n[j]), s=int(s[j]), whirl=str(whirl[j]), part=PARTS[int(parts[j])],
                           plate_mn=plate_mn[j]) for j in range(m))


def _sign_changes(prof: np.ndarray) -> np.ndarray:
    """Sign changes down each column of a complex (nr, m) profile after its best real rotation."""
    phi = 0.5 * np.angle(np.sum(prof**2, axis=0))
    q = (prof * np.exp(-1j * phi)).real
    keep = np.abs(q) > 0.02 * np.abs(q).max(axis=0)
    out = np.zeros(q.shape[1], int)
    for j in range(q.shape[1]):
        out[j] = np.count_nonzero(np.diff(np.sign(q[keep[:, j], j])))
    return out


PLATE_WAVES = 8


@lru_cache(maxsize=16)
def _sine_tables(La: float, Lb: float):
    """sin(m pi x / La) on the label grid's x (rows m-1) and likewise for y: projections are two products."""
    x = np.linspace(0, La, PLATE_GRID)
    y = np.linspace(0, Lb, PLATE_GRID)
    k = np.arange(1, PLATE_WAVES + 1)[:, None]
    return np.sin(k * np.pi * x / La), np.sin(k * np.pi * y / Lb)


def _plate_mn(Wb, case) -> list:
    """Half-wave counts (m, n) of each column: the sine product with the largest projection."""
    m = Wb.shape[1]
    phi = 0.5 * np.angle(np.sum(Wb**2, axis=0))
    w = (Wb * np.exp(-1j * phi)).real.reshape(PLATE_GRID, PLATE_GRID, m)
    sx, sy = _sine_tables(case.baseplate.La, case.baseplate.Lb)
    proj = np.abs(np.einsum("ax,xyj,by->jab", sx, w, sy, optimize=True)).reshape(m, -1)
    best = np.argmax(proj, axis=1)  # first maximum in (m, n) order
    live = np.abs(w).reshape(-1, m).max(axis=0) > 0
    return [(int(b // PLATE_WAVES) + 1, int(b % PLATE_WAVES) + 1) if live[j] else None for j, b in enumerate(best)]


def mass_normalise(vectors: np.ndarray, M) -> np.ndarray:
    """Scale columns so ``v^H M v = 1`` (helper for models)."""
    vec = np.asarray(vectors, complex)
    norms = np.sqrt(np.abs(np.einsum("ij,ij->j", vec.conj(), np.asarray(M @ vec))))
    return vec / np.where(norms > 0, norms, 1.0)
