"""Modal identification of a hammer test: LSCF poles, an automatic choice of the stable ones, LSFD residues.

From a :class:`measured.frf_data.MeasuredFRF` (one fixed DOF, the roving points), with sdypy-EMA:

1. **Poles** (``sdypy.EMA.Model.get_poles``, method ``"lscf"``: the least-squares complex-frequency estimator,
   a common-denominator polynomial in ``z = exp(i w dt)`` fitted to every FRF at once) for the model orders
   ``2, 4, ..., 2 max_order`` over the band.
2. **Stability**: a pole of order ``n`` inside the band (positive frequency, ``0 < zeta < max_damping``) is
   *stable* when the order below has a pole within ``freq_tol`` in frequency and ``damping_tol`` in damping
   (relative; sdypy-EMA's own defaults for its stability chart, 0.1 % and 5 %).  A physical mode stays put as
   the order grows, a computational pole wanders.
3. **Automatic choice** (what an analyst does on the stability diagram): the stable poles, sorted by frequency,
   fall into clusters (neighbours within ``2 freq_tol``); a cluster stable in at least ``min_share`` of the
   orders (and in 3) is a mode, represented by its pole nearest the cluster's median frequency and damping.  sdypy-EMA's own
   choices are interactive (``select_poles``) or need approximate frequencies (``select_closest_poles``).
4. **Residues** (``Model.get_constants``, method ``"lsfd"``: least squares in the frequency domain with lower
   and upper residual terms for the modes outside the band) of the chosen poles at every point.
5. **Shapes**: for a viscously, proportionally damped structure a receptance residue is
   ``A_pq = phi_p phi_q / (2 i w_d)`` (``w_d`` the damped frequency), so ``phi_p = 2 i w_d A_pq / phi_q``; with the
   driving point measured ``phi_q = sqrt(2 i w_d A_qq)`` and the shapes are mass-normalised [1/sqrt(kg)], else they
   are known to the factor ``phi_q``.  Each is turned to its best real form (the MAC is phase-blind either way).

The result becomes the same :class:`measured.data.MeasuredData` a dataset-55 file gives
(:meth:`Identification.measured_data`), so :func:`measured.source.load_test` maps it onto the case and
``diskxval correlate`` pairs it with the models exactly as measured modes.

Example
-------
Two modes (100 Hz and 180 Hz, 2 % damping) seen at two points, with the force at the first:

>>> import numpy as np
>>> from diskxval.measured.frf_data import MeasuredFRF
>>> f = np.arange(0.0, 300.0, 0.5); s = 2j * np.pi * f
>>> phi = np.array([[1.0, 0.6], [0.5, -1.0]]); wr = 2 * np.pi * np.array([100.0, 180.0])
>>> H = sum(np.outer(phi[:, r] * phi[0, r], 1 / (s**2 + 0.04 * wr[r] * s + wr[r]**2)) for r in range(2))
>>> frf = MeasuredFRF("demo", f, H, np.array([1, 2]), np.zeros((2, 3)), np.array([0, 1]),
...                   np.tile([0.0, 0, 1], (2, 1)), np.array([3, 3]), 0, np.array([0.0, 0, 1]), 3).check()
>>> ident = identify(frf, IdentSettings(band_hz=(20.0, 290.0), max_order=12))
>>> ident.frequency_hz.round(3).tolist(), ident.damping_ratio.round(4).tolist()
([100.0, 180.0], [0.02, 0.02])
>>> ident.shapes.real.round(4).tolist()     # mass-normalised (the driving point is measured), largest part > 0
[[1.0, -0.6], [0.5, 1.0]]
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from diskxval.errors import CaseError

from .data import MeasuredData
from .frf_data import MeasuredFRF

#: the cluster of a mode must be stable in at least this many orders, whatever ``min_share`` says
MIN_STABLE_ORDERS = 3
#: a line on an exact multiple of the spacing (LSCF maps line k to z = exp(i pi k / n)) to this share of a line
GRID_SHARE = 1e-3


@dataclass(frozen=True)
class IdentSettings:
    """How the modes are identified (the CLI's ``--band`` and ``--max-order``; the rest fixed, documented).

    Attributes
    ----------
    band_hz : (float, float) or None
        Frequency band [Hz] fitted; default the file's lines above 0 Hz.
    max_order : int
        Highest order, ``max_order`` complex pole pairs (polynomial degree ``2 max_order``).
    freq_tol, damping_tol : float
        Relative change to the order below that keeps a pole stable.
    min_share : float
        Share of the orders a mode's cluster must be stable in.
    max_damping : float
        Poles with a larger damping ratio are computational.
    """
    band_hz: tuple | None = None
    max_order: int = 40
    freq_tol: float = 1e-3
    damping_tol: float = 0.05
    min_share: float = 0.25
    max_damping: float = 0.2


def parse_band(text: str, field_name: str = "--band") -> tuple:
    """``LO:HI`` [Hz] -> ``(lo, hi)`` with ``0 < lo < hi``.

    Example
    -------
    >>> parse_band("500:3400")
    (500.0, 3400.0)
    """
    try:
        lo, hi = (float(v) for v in str(text).split(":"))
    except ValueError:
        lo = hi = float("nan")
    if not (0 < lo < hi < math.inf):
        raise CaseError(f"{field_name} = {text!r}: expected LO:HI [Hz] with 0 < LO < HI")
    return lo, hi


@dataclass(frozen=True)
class Identification:
    """The identified modes and what the stability diagram shows.

    Attributes
    ----------
    frf : MeasuredFRF
    settings : IdentSettings
    band_hz : (float, float)
        The band actually fitted (on the file's lines).
    pole_order, pole_hz, pole_zeta, pole_stable : ndarray
        Every pole in the band at every order: its order (polynomial degree), frequency ``|lambda| / 2 pi`` [Hz],
        damping ratio and stability.
    selected : ndarray of int
        Indices of the chosen poles in the ``pole_*`` arrays, by frequency.
    stable_orders, first_order : ndarray of int
        Per mode: in how many orders its cluster is stable, and the lowest order it is stable at.
    eigenvalues : ndarray of complex
        ``lambda = -zeta w + i w_d`` [rad/s] per mode.
    residues, shapes : ndarray of complex (npoints, nmodes)
        LSFD modal constants and the shapes (module docstring).
    lines_hz : ndarray
        The band's frequency lines.
    measured : ndarray of complex (npoints, nlines)
        The file's FRFs on them.
    synthesised : ndarray of complex (npoints, nlines)
        The FRFs the modes and residual terms rebuild on the band's lines.
    mass_normalised : bool
        The shapes are mass-normalised (the driving point is among the points).
    """
    frf: MeasuredFRF = field(repr=False)
    settings: IdentSettings
    band_hz: tuple
    pole_order: np.ndarray = field(repr=False)
    pole_hz: np.ndarray = field(repr=False)
    pole_zeta: np.ndarray = field(repr=False)
    pole_stable: np.ndarray = field(repr=False)
    selected: np.ndarray = field(repr=False)
    stable_orders: np.ndarray = field(repr=False)
    first_order: np.ndarray = field(repr=False)
    eigenvalues: np.ndarray = field(repr=False)
    residues: np.ndarray = field(repr=False)
    shapes: np.ndarray = field(repr=False)
    lines_hz: np.ndarray = field(repr=False)
    measured: np.ndarray = field(repr=False)
    synthesised: np.ndarray = field(repr=False)
    mass_normalised: bool = False

    @property
    def frequency_hz(self) -> np.ndarray:
        """Undamped natural frequencies ``|lambda| / 2 pi`` [Hz] (a model's frequency at rest, undamped)."""
        return np.abs(self.eigenvalues) / (2 * np.pi)

    @property
    def damped_hz(self) -> np.ndarray:
        """Damped natural frequencies ``Im(lambda) / 2 pi`` [Hz] (what a ``Modes`` calls its frequency)."""
        return self.eigenvalues.imag / (2 * np.pi)

    @property
    def damping_ratio(self) -> np.ndarray:
        return -self.eigenvalues.real / np.abs(self.eigenvalues)

    def synthesis_frac(self) -> np.ndarray:
        """FRAC of the rebuilt FRFs against the file's, per point (1: the modes explain the measurement)."""
        from diskxval.compare.frf_metrics import frac
        return frac(self.measured, self.synthesised)

    def measured_data(self) -> MeasuredData:
        """The identified modes as measured modal data (test frame, the file's nodes and DOFs), checked."""
        d = self.frf
        info = {"format": f"{d.info.get('format', 'frf')} (identified)", "units": d.info.get("units"),
                "notes": list(d.info.get("notes", [])), "header": dict(d.info.get("header", {})), "complex": True}
        return MeasuredData(d.source, d.node_ids, d.coords, d.point_node, d.point_dir, self.shapes, self.damped_hz,
                            self.damping_ratio, np.arange(1, len(self.eigenvalues) + 1), info).check()

    def to_dict(self) -> dict:
        """JSON-able summary: the settings, the band, and per mode its frequency, damping and stability."""
        from importlib.metadata import version
        s, d = self.settings, self.frf
        dp = d.driving_point
        return {"method": f"LSCF poles + LSFD residues (sdypy-EMA {version('sdypy-EMA')})",
                "band_hz": [float(v) for v in self.band_hz], "max_order": s.max_order, "lines": int(self.lines_hz.size),
                "points": d.npoints, "fixed_dof": d.fixed_name, "roving": d.roving, "kind": d.kind,
                "driving_point": None if dp is None else d.point_names[dp], "mass_normalised": self.mass_normalised,
                "criteria": {"freq_tol": s.freq_tol, "damping_tol": s.damping_tol, "min_share": s.min_share,
                             "max_damping": s.max_damping},
                "synthesis_frac_min": float(np.min(self.synthesis_frac())),
                "modes": [{"mode_id": k + 1, "frequency_hz": float(self.frequency_hz[k]),
                           "damped_hz": float(self.damped_hz[k]), "damping_ratio": float(self.damping_ratio[k]),
                           "stable_orders": int(self.stable_orders[k]), "first_order": int(self.first_order[k])}
                          for k in range(len(self.eigenvalues))]}


def _band(frf: MeasuredFRF, settings: IdentSettings) -> tuple:
    """The band on the file's lines, and the orders its lines allow; CaseError naming the option."""
    f = frf.freq_hz
    top_lo = f[f > 0][0] if np.any(f > 0) else f[-1]
    lo, hi = settings.band_hz if settings.band_hz is not None else (top_lo, f[-1])
    if not (f[0] <= lo < hi <= f[-1] * (1 + 1e-9)) or lo <= 0:
        raise CaseError(f"--band = {lo:g}:{hi:g}: expected a band inside the file's lines, {top_lo:g} to "
                        f"{f[-1]:g} Hz ({frf.source})")
    n = int(np.count_nonzero((f >= lo) & (f <= hi)))
    cap = n // 4
    low = MIN_STABLE_ORDERS + 1                    # stable in 3 orders needs an order below them
    if not low <= settings.max_order <= cap:
        raise CaseError(f"--max-order = {settings.max_order}: expected {low} <= order <= {cap} (a quarter of the {n} "
                        f"lines in {lo:g}-{hi:g} Hz)")
    return float(lo), float(hi)


def _on_zero_grid(frf: MeasuredFRF) -> tuple:
    """Lines ``k df`` from 0 Hz: the file's lines with zeros below its first (LSCF's discrete-time model)."""
    f = frf.freq_hz
    df = (f[-1] - f[0]) / (f.size - 1)
    k0 = f[0] / df
    if abs(k0 - round(k0)) > GRID_SHARE:
        raise CaseError(f"{frf.source}: first line {f[0]:g} Hz is not a multiple of the line spacing {df:g} Hz "
                        f"({k0:.4f} lines): LSCF needs lines at k x spacing (e.g. --freqs 0:4000:2001)")
    k0 = int(round(k0))
    lines = df * np.arange(k0 + f.size)
    H = np.concatenate([np.zeros((frf.npoints, k0), complex), frf.H], axis=1)
    return lines, H


def lscf_model(frf: MeasuredFRF, lo: float, hi: float, max_order: int):
    """sdypy-EMA's ``Model`` of the FRFs with its LSCF poles for every order up to ``max_order``."""
    from sdypy import EMA
    lines, H = _on_zero_grid(frf)
    upper = lines[min(np.searchsorted(lines, hi * (1 + 1e-12)), lines.size - 1)]   # Model keeps the lines below
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")   # poles rejected anyway (log of 0) and sdypy's band notices
        m = EMA.Model(H, lines, lower=lo, upper=upper, pol_order_high=int(max_order), frf_form=frf.kind)
        m.get_poles(method="lscf", show_progress=False)
    return m


def stability(model, lo: float, hi: float, settings: IdentSettings) -> tuple:
    """Every physical pole in the band per order and whether it is stable.

    Returns
    -------
    index : ndarray of int (npoles, 2)
        ``(order index, pole index)`` into ``model.all_poles``.
    f, zeta : ndarray
    stable : ndarray of bool
    """
    rows, f_all, z_all, st_all, prev = [], [], [], [], None
    for k, p in enumerate(model.all_poles):
        p = np.asarray(p, complex)
        with np.errstate(all="ignore"):
            f, z = np.abs(p) / (2 * np.pi), -p.real / np.abs(p)
        keep = np.flatnonzero(np.isfinite(p) & (p.imag > 0) & (f >= lo) & (f <= hi) & (z > 0)
                              & (z < settings.max_damping))
        fk, zk = f[keep], z[keep]
        stable = np.zeros(keep.size, bool)
        if prev is not None and prev[0].size and keep.size:
            near_f = np.abs(fk[:, None] / prev[0][None, :] - 1) < settings.freq_tol
            near_z = np.abs(zk[:, None] / prev[1][None, :] - 1) < settings.damping_tol
            stable = np.any(near_f & near_z, axis=1)
        rows += [(k, i) for i in keep]
        f_all.append(fk)
        z_all.append(zk)
        st_all.append(stable)
        prev = (fk, zk)
    return (np.array(rows, int).reshape(-1, 2), np.concatenate(f_all), np.concatenate(z_all),
            np.concatenate(st_all))


def choose(index, f, z, stable, settings: IdentSettings) -> tuple:
    """The automatic choice (module docstring): indices of one pole per mode, its stable-order count and first
    stable order index."""
    cand = np.flatnonzero(stable)
    cand = cand[np.argsort(f[cand], kind="stable")]
    if not cand.size:
        return np.zeros(0, int), np.zeros(0, int), np.zeros(0, int)
    cut = np.flatnonzero(np.diff(f[cand]) / f[cand][:-1] > 2 * settings.freq_tol) + 1
    need = max(MIN_STABLE_ORDERS, math.ceil(settings.min_share * settings.max_order))
    chosen, counts, first = [], [], []
    for c in np.split(cand, cut):
        orders = np.unique(index[c, 0])
        if orders.size < need:
            continue
        # the pole nearest the cluster's median frequency and damping (each in its own stability tolerance)
        dist = (np.abs(f[c] / np.median(f[c]) - 1) / settings.freq_tol) ** 2 \
            + (np.abs(z[c] / np.median(z[c]) - 1) / settings.damping_tol) ** 2
        chosen.append(c[int(np.argmin(dist))])
        counts.append(orders.size)
        first.append(orders.min())
    return np.array(chosen, int), np.array(counts, int), np.array(first, int)


def shapes_from_residues(A, eigenvalues, driving=None) -> tuple:
    """Mode shapes from receptance residues of one fixed DOF (module docstring), each turned to its best real form.

    Returns
    -------
    shapes : ndarray (npoints, nmodes)
    mass_normalised : bool
    """
    phi = 2j * eigenvalues.imag[None, :] * np.asarray(A, complex)        # phi_p phi_q
    if driving is not None:
        phi = phi / np.sqrt(phi[driving])[None, :]
    turn = np.exp(-0.5j * np.angle(np.sum(phi**2, axis=0)))
    phi = phi * turn[None, :]
    sign = np.sign(phi.real[np.argmax(np.abs(phi.real), axis=0), np.arange(phi.shape[1])])
    return phi * np.where(sign == 0, 1.0, sign)[None, :], driving is not None


def identify(frf: MeasuredFRF, settings: IdentSettings = IdentSettings()) -> Identification:
    """Identify the modes of a hammer test (module docstring).

    Parameters
    ----------
    frf : MeasuredFRF
        Checked (:meth:`measured.frf_data.MeasuredFRF.check`).
    settings : IdentSettings

    Returns
    -------
    Identification

    Raises
    ------
    CaseError
        A band outside the file's lines, an order its lines cannot carry, lines off a multiple of their spacing,
        or no stable pole (one line naming the option and the allowed range).
    """
    lo, hi = _band(frf, settings)
    m = lscf_model(frf, lo, hi, settings.max_order)
    index, f, z, stable = stability(m, lo, hi, settings)
    chosen, counts, first = choose(index, f, z, stable, settings)
    if not chosen.size:
        need = max(MIN_STABLE_ORDERS, math.ceil(settings.min_share * settings.max_order))
        raise CaseError(f"{frf.source}: no stable poles in {lo:g}-{hi:g} Hz up to --max-order = {settings.max_order} "
                        f"(stable: within {settings.freq_tol:g} in frequency and {settings.damping_tol:g} in damping "
                        f"of the order below, in >= {need} orders); give a --band holding resonances or a higher "
                        "--max-order")
    m.pole_ind = index[chosen]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")   # the residual terms' 1/w^2 at 0 Hz, outside the band's mask
        H_rec, A = m.get_constants(method="lsfd", whose_poles="own", f_lower=lo, f_upper=m.freq[-1])
    lam = np.array([m.all_poles[k][i] for k, i in index[chosen]], complex)
    band = (m.freq >= lo) & (m.freq <= m.freq[-1])
    shapes, normalised = shapes_from_residues(A, lam, frf.driving_point)
    order = 2 * (index[:, 0] + 1)                                            # polynomial degree of each order
    return Identification(frf, settings, (lo, float(m.freq[-1])), order, f, z, stable, chosen, counts,
                          2 * (first + 1), lam, np.asarray(A, complex), shapes, np.asarray(m.freq[band], float),
                          np.asarray(m.frf, complex)[:, band], np.asarray(H_rec, complex)[:, band], normalised)
