"""Test fixtures (not shipped with the library): synthetic ``Modes`` with known answers.

Nothing here models the drive; these are analytic mode sets built through the
real :func:`diskxval.make_modes`, so they are phase-normalised and labelled
exactly like a model's output:

* :func:`annulus_modes` — shapes ``R_s(r) cos n theta`` / ``sin n theta``, with
  the cos/sin basis of each pair rotated by an arbitrary angle (what an FE
  mesh does) and, when spinning, split into forward/backward travelling waves;
* :func:`plate_modes` — baseplate sine modes ``sin(m pi x/La) sin(k pi y/Lb)``;
* :func:`two_dof_modes` — two shapes whose frequencies follow ``eig([[f1(Omega), c], [c, f2]])``:
  a crossing for ``c = 0`` and a veering of minimum gap ``2c`` at
  ``f1(Omega) = f2`` otherwise.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from diskxval.case import Case
from diskxval.modes import Modes, make_modes


@dataclass(frozen=True)
class FieldObserver:
    """Observer whose DOFs are amplitudes of given analytic fields.

    Parameters
    ----------
    disk_fns : sequence of callable ``(r, theta) -> array``
        One disk field per DOF (a DOF with no disk field uses ``None``).
    base_fns : sequence of callable ``(x, y) -> array``, optional
        One baseplate field per DOF (``None`` entries allowed).
    spindle_map : ndarray, shape (5, ndof), optional
        Spindle ``(z, x, y, theta_x, theta_y)`` per DOF.

    Example
    -------
    >>> import numpy as np
    >>> obs = FieldObserver([lambda r, t: r * np.cos(t)])
    >>> obs.disk(np.array([1.0]), np.array([0.0])).tolist()
    [[1.0]]
    """
    disk_fns: Sequence = ()
    base_fns: Sequence = ()
    spindle_map: np.ndarray | None = None

    @property
    def ndof(self) -> int:
        return max(len(self.disk_fns), len(self.base_fns),
                   0 if self.spindle_map is None else self.spindle_map.shape[1])

    def _cols(self, fns, u, v):
        if not any(f is not None for f in fns):
            return None
        out = np.zeros((len(u), self.ndof))
        for k, f in enumerate(fns):
            if f is not None:
                out[:, k] = f(u, v)
        return out

    def disk(self, r, theta):
        return self._cols(self.disk_fns, r, theta)

    def base(self, x, y):
        return self._cols(self.base_fns, x, y)

    def spindle(self):
        return self.spindle_map


def radial(case: Case, s: int) -> Callable:
    """Radial profile with ``s`` sign changes in ``a < r < b``, zero at the clamp ``r = a``."""
    a, b = case.disk.a, case.disk.b

    def R(r):
        u = (np.asarray(r) - a) / (b - a)
        return np.sin((s + 0.5) * math.pi * u)
    return R


def annulus_frequency(n: int, s: int) -> float:
    """Toy rest frequencies [Hz]: distinct for every (n, s), pairs for n >= 1."""
    return 400.0 * (1 + 0.35 * n**2 + 2.2 * s) + 30.0 * (n == 0)


def annulus_modes(case: Case, speed_rpm: float = 0.0, n_max: int = 3, s_max: int = 1, angle=0.0,
                  freq_scale: float = 1.0, model: str = "toy", drop: Sequence = ()) -> Modes:
    """Disk (system ``disk``) modes ``R_s(r) cos n(theta - angle_n)``, ``sin n(...)``.

    Parameters
    ----------
    case : Case
        Geometry (radii) and the case passed to ``make_modes``.
    speed_rpm : float
        At 0 the n >= 1 modes are standing cos/sin pairs at equal frequency;
        otherwise forward/backward waves ``e^{-+ i n theta}`` at ``f -+ n Omega / 2 pi``.
    n_max, s_max : int
        Largest nodal diameter and nodal-circle counts.
    angle : float or callable ``n -> float``
        Rotation of each pair's basis [rad] (an "other model" picks its own).
    freq_scale : float or callable ``(n, s) -> float``
        Multiplies the frequencies (a model error).
    model : str
        Name stored in the Modes.
    drop : sequence of (n, s)
        Families left out (to test unmatched modes).

    Returns
    -------
    Modes

    Example
    -------
    >>> from diskxval import load_case
    >>> m = annulus_modes(load_case("paper"), n_max=1, s_max=0)
    >>> [round(float(f), 1) for f in m.frequency_hz]
    [430.0, 540.0, 540.0]
    """
    fns, lam, vec = [], [], []
    om = speed_rpm * 2 * math.pi / 60
    ndof = sum((1 if n == 0 else 2) for n in range(n_max + 1) for s in range(s_max + 1) if (n, s) not in drop)
    for n in range(n_max + 1):
        for s in range(s_max + 1):
            if (n, s) in drop:
                continue
            R = radial(case, s)
            f0 = annulus_frequency(n, s) * (freq_scale(n, s) if callable(freq_scale) else freq_scale)
            k = len(fns)
            if n == 0:
                fns.append(lambda r, t, R=R: R(r))
                v = np.zeros(ndof, complex)
                v[k] = 1
                lam.append(2j * math.pi * f0)
                vec.append(v)
                continue
            fns.append(lambda r, t, R=R, n=n: R(r) * np.cos(n * t))
            fns.append(lambda r, t, R=R, n=n: R(r) * np.sin(n * t))
            al = n * (angle(n) if callable(angle) else angle)
            if om == 0:
                basis = [(math.cos(al), math.sin(al)), (-math.sin(al), math.cos(al))]
                freqs = [f0, f0]
            else:  # forward e^{-i n theta} = cos - i sin (travels with +theta), backward cos + i sin
                ph = np.exp(1j * al)
                basis = [(ph, -1j * ph), (ph, 1j * ph)]
                freqs = [f0 + n * om / (2 * math.pi), f0 - n * om / (2 * math.pi)]
            for (cc, ss), f in zip(basis, freqs):
                v = np.zeros(ndof, complex)
                v[k], v[k + 1] = cc, ss
                lam.append(2j * math.pi * f)
                vec.append(v)
    kin = np.tile([1.0, 0, 0, 0], (len(lam), 1))
    return make_modes(model, "disk", case, speed_rpm, np.array(lam), np.array(vec).T, FieldObserver(fns), kin)


def plate_modes(case: Case, m_max: int = 3, k_max: int = 2, freq_scale: float = 1.0,
                model: str = "toy") -> Modes:
    """Baseplate (system ``base``) sine modes with simply-supported frequencies.

    Example
    -------
    >>> from diskxval import load_case
    >>> plate_modes(load_case("paper"), 1, 1).labels[0].plate_mn
    (1, 1)
    """
    p = case.baseplate
    fns, lam = [], []
    for m in range(1, m_max + 1):
        for k in range(1, k_max + 1):
            fns.append(lambda x, y, m=m, k=k: np.sin(m * math.pi * x / p.La) * np.sin(k * math.pi * y / p.Lb))
            w = math.pi**2 * ((m / p.La) ** 2 + (k / p.Lb) ** 2) * math.sqrt(p.D / (p.rho * p.h))
            lam.append(1j * w * freq_scale)
    kin = np.tile([0, 0, 0, 1.0], (len(lam), 1))
    return make_modes(model, "base", case, 0.0, np.array(lam), np.eye(len(lam)), FieldObserver((), fns), kin)


def _orthogonal_profile(case: Case) -> Callable:
    """``radial(case, 1)`` made orthogonal to ``radial(case, 0)`` with the area weight ``r dr``, same norm.

    The toy's two DOFs then are orthogonal as observed, as mass-normalised
    modes of a real model are, so MACs mean what they say.
    """
    a, b = case.disk.a, case.disk.b
    R0, R1 = radial(case, 0), radial(case, 1)
    r = a + (b - a) * (np.arange(4000) + 0.5) / 4000
    c = np.sum(R1(r) * R0(r) * r) / np.sum(R0(r) ** 2 * r)
    scale = math.sqrt(np.sum(R0(r) ** 2 * r) / np.sum((R1(r) - c * R0(r)) ** 2 * r))  # same norm as R0
    return lambda rr: scale * (R1(rr) - c * R0(rr))


def two_dof_frequencies(speed_rpm, f10=400.0, slope=0.02, f2=500.0, coupling=10.0) -> np.ndarray:
    """Exact toy frequencies [Hz], shape (..., 2): eigenvalues of ``[[f10 + slope rpm, c], [c, f2]]``."""
    s = np.asarray(speed_rpm, float)
    f1 = f10 + slope * s
    mid, half = (f1 + f2) / 2, np.sqrt(((f1 - f2) / 2) ** 2 + coupling**2)
    return np.stack([mid - half, mid + half], axis=-1)


def two_dof_modes(case: Case, speed_rpm: float, coupling: float = 10.0, same_symmetry: bool = True,
                  f10: float = 400.0, slope: float = 0.02, f2: float = 500.0, model: str = "toy") -> Modes:
    """Two disk shapes whose frequencies cross (``coupling = 0``) or veer.

    Shape 1 is ``R_0(r)`` (umbrella, n = 0).  Shape 2 is ``R_1(r)`` (n = 0, one
    nodal circle: same symmetry, can couple) or ``R_0(r) cos 2 theta``
    (different symmetry).  The frequency matrix ``[[f10 + slope rpm, c], [c, f2]]``
    gives a veering at ``rpm* = (f2 - f10) / slope`` with minimum gap ``2 |c|``.

    Example
    -------
    >>> from diskxval import load_case
    >>> m = two_dof_modes(load_case("paper"), 5000.0, coupling=10.0)
    >>> [round(float(f), 6) for f in m.frequency_hz]
    [490.0, 510.0]
    """
    R0, R1 = radial(case, 0), _orthogonal_profile(case)
    g2 = (lambda r, t: R1(r)) if same_symmetry else (lambda r, t: math.sqrt(2) * R0(r) * np.cos(2 * t))
    A = np.array([[f10 + slope * speed_rpm, coupling], [coupling, f2]])
    f, V = np.linalg.eigh(A)
    kin = np.tile([1.0, 0, 0, 0], (2, 1))
    return make_modes(model, "disk", case, speed_rpm, 2j * math.pi * f, V.astype(complex),
                      FieldObserver([lambda r, t: R0(r), g2]), kin)
