"""Automatic sizes of the reduced bases from the band of interest (``"auto"``; docs/reduced.md "Automatic sizes").

Each ``"auto"`` size is the smallest for which the model's *own* convergence estimate -- the change of every
mode in the band from the next-richer basis -- is below ``reduced.accuracy`` at every sampled speed of the
range ``0 .. top`` (:func:`diskxval.band.top_rpm`).  Nothing here looks at the FE model.

* **Nodal diameters** ``N``: harmonics ``n >= 2`` are exactly decoupled from each other, the hub and the
  plate (:mod:`diskxval.reduced.assemble`), so adding ``n = N + 1`` changes no other mode: ``N`` is the
  highest ``n`` whose lowest disk mode reaches the band edge in the space-fixed frame somewhere in the range.
  For the clamped disk the space-fixed frequencies are the rotating-frame ones ``+- n Omega / 2 pi``
  exactly, so the lowest is ``min |f_rot(Omega) - n Omega / 2 pi|`` over a fine speed grid: zero where
  the range crosses that harmonic's critical speed, which is therefore always in the basis.
* **Radial functions** ``S``: per harmonic, clamped-disk rotating-frame frequencies with ``S`` and
  ``S + 1`` functions (``R x R`` problems, microseconds); a mode counts if its space-fixed frequency
  reaches the band edge at some sampled speed.
* **Plate functions** ``P``: the baseplate alone (with its static foot shapes) over a geometric sequence
  of counts, each against the next.
* Then the assembled system itself, ``(N, S, P)`` against ``(N, S + 1, next P)``, at the sampled speeds;
  if that change exceeds the accuracy both grow and the check repeats.  Its largest change is the
  ``estimate`` reported with the sizes.

A change is measured relative to the mode's frequency, but not below :data:`FLOOR` times the band
(a backward wave near its critical speed, or a rigid-body mode, has ``f -> 0``), and it must be below
``SAFETY x accuracy``: with geometric convergence the change from the next basis underestimates the
error by the convergence ratio.

Example
-------
>>> from diskxval import load_case
>>> sizes = choose_sizes(load_case("paper", ["baseplate.edges=SSSS"]), "base")
>>> sizes.plate_modes > 40, sizes.estimate <= 1e-4
(True, True)
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla

from diskxval.band import band_edge_hz, is_auto, top_rpm
from diskxval.plate_geometry import require_rectangle
from diskxval.threads import single_threaded_blas

from .cache import LRU
from .disk import quadrature_points, radial_integrals
from .disk_basis import RadialSet
from .membrane import stresses

FLOOR = 0.01          #: relative changes are taken against max(f, FLOOR x band_hz)
SAFETY = 0.5          #: a change must be below SAFETY x accuracy (it underestimates the error)
SCAN_RADIAL = 10      #: radial functions of the nodal-diameter scan (converged far beyond its 10 % margin)
SCAN_SPEEDS = 65      #: speeds of the nodal-diameter scan over 0 .. top
MAX_ROUNDS = 6        #: growth rounds of the assembled-system check
SIZES = LRU("reduced auto sizes", 64)
#: the clamped disk's own scans (nodal diameters, radial functions): the same for every plate, foot and rotor a sweep
#: or a study varies, so a thickness sweep scans its disk once instead of once per point
DISK_SCANS = LRU("reduced auto disk scans", 32)


@dataclass(frozen=True)
class Sizes:
    """The reduced model's sizes, which of them were chosen automatically and why.

    Attributes
    ----------
    diameters, radial, plate_modes : int or str
        The sizes (``"auto"`` left for a part the system does not have).
    chosen : tuple of str
        The fields sized automatically.
    band_hz, edge_hz, top_rpm, accuracy : float
    estimate : float
        The assembled system's largest relative change from the next-richer basis over the band (NaN when
        no size was automatic).
    reasons : dict
        Field -> one sentence with the numbers that chose it.
    """
    diameters: object
    radial: object
    plate_modes: object
    chosen: tuple = ()
    band_hz: float = 0.0
    edge_hz: float = 0.0
    top_rpm: float = 0.0
    accuracy: float = 0.0
    estimate: float = float("nan")
    reasons: dict = field(default_factory=dict)

    def apply(self, case):
        """``case`` with these sizes in ``[reduced]``."""
        red = dataclasses.replace(case.reduced, diameters=self.diameters, radial=self.radial,
                                  plate_modes=self.plate_modes)
        return dataclasses.replace(case, reduced=red)

    def to_dict(self) -> dict:
        """Plain dict (JSON): sizes, ``chosen``, band, range, accuracy, ``estimate`` and ``reasons``."""
        out = {k: getattr(self, k) for k in ("diameters", "radial", "plate_modes")}
        out.update(chosen=list(self.chosen), band_hz=self.band_hz, edge_hz=self.edge_hz, top_rpm=self.top_rpm,
                   accuracy=self.accuracy,
                   estimate=None if np.isnan(self.estimate) else float(self.estimate), reasons=dict(self.reasons))
        return out


def choose_sizes(case, system: str, speeds_rpm=None) -> Sizes:
    """The sizes of ``case.reduced``, each ``"auto"`` one chosen from the band (module docstring).

    Parameters
    ----------
    case : diskxval.Case
    system : str
        ``"disk"``, ``"base"``, ``"rotor"`` or ``"full"``: only the parts the system has are sized.
    speeds_rpm : sequence of float, optional
        Speeds the model will be solved at; the range is sized to the fastest of these and ``speeds.campbell``.

    Returns
    -------
    Sizes

    Example
    -------
    >>> from diskxval import load_case
    >>> choose_sizes(load_case("paper", ["reduced.diameters=3"]), "disk").diameters
    3
    """
    st = case.reduced
    has_disk, has_base = system in ("disk", "rotor", "full"), system in ("base", "full")
    if has_base and st.plate != "modal":
        require_rectangle(case.baseplate, "the reduced model", 'holds a Ritz basis on a rectangle only: set '
                          'reduced.plate = "modal" with a reduced.plate_file (docs/baseplates.md)')
    auto = tuple(k for k, used in (("diameters", has_disk), ("radial", has_disk), ("plate_modes", has_base))
                 if used and is_auto(getattr(st, k)))
    if not auto:
        return Sizes(st.diameters, st.radial, st.plate_modes)
    top = top_rpm(case, speeds_rpm)
    key = (case.disk, case.rotor, case.baseplate, case.joint, st, case.compare.band_hz, system, top)
    return SIZES.get(key, lambda: _choose(case, system, top, auto))


def _choose(case, system, top, auto) -> Sizes:
    st = case.reduced
    edge = band_edge_hz(case)   # what the bases must hold; the accuracy is asked of the band itself
    band = case.compare.band_hz
    tol = SAFETY * st.accuracy
    floor = FLOOR * case.compare.band_hz
    speeds = np.unique([0.0, top / 2, top])
    omegas = np.array([case.omega(float(s)) for s in speeds])
    reasons = {}
    with single_threaded_blas():
        N, S, P = st.diameters, st.radial, st.plate_modes
        if "diameters" in auto:  # case.omega is rpm -> rad/s, validated above (omegas): the disk, top and edge decide
            N, reasons["diameters"] = DISK_SCANS.get(("diameters", case.disk, top, edge),
                                                     lambda: _diameters(case.disk, case, top, edge))
        if "radial" in auto:
            S, reasons["radial"] = DISK_SCANS.get(("radial", case.disk, int(N), tuple(omegas), band, tol, floor),
                                                  lambda: _radial(case.disk, int(N), omegas, band, tol, floor))
        cap = plate_cap(case) if "plate_modes" in auto else 900
        if "plate_modes" in auto:
            P, reasons["plate_modes"] = _plate(case, band, tol, floor, cap)
        sizes = Sizes(N, S, P, auto, case.compare.band_hz, edge, top, st.accuracy)
        first = sizes
        growable = [k for k in ("radial", "plate_modes") if k in auto]
        for _ in range(MAX_ROUNDS):
            changes = _system_changes(sizes, case, system, omegas, band, floor, growable, cap)
            estimate = sum(changes.values())
            if estimate <= tol or not changes:
                break
            grow = [k for k, v in changes.items() if v > tol / 2] or [max(changes, key=changes.get)]
            grown = dataclasses.replace(sizes, **{k: _richer(k, getattr(sizes, k), cap) for k in grow})
            if grown == sizes:
                break   # at the largest sizes (a modal file's last mode): the estimate says how far off
            sizes = grown
        for k in ("radial", "plate_modes"):
            if getattr(sizes, k) != getattr(first, k):
                reasons[k] += f"; grown to {getattr(sizes, k)} by the {system} check"
    reasons["system"] = (f"{system}: largest change of a mode below {band:.0f} Hz from the next-richer bases "
                         f"{estimate:.2g} (summed over the automatic ones) at {', '.join(f'{s:g}' for s in speeds)} rpm "
                         f"({'within' if estimate <= tol else 'NOT within'} {tol:.2g} = {SAFETY:g} x accuracy)")
    return dataclasses.replace(sizes, estimate=float(estimate), reasons=reasons)


def _richer(key: str, value: int, cap: int = 900) -> int:
    """The next-richer size of one basis: one more radial function, or the next plate count."""
    return min(value + 1, 40) if key == "radial" else next_plate_count(value, cap)


def next_plate_count(p: int, cap: int = 900) -> int:
    """The next plate count of the sequence (about x 1.25, at least + 8), at most ``cap`` (900; a modal file's
    mode count)."""
    return min(cap, max(p + 8, int(round(1.25 * p))))


def plate_cap(case) -> int:
    """The largest plate count: 900, or the modes a modal baseplate file holds."""
    if case.reduced.plate != "modal" or not case.reduced.plate_file:
        return 900
    from .assemble import plate_model
    return plate_model(case, "auto").size


def _rel_change(f, g, floor) -> float:
    """Largest ``|f - g| / max(g, floor)`` over the modes both lists hold (both ascending)."""
    k = min(len(f), len(g))
    if k == 0:
        return 0.0
    return float(np.max(np.abs(f[:k] - g[:k]) / np.maximum(np.abs(g[:k]), floor)))


# -- nodal diameters and radial functions: the clamped disk harmonic by harmonic ------------------------------

def harmonic_hz(disk, n: int, count: int, omegas) -> np.ndarray:
    """Rotating-frame frequencies [Hz] of the clamped disk's harmonic ``n``, shape ``(len(omegas), count)``.

    ``M``, bending ``K_b`` and membrane ``K_s`` per unit ``Omega^2`` of :func:`reduced.disk.radial_integrals`
    without the rigid hub functions (a fixed hub); in the rotating frame there is no Coriolis term and no
    kinetic softening, so ``(K_b + Omega^2 h K_s) v = omega^2 rho h M v``.
    """
    r, w = quadrature_points(disk, count)
    sig_r, sig_t = stresses(disk, 1.0, r)
    I = radial_integrals(disk, RadialSet(disk, n, count), r, w, sig_r, sig_t)
    cut = slice(1, None) if I["rigid"] else slice(None)
    m, kb, ks = (I[k][cut, cut] for k in ("m", "kb", "ks"))
    out = np.empty((len(omegas), count))
    for i, om in enumerate(omegas):
        mu = sla.eigh(kb + om**2 * disk.h * ks, disk.rho * disk.h * m, eigvals_only=True)
        out[i] = np.sqrt(np.clip(mu, 0, None)) / (2 * np.pi)
    return out


def _diameters(disk, case, top, edge):
    """Highest ``n`` whose lowest space-fixed frequency reaches ``edge`` in ``0 .. top`` (at least 1)."""
    grid = np.linspace(0.0, top, SCAN_SPEEDS) if top > 0 else np.zeros(1)
    omegas = np.array([case.omega(float(s)) for s in grid])
    spin_hz = omegas / (2 * np.pi)
    N, lowest, outside = 1, {}, 0
    for n in range(0, 31):
        back = harmonic_hz(disk, n, SCAN_RADIAL, omegas)[:, 0] - n * spin_hz
        low = 0.0 if back.min() <= 0 <= back.max() else float(np.abs(back).min())
        lowest[n] = low
        if low <= edge:
            N, outside = max(N, n), 0
        else:
            outside += 1
            if outside == 2 and lowest[n] > lowest[n - 1]:
                break  # growing: no higher harmonic comes back into the band
    nxt = N + 1
    why = (f"n = 0..{N}: n = {N} reaches {lowest[N]:.0f} Hz in the space-fixed frame over 0-{top:g} rpm; "
           + (f"n = {nxt} stays above {lowest[nxt]:.0f} Hz > the band edge {edge:.0f} Hz "
              "(harmonics n >= 2 are decoupled: adding it changes no mode)" if nxt in lowest else
              "the largest allowed"))
    return N, why


def _radial(disk, N, omegas, edge, tol, floor):
    """Smallest count whose in-band harmonic modes change by less than ``tol`` at ``S + 1``, every ``n <= N``."""
    spin_hz = omegas / (2 * np.pi)
    worst = {}
    for S in range(2, 40):
        ok, worst = True, {}
        for n in range(N + 1):
            f, g = harmonic_hz(disk, n, S, omegas), harmonic_hz(disk, n, S + 1, omegas)[:, :S]
            space = np.abs(g - n * spin_hz[:, None])   # the lower (backward) wave's space-fixed frequency
            inband = space <= edge
            ch = np.abs(f - g) / np.maximum(space, floor)
            worst[n] = float(ch[inband].max()) if inband.any() else 0.0
            if worst[n] > tol:
                ok = False
                break
        if ok:
            n_max = max(worst, key=worst.get)
            return S, (f"{S} per n: the clamped disk's modes below {edge:.0f} Hz (space-fixed, every speed) change "
                       f"by at most {worst[n_max]:.2g} (n = {n_max}) with {S + 1}")
    return 39, "39 per n: the largest allowed (not converged)"


# -- plate functions: the baseplate alone ---------------------------------------------------------------------

def _plate_hz(case, count) -> np.ndarray:
    from .assemble import plate_model
    pb = plate_model(case, count)
    mu = sla.eigh(pb.K, pb.M, eigvals_only=True)
    return np.sqrt(np.clip(mu, 0, None)) / (2 * np.pi)


def _plate(case, edge, tol, floor, cap=900):
    """Smallest count of the sequence whose baseplate modes below ``edge`` change by less than ``tol`` next."""
    P = min(16, cap)
    f = _plate_hz(case, P)
    while P < cap:
        Q = next_plate_count(P, cap)
        g = _plate_hz(case, Q)
        inband = g[g <= edge]
        ch = _rel_change(f[:len(inband)], inband, floor)
        if ch <= tol and len(f) > len(inband):   # P holds every mode below the edge (a modal file's count)
            return P, (f"{P} ({case.reduced.plate_basis}): the baseplate's {len(inband)} modes below {edge:.0f} Hz "
                       f"change by at most {ch:.2g} with {Q}")
        P, f = Q, g
    return cap, f"{cap}: the largest allowed (not converged)"


# -- the assembled system ---------------------------------------------------------------------------------------

def _system_changes(sizes, case, system, omegas, edge, floor, keys, cap=900) -> dict:
    """Per automatic basis in ``keys``: the largest relative change of the system's modes below ``edge`` when
    only that basis grows to its next-richer size (``S + 1``; the next plate count), over ``omegas``."""
    from .assemble import assemble
    from .solve import Solver

    def spectra(sz):
        sv = Solver(assemble(sz.apply(case), system))
        return [sv.frequencies(om) / (2 * np.pi) for om in omegas]

    keys = [k for k in keys if isinstance(getattr(sizes, k), int)]
    if not keys:
        return {}
    base = spectra(sizes)
    out = {}
    for k in keys:
        rich = spectra(dataclasses.replace(sizes, **{k: _richer(k, getattr(sizes, k), cap)}))
        out[k] = max(_rel_change(f, g[g <= edge], floor) for f, g in zip(base, rich))
    return out
