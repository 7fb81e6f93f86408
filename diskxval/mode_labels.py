"""Mode labels: what a person reads in the paper's tables, read off the observed field.

* :class:`ModeLabel` and its text (``(s,n) part whirl``, ``#2`` for a repeat, ``rocking+disk`` for a mix);
* :func:`label_fields` / :func:`reflected_text`: the one reader and the one reflection rule of label texts;
* the label grid (:func:`label_grid`, :func:`disk_harmonics`, the plate sine projections) the labels
  and the phase rule are read on;
* the labelling rules (:func:`label_modes`: nodal diameters, nodal circles, whirl, dominant part, rigid
  body; :func:`unique_labels`: texts unique within one speed).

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
    if " forward" in text:
        return text.replace(" forward", " " + REFLECTED, 1)
    return text + " (reflected)"


@dataclass(frozen=True)
class ModeLabel:
    """What a person reads in the paper's Table 4 rows.

    ``text`` is unique within one system and speed: a degenerate pair (both members within
    ``case.compare.cluster_tol``) shares its family's text, a *different* mode with the same text
    gets ``#2``, ``#3``, ... in frequency order (``index``).  Where no part carries at least
    :data:`MIX_DOMINANT` of the kinetic energy the two largest are shown, e.g. ``rocking+disk``.
    Rigid-body modes of an unsupported (FFFF) plate read ``rigid-body``.  A disk wave past its
    critical speed whose space-frame whirl reads forward below ``n Omega / 2 pi`` is a backward
    wave reflected through 0 Hz: whirl :data:`REFLECTED`, e.g. ``(0,3) disk backward (reflected)``
    (the rule and where it applies: :func:`label_modes`).
    """
    n: int            #: nodal diameters of the disk's response
    s: int            #: nodal circles of the disk's response
    whirl: str        #: "forward", "backward", "standing" or REFLECTED ("backward (reflected)")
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
    p = case.baseplate
    x = np.linspace(0, p.La, PLATE_GRID)
    y = np.linspace(0, p.Lb, PLATE_GRID)
    X, Y = np.meshgrid(x, y, indexing="ij")
    return R, T, X, Y


PLATE_WAVES = 8


@lru_cache(maxsize=16)
def _sine_tables(La: float, Lb: float):
    """sin(m pi x / La) on the label grid's x (rows m-1) and likewise for y: projections are two products."""
    x = np.linspace(0, La, PLATE_GRID)
    y = np.linspace(0, Lb, PLATE_GRID)
    k = np.arange(1, PLATE_WAVES + 1)[:, None]
    return np.sin(k * np.pi * x / La), np.sin(k * np.pi * y / Lb)


def project_plate(W, La: float, Lb: float):
    """Sine-product projections of plate fields (npoints, cols) -> (PLATE_WAVES^2, cols), (m, n) row order."""
    sx, sy = _sine_tables(La, Lb)
    return np.einsum("ax,by,xyj->abj", sx, sy, W.reshape(PLATE_GRID, PLATE_GRID, -1),
                     optimize=True).reshape(PLATE_WAVES**2, -1)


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


class UnsupportedPlateWarning(UserWarning):
    """The baseplate has no support (FFFF): rigid-body modes at 0 Hz."""


def label_modes(c, proj, energy, lam, spin=None, floating: bool = False, spin_hz=None) -> tuple:
    """Labels of all modes at once from disk harmonics ``c``, plate projections and spindle motion.

    Whirl of a mode dominated by the rocking part is read from the spindle (tilt and radial
    translation: forward when ``q_x + i q_y`` outweighs ``q_x - i q_y``), whose motion *is* the
    whirl, and it is a one-diameter motion (n = 1); other modes read it from the disk field.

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
    """
    m = len(lam)
    order = np.argsort(-energy, axis=1) if m else np.zeros((0, 4), int)
    parts = order[:, 0] if m else np.zeros(0, int)
    n = np.zeros(m, int)
    s = np.zeros(m, int)
    whirl = np.array(["standing"] * m, dtype=object)
    rocking = parts == PARTS.index("rocking")
    spins = np.abs(lam.imag) > 0
    if c is not None and m:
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
        moving = (n > 0) & spins & (np.abs(rho) > WHIRL_MIN)
        whirl[moving & (rho > 0)] = "forward"
        whirl[moving & (rho < 0)] = "backward"
        if spin_hz is not None:  # f - n Omega / 2 pi < 0 on a disk wave reading forward: a reflected backward wave
            disk_wave = energy[:, PARTS.index("disk")] >= MIX_DOMINANT
            below = np.abs(lam.imag) / (2 * math.pi) < n * np.asarray(spin_hz, float)
            whirl[moving & (rho > 0) & disk_wave & below & ~rocking] = REFLECTED
        prof = np.where((n == 0) | (af >= ab), fwd, bwd)       # n = 0: fwd is c_0
        s = _sign_changes(prof)
        if spin is not None:  # radial translation moves the disk in its plane: no transverse profile to read
            q = np.asarray(spin)
            trans = np.abs(q[1]) ** 2 + np.abs(q[2]) ** 2 > np.abs(q[3]) ** 2 + np.abs(q[4]) ** 2
            s = np.where(rocking & trans, 0, s)
        live = power.max(axis=0) > 0
        n, s = np.where(live | rocking, n, 0), np.where(live, s, 0)
    elif spin is not None and m:                               # no disk observed: rocking is still n = 1
        n = np.where(rocking, 1, 0)
    plate_mn = [None] * m
    if proj is not None and m:
        best = np.argmax(proj, axis=1)  # first maximum in (m, n) order
        live = proj.max(axis=1) > 0
        plate_mn = [(int(b // PLATE_WAVES) + 1, int(b % PLATE_WAVES) + 1) if live[j] else None
                    for j, b in enumerate(best)]
    share = np.take_along_axis(energy, order, axis=1) if m else np.zeros((0, 4))
    mix = [f"{PARTS[order[j, 0]]}+{PARTS[order[j, 1]]}"
           if share[j, 0] < MIX_DOMINANT and share[j, 1] >= MIX_SECOND else None for j in range(m)]
    rigid = floating & (np.abs(lam) < 2 * math.pi * RIGID_HZ) if m else np.zeros(0, bool)
    return tuple(_mode_label(int(n[j]), int(s[j]), str(whirl[j]), PARTS[int(parts[j])], plate_mn[j], mix[j], 1,
                             bool(rigid[j])) for j in range(m))


@lru_cache(maxsize=4096)
def _mode_label(n, s, whirl, part, plate_mn, mix=None, index=1, rigid=False) -> ModeLabel:
    """Shared immutable labels: a sweep repeats a few dozen distinct ones thousands of times."""
    return ModeLabel(n=n, s=s, whirl=whirl, part=part, plate_mn=plate_mn, mix=mix, index=index, rigid=rigid)


def unique_labels(labels, freq_hz, cluster_tol: float) -> tuple:
    """Make label texts unique within one speed: a repeated text at a distinct frequency gets ``#2``, ``#3``.

    Members of one degenerate group (neighbours in frequency closer than ``cluster_tol``, a cos/sin
    pair or an FE pair split by the mesh) are one family and share its text.

    Parameters
    ----------
    labels : sequence of ModeLabel
        One speed's labels, modes sorted by frequency.
    freq_hz : array_like
        Their frequencies.
    cluster_tol : float
        Relative gap of a degenerate group.

    Returns
    -------
    tuple of ModeLabel

    Example
    -------
    >>> lab = ModeLabel(1, 0, "standing", "rocking")
    >>> [l.text for l in unique_labels([lab, lab, lab], [400.0, 400.1, 5600.0], 0.02)]
    ['(0,1) rocking standing', '(0,1) rocking standing', '(0,1) rocking standing #2']
    """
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
            if gap >= cluster_tol and not (labels[j].rigid and labels[prev].rigid):
                k += 1
            prev = j
            if k > 1:
                l = labels[j]
                out[j] = _mode_label(l.n, l.s, l.whirl, l.part, l.plate_mn, l.mix, k, l.rigid)
    return tuple(out)


def _sign_changes(prof: np.ndarray) -> np.ndarray:
    """Sign changes down each column of a complex (nr, m) profile after its best real rotation.

    Values below 2 % of the column's largest are skipped (they carry no sign), vectorised by carrying
    the last kept sign forward.
    """
    phi = 0.5 * np.angle(np.sum(prof**2, axis=0))
    q = (prof * np.exp(-1j * phi)).real
    sign = np.where(np.abs(q) > 0.02 * np.abs(q).max(axis=0), np.sign(q), 0.0)
    idx = np.where(sign != 0, np.arange(len(q))[:, None], 0)
    np.maximum.accumulate(idx, axis=0, out=idx)                # row of the last kept value so far
    carried = np.take_along_axis(sign, idx, axis=0)
    changes = (carried[1:] * carried[:-1] < 0) & (sign[1:] != 0)
    return changes.sum(axis=0).astype(int)

