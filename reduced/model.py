"""The reduced assumed-mode model (paper section 2): ``reduced.build(case, system)``.

Example
-------
>>> from diskxval import reduced
>>> from diskxval import load_case
>>> model = reduced.build(load_case("paper-fit"), "full")
>>> M, C, G, K = model.matrices(3000.0)
>>> modes = model.solve(3000.0)               # diskxval.Modes, space-fixed frame
>>> sweep = model.campbell([0, 1000, 2000])   # list of Modes
"""
from __future__ import annotations

import time

import numpy as np

from diskxval import CaseError, make_modes, make_modes_many

from .assemble import assemble
from .energy import kinetic_shares
from diskxval.threads import single_threaded_blas
from .observer import ReducedObserver
from .solve import GroupSolver, Solver
from .estimate import check_size
from .sizing import choose_sizes


def _rpm(speed_rpm):
    """Python number from a numpy scalar (``Case.omega`` accepts only int/float)."""
    return speed_rpm.item() if isinstance(speed_rpm, np.generic) else speed_rpm


class ReducedModel:
    """Assembled assumed-mode model of one system of a case.

    Parameters
    ----------
    case : diskxval.Case
    system : str
        ``"disk"``, ``"base"``, ``"rotor"`` or ``"full"``.

    Attributes
    ----------
    case, system, ndof
    assembly : reduced.assemble.Assembly
        Speed-independent blocks ``M, G1, K0, K2, C`` (built once).
    observer : reduced.observer.ReducedObserver
    """

    def __init__(self, case, system: str, sizes=None):
        self.system = case.check_system(system)
        self.sizes = sizes if sizes is not None else choose_sizes(case, system)
        self._warned: set = set()   # speeds above the sized range already warned of
        self.case = self.sizes.apply(case)
        t0 = time.perf_counter()
        with single_threaded_blas():
            self.assembly = assemble(case, system)
            self.observer = ReducedObserver(self.assembly)
            self.solver = Solver(self.assembly)
        self.assembly_time = time.perf_counter() - t0

    @property
    def ndof(self) -> int:
        """Number of generalised coordinates."""
        return self.assembly.ndof

    @property
    def settings(self) -> dict:
        """The settings that define the discretisation (stored in ``Modes.info``)."""
        st = self.case.reduced
        out = dict(diameters=st.diameters, radial=st.radial, plate_modes=st.plate_modes,
                   plate_basis=st.plate_basis, foot=self.case.joint.foot, edges=self.case.baseplate.edges)
        if st.plate == "modal":   # the report says where the plate's modes came from
            pb = self.assembly.plate
            out.update(plate="modal", residual=st.residual, plate_source=getattr(pb, "source", ""))
        return out

    @property
    def sizing(self) -> dict:
        """Which sizes were chosen automatically and why (:class:`diskxval.reduced.sizing.Sizes`)."""
        return self.sizes.to_dict()

    def matrices(self, speed_rpm: float = 0.0, frame: str = "space"):
        """``M, C, G, K`` (dense) at a speed.

        Parameters
        ----------
        speed_rpm : float
            Spin speed [rpm].
        frame : str
            ``"space"`` (default): Eulerian, ``G`` skew, ``K`` with membrane stiffening
            and kinetic softening.  ``"rotating"`` (system ``disk`` only): the reference
            frame turning with the disk, no Coriolis or softening, only membrane
            stiffening (``G = 0``).

        Returns
        -------
        M, C, G, K : ndarray
        """
        omega = self.case.omega(_rpm(speed_rpm))
        a = self.assembly
        if frame == "space":
            return a.matrices(omega)
        if frame == "rotating":
            if self.system != "disk":
                raise CaseError(f"frame = 'rotating': only for system 'disk', not {self.system!r}")
            return a.M, a.C, np.zeros_like(a.M), a.K0 + omega**2 * a.K2_stress
        raise CaseError(f"frame = {frame!r}: expected 'space' or 'rotating'")

    def _modes(self, speed_rpm, lam, V, frame, t_solve):
        """Energy shares and ``make_modes`` (labels, phase) for a raw solution."""
        info = self._info(t_solve)
        with single_threaded_blas():  # the shares' and make_modes' (npoints x ndof) products are small too
            kin = kinetic_shares(self.assembly, self.case, V)
            return make_modes(model="reduced", system=self.system, case=self.case, speed_rpm=speed_rpm,
                          eigenvalues=lam, vectors=V, observer=self.observer, kinetic=kin, frame=frame,
                          info=info)

    def _info(self, t_solve: float) -> dict:
        # wall-clock times only under "timings" (diskxval.io.split_timings keeps them out of results)
        return dict(ndof=self.ndof, settings=self.settings, sizing=self.sizing, groups=[len(g) for g in self.assembly.groups],
                    timings={"assembly_s": self.assembly_time, "solve_s": t_solve})

    def eigen(self, speed_rpm: float = 0.0, frame: str = "space", fmax: float | None = None):
        """Raw eigen-solution (no labels): ``lam`` (Im >= 0) and ``V`` (``v^H M v = 1``), unsorted.

        ``fmax`` [Hz]: every root up to it, and (where the solver can skip them) not all of those above.
        """
        self._check_range(speed_rpm)
        omega = self.case.omega(_rpm(speed_rpm))
        with single_threaded_blas():
            if frame == "space":
                return self.solver.solve(omega, None if fmax is None else 2 * np.pi * fmax)
            M, C, G, K = self.matrices(speed_rpm, frame)
            a = self.assembly
            return GroupSolver(M, C, G, a.K0, a.K2_stress).solve(omega)

    def _check_range(self, speed_rpm) -> None:
        """Warn (:class:`diskxval.errors.SizingRangeWarning`, once per speed) of a speed above the range the automatic
        sizes were chosen for: their accuracy is known only inside it."""
        top, rpm = self.sizes.top_rpm, abs(_rpm(speed_rpm))
        if self.sizes.chosen and rpm > top * (1 + 1e-9) + 1e-9 and rpm not in self._warned:
            import warnings
            from diskxval.errors import SizingRangeWarning
            self._warned.add(rpm)
            warnings.warn(f"speed_rpm = {rpm:g}: above {top:g} rpm, the fastest speed the automatic sizes "
                          f"({', '.join(self.sizes.chosen)}) were chosen for, so their accuracy is not known there; "
                          f"build the model for it: reduced.build(case, system, speeds_rpm=[{rpm:g}])",
                          SizingRangeWarning, stacklevel=3)

    def solve(self, speed_rpm: float = 0.0, frame: str = "space", fmax: float | None = None):
        """All modes at one speed (or those up to ``fmax``).

        Parameters
        ----------
        speed_rpm : float
            Spin speed [rpm].
        frame : str
            ``"space"`` or (system ``disk``) ``"rotating"``.
        fmax : float, optional
            Keep only modes up to this frequency [Hz]: labelling is most of the cost of a sweep,
            and the basis's highest modes are its least accurate anyway.

        Returns
        -------
        diskxval.Modes
        """
        t0 = time.perf_counter()
        lam, V = self.eigen(speed_rpm, frame, fmax)
        if fmax is not None:
            keep = lam.imag <= 2 * np.pi * fmax
            lam, V = lam[keep], V[:, keep]
        return self._modes(speed_rpm, lam, V, frame, time.perf_counter() - t0)

    def stiffness_spectrum(self, speed_rpm: float) -> np.ndarray:
        """Eigenvalues ``mu`` of ``K(Omega) v = mu M v`` [rad^2/s^2], ascending (space frame).

        ``lambda = 0`` is a root of ``lambda^2 M + lambda (C + G) + K`` iff ``K`` is singular, so a ``mu``
        changing sign is a backward wave standing still: the model's own critical speeds.
        """
        self._check_range(speed_rpm)
        omega = self.case.omega(_rpm(speed_rpm))
        with single_threaded_blas():
            mu = [np.linalg.eigvalsh(gs.K0 + omega**2 * gs.K2) for gs in self.solver.solvers]  # T^T M T = I
        return np.sort(np.concatenate(mu))

    def stiffness_inertia(self, speed_rpm: float) -> int:
        """Negative eigenvalues of ``K(Omega)``: backward waves past their critical speed (a pair counts 2)."""
        return int(np.count_nonzero(self.stiffness_spectrum(speed_rpm) < 0))

    def stiffness_eigenvalue(self, speed_rpm: float, j: int) -> float:
        """The ``j``-th (0-based, ascending) eigenvalue of ``K(Omega) v = mu M v`` [rad^2/s^2]."""
        return float(self.stiffness_spectrum(speed_rpm)[j])

    def campbell(self, speeds_rpm, fmax: float | None = None) -> list:
        """Modes at each speed (cached speed-independent blocks; only ``Omega`` combinations change).

        Parameters
        ----------
        speeds_rpm : sequence of float
        fmax : float, optional
            As for :meth:`solve`.

        Returns
        -------
        list of diskxval.Modes
        """
        lams, vecs, kins, infos, rpms = [], [], [], [], []
        with single_threaded_blas():
            for s in speeds_rpm:
                t0 = time.perf_counter()
                lam, V = self.eigen(_rpm(s), fmax=fmax)
                if fmax is not None:
                    keep = lam.imag <= 2 * np.pi * fmax
                    lam, V = lam[keep], V[:, keep]
                lams.append(lam)
                vecs.append(V)
                kins.append(kinetic_shares(self.assembly, self.case, V))
                infos.append(self._info(time.perf_counter() - t0))
                rpms.append(_rpm(s))
            # labelling in passes of ~2000 modes: per-speed overheads dominate small models,
            # memory traffic dominates beyond that
            out, chunk = [], max(1, 2000 // max(1, max(len(l) for l in lams)))
            for i in range(0, len(rpms), chunk):
                sl = slice(i, i + chunk)
                out += make_modes_many("reduced", self.system, self.case, rpms[sl], lams[sl], vecs[sl],
                                       self.observer, kins[sl], "space", infos[sl])
            return out


def build(case, system: str, speeds_rpm=None) -> ReducedModel:
    """Build the reduced model of ``system`` (``disk``, ``base``, ``rotor``, ``full``) of ``case``.

    ``"auto"`` sizes (the default) are chosen first (:func:`diskxval.reduced.sizing.choose_sizes`) for the
    band ``compare.band_hz`` over ``0 .. top`` rpm, ``top`` the largest of ``speeds.campbell`` and
    ``speeds_rpm``; the model's case holds the chosen numbers and :attr:`ReducedModel.sizing` says why.

    Raises
    ------
    diskxval.CaseError
        On an unknown system, or a model larger than the size limit (``reduced.max_dofs``).
    """
    sizes = choose_sizes(case, case.check_system(system), speeds_rpm)
    sized = sizes.apply(case)
    check_size(sized, system)  # refuse before assembling anything
    return ReducedModel(sized, system, sizes)
