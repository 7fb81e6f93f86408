"""The frame check of a mode animation: how far, and which way, the wave pattern turns per period.

A disk mode with ``n`` nodal diameters, ``phi ~ e^{-i n theta}`` (forward) or ``e^{+i n theta}`` (backward), moves as
``cos(omega t -+ n theta)`` in the space-fixed frame: its crests turn by ``360 / n`` degrees per period of its own
frequency, with the spin (``+theta``, counter-clockwise seen from +z, docs/physics.md) for a forward wave and against
it for a backward one.  The check measures it on the frames, without the label's help:

1. the disk's values on a ring, per frame -- from the fields that produced the frames (:func:`ring_of_fields`), or
   decoded from the colours of rendered top-view frames (:func:`ring_of_image`, the still images' colour read-back);
2. the phase ``psi_k`` of the ring's ``n``-th angular harmonic ``sum v e^{-i n theta}``; the pattern's angle is
   ``-psi_k / n`` (a crest at ``theta_0`` gives ``psi = -n theta_0``);
3. ``psi`` unwrapped over the frames (a frame advances it by ``360 / frames <= 15`` degrees, far below the
   ambiguity of 180) and fitted by a line: the slope times the frames of a period is the measured turn
   ``turn_deg``; the sum of the wrapped steps round the closed loop of frames is the ``winding`` number;
4. compared with the expectation of the label's whirl (:func:`expected_turn_deg`).

Example
-------
>>> th = 2 * np.pi * np.arange(90) / 90
>>> v = np.array([np.cos(2 * th - 2 * np.pi * k / 24) for k in range(24)])   # n = 2, forward
>>> round(turn_per_period(v, th, 2)["turn_deg"], 6)
180.0
"""
from __future__ import annotations

from typing import Optional

import numpy as np

from .image_pixels import panel_geometry, sample_pixels

#: measured turn vs 360/n from the fields [degrees].  A pure travelling wave measures it to rounding (1e-9); the
#: paper's (0,1) disk waves on the rectangular plate, slightly elliptical (they swing by 0.5-0.7 degrees about their
#: mean rate), measure within 0.0022 after the fit's twice-per-period term; 0.1 leaves a factor 45
TURN_TOL_DEG = 0.1
#: from decoded pixels [degrees]: the colour map's step (2/256 of the peak), nearest-pixel sampling on the ring and
#: the samples lost under nodal lines; see docs/images.md "Animations" for the measured errors
PIXEL_TOL_DEG = 0.25
#: largest swing [degrees] of the pattern's angle about the fitted line for which the amount is judged on the fit;
#: beyond it (a strongly elliptical whirl) the amount is the winding number's (:func:`judge`)
EVEN_DEG = 10.0
RING_SAMPLES = 720   #: decoded samples on the ring of a rendered frame
RING_MAX = 0.9       #: the checked ring lies within this fraction of b (the rim's pixels are anti-aliased edge)


def harmonic_phase(values: np.ndarray, theta: np.ndarray, n: int) -> np.ndarray:
    """Phase [rad] of the ``n``-th angular harmonic of each row of ``values`` (``nan`` samples ignored).

    Parameters
    ----------
    values : ndarray, shape (frames, samples)
        Ring values per frame.
    theta : ndarray, shape (samples,)
        Their angles [rad], evenly spread over the circle.
    n : int
        Harmonic (nodal diameters), >= 1.

    Returns
    -------
    ndarray, shape (frames,)

    Example
    -------
    >>> th = np.linspace(0, 2 * np.pi, 8, endpoint=False)
    >>> round(float(harmonic_phase(np.cos(th - 0.5)[None], th, 1)[0]), 12)
    -0.5
    """
    v = np.atleast_2d(np.asarray(values, float))
    e = np.exp(-1j * int(n) * np.asarray(theta, float))
    ok = np.isfinite(v)
    return np.angle(np.sum(np.where(ok, v, 0.0) * e[None, :], axis=1))


def turn_per_period(values: np.ndarray, theta: np.ndarray, n: int) -> dict:
    """How far the ring's ``n``-diameter pattern turns over the frames of one period.

    Parameters
    ----------
    values : ndarray, shape (frames, samples)
        Ring values of the frames ``t_k = k T / frames`` of one period.
    theta : ndarray
        Sample angles [rad].
    n : int

    Returns
    -------
    dict
        ``turn_deg`` (line fitted to the unwrapped pattern angle, times ``frames``: + = counter-clockwise, with the
        spin), ``winding`` (whole turns of the harmonic's phase round the closed loop of frames; ``-1`` for a
        forward wave, ``+1`` backward, ``0`` standing), ``unevenness_deg`` (largest departure of the pattern's angle
        from the fitted line) and ``frames``.

    Example
    -------
    >>> th = 2 * np.pi * np.arange(60) / 60
    >>> v = np.array([np.cos(th + 2 * np.pi * k / 30) for k in range(30)])      # n = 1, backward
    >>> r = turn_per_period(v, th, 1)
    >>> round(r["turn_deg"], 6), r["winding"]
    (-360.0, 1)
    """
    psi = harmonic_phase(values, theta, n)
    frames = len(psi)
    steps = np.angle(np.exp(1j * np.diff(np.r_[psi, psi[0]])))  # wrapped steps, the last one closing the loop
    winding = int(round(float(np.sum(steps)) / (2 * np.pi)))
    angle = -np.unwrap(psi) / int(n)  # the pattern's angle [rad]
    k = np.arange(frames)
    # a line plus a twice-per-period term: an elliptical whirl (forward and some backward content) turns unevenly,
    # its angle swinging about the mean rate twice a period; a line alone would lean with that swing
    two = 4 * np.pi * k / frames
    A = np.column_stack([np.ones(frames), k, np.cos(two), np.sin(two)])
    coef = np.linalg.lstsq(A, angle, rcond=None)[0]
    line = coef[0] + coef[1] * k
    return {"turn_deg": float(np.degrees(coef[1] * frames)), "winding": winding,
            "unevenness_deg": float(np.degrees(np.max(np.abs(angle - line)))), "frames": frames}


def expected_turn_deg(label) -> Optional[float]:
    """The turn per period a mode's label expects [degrees]: ``+360/n`` forward, ``-360/n`` backward.

    A backward wave past its critical speed (whirl ``backward (reflected)``) is reported at
    ``|f| = n Omega / 2 pi - f_rot`` and turns *with* the spin in space: ``+360/n``.  None for ``n = 0`` and
    standing modes (nothing turns).

    Example
    -------
    >>> from diskxval.modes import ModeLabel
    >>> expected_turn_deg(ModeLabel(2, 0, "forward", "disk")), expected_turn_deg(ModeLabel(3, 0, "backward", "disk"))
    (180.0, -120.0)
    """
    if label.n < 1:
        return None
    if label.whirl == "forward" or label.reflected:
        return 360.0 / label.n
    if label.whirl == "backward":
        return -360.0 / label.n
    return None


def ring_of_fields(mode, frames: int) -> tuple:
    """The disk's frames on one ring of the drawing grid: of the rings within ``RING_MAX b``, the largest RMS one.

    Parameters
    ----------
    mode : AnimatedMode
    frames : int

    Returns
    -------
    theta : ndarray, shape (DISK_NT - 1,)
        Angles [rad] (the grid's repeated seam dropped).
    values : ndarray, shape (frames, DISK_NT - 1)
        ``Re(phi e^{2 pi i k / frames})`` on the ring [m].
    radius : float
        The ring's radius [m].
    """
    from .animate_fields import frame_stack
    from .image_fields import disk_grid
    P = mode.drawn["disk"][:, :-1]
    R, T = disk_grid(mode.modes.case)
    # away from a nodal circle, where the ring reads nothing, and inside the rim, whose pixels are the edge's
    rms = np.where(R[:, 0] <= RING_MAX * mode.modes.case.disk.b, np.mean(np.abs(P) ** 2, axis=1), -1.0)
    row = int(np.argmax(rms))
    return T[row, :-1], frame_stack(P[row], frames), float(R[row, 0])


def ring_of_image(img: np.ndarray, case, radius: float, parts=("disk",), pair: bool = False, column: int = 0,
                  nsamples: int = RING_SAMPLES) -> tuple:
    """Colour-decoded ``w / peak`` on a ring of the disk panel of one rendered top-view frame.

    The frame's pixels, as :func:`workflows.image_checks.disk_circle_values` reads a PNG (same panel geometry,
    same colour map read-back), from the array the renderer returned.

    Parameters
    ----------
    img : ndarray, shape (height, width, 3)
        RGB, ``uint8`` or floats on ``0..1``.
    case : diskxval.Case
    radius : float
        Ring radius [m].
    parts, pair, column
        Where the panel lies (:func:`workflows.image_pixels.panel_geometry`).
    nsamples : int

    Returns
    -------
    theta : ndarray
        [rad], from +x counter-clockwise.
    values : ndarray
        ``nan`` where a pixel is not a colour-map colour (nodal lines, text).
    """
    img = np.asarray(img)
    img = img[..., :3] / 255.0 if img.dtype == np.uint8 else np.asarray(img, float)[..., :3]
    g = panel_geometry(img.shape, case, "disk", parts=tuple(parts), pair=pair, column=column)
    cy, cx = g["center"]
    rho = radius * g["px_per_m"]
    t = 2 * np.pi * np.arange(nsamples) / nsamples
    # the image's first row is the top: world +y is up
    return t, sample_pixels(img, cy - 0.5 - rho * np.sin(t), cx - 0.5 + rho * np.cos(t), 0.03)


def judge(measured: dict, expected: Optional[float], tol_deg: float) -> dict:
    """The check of one measurement: the direction and the amount against the label's expectation.

    The direction is right when the fitted turn and the winding number both have the expected sense.  The amount
    is judged on the fitted turn where the pattern turns evenly (``unevenness_deg <= EVEN_DEG``); a strongly
    elliptical whirl (a rocking mode on the rectangular plate swings by 40-60 degrees about its mean rate) turns
    360/n per period only on average, which its winding number states exactly, so there the amount is the
    winding's.

    Returns
    -------
    dict
        ``measured`` plus ``expected_deg``, ``error_deg``, ``tolerance_deg``, ``amount_from`` (``"fit"`` or
        ``"winding"``), ``direction_ok`` and ``ok`` (direction right and the amount within ``tol_deg``); a mode that
        should not turn is not judged (``ok`` None).

    Example
    -------
    >>> judge({"turn_deg": -179.6, "winding": 1, "unevenness_deg": 0.0}, 180.0, 1.0)["direction_ok"]
    False
    """
    out = dict(measured, expected_deg=expected, tolerance_deg=float(tol_deg))
    if expected is None:
        return dict(out, error_deg=None, amount_from=None, direction_ok=None, ok=None)
    sense = float(np.sign(expected))
    direction = bool(np.sign(measured["turn_deg"]) == sense and measured["winding"] == -sense)
    err = float(measured["turn_deg"] - expected)
    even = measured["unevenness_deg"] <= EVEN_DEG
    amount = abs(err) <= tol_deg if even else measured["winding"] == -sense
    return dict(out, error_deg=err, amount_from="fit" if even else "winding", direction_ok=direction,
                ok=bool(direction and amount))


def measure_fields(mode, frames: int) -> dict:
    """The frame check on the fields that produce the frames (:func:`ring_of_fields`), judged.

    Example
    -------
    >>> measure_fields(left, 36)["turn_deg"]          # doctest: +SKIP
    360.0000...
    """
    th, v, radius = ring_of_fields(mode, frames)
    n = max(int(mode.label.n), 1)
    res = dict(turn_per_period(v, th, n), n=int(mode.label.n), ring_radius_m=radius, source="fields")
    return judge(res, expected_turn_deg(mode.label), TURN_TOL_DEG)


def measure_images(images, mode, radius: float, pair: bool = False, column: int = 0) -> dict:
    """The frame check on rendered top-view frames (decoded colours on a ring of radius ``radius``), judged.

    Parameters
    ----------
    images : sequence of ndarray
        The frames of one period, ``view="top"`` (unlit: colours are exact colour-map entries).
    mode : AnimatedMode
        The model drawn in ``column``.
    radius : float
        [m]
    pair : bool
    column : int

    Returns
    -------
    dict
        As :func:`judge`, plus ``decoded`` (share of the ring samples that decoded to a value).
    """
    rings = [ring_of_image(img, mode.modes.case, radius, mode.parts, pair, column) for img in images]
    th = rings[0][0]
    v = np.array([r[1] for r in rings])
    n = max(int(mode.label.n), 1)
    res = dict(turn_per_period(v, th, n), n=int(mode.label.n), ring_radius_m=float(radius), source="pixels",
               decoded=float(np.isfinite(v).mean()))
    return judge(res, expected_turn_deg(mode.label), PIXEL_TOL_DEG)
