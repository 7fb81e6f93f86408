"""Which family a mode belongs to, for damping per family: disk (with its nodal circles and diameters), baseplate
or spindle.

A drive's damping differs by family: a disk's waves are damped by the air and the disk's material (by ``(s, n)``,
e.g. ``(0,0)`` by the clamp), the baseplate by its joints, the spindle by its bearings.  The family is read from
the mode itself, the same way for both models: the part carrying most kinetic energy (the models' shares: disk,
rocking, axial, baseplate — rocking and axial are the spindle's), and for a disk mode ``n`` = the strongest
harmonic ``cos n theta`` of ``w`` on a ring grid and ``s`` = the sign changes of that harmonic's radial profile
(phase-aligned; a travelling wave's profile is complex).

Example
-------
>>> import numpy as np
>>> r, t = np.linspace(0.2, 1.0, 12), np.linspace(0, 2 * np.pi, 48, endpoint=False)
>>> W = np.outer(r - 0.6, np.cos(3 * t))                  # one nodal circle, three nodal diameters
>>> disk_indices(W[None])
[(1, 3)]
"""
from __future__ import annotations

import numpy as np

from .mode_container import apply_matrix

#: kinetic-share columns (the models' ``kinetic``: disk, rocking, axial, baseplate) -> family
SHARE_FAMILY = ("disk", "spindle", "spindle", "base")
FAMILIES = ("disk", "base", "spindle")
#: radial samples below this share of the profile's peak are not counted in the sign changes (round-off nodes)
PROFILE_FLOOR = 0.02


def ring_grid(a: float, b: float, nr: int = 12, nt: int = 48):
    """Radii from just outside the clamp ``a`` to the rim ``b`` and angles, flattened as the observer reads them."""
    r = np.linspace(a + 0.05 * (b - a), b, nr)
    t = np.linspace(0.0, 2 * np.pi, nt, endpoint=False)
    R, T = np.meshgrid(r, t, indexing="ij")
    return R.ravel(), T.ravel(), (nr, nt)


def disk_indices(W: np.ndarray) -> list:
    """``(s, n)`` of each field ``W[k]`` on the ring grid (shape ``(m, nr, nt)``, complex allowed)."""
    N = W.shape[2]
    C = np.fft.fft(np.asarray(W), axis=2) / N               # C[:, :, n] and C[:, :, N - n]: e^{+-i n theta}
    ns = np.arange(N // 2 + 1)
    plus, minus = np.sum(np.abs(C[:, :, ns]) ** 2, axis=1), np.sum(np.abs(C[:, :, (-ns) % N]) ** 2, axis=1)
    power = plus + np.where(ns > 0, minus, 0.0)
    out = []
    for k in range(W.shape[0]):
        n = int(np.argmax(power[k]))
        prof = C[k, :, n] if plus[k, n] >= minus[k, n] else C[k, :, (-n) % N]
        peak = prof[np.argmax(np.abs(prof))]
        real = np.real(prof * np.conj(peak)) / max(abs(peak), 1e-300)
        real = real[np.abs(real) > PROFILE_FLOOR * np.abs(real).max(initial=0.0)]
        out.append((int(np.count_nonzero(np.diff(np.sign(real)) != 0)), n))
    return out


def mode_families(X: np.ndarray, shares: np.ndarray, disk_rows=None, grid_shape=None) -> list:
    """Family keys of the columns of ``X`` (displacement vectors): ``"base"``, ``"spindle"`` or ``"disk s,n"``.

    Parameters
    ----------
    X : ndarray, shape (ndof, m)
    shares : ndarray, shape (m, 4)
        Kinetic energies per part (the model's): disk, rocking, axial, baseplate.
    disk_rows : ndarray or sparse, shape (nr * nt, ndof), optional
        The observer's rows of the disk's ``w`` on :func:`ring_grid`; without them disk modes are ``"disk"``.
    grid_shape : tuple, optional
        ``(nr, nt)``.

    Returns
    -------
    list of str
    """
    share = np.asarray(shares, float)
    part = [SHARE_FAMILY[int(np.argmax([s[0], s[1] + s[2], 0.0, s[3]]))] for s in share]
    if disk_rows is None or not any(p == "disk" for p in part):
        return part
    W = np.asarray(disk_rows @ X).T.reshape((X.shape[1],) + tuple(grid_shape))
    idx = disk_indices(W)
    return [f"disk {s},{n}" if p == "disk" else p for p, (s, n) in zip(part, idx)]


def family_zeta(key: str, families, default: float) -> float:
    """The damping ratio of a mode of family ``key`` (``"disk s,n"``, ``"disk"``, ``"base"``, ``"spindle"``):
    its own ``s,n`` entry, else its part's, else ``default``."""
    table = dict(families)
    if key in table:
        return float(table[key])
    return float(table.get(key.split(" ")[0], default))


def classifier(observer, disk, kinetic, has_disk: bool, Q=None):
    """``X -> family keys`` of a model's modes, for modal damping per family: :func:`mode_families` with the model's
    kinetic shares (``kinetic(V)``) and its observer's disk rows on :func:`ring_grid`; ``X`` on the basis ``Q``
    (a projected system's) or full vectors.  The one builder both models' FRF and shock routes use."""
    rows = grid = None
    if has_disk:
        R, T, grid = ring_grid(disk.a, disk.b)
        rows = observer.disk(R, T)

    def classify(X):
        V = X if Q is None else apply_matrix(Q, X)  # a real basis times complex modes: no complex copy of Q
        return mode_families(V, kinetic(V), rows, grid)
    return classify

