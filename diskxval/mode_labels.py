"""Mode labels: what a person reads in the paper's tables, read off the observed field.

* :class:`ModeLabel` and its text (``(s,n) part whirl``, ``#2`` for a repeat, ``rocking+disk`` for a mix);
* :func:`label_fields` / :func:`reflected_text`: the one reader and the one reflection rule of label texts;
* the label grid (:func:`label_grid`, :func:`disk_harmonics`) the labels
  and the phase rule are read on;
* the labelling rules (:func:`label_modes`: nodal diameters, nodal circles, whirl, dominant part, rigid
  body, exactly repeated pairs; :func:`plate_half_waves`: plate (m, n) from nodal lines;
  :func:`unique_labels`: texts unique within one speed).

Everything here is a function of observed quantities only, identical for every model;
:mod:`diskxval.mode_normalise` observes a model's vectors and calls it.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass
from functools import lru_cache
from typing import Optional

import numpy as np

from .case import Case
from .mode_container import PARTS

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
    if BOTH_WHIRLS in text:  # a repeated pair has no single sense to reflect
        return text + " (reflected)"
    if " forward" in text:
        return text.replace(" forward", " " + REFLECTED, 1)
    return text + " (reflected)"


@dataclass(frozen=True)
class ModeLabel:
    """What a person reads in the paper's Table 4 rows.

    ``text`` is unique within one system and speed: an exactly repeated pair (both members within
    :data:`REPEAT_TOL`) shares its family's text, a *different* mode with the same text gets ``#2``,
    ``#3``, ... in frequency order (``index``); at speed such a pair's whirl is :data:`BOTH_WHIRLS`.
    Where no part carries at least :data:`MIX_DOMINANT` of the kinetic energy the two largest are
    shown, e.g. ``rocking+disk``.
    Rigid-body modes of an unsupported (FFFF) plate read ``rigid-body``.  A disk wave past its
    critical speed whose space-frame whirl reads forward below ``n Omega / 2 pi`` is a backward
    wave reflected through 0 Hz: whirl :data:`REFLECTED`, e.g. ``(0,3) disk backward (reflected)``
    (the rule and where it applies: :func:`label_modes`).
    """
    n: int            #: nodal diameters of the disk's response
    s: int            #: nodal circles of the disk's response
    whirl: str        #: "forward", "backward", "standing", REFLECTED or BOTH_WHIRLS ("forward+backward")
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
        elif self.part == "baseplate":
            t = who   # no (m, n) (a general plate's shape): "baseplate", told apart by "#k"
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
        """JSON fields; the repeat counter is ``label_repeat`` (``index`` in a mode's JSON is its mode number)."""
        return {"n": self.n, "s": self.s, "whirl": self.whirl, "part": self.part,
                "plate_mn": list(self.plate_mn) if self.plate_mn else None, "mix": self.mix,
                "label_repeat": self.index, "rigid": self.rigid, "label": self.text}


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


# ----------------------------------------------------------------------------
# the label grid: where every model's shapes are observed for labels and phase
# ----------------------------------------------------------------------------
LABEL_NR, LABEL_NT, PLATE_GRID = 12, 64, 25


def label_grid(case: Case):
    """Standard observation points used for phase normalisation and labels."""
    a, b = case.disk.a, case.disk.b
    r = a + (b - a) * np.arange(1, LABEL_NR + 1) / LABEL_NR
    t = 2 * np.pi * np.arange(LABEL_NT) / LABEL_NT
    R, T = np.meshgrid(r, t, indexing="ij")
    from .plate_geometry import plate_box
    x0, y0, x1, y1 = plate_box(case.baseplate)   # a general plate: its bounding box (points off it are masked)
    x = np.linspace(x0, x1, PLATE_GRID)
    y = np.linspace(y0, y1, PLATE_GRID)
    X, Y = np.meshgrid(x, y, indexing="ij")
    return R, T, X, Y


#: a plate line's value below this share of the line's largest carries no sign (a tiny wiggle near a clamped
#: edge or a nodal line is not a crossing); lines below PLATE_LINE_MIN of the strongest line (near a nodal
#: line parallel to them) do not vote
PLATE_FLOOR, PLATE_LINE_MIN = 0.1, 0.5


def plate_half_waves(Wb: np.ndarray) -> list:
    """Half-wave counts ``(m, n)`` along x and y of observed plate fields, from their nodal lines.

    ``m - 1`` is the number of sign changes along a grid line parallel to x (after each field's best
    real rotation), ``n - 1`` likewise along y: ``m`` half-waves are ``m - 1`` interior nodal lines
    across x, whatever the edges (S, C or F), so a free-free direction's first bending shape (two
    nodal lines) is ``m = 3`` and its "rocking" shape (one line) ``m = 2``.  Each line votes with its
    amplitude; lines weaker than :data:`PLATE_LINE_MIN` of the strongest (those lying near a nodal line)
    and values below :data:`PLATE_FLOOR` of their line's largest do not count.  The rule needs no basis,
    so it is the same for every model and every edge combination.

    Parameters
    ----------
    Wb : ndarray, shape (PLATE_GRID**2, m)
        Plate fields on the label grid (x major), real or complex.

    Returns
    -------
    list of tuple or None
        ``(m, n)`` per field, ``None`` for a field that is zero.
    """
    k = Wb.shape[1]
    if k == 0:
        return []
    phi = 0.5 * np.angle(np.sum(Wb**2, axis=0))
    Q = (Wb * np.exp(-1j * phi)).real.reshape(PLATE_GRID, PLATE_GRID, k)
    counts = []
    for lines in (Q, Q.transpose(1, 0, 2)):                      # along x (axis 0), then along y
        amp = np.abs(lines).max(axis=0)                          # (line, field)
        changes = _sign_changes(lines.reshape(PLATE_GRID, -1), PLATE_FLOOR, rotate=False).reshape(PLATE_GRID, k)
        weight = np.where(amp >= PLATE_LINE_MIN * amp.max(axis=0), amp, 0.0)
        votes = np.stack([np.where(changes == c, weight, 0.0).sum(axis=0) for c in range(PLATE_GRID)])
        counts.append(np.argmax(votes, axis=0) + 1)
    live = np.abs(Q).max(axis=(0, 1)) > 0
    return [(int(counts[0][j]), int(counts[1][j])) if live[j] else None for j in range(k)]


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
#: relative gap below which two modes are one exactly repeated pair (they share a text; at speed their whirl is
#: BOTH_WHIRLS): above the default FE mesh's split of a cos/sin pair (~3e-8) and below the smallest physical
#: split seen (the paper plate's 4e-3 on the (1,1) disk pair; 1.3e-4 between the rotor's radial-translation pair
#: and the axial mode at 20000 rpm)
REPEAT_TOL = 1e-5
#: whirl of an exactly repeated pair at speed: its eigenspace holds a forward and a backward whirl at one
#: frequency, and which basis of it a solver returns is arbitrary
BOTH_WHIRLS = "forward+backward"


class UnsupportedPlateWarning(UserWarning):
    """The baseplate has no support (FFFF): rigid-body modes at 0 Hz."""


def label_modes(c, plate, energy, lam, spin=None, floating: bool = False, spin_hz=None, speed_rpm=None,
                hub_ratio: float = 0.0, plate_cols=None) -> tuple:
    """Labels of all modes at once from disk harmonics ``c``, plate fields ``plate`` and spindle motion.

    Whirl of a mode dominated by the rocking part is read from the spindle (tilt and radial
    translation: forward when ``q_x + i q_y`` outweighs ``q_x - i q_y``), whose motion *is* the
    whirl, and it is a one-diameter motion (n = 1); other modes read it from the disk field.
    Nodal circles ``s`` of a disk-dominated mode are counted on the disk's *elastic* deflection: the
    field minus the rigid motion of the hub (``z + r sin(theta) theta_x - r cos(theta) theta_y``), which
    vanishes at the clamp, so a hub that moves adds no circle near it; a mode dominated by another part
    (rocking, axial) names its space-fixed shape, read from the clamp radius on (the hub's value at
    ``r = a``, then the label radii; ``hub_ratio``: ``a / b``).  Plate half-waves: :func:`plate_half_waves` of the fields ``plate`` of modes ``plate_cols``
    (default: all); the other modes get ``plate_mn = None``.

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

    **Exactly repeated pairs at speed** (``speed_rpm``, space frame): two modes within
    :data:`REPEAT_TOL` whose eigenspace holds a forward and a backward whirl at one frequency (the
    rotor's radial translation); any basis of it is the solver's choice, so both read
    :data:`BOTH_WHIRLS`.
    """
    m = len(lam)
    order = np.argsort(-energy, axis=1) if m else np.zeros((0, 4), int)
    parts = order[:, 0] if m else np.zeros(0, int)
    n, s = np.zeros(m, int), np.zeros(m, int)
    whirl = np.array(["standing"] * m, dtype=object)
    rocking = parts == PARTS.index("rocking")
    if c is not None and m:
        n, s, whirl = _disk_labels(c, energy, lam, spin, rocking, spin_hz, hub_ratio)
    elif spin is not None and m:                               # no disk observed: rocking is still n = 1
        n = np.where(rocking, 1, 0)
    if spin_hz is not None and speed_rpm is not None and m:
        whirl = _repeated_pairs_whirl(whirl, n, lam, np.asarray(speed_rpm, float))
    plate_mn = [None] * m
    if plate is not None and m:
        cols = np.arange(m) if plate_cols is None else np.asarray(plate_cols, int)
        for j, mn in zip(cols, plate_half_waves(plate)):
            plate_mn[j] = mn
    share = np.take_along_axis(energy, order, axis=1) if m else np.zeros((0, 4))
    mix = [f"{PARTS[order[j, 0]]}+{PARTS[order[j, 1]]}"
           if share[j, 0] < MIX_DOMINANT and share[j, 1] >= MIX_SECOND else None for j in range(m)]
    rigid = floating & (np.abs(lam) < 2 * math.pi * RIGID_HZ) if m else np.zeros(0, bool)
    return tuple(_mode_label(int(n[j]), int(s[j]), str(whirl[j]), PARTS[int(parts[j])], plate_mn[j], mix[j], 1,
                             bool(rigid[j])) for j in range(m))


def _disk_labels(c, energy, lam, spin, rocking, spin_hz, hub_ratio):
    """``(n, s, whirl)`` of every mode from its disk harmonics (and the spindle for rocking modes)."""
    m = len(lam)
    whirl = np.array(["standing"] * m, dtype=object)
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
    moving = (n > 0) & (np.abs(lam.imag) > 0) & (np.abs(rho) > WHIRL_MIN)
    whirl[moving & (rho > 0)] = "forward"
    whirl[moving & (rho < 0)] = "backward"
    if spin_hz is not None:  # f - n Omega / 2 pi < 0 on a disk wave reading forward: a reflected backward wave
        disk_wave = energy[:, PARTS.index("disk")] >= MIX_DOMINANT
        below = np.abs(lam.imag) / (2 * math.pi) < n * np.asarray(spin_hz, float)
        whirl[moving & (rho > 0) & disk_wave & below & ~rocking] = REFLECTED
    prof = np.where((n == 0) | (af >= ab), fwd, bwd)       # n = 0: fwd is c_0
    if spin is not None:  # disk-dominated: the elastic part; else the space-fixed field from the clamp radius on
        rig, rig_a = _rigid_harmonics(np.asarray(spin), n, af >= ab, hub_ratio)
        disk_part = energy[:, PARTS.index("disk")] >= energy.max(axis=1)
        prof = np.where(disk_part, np.vstack([np.zeros((1, m)), prof - rig]), np.vstack([rig_a, prof]))
    s = _sign_changes(prof)
    if spin is not None:  # radial translation moves the disk in its plane: no transverse profile to read
        q = np.asarray(spin)
        trans = np.abs(q[1]) ** 2 + np.abs(q[2]) ** 2 > np.abs(q[3]) ** 2 + np.abs(q[4]) ** 2
        s = np.where(rocking & trans, 0, s)
    live = power.max(axis=0) > 0
    return np.where(live | rocking, n, 0), np.where(live, s, 0), whirl


def _rigid_harmonics(q, n, forward, hub_ratio: float):
    """The rigid hub motion's part of each mode's read harmonic, on the label radii and at the clamp radius.

    The hub moves the disk by ``z + r sin(theta) theta_x - r cos(theta) theta_y`` (:mod:`diskxval.case`'s
    convention; ``q`` rows ``(z, x, y, b theta_x, b theta_y)``).  With ``W = sum_k c_k e^{i k theta}`` the
    heave is ``k = 0`` and the tilt puts ``(r / b)(-i b theta_x - b theta_y) / 2`` on ``k = +1`` and
    ``(r / b)(i b theta_x - b theta_y) / 2`` on ``k = -1``; a harmonic ``|k| >= 2`` has none.  The read
    harmonic is ``k = -n`` (``forward``) or ``k = +n``.  ``hub_ratio`` is ``a / b``: the label radii are
    ``r / b = a/b + (1 - a/b) j / LABEL_NR``, ``j = 1 .. LABEL_NR``.

    Returns
    -------
    (ndarray, ndarray)
        ``(LABEL_NR, m)`` on the label radii and ``(1, m)`` at ``r = a``.
    """
    rb = hub_ratio + (1 - hub_ratio) * np.arange(0, LABEL_NR + 1)[:, None] / LABEL_NR
    sign = np.where(forward, -1.0, 1.0)                      # k = -n (forward) or +n
    tilt = rb * (-1j * sign * q[3] - q[4]) / 2               # k = +1: -i q3 - q4; k = -1: +i q3 - q4
    out = np.where(n == 0, np.broadcast_to(q[0], tilt.shape), np.where(n == 1, tilt, 0.0))
    return out[1:], out[:1]


def _repeated_pairs_whirl(whirl, n, lam, speed_rpm):
    """:data:`BOTH_WHIRLS` for the members (n > 0) of a group within :data:`REPEAT_TOL` at a nonzero speed."""
    f = np.abs(lam.imag)
    close = np.zeros(len(f) + 1, bool)
    gap = np.abs(np.diff(f)) / np.maximum(np.maximum(f[1:], f[:-1]), 1e-9)
    close[1:-1] = (gap < REPEAT_TOL) & (speed_rpm[1:] == speed_rpm[:-1]) & (speed_rpm[1:] != 0)
    member = close[:-1] | close[1:]                             # j is close to j - 1 or to j + 1
    out = whirl.copy()
    out[member & (n > 0)] = BOTH_WHIRLS
    return out


@lru_cache(maxsize=4096)
def _mode_label(n, s, whirl, part, plate_mn, mix=None, index=1, rigid=False) -> ModeLabel:
    """Shared immutable labels: a sweep repeats a few dozen distinct ones thousands of times."""
    return ModeLabel(n=n, s=s, whirl=whirl, part=part, plate_mn=plate_mn, mix=mix, index=index, rigid=rigid)


def unique_labels(labels, freq_hz, tol: float = REPEAT_TOL, unsplit_tol: float | None = None,
                  axisymmetric: bool = False) -> tuple:
    """Make label texts unique within one speed: a repeated text at a distinct frequency gets ``#2``, ``#3``.

    Members of one exactly repeated group (neighbours in frequency closer than ``tol``: a cos/sin pair,
    or an FE pair split by round-off) share their family's text; modes of one family split by a physical
    asymmetry (the rocking pair on the rectangular plate, 1.4 % apart) are distinct modes and get ``#2``.
    A pair no support can split -- every pair of an axisymmetric system (``disk``, ``rotor``), and a
    disk family with ``n >= 2`` on any system (the hub feels only n = 0 and 1) -- is repeated
    physically, so any split is the mesh's: it is one group within ``unsplit_tol`` (the comparison's
    ``cluster_tol``; default ``tol``).

    Parameters
    ----------
    labels : sequence of ModeLabel
        One speed's labels, modes sorted by frequency.
    freq_hz : array_like
        Their frequencies.
    tol : float
        Relative gap of an exactly repeated group (default :data:`REPEAT_TOL`).
    unsplit_tol : float, optional
        Relative gap of a group no support can split.
    axisymmetric : bool
        The system is axisymmetric (no support splits any pair).

    Returns
    -------
    tuple of ModeLabel

    Example
    -------
    >>> lab = ModeLabel(1, 0, "standing", "rocking")
    >>> [l.text for l in unique_labels([lab, lab, lab], [400.0, 400.1, 5600.0], 0.02)]
    ['(0,1) rocking standing', '(0,1) rocking standing', '(0,1) rocking standing #2']
    >>> [l.text for l in unique_labels([lab, lab], [397.79, 403.52])]   # split 1.4 % by the plate
    ['(0,1) rocking standing', '(0,1) rocking standing #2']
    """
    loose = tol if unsplit_tol is None else max(tol, unsplit_tol)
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
            unsplit = axisymmetric or (labels[j].n >= 2 and labels[j].part == "disk")
            if gap >= (loose if unsplit else tol) and not (labels[j].rigid and labels[prev].rigid):
                k += 1
            prev = j
            if k > 1:
                l = labels[j]
                out[j] = _mode_label(l.n, l.s, l.whirl, l.part, l.plate_mn, l.mix, k, l.rigid)
    return tuple(out)


def _sign_changes(prof: np.ndarray, floor: float = 0.02, rotate: bool = True) -> np.ndarray:
    """Sign changes down each column of a complex (nr, m) profile after its best real rotation.

    Values below ``floor`` of the column's largest are skipped (they carry no sign), vectorised by
    carrying the last kept sign forward; ``rotate=False`` reads an already real profile as it is.
    """
    if rotate:
        phi = 0.5 * np.angle(np.sum(prof**2, axis=0))
        q = (prof * np.exp(-1j * phi)).real
    else:
        q = np.asarray(prof, float)
    sign = np.where(np.abs(q) > floor * np.abs(q).max(axis=0), np.sign(q), 0.0)
    idx = np.where(sign != 0, np.arange(len(q))[:, None], 0)
    np.maximum.accumulate(idx, axis=0, out=idx)                # row of the last kept value so far
    carried = np.take_along_axis(sign, idx, axis=0)
    changes = (carried[1:] * carried[:-1] < 0) & (sign[1:] != 0)
    return changes.sum(axis=0).astype(int)

