"""The fields of a mode animation, no renderer: a complex mode's phasors and its frames in the space-fixed frame.

A mode ``phi`` (complex, gyroscopic) moves as ``w(r, theta, t) = Re(phi(r, theta) e^{i omega t})``; frame ``k`` of
``N`` per period is ``t_k = k T / N`` (``T = 1 / f``), so frame ``k`` is ``Re(phi e^{2 pi i k / N})``.  The still
images' rules are reused: the fields are sampled on their drawing grids (:func:`workflows.image_fields.mode_fields`)
and ``phi`` is first multiplied by the still image's real factor (:func:`workflows.image_fields.real_factor`), so
frame 0 *is* the still picture's shape; the right-hand model of a pair by the factor that matches the left one's
frame 0.  A common factor is only a shift of the time origin: it does not change how the pattern moves.

Besides the still images' disk (``a <= r <= b``) and plate fields, an animation carries the rigid hub
(``0 <= r <= a``, :meth:`diskxval.Modes.disk_w` inside the clamp: the spindle's heave and tilt) and the spindle's
``(z, x, y, theta_x, theta_y)``, so the drawn spindle tilts with the disk.

One scale per panel for the whole animation (:func:`panel_peaks`): the largest ``|w|`` over *all* frames, so a
standing wave visibly breathes through zero and a travelling wave keeps its amplitude; nothing is renormalised
per frame.

Example
-------
>>> np.round(frame_phases(4), 12) + 0.0
array([ 1.+0.j,  0.+1.j, -1.+0.j,  0.-1.j])
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from diskxval.errors import CaseError

from .image_fields import DISK_NT, drawn_parts, general_plate, mode_fields, plate_surface_field, real_factor

DEFAULT_FRAMES = 36   #: frames per period (10 degrees of phase per frame)
MIN_FRAMES = 24       #: fewest frames per period: 15 degrees of phase per frame, so the pattern's angle unwraps
DEFAULT_FPS = 20.0    #: frames per second: a GIF stores frame times in 10 ms steps, and 1000 / 20 = 50 ms exactly
MAX_FPS = 50.0        #: browsers play GIF frames no faster than 20 ms
HUB_NR = 6            #: hub grid: radial points from the axis to the clamp r = a
#: a panel whose peak is below this share of the mode's largest is drawn flat (a part that does not move): an FE
#: plate under a (0,2) disk wave moves by rounding-level amounts, which its own scale would blow up to +-1
NOISE_FLOOR = 1e-3


@dataclass(frozen=True)
class AnimatedMode:
    """One model's mode ready to be animated: its phasors on the drawing grids, the phase of frame 0 applied.

    Attributes
    ----------
    modes : diskxval.Modes
    index : int
        Mode index in ``modes``.
    parts : tuple of str
        Drawn parts (``"disk"``, ``"base"``), those of the pair when it is one.
    common : dict
        Complex phasors on the grids every model shares (:func:`workflows.image_fields.mode_fields`): what the
        phase of a pair and the checks use.
    drawn : dict
        Complex phasors as drawn: ``"disk"`` (the annulus), ``"hub"`` (``HUB_NR x DISK_NT``, the rigid hub) and
        ``"base"`` (the rectangle's grid, or a general plate's field on ``surface``).
    spindle : ndarray of complex, shape (5,)
        ``(z, x, y, theta_x, theta_y)`` [m, rad], with the same phase.
    surface : tuple or None
        A general plate's drawing surface ``(xy, tri, own)`` (:func:`workflows.image_plate.plate_surface`).

    Example
    -------
    >>> m = animated_mode(red, 3)                   # doctest: +SKIP
    >>> m.label.text, round(m.frequency_hz, 2)      # doctest: +SKIP
    ('(0,1) disk forward', 501.99)
    """
    modes: object = field(repr=False)
    index: int
    parts: tuple
    common: dict = field(repr=False)
    drawn: dict = field(repr=False)
    spindle: np.ndarray = field(repr=False)
    surface: Optional[tuple] = field(default=None, repr=False)

    @property
    def frequency_hz(self) -> float:
        """Damped natural frequency [Hz]: the animation's period is its inverse."""
        return float(self.modes.frequency_hz[self.index])

    @property
    def label(self):
        """The mode's :class:`diskxval.ModeLabel`."""
        return self.modes.labels[self.index]

    @property
    def number(self) -> int:
        """The mode's number in its model (a re-combined FE mode keeps its source's number)."""
        return int(self.modes.info.get("mode_numbers", {}).get(self.index, self.index))


def hub_grid(case, nr: int = HUB_NR, nt: int = DISK_NT):
    """Polar grid of the rigid hub ``0 <= r <= a`` (seam repeated, the angles of the disk's grid).

    Returns
    -------
    R, T : ndarray, shape (nr, nt)

    Example
    -------
    >>> from diskxval import load_case
    >>> R, T = hub_grid(load_case("paper"))
    >>> R.shape, float(R[0, 0]), bool(np.isclose(R[-1, 0], load_case("paper").disk.a))
    ((6, 181), 0.0, True)
    """
    return np.meshgrid(np.linspace(0.0, case.disk.a, nr), np.linspace(0.0, 2 * np.pi, nt), indexing="ij")


def animated_mode(modes, i: int, parts=None, reference: Optional[dict] = None) -> AnimatedMode:
    """The phasors of mode ``i`` of ``modes``, multiplied by the still image's real factor.

    Parameters
    ----------
    modes : diskxval.Modes
    i : int
        Mode index.
    parts : sequence of str, optional
        Parts drawn (default: the model's own, :func:`workflows.image_fields.drawn_parts`).
    reference : dict, optional
        Real fields (frame 0 of the other model of a pair, :func:`frame0`): the phase then matches them.

    Returns
    -------
    AnimatedMode

    Example
    -------
    >>> left = animated_mode(red, 3)                                   # doctest: +SKIP
    >>> right = animated_mode(fe, 0, left.parts, frame0(left))         # doctest: +SKIP
    """
    if not 0 <= int(i) < len(modes):
        raise CaseError(f"mode {i}: expected a mode number 0..{len(modes) - 1} of the {modes.model} model")
    parts = drawn_parts(modes) if parts is None else tuple(parts)
    fields = mode_fields(modes, int(i), parts)
    c = real_factor(fields, reference)
    common = {k: np.asarray(v, complex) * c for k, v in fields.items()}
    drawn = dict(common)
    surface = None
    if "disk" in parts:
        R, T = hub_grid(modes.case)
        drawn["hub"] = modes.select([int(i)]).disk_w(R, T)[:, 0].reshape(R.shape) * c
    if "base" in parts and general_plate(modes.case):
        from .image_plate import plate_surface
        surface = plate_surface(modes)  # the FE on its own mesh, any other model on the drawing mesh
        if surface[2] and modes.has_part("base"):
            drawn["base"] = plate_surface_field(modes, int(i), surface) * c
    spindle = modes.spindle_q()[:, int(i)] * c
    return AnimatedMode(modes, int(i), parts, common, drawn, np.asarray(spindle, complex), surface)


def frame0(mode: AnimatedMode) -> dict:
    """The real fields of frame 0 on the common grids (the reference a pair's right-hand model is turned onto).

    Example
    -------
    >>> frame0(left)["disk"].shape          # doctest: +SKIP
    (32, 181)
    """
    return {k: v.real for k, v in mode.common.items()}


def frame_phases(frames: int) -> np.ndarray:
    """``e^{i omega t_k}`` of the frames of one period, ``t_k = k T / frames``.

    Parameters
    ----------
    frames : int

    Returns
    -------
    ndarray of complex, shape (frames,)

    Example
    -------
    >>> np.round(np.angle(frame_phases(36)[:2], deg=True), 9).tolist()
    [0.0, 10.0]
    """
    return np.exp(2j * np.pi * np.arange(int(frames)) / int(frames))


def frame_times(frequency_hz: float, frames: int) -> np.ndarray:
    """Times ``t_k = k / (frames f)`` [s] of the frames of one period.

    Example
    -------
    >>> frame_times(500.0, 4).tolist()
    [0.0, 0.0005, 0.001, 0.0015]
    """
    return np.arange(int(frames)) / (int(frames) * float(frequency_hz))


def frame_stack(phasor: np.ndarray, frames: int) -> np.ndarray:
    """Every frame of one phasor field: ``Re(P e^{2 pi i k / frames})``, shape ``(frames, *P.shape)``.

    Example
    -------
    >>> (frame_stack(np.array([1j]), 4)[:, 0].round(12) + 0.0).tolist()
    [0.0, -1.0, 0.0, 1.0]
    """
    p = np.asarray(phasor, complex)
    return (frame_phases(frames).reshape((-1,) + (1,) * p.ndim) * p[None]).real


def panel_peaks(mode: AnimatedMode, frames: int) -> dict:
    """Each drawn part's largest ``|w|`` over all frames [m]: the one scale of its panel for the animation.

    The disk's panel holds the annulus and the hub, so its peak covers both.

    Example
    -------
    >>> panel_peaks(left, 36)            # doctest: +SKIP
    {'disk': 1.9e-05, 'base': 2.1e-07}
    """
    out = {}
    for part in mode.parts:
        keys = ("disk", "hub") if part == "disk" else ("base",)
        vals = [np.max(np.abs(frame_stack(mode.drawn[k], frames))) for k in keys
                if k in mode.drawn and np.size(mode.drawn[k])]
        out[part] = float(max(vals)) if vals else 0.0
    return out


def relative_peaks(peaks: dict) -> dict:
    """Each panel's peak as a share of the mode's largest (the still images' "peak % of the mode's largest").

    Example
    -------
    >>> relative_peaks({"disk": 2.0, "base": 0.5})
    {'disk': 1.0, 'base': 0.25}
    """
    top = max(peaks.values()) if peaks else 0.0
    return {k: (p / top if top > 0 else 0.0) for k, p in peaks.items()}


def whirl_text(label) -> str:
    """What the whirl means in the space-fixed frame, for a panel's text.

    Example
    -------
    >>> from diskxval.modes import ModeLabel
    >>> whirl_text(ModeLabel(2, 0, "backward", "disk"))
    'backward: turns against the spin (-theta)'
    """
    w = label.whirl
    if w == "forward":
        return "forward: turns with the spin (+theta)"
    if w == "backward":
        return "backward: turns against the spin (-theta)"
    if label.reflected:
        return "backward, reflected: turns with the spin in space"
    return f"whirl {w}"
