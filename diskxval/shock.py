"""Half-sine shock of either model: the pulse, its shock response spectrum and the modal time response (issue 24).

Nothing here knows either model; it takes their matrices (or their roots and factors) and an inertial load.

* :func:`half_sine` -- ``a(t) = A g sin(pi t / T)`` for ``0 <= t <= T``, 0 after (``g = 9.80665 m/s^2``).
* :func:`shock_response_spectrum` -- the maximax absolute-acceleration SRS by Smallwood's ramp-invariant digital
  filter (D. O. Smallwood, "An improved recursive formula for calculating shock response spectra", *Shock and
  Vibration Bulletin* 51, 1981), run with :func:`scipy.signal.lfilter`.
* :func:`modal_time_response` -- complex-mode superposition of ``M q'' + D q' + K q = -load a(t)``: with the roots
  and factors of :func:`diskxval.receptance.modal_decomposition` (``P(s)^-1 = X diag(1 / (s - lam)) Y``) each mode
  obeys ``eta_r' = lam_r eta_r - (Y load)_r a(t)`` and ``q = X eta``.  Between samples ``a`` is taken linear
  (first-order hold), which each mode integrates exactly:

      ``eta_{k+1} = e^{lam h} eta_k + p [a_k (Gamma0 - Gamma1) + a_{k+1} Gamma1]``,
      ``Gamma0 = h phi1(lam h)``, ``Gamma1 = h phi2(lam h)``, ``phi1(z) = (e^z - 1) / z``,
      ``phi2(z) = (e^z - 1 - z) / z^2``.

  A truncated set (``|Im lam| <= 2 pi fmax``) can add the left-out modes' quasi-static share
  ``B_out [K^-1 - sum_kept X_r Y_r / (-lam_r)] (-load) a(t)`` (MacNeal's residual, as
  :func:`diskxval.receptance.modal_response` adds it to a receptance).  Each mode's share of each output's peak is
  kept ("which modes carry the peak").
* :func:`newmark` -- average-acceleration Newmark (trapezoidal, unconditionally stable, second order) on the dense
  matrices: the independent direct time integration the modal route is checked against.

Units SI; ``q`` is the motion *relative* to the moving supports (docs/shock.md), in the space-fixed frame.

Example
-------
>>> import numpy as np
>>> t = np.linspace(0.0, 0.01, 2001)
>>> a = half_sine(t, 300.0, 1e-3)                         # 300 g, 1 ms: the standard's drive shock level
>>> round(float(a.max() / G), 3)
300.0
>>> srs = shock_response_spectrum(t, a, [250.0], q=np.inf)   # undamped, rho = 2 f_n T = 0.5: the residual peak
>>> round(float(srs[0] / a.max()), 4)                      # 2 rho |cos(pi rho / 2)| / |rho^2 - 1| = 0.9428
0.9428
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from diskxval.errors import CaseError
from diskxval.receptance import Damping, modal_decomposition
from diskxval.threads import single_threaded_blas

G = 9.80665                 #: standard gravity [m/s^2]
SRS_POINTS_PER_CYCLE = 32   #: the SRS samples each oscillator at least this often: a peak within 1 - cos(pi/32)
SAMPLES_PER_PERIOD = 10     #: the time step must sample the highest kept mode at least this often
SERIES_BELOW = 0.05         #: |lam h| below which phi1, phi2 come from their Taylor series (no cancellation)


def half_sine(t, amplitude_g: float, duration_s: float) -> np.ndarray:
    """A half-sine acceleration pulse [m/s^2]: ``A g sin(pi t / T)`` on ``0 <= t <= T``, 0 elsewhere.

    Raises
    ------
    CaseError
        ``amplitude_g <= 0`` or ``duration_s <= 0`` (or not finite).

    Example
    -------
    >>> [round(float(v / G), 12) for v in half_sine([0.0, 1e-3, 3e-3], 50.0, 2e-3)]   # the paper's 2 ms 50 g
    [0.0, 50.0, 0.0]
    """
    if not (math.isfinite(amplitude_g) and amplitude_g > 0):
        raise CaseError(f"amplitude = {amplitude_g!r}: expected a peak acceleration > 0 [g]")
    if not (math.isfinite(duration_s) and duration_s > 0):
        raise CaseError(f"duration = {duration_s!r}: expected a pulse duration > 0 [s]")
    t = np.asarray(t, float)
    inside = (t >= 0) & (t <= duration_s)
    return np.where(inside, amplitude_g * G * np.sin(np.pi * np.clip(t, 0, duration_s) / duration_s), 0.0)


def _uniform_step(t) -> float:
    """The step of a uniform, increasing time grid (two or more samples)."""
    t = np.asarray(t, float)
    if t.ndim != 1 or t.size < 2:
        raise CaseError("t: expected a time grid of two or more samples")
    d = np.diff(t)
    h = float(d.mean())
    if not (h > 0 and np.all(np.abs(d - h) <= 1e-6 * h)):
        raise CaseError("t: expected uniform, increasing time steps")
    return h


def check_time_step(dt_s: float, fmax_hz: float, duration_s: float | None = None) -> None:
    """Refuse a time step that samples the highest kept mode (or the pulse) too coarsely.

    ``dt <= 1 / (SAMPLES_PER_PERIOD fmax)``: the first-order hold integrates every mode exactly for the sampled
    ``a(t)``, but a peak between samples is missed by up to ``1 - cos(pi / SAMPLES_PER_PERIOD)`` (5 %), and the
    pulse needs as many samples (``dt <= T / SAMPLES_PER_PERIOD``).

    Example
    -------
    >>> check_time_step(1e-5, 5000.0, 1e-3)
    >>> check_time_step(1e-4, 5000.0)
    Traceback (most recent call last):
    ...
    diskxval.errors.CaseError: dt = 0.0001 s: too coarse for fmax = 5000 Hz; expected dt <= 2e-05 s (10 samples per period of the highest kept mode)
    """
    if not (math.isfinite(dt_s) and dt_s > 0):
        raise CaseError(f"dt = {dt_s!r}: expected a time step > 0 [s]")
    top = 1.0 / (SAMPLES_PER_PERIOD * fmax_hz)
    if dt_s > top * (1 + 1e-9):
        raise CaseError(f"dt = {dt_s:g} s: too coarse for fmax = {fmax_hz:g} Hz; expected dt <= {top:g} s "
                        f"({SAMPLES_PER_PERIOD} samples per period of the highest kept mode)")
    if duration_s is not None and dt_s > duration_s / SAMPLES_PER_PERIOD * (1 + 1e-9):
        raise CaseError(f"dt = {dt_s:g} s: too coarse for the pulse of {duration_s:g} s; expected dt <= "
                        f"{duration_s / SAMPLES_PER_PERIOD:g} s ({SAMPLES_PER_PERIOD} samples per pulse)")


def smallwood_coefficients(fn_hz: float, q: float, dt: float):
    """``(b, a)`` of Smallwood's ramp-invariant filter from base to absolute acceleration of an SDOF oscillator.

    ``E = exp(-zeta w_n dt)``, ``B = w_d dt``, ``C = E cos B``, ``S = E sin B / B``: ``b = (1 - S, 2 (S - C), E^2 - S)``,
    ``a = (1, -2 C, E^2)`` (``zeta = 1 / (2 Q)``; ``Q = inf`` is undamped).
    """
    zeta = 0.0 if math.isinf(q) else 1.0 / (2.0 * q)
    wn = 2 * math.pi * fn_hz
    E = math.exp(-zeta * wn * dt)
    B = wn * math.sqrt(1 - zeta**2) * dt
    C = E * math.cos(B)
    S = E * math.sin(B) / B
    return np.array([1 - S, 2 * (S - C), E * E - S]), np.array([1.0, -2 * C, E * E])


def shock_response_spectrum(t, accel, freqs_hz, q: float = 10.0,
                            points_per_cycle: int = SRS_POINTS_PER_CYCLE) -> np.ndarray:
    """Maximax absolute-acceleration shock response spectrum [units of ``accel``].

    For each natural frequency the input, taken linear between samples, is resampled (linear interpolation: the
    same signal) to at least ``points_per_cycle`` samples per cycle, followed by zeros for 1.5 cycles so the
    residual peak after a pulse is seen, and filtered by :func:`smallwood_coefficients`.

    Parameters
    ----------
    t : array_like
        Uniform time grid [s].
    accel : array_like
        Base acceleration at ``t``.
    freqs_hz : array_like
        Natural frequencies [Hz], > 0.
    q : float
        Quality factor ``Q = 1 / (2 zeta)`` (10: 5 % damping, the usual; ``inf``: undamped).
    points_per_cycle : int

    Returns
    -------
    ndarray, shape (len(freqs_hz),)
        ``max_t |x''(t)|`` of each oscillator.

    Example
    -------
    >>> import numpy as np
    >>> t = np.linspace(0.0, 0.02, 4001)
    >>> srs = shock_response_spectrum(t, half_sine(t, 50.0, 2e-3), [1.0, 10000.0], q=10.0)
    >>> [round(float(s / (50 * G)), 2) for s in srs]    # far below: ~ 4 f_n T; far above: the input's own peak
    [0.01, 1.0]
    """
    from scipy.signal import lfilter
    dt = _uniform_step(t)
    t = np.asarray(t, float)
    x = np.asarray(accel, float)
    if x.shape != t.shape:
        raise CaseError(f"accel: expected one value per time sample ({t.size}), got shape {x.shape}")
    f = np.asarray(freqs_hz, float).ravel()
    if f.size == 0 or not np.all(np.isfinite(f) & (f > 0)):
        raise CaseError(f"freqs_hz = {freqs_hz!r}: expected natural frequencies > 0 [Hz]")
    if not (q > 0.5):
        raise CaseError(f"q = {q!r}: expected a quality factor > 0.5 (an underdamped oscillator)")
    out = np.zeros(f.size)
    for k, fn in enumerate(f):
        h = min(dt, 1.0 / (points_per_cycle * fn))
        n = int(math.ceil((t[-1] - t[0] + 1.5 / fn) / h)) + 1
        tf = t[0] + h * np.arange(n)
        xf = np.interp(tf, t, x, right=0.0)     # after the record: at rest (zeros), linear to them
        b, a = smallwood_coefficients(fn, q, h)
        out[k] = np.abs(lfilter(b, a, xf)).max()
    return out


def _phi(z: np.ndarray):
    """``phi1(z) = (e^z - 1) / z`` and ``phi2(z) = (e^z - 1 - z) / z^2`` (complex), by series where ``|z|`` is small."""
    z = np.asarray(z, complex)
    small = np.abs(z) < SERIES_BELOW
    zs = np.where(small, z, 0.0)
    p1s = sum(zs**k / math.factorial(k + 1) for k in range(12))
    p2s = sum(zs**k / math.factorial(k + 2) for k in range(12))
    zb = np.where(small, 1.0, z)
    # expm1 of a complex number, with no cancellation in the real part: e^x cos y - 1 = expm1(x) cos y - 2 sin^2(y/2)
    em1 = np.expm1(zb.real) * np.cos(zb.imag) - 2 * np.sin(zb.imag / 2) ** 2 + 1j * np.exp(zb.real) * np.sin(zb.imag)
    return np.where(small, p1s, em1 / zb), np.where(small, p2s, (em1 - zb) / zb**2)


def select_modes(lam, fmax_hz: float | None = None, n_modes: int | None = None) -> np.ndarray:
    """Which roots to keep: ``|Im lam| <= 2 pi fmax_hz``, or the ``n_modes`` lowest (a conjugate pair is one mode),
    or (neither) all.  A pair is never split.

    Example
    -------
    >>> import numpy as np
    >>> lam = np.array([-1 + 10j, -1 - 10j, -2 + 30j, -2 - 30j])
    >>> select_modes(lam, n_modes=1).tolist(), select_modes(lam, fmax_hz=40 / (2 * np.pi)).tolist()
    ([True, True, False, False], [True, True, True, True])
    """
    lam = np.asarray(lam)
    if fmax_hz is not None and n_modes is not None:
        raise CaseError("give fmax_hz or n_modes, not both")
    if fmax_hz is not None:
        if not (math.isfinite(fmax_hz) and fmax_hz > 0):
            raise CaseError(f"fmax = {fmax_hz!r}: expected a frequency > 0 [Hz]")
        return np.abs(lam.imag) <= 2 * np.pi * fmax_hz * (1 + 1e-12)
    if n_modes is None:
        return np.ones(lam.size, bool)
    up = np.sort(np.abs(lam[lam.imag >= 0].imag))
    if not (isinstance(n_modes, (int, np.integer)) and 1 <= n_modes <= up.size):
        raise CaseError(f"n_modes = {n_modes!r}: expected an integer 1 <= n_modes <= {up.size}")
    return np.abs(lam.imag) <= up[n_modes - 1] * (1 + 1e-12)


@dataclass(frozen=True)
class TimeResponse:
    """Outputs of a modal time response and each mode's share of each output's peak.

    Attributes
    ----------
    t : ndarray (n_t,)
    y : ndarray (n_out, n_t)
        The outputs (relative displacement [m] for displacement rows).
    peak_index : ndarray of int (n_out,)
        Sample of ``max |y|`` per output.
    frequency_hz, zeta : ndarray (n_modes,)
        Each kept mode (a conjugate pair, or a real root): ``|Im lam| / 2 pi`` and ``-Re lam / |lam|``.
    contribution : ndarray (n_out, n_modes)
        Each mode's share of ``y`` at that output's peak (a pair's two roots summed: real).
    static : ndarray (n_out,)
        The quasi-static residual's share at the peak (0 without it).
    """
    t: np.ndarray
    y: np.ndarray
    peak_index: np.ndarray
    frequency_hz: np.ndarray
    zeta: np.ndarray
    contribution: np.ndarray
    static: np.ndarray

    @property
    def peak(self) -> np.ndarray:
        """Signed value of ``y`` at each output's peak of ``|y|``."""
        return self.y[np.arange(self.y.shape[0]), self.peak_index]

    @property
    def peak_time(self) -> np.ndarray:
        """Time of each output's peak [s]."""
        return self.t[self.peak_index]

    def top_modes(self, out: int = 0, count: int = 5) -> list:
        """The ``count`` modes of largest ``|contribution|`` to output ``out``'s peak, with their share of it."""
        c = self.contribution[out]
        order = np.argsort(-np.abs(c), kind="stable")[:count]
        pk = float(self.peak[out]) or 1.0
        return [{"frequency_hz": float(self.frequency_hz[k]), "zeta": float(self.zeta[k]),
                 "contribution": float(c[k]), "share": float(c[k] / pk)} for k in order]


def _modal_histories(lam, p, h, a):
    """``eta_r (n_t,)`` of ``eta' = lam_r eta + p_r a(t)`` from rest, one mode at a time (``a`` linear between
    samples: exact), so a long record never holds every mode's history at once."""
    from scipy.signal import lfilter
    p1, p2 = _phi(lam * h)
    g0, g1 = h * p1, h * p2
    E = np.exp(lam * h)
    u = np.zeros(a.size, complex)
    for r in range(lam.size):
        u[1:] = p[r] * ((g0[r] - g1[r]) * a[:-1] + g1[r] * a[1:])
        yield lfilter([1.0], [1.0, -E[r]], u)


def _pair_up(lam) -> tuple:
    """Index of each kept mode's representative root (Im >= 0) for every root: a pair's two roots map to one."""
    lam = np.asarray(lam)
    reps = np.flatnonzero(lam.imag >= 0)
    owner = np.array([reps[np.argmin(np.abs(lam[reps] - (v if v.imag >= 0 else np.conj(v))))] for v in lam])
    return reps, np.searchsorted(reps, owner)


def modal_time_response(lam, X, Y, load, B_out, t, accel, keep=None, K=None) -> TimeResponse:
    """The outputs ``B_out q(t)`` of ``M q'' + D q' + K q = -load a(t)`` from rest by complex-mode superposition.

    Parameters
    ----------
    lam, X, Y : ndarray
        :func:`diskxval.receptance.modal_decomposition`'s roots (2n,), displacement (n, 2n) and force (2n, n) factors.
    load : ndarray (n,)
        The inertial load per unit base acceleration (``M r``).
    B_out : ndarray (n_out, n)
    t : ndarray
        Uniform time grid [s] from the start of the motion (rest at ``t[0]``).
    accel : ndarray
        ``a(t)`` at ``t`` [m/s^2].
    keep : ndarray of bool (2n,), optional
        Roots kept (:func:`select_modes`); default all.
    K : ndarray (n, n), optional
        The stiffness: with it the left-out roots' quasi-static share is added (module docstring).

    Returns
    -------
    TimeResponse

    Example
    -------
    >>> import numpy as np
    >>> from diskxval.receptance import modal_decomposition
    >>> M, Z, K = np.eye(1), np.zeros((1, 1)), np.array([[(2 * np.pi * 100.0) ** 2]])
    >>> lam, X, Y = modal_decomposition(M, Z, Z, K)
    >>> t = np.linspace(0.0, 0.05, 5001)
    >>> r = modal_time_response(lam, X, Y, np.ones(1), np.eye(1), t, np.full(t.size, 1.0))   # a step of 1 m/s^2
    >>> round(float(r.peak[0] * K[0, 0]), 6)     # an undamped step overshoots to twice the static -1/w^2
    -2.0
    """
    h = _uniform_step(t)
    a = np.asarray(accel, float)
    lam = np.asarray(lam)
    keep = np.ones(lam.size, bool) if keep is None else np.asarray(keep, bool)
    kl = lam[keep]
    with single_threaded_blas():      # small dense products: BLAS threads cost more than they save (2 cores)
        BX = (B_out @ X)[:, keep]
        p = -(Y[keep] @ np.asarray(load, float))
        y = np.zeros((B_out.shape[0], a.size))
        for r, eta in enumerate(_modal_histories(kl, p, h, a)):
            y += np.real(BX[:, r:r + 1] * eta)
        static = np.zeros(B_out.shape[0])
        if K is not None and not keep.all():
            if np.any(kl == 0):
                raise CaseError("static correction: a kept root is 0 (a floating structure has no static response)")
            static = np.real(B_out @ np.linalg.solve(K, -np.asarray(load, float)) - BX @ (p / -kl))
            y = y + static[:, None] * a[None]
        k = np.argmax(np.abs(y), axis=1)
        at_peak = np.zeros(BX.shape)                              # (n_out, kept): each root's share at the peaks
        for r, eta in enumerate(_modal_histories(kl, p, h, a)):  # again: cheaper than keeping every history
            at_peak[:, r] = np.real(BX[:, r] * eta[k])
    reps, group = _pair_up(kl)
    contrib = np.zeros((y.shape[0], reps.size))
    np.add.at(contrib.T, group, at_peak.T)
    rl = kl[reps]
    mag = np.abs(rl)
    return TimeResponse(np.asarray(t, float), y, k, np.abs(rl.imag) / (2 * np.pi),
                        np.where(mag > 0, -rl.real / np.where(mag > 0, mag, 1), 0.0), contrib, static * a[k])


def shock_response(M, C, G, K, load, B_out, t, accel, damping: Damping = Damping(), fmax_hz: float | None = None,
                   n_modes: int | None = None, residual: bool = True, classify=None) -> TimeResponse:
    """:func:`modal_time_response` of dense matrices: their roots (:func:`diskxval.receptance.modal_decomposition`
    with ``damping``), those :func:`select_modes` keeps, and (``residual``, a truncated set) the static share.

    Example
    -------
    >>> import numpy as np
    >>> M, Z, K = np.eye(2), np.zeros((2, 2)), np.diag([1.0, 1e4]) * (2 * np.pi * 100.0) ** 2   # 100 Hz, 10 kHz
    >>> t = np.linspace(0.0, 0.04, 4001)
    >>> a = half_sine(t, 1.0, 20e-3)
    >>> run = lambda **kw: shock_response(M, Z, Z, K, np.ones(2), np.ones((1, 2)), t, a, Damping(zeta=0.02), **kw)
    >>> full, one, bare = run(), run(n_modes=1), run(n_modes=1, residual=False)
    >>> [bool(abs(r.peak[0] / full.peak[0] - 1) < 1e-6) for r in (one, bare)]   # the 10 kHz mode: quasi-static
    [True, False]
    """
    lam, X, Y = modal_decomposition(M, C, G, K, damping, classify)   # classify: families' ratios (its docstring)
    keep = select_modes(lam, fmax_hz, n_modes)
    return modal_time_response(lam, X, Y, load, B_out, t, accel, keep, K if residual else None)


def newmark(M, C, K, f_of_t, t, q0=None, v0=None) -> np.ndarray:
    """``M q'' + C q' + K q = f(t)`` by average-acceleration Newmark (``beta = 1/4``, ``gamma = 1/2``), dense.

    Unconditionally stable, second order: a mode of ``w h`` small has its period lengthened by ``(w h)^2 / 12``
    (Hughes, *The Finite Element Method*, §9.3), which is the check's own error.

    Parameters
    ----------
    M, C, K : ndarray (n, n)
        ``C`` is every velocity term (dampers, gyroscopic, Rayleigh).
    f_of_t : callable
        ``t -> f`` (n,).
    t : ndarray
        Uniform time grid [s].
    q0, v0 : ndarray (n,), optional
        Initial displacement and velocity (rest).

    Returns
    -------
    ndarray (n, n_t)

    Example
    -------
    >>> import numpy as np
    >>> w = 2 * np.pi * 10.0
    >>> t = np.linspace(0.0, 0.1, 2001)
    >>> q = newmark(np.eye(1), np.zeros((1, 1)), np.array([[w * w]]), lambda s: np.zeros(1), t, q0=np.ones(1))
    >>> round(float(q[0, -1]), 4)                 # one period later: back at 1 (to the period error)
    1.0
    """
    import scipy.linalg as la
    h = _uniform_step(t)
    t = np.asarray(t, float)
    n = M.shape[0]
    q = np.zeros((n, t.size))
    u = np.zeros(n) if q0 is None else np.asarray(q0, float).copy()
    v = np.zeros(n) if v0 is None else np.asarray(v0, float).copy()
    c0, c1 = 4.0 / h**2, 2.0 / h                  # 1 / (beta h^2), gamma / (beta h)
    with single_threaded_blas():
        acc = np.linalg.solve(M, np.asarray(f_of_t(t[0]), float) - C @ v - K @ u)
        lu = la.lu_factor(K + c1 * C + c0 * M)
        q[:, 0] = u
        for k in range(1, t.size):
            rhs = np.asarray(f_of_t(t[k]), float) + M @ (c0 * u + 4.0 / h * v + acc) + C @ (c1 * u + v)
            un = la.lu_solve(lu, rhs, check_finite=False)
            an = c0 * (un - u) - 4.0 / h * v - acc
            v = v + 0.5 * h * (acc + an)
            u, acc = un, an
            q[:, k] = u
    return q
