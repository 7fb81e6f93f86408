"""The public FE model: ``fem.build(case, system)`` -> :class:`FEModel`.

Example
-------
>>> import diskxval
>>> from diskxval import fem
>>> case = diskxval.load_case("paper", ["fem.mesh_size=3e-3"])
>>> model = fem.build(case, "disk")
>>> modes = model.solve(0.0, n_modes=4)
>>> [round(f) for f in modes.frequency_hz]   # doctest: +SKIP
"""
from __future__ import annotations

import threading
import time

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as sla
from skfem import MeshTri

from diskxval import CaseError, make_modes
from diskxval.errors import NumericalError
from diskxval.modes import mass_normalise
from diskxval.band import FORCED_RESPONSE_SPAN, band_edge_hz, is_auto
from diskxval.progress import SILENT, Progress

from . import coupling, eigen
from .baseplate import BasePart
from .disk import DiskPart
from .geometry import base_mesh, disk_mesh
from .shapes import FemObserver
from .estimate import check_size
from diskxval.threads import single_threaded_blas

FRAMES = ("space", "rotating")
RIGID_W2 = 1e-10  #: omega^2 below this fraction of the largest computed is a rigid-body 0 (FE round-off ~1e-13)
ACCURATE_EXTRA = 2  #: modes past the reported ones solved to full accuracy (a pair partner); the rest guard the count


class FEModel:
    """A built FE system of one case (see :func:`build`).

    Attributes
    ----------
    case : diskxval.Case
    system : str
    frame : str
    ndof : int
    disk : fem.disk.DiskPart or None
    base : fem.baseplate.BasePart or None
    maps : dict
        Part DOF vectors from global vectors (``"disk"`` gives absolute W).
    info : dict
        Element, DOFs, mesh sizes; wall-clock times under ``"timings"`` (``assembly_s``).
    """

    def __init__(self, case, system, disk, base, frame, progress, info):
        self.case, self.system, self.frame, self.disk, self.base = case, system, frame, disk, base
        self.progress = progress
        with progress.step(f"fem: coupling {system}"):
            data = coupling.assemble(system, case, disk, base)
        self._M, self._C, self._K0 = data["M"], data["C"], data["K0"]
        self._spin = None  # (G1, K2), assembled on the first speed > 0
        self._bases = {}  # basis size -> RestBasis, for spinning solves (:meth:`rest_basis`)
        # inertia of K(Omega) by t = Omega^2 (counts made), Ritz estimates of the critical t
        self._negatives, self._t_crit = {}, None
        self._band_count = {}
        self._lock = threading.RLock()  # the lazy parts above, built once with solves on two threads (solve_pool)
        self.maps, self.layout, self.ndof, self.inertia = data["maps"], data["layout"], data["ndof"], data["inertia"]
        self.info = dict(info, ndof=self.ndof)
        self.observer = FemObserver(self)
        self._floating = base is not None and base.floating

    def matrices(self, speed_rpm: float = 0.0):
        """System matrices at a spin speed.

        Parameters
        ----------
        speed_rpm : float
            Spin speed [rpm].

        Returns
        -------
        M, C, G, K : scipy.sparse.csr_matrix
            ``M q'' + (C + G) q' + K q = 0``; G skew, the rest symmetric.

        Example
        -------
        >>> M, C, G, K = model.matrices(3000.0)   # doctest: +SKIP
        """
        om = self.case.omega(speed_rpm)
        if om == 0.0:  # no explicit zeros: solve() tests G.nnz to pick the symmetric solver
            return self._M, self._C, sp.csr_matrix(self._M.shape), self._K0
        with self._lock:
            if self._spin is None:
                with self.progress.step("fem: spin terms and plane-stress solve"):
                    self._spin = coupling.spin_terms(self.system, self.case, self.disk, self.base, self.frame)
        G1, K2 = self._spin
        return self._M, self._C, (om * G1).tocsr(), (self._K0 + om**2 * K2).tocsr()

    def rest_basis(self, n_req: int):
        """The cached :class:`fem.eigen.RestBasis` for ``n_req`` modes, of :meth:`basis_size` ``(n_req)``.

        The size depends on ``n_req`` and the case alone, never on what this model solved before, and BLAS runs on
        one thread: a solve's result is the same whether the model is fresh or shared by several studies (a Campbell
        window, a single speed, a forced response), in whatever order they ran."""
        size = self.basis_size(n_req)
        with self._lock:
            if size not in self._bases:
                self.matrices(1.0)  # make sure the spin terms exist
                G1, K2 = self._spin
                with self.progress.step(f"fem: rest-mode basis {self.system} ({self.ndof} DOFs)"), \
                        single_threaded_blas():  # the bits of a basis a solve builds, whoever asks first
                    basis = eigen.RestBasis.shared(self._M, self._C, self._K0, K2, G1, size)
                while len(self._bases) >= 2:  # a larger request (a forced response's band, a retry) adds one
                    self._bases.pop(next(iter(self._bases)))
                self._bases[size] = basis
            return self._bases[size]

    def basis_size(self, n_req: int) -> int:
        """Modes the rest basis of a spinning solve asking for ``n_req`` is built for: at least what the default
        solve at speed asks for (every mode to the band edge, :meth:`solve`) and what a forced response to the band
        asks for (every mode to :data:`~diskxval.band.FORCED_RESPONSE_SPAN` x the band, :mod:`fem.frf`), so that
        the solves of one model below the band and its forced response to the band share one basis.

        Example
        -------
        The paper drive: 65 (its forced response's 64 modes below twice the band, plus one), more than the 60 of
        the band's own solve at speed.

        >>> fem.build(case, "full").basis_size(1)   # doctest: +SKIP
        65
        """
        forced = 0
        if is_auto(self.case.fem.n_modes):
            n = self._first_count(self.band_count(), spinning=True)
            # one more basis would cost a second Lanczos run of twice its modes (validate: 3 s of the FRF step)
            forced = min(self.band_count(FORCED_RESPONSE_SPAN * self.case.compare.band_hz) + 1, self.ndof - 3)
        else:
            n = int(self.case.fem.n_modes)
        return max(int(n_req), self._requested(n), forced)

    def _first_count(self, count: int, spinning: bool) -> int:
        # the band's first try: its Sturm count at rest plus the first mode above the edge, plus an eighth at speed
        # (the gyroscopic split brings backward waves down across the edge)
        return min(count + 1 + (max(2, count // 8) if spinning else 0), self.ndof - 3)

    def _requested(self, n_modes: int) -> int:
        # modes computed for n_modes reported: a half more as guards of the spectrum count (fem.lanczos)
        return min(n_modes + max(6, n_modes // 2), self.ndof - 2)

    def solve(self, speed_rpm: float = 0.0, n_modes: int | None = None, method: str = "auto",
              fmax: float | None = None, certify: bool = True):
        """Lowest modes at a spin speed.

        Parameters
        ----------
        speed_rpm : float
            Spin speed [rpm].
        n_modes : int, optional
            Modes to report (default ``case.fem.n_modes``; ``"auto"``: every mode to the band edge,
            :meth:`band_count`); more are computed so that a repeated pair is never cut in half (its
            partner is kept).
        method : str
            For spinning or damped systems: ``"projection"`` (default with ``"auto"``;
            Rayleigh-Ritz on rest modes plus static corrections, built once and reused for
            every speed, relative frequency error < 1e-6 measured against ``"direct"``)
            or ``"direct"`` (sparse shift-invert Arnoldi on the linearised problem).
        fmax : float, optional
            With ``fem.n_modes = "auto"``: every mode to this frequency [Hz] instead of the band edge (a
            Campbell diagram's window); an explicit ``n_modes`` ignores it.
        certify : bool
            ``False`` skips the spectrum count that proves no mode below the highest reported one is missing
            (``info["certified"]`` says so): for a probe whose modes are only compared, never reported (the
            Campbell tracker's check of a crossing, :func:`diskxval.compare.tracking.track`).

        Returns
        -------
        diskxval.Modes
            ``model="fem"``; frequencies in the frame of :attr:`frame`.

        Example
        -------
        >>> modes = fem.build(case, "rotor").solve(5000.0)   # doctest: +SKIP
        """
        if n_modes is None and is_auto(self.case.fem.n_modes):
            return self._solve_band(speed_rpm, method, fmax, certify)
        n_modes = self.case.fem.n_modes if n_modes is None else n_modes
        return self._solve_count(speed_rpm, n_modes, method, certify)

    def band_count(self, edge_hz: float | None = None) -> int:
        """Modes below ``edge_hz`` at rest: the Sturm count of ``K0 - (2 pi f_edge)^2 M`` (cached per edge).

        Default edge ``compare.band_hz (1 + BAND_MARGIN)`` (:func:`diskxval.band.band_edge_hz`): the negative
        pivots of the shifted pencil's symmetric factorisation count the eigenvalues below it (rigid-body
        zeros included), whatever the solver would find.
        """
        edge = band_edge_hz(self.case) if edge_hz is None else float(edge_hz)
        with self._lock:
            if edge not in self._band_count:
                _, Ks, Ms = eigen.scaled_pencil(self._K0, self._M)
                self._band_count[edge] = eigen.inertia(eigen.shifted(Ks, Ms, (2 * np.pi * edge) ** 2))
            return self._band_count[edge]

    def _solve_band(self, speed_rpm, method, fmax=None, certify=True):
        """``fem.n_modes = "auto"``: every mode to the band edge (or ``fmax``) and the first above it.

        At rest the Sturm count is exact; at speed the gyroscopic splitting moves modes across the edge (backward
        waves come down from above it), so the count plus an eighth is the first try, and while the highest
        certified mode is below the edge the solve asks for half as many again.
        """
        edge = band_edge_hz(self.case) if fmax is None else float(fmax)
        count = self.band_count(edge)
        n = self._first_count(count, bool(speed_rpm))
        while True:
            modes = self._solve_count(speed_rpm, n, method, certify)
            top = float(np.max(modes.frequency_hz)) if len(modes.frequency_hz) else 0.0
            if top >= edge or n >= self.ndof - 3:
                break
            n = min(int(np.ceil(1.5 * n)) + 2, self.ndof - 3)
        modes.info["n_modes"] = {
            "value": len(modes.frequency_hz), "chosen": "auto", "edge_hz": edge, "sturm_count_at_rest": count,
            "why": f"{count} modes below the band edge {edge:.0f} Hz at rest (Sturm count of K - w^2 M); "
                   f"{len(modes.frequency_hz)} computed at {speed_rpm:g} rpm, the highest {top:.0f} Hz"}
        return modes

    def _solve_count(self, speed_rpm, n_modes, method, certify=True):
        if isinstance(n_modes, bool) or not isinstance(n_modes, (int, np.integer)) or not (
                1 <= n_modes <= self.ndof - 3):
            raise CaseError(f"n_modes = {n_modes!r}: expected an integer 1 <= n_modes <= {self.ndof - 3} (ndof - 3)")
        if method not in ("auto", "projection", "direct"):
            raise CaseError(f"method = {method!r}: expected auto, projection or direct")
        M, C, G, K = self.matrices(speed_rpm)
        n_req = self._requested(n_modes)
        t0 = time.perf_counter()
        with self.progress.step(f"fem: eigen {self.system} ({self.ndof} DOFs, {speed_rpm:g} rpm)"), \
                single_threaded_blas():
            accurate = min(n_modes + ACCURATE_EXTRA, n_req)  # the rest are guards for the count (fem.lanczos)
            for attempt in range(4):  # a spectrum count short of the kept modes asks for more (never a shorter list)
                lam, V, conservative = self._eigen(M, C, G, K, n_req, method, speed_rpm, accurate)
                m = self._kept(lam, n_modes)
                if m > accurate:  # a cluster reaches into the guards: solve again with all kept modes accurate
                    accurate = min(m, n_req)
                    continue
                certified = self._certify(M, G, K, conservative, m, speed_rpm) if certify else m
                if certified >= m or n_req >= self.ndof - 2:
                    break
                n_req = min(2 * n_req, self.ndof - 2)
            if certified < m:
                raise NumericalError(f"FE spectrum count: only {certified} of the {m} lowest modes could be "
                                     f"certified complete with {n_req} computed ({self.system}, {speed_rpm:g} rpm)")
        t_eig = time.perf_counter() - t0
        # a symmetric solve's vectors are real and M-orthonormal already (fem.lanczos): energies in real arithmetic,
        # and make_modes makes the complex copy
        V = V[:, :m] if conservative[0] == "symmetric" else mass_normalise(V[:, :m], M)
        shares = self.kinetic(V)
        lam = lam[:m]
        # wall-clock times only under "timings" (diskxval.io.split_timings keeps them out of results)
        info = dict(self.info, timings=dict(self.info.get("timings", {}), eigen_s=t_eig), n_requested=n_req,
                    certified=bool(certify),
                    solver="symmetric" if G.nnz == 0 and C.nnz == 0 else ("direct" if method == "direct" else
                                                                           "projection"))
        return make_modes("fem", self.system, self.case, speed_rpm, lam, V, self.observer, shares,
                          frame=self.frame, info=info)

    def _eigen(self, M, C, G, K, n_req, method, speed_rpm, accurate=None):
        """Roots (sorted by Im), vectors and the conservative solution the spectrum count checks."""
        if G.nnz == 0 and C.nnz == 0:
            pencil = eigen.scaled_pencil(K, M)  # scaled once for the solve and its spectrum count
            w2, V = eigen.solve_symmetric(K, M, n_req, accurate=accurate, pencil=pencil)
            # rigid-body modes of an unsupported structure: round-off of an exact 0 (as the reduced model gives)
            w2 = np.where(np.abs(w2) <= RIGID_W2 * np.abs(w2).max(), 0.0, w2)
            lam = 1j * np.sqrt(np.clip(w2, 0, None)) + 0j
            lam = np.where(w2 < 0, np.sqrt(np.abs(w2)) + 0j, lam)  # negative: unstable, real lambda
            return lam, V, ("symmetric", w2, pencil)
        damped = C.nnz > 0 and abs(C).max() > 0
        if method == "direct":
            sigma = -2 * np.pi * 10.0 if self._floating else 0.0
            lam, V = eigen.solve_gyroscopic(M, C + G, K, n_req, sigma=sigma, damped=damped)
            cons = eigen.solve_gyroscopic(M, G, K, n_req, sigma=sigma, damped=False) if damped else (lam, V)
        else:
            rb = self.rest_basis(n_req)
            om = self.case.omega(speed_rpm)
            lam, V = rb.solve(om, n_req)
            cons = rb.solve(om, n_req, damped=False) if damped else (lam, V)
        order = np.argsort(lam.imag, kind="stable")
        return lam[order], V[:, order], ("gyroscopic",) + tuple(cons)

    def _kept(self, lam, n_modes: int) -> int:
        """How many of the sorted roots are reported: ``n_modes`` plus every member of a cut cluster."""
        m = min(n_modes, len(lam))
        tol = self.case.compare.cluster_tol  # the comparison's notion of a repeated cluster
        while m < len(lam) and abs(lam.imag[m] - lam.imag[m - 1]) <= tol * max(abs(lam.imag[m]), 1.0):
            m += 1  # keep every member of a repeated pair/cluster
        return m

    def _certify(self, M, G, K, conservative, m: int, speed_rpm: float = 0.0) -> int:
        """Modes certified complete by an inertia (Sturm) count (fem.eigen.check_*_count)."""
        if conservative[0] == "symmetric":
            return eigen.check_symmetric_count(K, M, conservative[1], m, pencil=conservative[2])
        lam, V = conservative[1], conservative[2]
        order = np.argsort(lam.imag, kind="stable")
        return eigen.check_gyroscopic_count(M, G, K, lam[order], V[:, order], m, floating=self._floating,
                                            stiffness_negatives=lambda: self._stiffness_negatives(speed_rpm))

    def _stiffness_negatives(self, speed_rpm: float) -> int:
        """Inertia of ``K(Omega) = K0 + Omega^2 K2``, factorising only where monotonicity does not give it.

        With ``K0 > 0`` (a supported structure), ``K(t)`` is congruent to ``I + t C`` (``C`` =
        ``K0^-1/2 K2 K0^-1/2``, eigenvalues ``nu_j``), which has ``#{j : nu_j < -1/t}`` negative
        eigenvalues: a non-decreasing function of ``t = Omega^2``, 0 at ``t = 0``.  So two counts that agree
        fix the count everywhere between them.  A speed not bracketed that way probes at 98 % of the next
        Ritz estimate of a critical speed (``-1/nu_j`` of the rest basis's ``(K2, K0)`` pencil) or at
        ``speeds.max_rpm``: below the first critical speed one factorisation then covers every slower speed,
        past it two per critical speed crossed instead of one per speed.  The counts are exact integers
        whichever factorisations give them: no result depends on the order of the solves.
        """
        t = self.case.omega(speed_rpm) ** 2
        with self._lock:  # the counts made so far are read and added to by each solve (two threads: one at a time)
            if self._floating:  # K0 singular: no monotone count to lean on
                return self._factor_negatives(t)
            known = sorted(self._negatives.items())
            lo = max((kv for kv in known if kv[0] <= t), default=(0.0, 0))  # K(0) = K0 > 0
            hi = min((kv for kv in known if kv[0] >= t), default=None)
            if lo[0] == t or (hi is not None and hi[1] == lo[1]):
                return lo[1]
            probe = self._probe_above(t)
            if probe is not None and (hi is None or probe < hi[0]):
                try:
                    if self._factor_negatives(probe) == lo[1]:
                        return lo[1]
                except NumericalError:  # K singular at the probe itself (a critical speed): no proof, count at t
                    pass
            return self._factor_negatives(t)

    def _factor_negatives(self, t: float) -> int:
        if t not in self._negatives:
            self._negatives[t] = self._stiffness_factor_t(t)[2][0]
        return self._negatives[t]

    def _probe_above(self, t: float):
        """The next probe above ``t``: 98 % of the next Ritz critical ``Omega^2``, else ``speeds.max_rpm``
        (None without a rest basis, or when nothing lies above ``t``)."""
        if not self._bases:
            return None
        if self._t_crit is None:
            import scipy.linalg as la
            # any basis: the estimates only place the probes, the counts made there are exact
            rb = next(iter(self._bases.values()))
            nu = la.eigh(rb.K2r, rb.K0r, eigvals_only=True)
            self._t_crit = np.sort(-1.0 / nu[nu < 0])
        above = [0.98 * c for c in self._t_crit if 0.98 * c > t] + [self.case.omega(self.case.speeds.max_rpm) ** 2]
        above = [x for x in above if x > t]
        return min(above) if above else None

    def _stiffness_factor(self, speed_rpm: float):
        """Scaled ``K(Omega)``, ``M`` and the symmetric factorisation giving both the inertia and ``K^-1``."""
        return self._stiffness_factor_t(self.case.omega(speed_rpm) ** 2)

    def _stiffness_factor_t(self, t: float):
        self.matrices(1.0)  # make sure the spin terms exist
        K = (self._K0 + t * self._spin[1]).tocsr() if t > 0 else self._K0
        s = eigen.scale_factors(self._K0)
        Ks, Ms = eigen.scaled(K, s), eigen.scaled(self._M, s)
        return Ks, Ms, eigen.symmetric_factor(Ks)

    def stiffness_inertia(self, speed_rpm: float) -> int:
        """Negative eigenvalues of ``K(Omega)``: backward waves past their critical speed (each pair counts 2).

        Example
        -------
        >>> model.stiffness_inertia(30000.0)   # doctest: +SKIP
        4
        """
        with single_threaded_blas():
            return self._stiffness_negatives(speed_rpm)

    def stiffness_eigenvalue(self, speed_rpm: float, j: int) -> float:
        """The ``j``-th (0-based, ascending) eigenvalue ``mu`` of ``K(Omega) v = mu M v`` [rad^2/s^2].

        ``mu`` changes sign exactly where a backward wave's space-frame frequency does (``lambda = 0`` is a
        root of ``lambda^2 M + lambda (C + G) + K`` iff ``K`` is singular): the model's own critical speeds.
        Computed near zero by shift-invert on the same symmetric factorisation that gives
        :meth:`stiffness_inertia`, which indexes them.
        """
        with single_threaded_blas():
            Ks, Ms, (neg, solve) = self._stiffness_factor(speed_rpm)
            k = min(max(4, 2 * abs(j - neg) + 2), self.ndof - 2)  # the pair next to zero on each side
            op = sla.LinearOperator(Ks.shape, matvec=lambda x: solve(np.asarray(x, float)), dtype=float)
            mu = sla.eigsh(Ks, k, Ms, sigma=0.0, OPinv=op, which="LM", return_eigenvectors=False,
                           v0=np.random.default_rng(eigen.SEED).standard_normal(Ks.shape[0]))
        mu = np.sort(mu)
        below, above = mu[mu < 0], mu[mu >= 0]
        if j >= neg:
            if j - neg >= len(above):
                raise NumericalError(f"stiffness eigenvalue {j}: only {len(above)} computed above zero")
            return float(above[j - neg])
        if neg - 1 - j >= len(below):
            raise NumericalError(f"stiffness eigenvalue {j}: only {len(below)} computed below zero")
        return float(below[len(below) - (neg - j)])

    def _free_mass(self, name: str):
        """``(M_1 on the part's free DOFs, rho h)``: the unit operator is geometry only, kept per mesh."""
        part = self.disk if name == "disk" else self.base
        return part.free_mass_unit(), part.scale["rho_h"]

    def kinetic(self, V: np.ndarray) -> np.ndarray:
        """Kinetic-energy shares (disk elastic, rocking, axial, baseplate) of the columns of V.

        Parameters
        ----------
        V : ndarray, shape (ndof, m)

        Returns
        -------
        ndarray, shape (m, 4)
        """
        out = np.zeros((V.shape[1], 4))
        if "disk" in self.layout:
            s, k = self.layout["disk"]
            M1, rho_h = self._free_mass("disk")
            w = V[s:s + k]
            out[:, 0] = 0.5 * rho_h * np.real(np.einsum("ij,ij->j", w.conj(), M1 @ w))
        if "spindle" in self.layout:
            s = self.layout["spindle"][0]
            q = V[s:s + 5]
            mt, It = self.inertia["m_total"], self.inertia["It_total"]
            out[:, 1] = 0.5 * (It * (abs(q[3]) ** 2 + abs(q[4]) ** 2) + mt * (abs(q[1]) ** 2 + abs(q[2]) ** 2))
            out[:, 2] = 0.5 * mt * abs(q[0]) ** 2
        if "base" in self.layout:
            s, k = self.layout["base"]
            M1, rho_h = self._free_mass("base")
            b = V[s:s + k]
            out[:, 3] = 0.5 * rho_h * np.real(np.einsum("ij,ij->j", b.conj(), M1 @ b))
        return out


def build(case, system: str, progress: Progress = SILENT, frame: str = "space") -> FEModel:
    """Build the FE model of a system.

    Parameters
    ----------
    case : diskxval.Case
        The case; FE settings from ``case.fem`` (element, mesh_size, mesh, n_modes).
    system : str
        ``"disk"``, ``"base"``, ``"rotor"`` or ``"full"``.
    progress : diskxval.progress.Progress
        Reports long steps on stderr.
    frame : str
        ``"space"`` (Eulerian, space-fixed frequencies) or ``"rotating"`` (disk system only:
        no gyroscopic or spin-softening terms, frequencies seen by the spinning disk).

    Returns
    -------
    FEModel

    Raises
    ------
    CaseError
        Bad system, frame, element or mesh file.

    Example
    -------
    >>> model = build(case, "full")   # doctest: +SKIP
    >>> M, C, G, K = model.matrices(3000.0)   # doctest: +SKIP
    """
    system = case.check_system(system)
    if frame not in FRAMES:
        raise CaseError(f"frame = {frame!r}: expected one of {', '.join(FRAMES)}")
    if frame == "rotating" and system != "disk":
        raise CaseError(f"frame = 'rotating' with system = {system!r}: the rotating frame is defined for "
                        "system 'disk' only")
    check_size(case, system)  # refuse before meshing: estimated DOFs and memory against the limit
    element = case.fem.element
    info = {"element": element, "mesh_size": case.fem.mesh_size, "mesh": case.fem.mesh or None}
    with single_threaded_blas():
        return _build(case, system, progress, frame, element, info)


def _build(case, system, progress, frame, element, info):
    disk = base = None
    t0 = time.perf_counter()
    if system in ("disk", "rotor", "full"):
        with progress.step("fem: disk mesh and matrices"):
            p, t = disk_mesh(case)
            disk = DiskPart(MeshTri(p, t), case.disk, element)
        info.update(disk_cells=int(t.shape[1]), disk_dofs=int(disk.ndof))
    if system in ("base", "full"):
        with progress.step("fem: baseplate mesh and matrices"):
            if case.baseplate.shape != "rectangle":   # gmsh or file mesh, per-cell properties, supports as a reduction
                from .outline_part import outline_part
                base = outline_part(case)
                t = base.om.t
            else:
                p, t = base_mesh(case)
                base = BasePart(MeshTri(p, t), case.baseplate, element)
        info.update(base_cells=int(t.shape[1]), base_dofs=int(base.ndof))
    info["timings"] = {"assembly_s": time.perf_counter() - t0}
    return FEModel(case, system, disk, base, frame, progress, info)
