"""Frequency response by direct solution, shared by both models (issue 24, part 1): where a force acts and a
response is read (:class:`Station`), the damping added (:class:`Damping`), and the solve at each frequency.

A model's equations of motion ``M q'' + (C + G) q' + K q = B_in^T f`` (``C`` its dampers, ``G`` gyroscopic, at
the spin speed, space-fixed frame) with added Rayleigh damping ``alpha M + beta K`` give, for ``f e^{i w t}``,

    ``H(w) = B_out [(1 + i w beta) K - w^2 M + i w (C + G + alpha M)]^-1 B_in^T``     (receptance, m/N)

(Inman, *Engineering Vibration*, ch. 4; Genta, *Dynamics of Rotating Systems*, ch. 4 for the gyroscopic
term).  ``B_out`` are the rows that read ``w`` at a point (the models' observers, the same rows their mode
shapes are read with); a point force enters by virtual work as the same row transposed, so a model is
reciprocal (``H_ij = H_ji``) at rest by construction and ``H(Omega) = H(-Omega)^T`` when spinning.
Mobility and accelerance are ``i w H`` and ``-w^2 H``.

Nothing here knows either model: :func:`direct_response` takes their matrices and a factorisation.

Example
-------
>>> import numpy as np
>>> M, K = np.eye(1), np.array([[4.0]])                       # one DOF: k = 4 N/m, m = 1 kg
>>> Z = np.zeros((1, 1))
>>> dense = lambda A: (lambda B: np.linalg.solve(A, B))
>>> H = direct_response(M, Z, Z, K, np.eye(1), np.eye(1), [0.0], Damping(), dense)
>>> float(H[0, 0, 0].real)                                     # static compliance 1 / k
0.25
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from diskxval.errors import CaseError

PARTS = ("disk", "base", "hub", "support")
HUB_DOFS = ("z", "x", "y", "tx", "ty")     #: the spindle's DOFs (translations [m], tilts [rad]), observer order
KINDS = {"receptance": (0, "m/N"), "mobility": (1, "m/(N s)"), "accelerance": (2, "m/(N s^2)")}


@dataclass(frozen=True)
class Station:
    """A point where a force acts or a response is read.

    ``part`` is ``"disk"`` (``r`` [m], ``theta`` [rad], space-fixed: where a head or a gap sensor sits),
    ``"base"`` (``x``, ``y`` [m] on the baseplate) or ``"hub"`` (one spindle DOF: ``z``, ``x``, ``y``, ``tx``,
    ``ty``); the plate and disk read ``w`` (the ``z`` direction).  ``"support"`` (``support:z``, an input only) is base
    excitation: every support moves in ``z`` together with a unit acceleration [m/s^2], the load on the structure
    ``-M r`` (``r`` its rigid translation: the models' ``base_motion.influence_load``), the response relative to the
    supports.
    """
    part: str
    at: tuple = ()
    dof: str = "z"

    @property
    def name(self) -> str:
        """The station as written on the command line, e.g. ``disk:0.022,0,z``."""
        if self.part in ("hub", "support"):
            return f"{self.part}:{self.dof}"
        return f"{self.part}:{','.join(f'{v:g}' for v in self.at)},{self.dof}"


def parse_station(text: str, field: str = "--input") -> Station:
    """``disk:r,theta[,z]``, ``base:x,y[,z]``, ``hub:z|x|y|tx|ty`` (SI: m, rad) or ``support:z`` (base excitation).

    Raises
    ------
    CaseError
        One line naming ``field`` and the value.

    Example
    -------
    >>> parse_station("base:0.037,0.026,z")
    Station(part='base', at=(0.037, 0.026), dof='z')
    >>> parse_station("hub:tx").name
    'hub:tx'
    """
    part, _, rest = str(text).partition(":")
    bad = (f"{field} = {text!r}: expected disk:r,theta[,z] (m, rad), base:x,y[,z] (m), hub:DOF with DOF one of "
           f"{', '.join(HUB_DOFS)}, or support:z (base excitation, an input)")
    if part not in PARTS or not rest:
        raise CaseError(bad)
    if part == "support":
        if rest != "z":
            raise CaseError(bad)
        return Station("support", (), "z")
    if part == "hub":
        if rest not in HUB_DOFS:
            raise CaseError(bad)
        return Station("hub", (), rest)
    items = rest.split(",")
    if items[-1] == "z":
        items = items[:-1]
    try:
        at = tuple(float(v) for v in items)
    except ValueError:
        raise CaseError(bad) from None
    if len(at) != 2 or not all(math.isfinite(v) for v in at):
        raise CaseError(bad)
    if part == "disk" and at[0] < 0:
        raise CaseError(f"{field} = {text!r}: the radius r = {at[0]:g} m must be >= 0")
    return Station(part, at, "z")


@dataclass(frozen=True)
class Damping:
    """Damping added to a model's own dampers: Rayleigh ``C_R = alpha M + beta K`` [1/s, s] and/or a modal
    damping ratio ``zeta`` added to every mode, or per family (the modal route only, :func:`modal_response`).

    Under Rayleigh damping a mode of frequency ``w_j`` gets ``zeta_j = alpha / (2 w_j) + beta w_j / 2``.
    ``families``: ``(key, zeta)`` pairs overriding ``zeta`` for a family of modes (:mod:`diskxval.mode_family`):
    ``"disk"``, ``"base"``, ``"spindle"`` or one disk mode ``"disk s,n"`` (``s`` nodal circles, ``n`` diameters).
    """
    alpha: float = 0.0
    beta: float = 0.0
    zeta: float = 0.0
    families: tuple = ()

    @property
    def modal(self) -> bool:
        """A modal damping ratio on some mode (the modal route is needed)."""
        return bool(self.zeta) or any(z for _, z in self.families)

    @property
    def text(self) -> str:
        """How the output states it."""
        parts = [f"rayleigh: alpha = {self.alpha:g} 1/s, beta = {self.beta:g} s"] if self.alpha or self.beta else []
        if self.modal:
            fam = "".join(f", {k}: {z:g}" for k, z in self.families)
            parts.append(f"modal: zeta = {self.zeta:g} on every mode{fam}" if fam else
                         f"modal: zeta = {self.zeta:g} on every mode")
        return "; ".join(parts or ["none added"]) + " (plus the model's bearing dampers)"


#: the families a modal damping ratio may be given for (``disk:S/N`` names one disk mode)
FAMILY_KEYS = ("disk", "base", "spindle")


def _family_key(text: str) -> str | None:
    if text in FAMILY_KEYS:
        return text
    head, _, sn = text.partition(":")
    s, _, n = sn.partition("/")
    if head == "disk" and s.isdigit() and n.isdigit():
        return f"disk {int(s)},{int(n)}"
    return None


def parse_families(items, field: str) -> tuple:
    """``["base=0.02", "disk:0/2=0.005"]`` -> ``(("base", 0.02), ("disk 0,2", 0.005))`` (one-line errors)."""
    out = []
    for item in items:
        key, _, value = str(item).partition("=")
        name = _family_key(key.strip())
        try:
            z = float(value)
        except ValueError:
            z = float("nan")
        if name is None or not (0 <= z < 1):
            raise CaseError(f"{field}: {item!r}: expected FAMILY=ZETA with FAMILY one of disk, base, spindle or "
                            "disk:S/N (S nodal circles, N nodal diameters) and 0 <= ZETA < 1")
        out.append((name, z))
    return tuple(out)


def parse_damping(text: str, field: str = "--damping") -> Damping:
    """``rayleigh:alpha,beta`` [1/s, s], ``modal:zeta[,FAMILY=zeta...]`` or ``none``.

    Example
    -------
    >>> parse_damping("rayleigh:0,1e-6"), parse_damping("modal:0.01").zeta
    (Damping(alpha=0.0, beta=1e-06, zeta=0.0, families=()), 0.01)
    >>> parse_damping("modal:0.01,base=0.03,disk:0/2=0.005").families
    (('base', 0.03), ('disk 0,2', 0.005))
    """
    if text in ("none", "", None):
        return Damping()
    kind, _, rest = str(text).partition(":")
    items = rest.split(",")
    if kind == "modal" and items:
        fam = parse_families(items[1:], field)
        items = items[:1]
    try:
        values = [float(v) for v in items]
    except ValueError:
        values = []
    ok = all(math.isfinite(v) and v >= 0 for v in values)
    if kind == "rayleigh" and len(values) == 2 and ok:
        return Damping(values[0], values[1])
    if kind == "modal" and len(values) == 1 and ok and values[0] < 1:
        return Damping(zeta=values[0], families=fam)
    raise CaseError(f"{field} = {text!r}: expected rayleigh:alpha,beta with alpha >= 0 [1/s] and beta >= 0 [s], "
                    "modal:zeta[,FAMILY=zeta...] with 0 <= zeta < 1 (FAMILY: disk, base, spindle, disk:S/N), or none")


def damping_of(settings, field: str = "damping") -> Damping:
    """The case's ``[damping]`` section (:class:`diskxval.case_schema.DampingSettings`) as a :class:`Damping`.

    Example
    -------
    >>> from diskxval import load_case
    >>> d = damping_of(load_case("paper", ["damping.base=0.03", "damping.disk_modes=0/0=0.02"]).damping)
    >>> d.zeta, d.families
    (0.01, (('base', 0.03), ('disk 0,0', 0.02)))
    """
    fam = tuple((k, float(getattr(settings, k))) for k in FAMILY_KEYS if math.isfinite(getattr(settings, k)))
    modes = parse_families([f"disk:{item}" for item in settings.disk_modes.split()], f"{field}.disk_modes")
    return Damping(settings.alpha, settings.beta, settings.zeta, fam + modes)


def station_rows(observer, stations, ndof: int, support=None):
    """The rows reading each station from a model's DOFs, shape (len(stations), ndof), dense.

    ``observer`` is a model's (``disk(r, theta)``, ``base(x, y)``, ``spindle()``), so the rows are the ones its mode
    shapes are read with.  A station on a part the system lacks is refused.  ``support``: a callable giving the
    base-excitation load ``-M r`` of a unit support acceleration (inputs); without it ``support:z`` is refused (it is
    no response).
    """
    rows = np.zeros((len(stations), ndof))
    for k, s in enumerate(stations):
        if s.part == "support":
            if support is None:
                raise CaseError(f"station {s.name}: base excitation is an input (--input support:z), not a response")
            rows[k] = support()
            continue
        if s.part == "disk":
            r, theta = s.at
            row = observer.disk(np.array([r]), np.array([theta]))
        elif s.part == "base":
            row = observer.base(np.array([s.at[0]]), np.array([s.at[1]]))
        else:
            sp = observer.spindle()
            row = None if sp is None else sp[HUB_DOFS.index(s.dof):HUB_DOFS.index(s.dof) + 1]
        if row is None:
            raise CaseError(f"station {s.name}: the system has no {s.part} (systems: disk, base, rotor, full)")
        rows[k] = row.toarray()[0] if hasattr(row, "toarray") else np.asarray(row)[0]
    return rows


def direct_response(M, C, G, K, B_in, B_out, omegas, damping: Damping, factor) -> np.ndarray:
    """Receptance ``H[out, in, k]`` at the circular frequencies ``omegas`` [rad/s] by direct solution.

    Parameters
    ----------
    M, C, G, K : ndarray or scipy.sparse matrix
        The model's matrices at its spin speed.
    B_in, B_out : ndarray, shape (n_in, ndof), (n_out, ndof)
        Station rows (:func:`station_rows`).
    omegas : sequence of float
    damping : Damping
    factor : callable
        ``A -> solve`` where ``solve(B)`` returns ``A^-1 B`` (dense or a sparse LU's).

    Returns
    -------
    ndarray of complex, shape (n_out, n_in, len(omegas))
    """
    if damping.modal:
        raise CaseError(f"damping modal:{damping.zeta:g}: modal damping needs the modes (route = \"modal\"); the direct "
                        "route takes Rayleigh damping")
    H = np.zeros((B_out.shape[0], B_in.shape[0], len(omegas)), complex)
    D = C + G + damping.alpha * M
    F = np.ascontiguousarray(B_in.T, dtype=complex)
    for k, w in enumerate(omegas):
        A = (1 + 1j * w * damping.beta) * K - w**2 * M + 1j * w * D
        solve = factor(A)
        H[:, :, k] = B_out @ solve(F)
    return H


def as_kind(H: np.ndarray, omegas, kind: str) -> np.ndarray:
    """Receptance to ``kind`` (``receptance``, ``mobility``, ``accelerance``): times ``(i w)^p``."""
    if kind not in KINDS:
        raise CaseError(f"kind = {kind!r}: expected one of {', '.join(KINDS)}")
    return H * (1j * np.asarray(omegas, float)) ** KINDS[kind][0]


def modal_decomposition(M, C, G, K, damping: Damping = Damping(), classify=None):
    """Roots and residue factors of ``P(s) = s^2 M + s D + K`` (dense): ``P(s)^-1 = X diag(1 / (s - lam)) Y``.

    ``D = C + G`` plus the Rayleigh terms.  In mass-orthonormal coordinates (``M = L L^T``) ``P`` is linearised as
    ``A = [[0, w0 I], [-K~ / w0, -D~]]`` (``w0``, the stiffness's mean eigenvalue, balances the blocks: unbalanced,
    the roots of a 5 kHz band and a 50 kHz top lose 1e-3 to round-off); with its eigenvectors ``Z``,
    ``(s - A)^-1 = Z (s - Lambda)^-1 Z^-1``, and ``P(s)^-1`` is its displacement-force block (Tisseur &
    Meerbergen, SIAM Rev. 43, 2001, §3; the rows of ``Z^-1`` are the left vectors, bi-orthogonal even for a
    repeated root such as a disk's cos/sin pair at rest).  ``damping.zeta`` adds modal damping to every
    oscillating root, ``lambda = |lambda| (-zeta_r + i sqrt(1 - zeta_r^2))`` getting ``zeta_r + zeta``, its residue
    scaled by the ratio of the old to the new damped frequency (exact for a conservative system: the
    proportional-damping ``phi phi^T / (w_r^2 - w^2 + 2 i zeta w_r w)``).  ``classify``: ``X -> family keys`` of
    the roots (:func:`diskxval.mode_family.mode_families`), for ``damping.families``.  In the time domain the same factors give
    ``q = X eta`` with ``eta_r' = lam_r eta_r + Y_r f(t)``.

    Returns
    -------
    lam : ndarray, shape (2n,)
    X : ndarray, shape (n, 2n)
        Displacement factors (physical coordinates).
    Y : ndarray, shape (2n, n)
        Force factors.

    Example
    -------
    >>> import numpy as np
    >>> lam, X, Y = modal_decomposition(np.eye(1), np.zeros((1, 1)), np.zeros((1, 1)), np.array([[4.0]]))
    >>> sorted(np.round(lam.imag, 9).tolist()), round(float(np.real(np.sum(X[0] * Y[:, 0] / -lam))), 12)  # 1/k
    ([-2.0, 2.0], 0.25)
    """
    from diskxval.threads import single_threaded_blas
    with single_threaded_blas():   # a dense eig of a few hundred: more BLAS threads cost more than they give
        return _decomposition(M, C, G, K, damping, classify)


def _decomposition(M, C, G, K, damping: Damping, classify):
    import scipy.linalg as la
    zeta = damping.zeta
    n = K.shape[0]
    D = C + G + damping.alpha * M + damping.beta * K
    L = np.linalg.cholesky(M)
    Kt = la.solve_triangular(L, la.solve_triangular(L, K, lower=True).T, lower=True).T
    Dt = la.solve_triangular(L, la.solve_triangular(L, D, lower=True).T, lower=True).T
    w0 = np.sqrt(max(np.trace(Kt).real / n, 1e-300))
    A = np.block([[np.zeros((n, n)), w0 * np.eye(n)], [-Kt / w0, -Dt]])
    lam, Z = la.eig(A)
    X = la.solve_triangular(L.T, Z[:n], lower=False) / w0                     # (n, 2n)
    # the force block of Z^-1 times L^-1: Y = Z^-1 [0; L^-1]
    Linv = la.solve_triangular(L, np.eye(n), lower=True)
    Y = np.linalg.solve(Z, np.vstack([np.zeros((n, n)), Linv]))              # (2n, n)
    if damping.families and classify is not None:
        from diskxval.mode_family import family_zeta
        zeta = np.array([family_zeta(k, damping.families, damping.zeta) for k in classify(X)])
    if np.any(np.asarray(zeta) > 0):
        mag = np.abs(lam)
        z0 = np.clip(-lam.real / np.where(mag > 0, mag, 1), -1, 1)
        z1 = np.minimum(z0 + zeta, 1 - 1e-12)
        wd0, wd1 = mag * np.sqrt(1 - z0**2), mag * np.sqrt(1 - z1**2)
        osc = wd0 > 0
        scale = np.where(osc, wd0 / np.where(wd1 > 0, wd1, 1), 1.0)
        lam = np.where(osc, mag * (-z1 + 1j * np.sign(lam.imag) * np.sqrt(1 - z1**2)), lam)
        Y = Y * scale[:, None]
    return lam, X, Y


def modal_response(M, C, G, K, B_in, B_out, omegas, damping: Damping = Damping(), keep_hz: float | None = None,
                   residual: bool = True, classify=None) -> np.ndarray:
    """Receptance by complex-mode superposition of a dense system, ``H[out, in, k]``: the roots and residue
    factors of :func:`modal_decomposition` at ``s = i w``.  Every mode: the direct solution to round-off.
    ``keep_hz``: only the roots with ``|Im lambda| <= 2 pi keep_hz``, plus (``residual``) the static share of the
    rest, ``P(0)^-1`` less the kept modes' value at ``s = 0`` (a frequency-independent correction, MacNeal's
    residual flexibility).

    Parameters
    ----------
    M, C, G, K : ndarray
    B_in, B_out : ndarray
    omegas : sequence of float
        [rad/s].
    damping : Damping
        Rayleigh terms added to ``D`` before the eigen-solution; ``zeta`` added to every mode after it.
    keep_hz : float, optional
    residual : bool
    classify : callable, optional
        ``X -> family keys`` (:func:`modal_decomposition`).

    Returns
    -------
    ndarray of complex, shape (n_out, n_in, len(omegas))
    """
    lam, out, inp = modal_decomposition(M, C, G, K, damping, classify)
    out, inp = B_out @ out, inp @ B_in.T
    keep = np.ones(lam.size, bool) if keep_hz is None else np.abs(lam.imag) <= 2 * np.pi * keep_hz
    H = np.zeros((B_out.shape[0], B_in.shape[0], len(omegas)), complex)
    for k, w in enumerate(omegas):
        H[:, :, k] = (out[:, keep] / (1j * w - lam[keep])) @ inp[keep]
    if keep_hz is not None and residual:
        static = B_out @ np.linalg.solve(K, B_in.T)
        H += (static - (out[:, keep] / (-lam[keep])) @ inp[keep])[:, :, None]
    return H


def unbalance_response(matrices, hub, B_out, speeds_rpm, me: float, damping: Damping, factor,
                       couple: float = 0.0) -> np.ndarray:
    """Synchronous response to a hub unbalance at each speed, complex amplitudes ``X[out, k]`` [m].

    A static unbalance ``me`` [kg m] (at angle 0 at ``t = 0``) pulls with ``me W^2 (cos W t, sin W t)`` on the hub's
    ``x``, ``y``; a couple unbalance ``couple`` [kg m^2] (the disk's principal axis tilted, in the same plane)
    turns with it as ``couple W^2 (cos W t, sin W t)`` on ``theta_x``, ``theta_y``.  In complex amplitudes at
    ``e^{i W t}``, ``F = W^2 [me (row_x - i row_y) + couple (row_tx - i row_ty)]^T``: a forward-turning load,
    which excites the forward whirls.  At every speed
    ``[K(W) - W^2 M + i W (C + G(W))] X = F`` with the matrices at that speed (Genta, *Dynamics of Rotating
    Systems*, §4.4); the response is read in the space-fixed frame (a head sees ``Re(X e^{i W t})``).

    Parameters
    ----------
    matrices : callable
        ``speed_rpm -> (M, C, G, K)``, a model's.
    hub : ndarray, shape (5, ndof)
        The rows of the hub's ``z, x, y, theta_x, theta_y`` (the observer's ``spindle()``).
    B_out : ndarray, shape (n_out, ndof)
    speeds_rpm : sequence of float
    me : float
        Static unbalance [kg m].
    damping : Damping
        Rayleigh terms (no modal ratio: a direct solution).
    factor : callable
        As :func:`direct_response`'s.
    couple : float
        Couple unbalance [kg m^2].

    Returns
    -------
    ndarray of complex, shape (n_out, len(speeds_rpm))
    """
    if damping.modal:
        raise CaseError(f"damping modal:{damping.zeta:g}: the unbalance response is a direct solution; give Rayleigh "
                        "damping (rayleigh:alpha,beta)")
    X = np.zeros((B_out.shape[0], len(speeds_rpm)), complex)
    for k, rpm in enumerate(speeds_rpm):
        W = 2 * np.pi * float(rpm) / 60
        M, C, G, K = matrices(float(rpm))
        A = (1 + 1j * W * damping.beta) * K - W**2 * M + 1j * W * (C + G + damping.alpha * M)
        F = W**2 * (me * (hub[1] - 1j * hub[2]) + couple * (hub[3] - 1j * hub[4]))
        X[:, k] = B_out @ factor(A)(F[:, None].astype(complex))[:, 0]
    return X
