"""Mode animations in the space-fixed frame: GIF and MP4 of ``w(r, theta, t) = Re(phi e^{i omega t})``.

A complex (gyroscopic) mode keeps its phase, so a forward wave travels with the spin (+theta), a backward one
against it; the hub and the spindle tilt with the disk and the baseplate moves with them.  Reduced and FE side by
side (paired by MAC, as ``diskxval shapes`` pairs them), one scale per panel for the whole animation.  The pieces:

* :mod:`workflows.animate_fields` -- phasors on the still images' grids, frames, the panels' peaks;
* :mod:`workflows.animate_render` -- the frames rendered off-screen (the still images' pipeline), GIF and MP4;
* :mod:`workflows.animate_checks` -- the frame check: how far and which way the pattern turns per period.

Public names of those modules are importable from here.

Example
-------
>>> from diskxval import load_case
>>> from diskxval.workflows.animate import animate_mode
>>> res = animate_mode(load_case("paper"), "full", 3, 5400.0, "out")    # doctest: +SKIP
>>> [p.name for p in res.paths]                                          # doctest: +SKIP
['animate_full_mode3_5400rpm.gif', 'animate_full_mode3_5400rpm.mp4']
"""
from __future__ import annotations

import dataclasses
import json
import time
from dataclasses import dataclass, field
from pathlib import Path

from diskxval.errors import CaseError
from diskxval.progress import SILENT

from .animate_checks import (PIXEL_TOL_DEG, TURN_TOL_DEG, expected_turn_deg, measure_fields, measure_images,
                             ring_of_fields, turn_per_period)
from .animate_fields import (DEFAULT_FPS, DEFAULT_FRAMES, MAX_FPS, MIN_FRAMES, AnimatedMode, animated_mode, frame0,
                             frame_stack, panel_peaks)
from .animate_render import render_frames, write_gif, write_mp4
from .png_writer import write_later

__all__ = ["DEFAULT_FPS", "DEFAULT_FRAMES", "DEFAULT_PERIODS", "FORMATS", "MAX_FPS", "MIN_FRAMES", "PIXEL_TOL_DEG",
           "TURN_TOL_DEG", "AnimatedMode", "Animation", "animate_columns", "animate_mode", "animated_mode",
           "animation_name", "check_options", "expected_turn_deg", "frame0", "frame_stack", "lowest_disk_pair",
           "measure_fields", "measure_images", "panel_peaks", "report_animations", "ring_of_fields", "solve_columns",
           "turn_per_period"]

DEFAULT_PERIODS = 3        #: periods in the MP4 (the GIF holds one and loops)
FORMATS = ("gif", "mp4")


@dataclass
class Animation:
    """What :func:`animate_mode` wrote and measured.

    Attributes
    ----------
    system : str
    speed_rpm : float
    mode : int
        The mode number asked for (the left model's).
    columns : list of dict
        Per model drawn: ``model``, ``number``, ``frequency_hz``, ``label``, ``whirl``, ``n``.
    mac : float or None
        The pair's MAC (``model="both"``).
    frames, fps, periods : int, float, int
    view : str
    paths : list of Path
        GIF, then MP4 (those asked for).
    checks : list of dict
        The frame check per model (:func:`workflows.animate_checks.judge`); for ``view="top"`` also from pixels.
    seconds : float
        Wall time of the rendering and writing (not in :meth:`to_dict`).
    """
    system: str
    speed_rpm: float
    mode: int
    columns: list
    mac: object
    frames: int
    fps: float
    periods: int
    view: str
    paths: list = field(default_factory=list)
    checks: list = field(default_factory=list)
    seconds: float = 0.0

    @property
    def ok(self) -> bool:
        """No judged check failed (a mode that should not turn, ``n = 0`` or standing, is not judged)."""
        return all(c["ok"] is not False for c in self.checks)

    def to_dict(self) -> dict:
        """JSON-able, no wall-clock times (identical inputs give identical output)."""
        d = {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name != "seconds"}
        d["paths"] = [str(p) for p in self.paths]
        d["ok"] = self.ok
        return d

    def to_json(self, timings: bool = False) -> str:
        """``animate --json``: :meth:`to_dict` as JSON text, final newline included (``timings``: accepted, none)."""
        return json.dumps(self.to_dict(), indent=2) + "\n"

    def summary(self) -> str:
        """Readable lines: the mode(s) and the measured turn per period against 360/n."""
        lines = [f"animation of mode {self.mode}, system {self.system}, {self.speed_rpm:g} rpm, space-fixed frame: "
                 f"{self.frames} frames per period at {self.fps:g} fps ({self.view} view)"]
        for c in self.columns:
            lines.append(f"  {c['model']} #{c['number']}: {c['frequency_hz']:.2f} Hz  {c['label']}")
        for c in self.checks:
            if c["expected_deg"] is None:
                lines.append(f"  {c['model']} ({c['source']}): n = {c['n']}, nothing turns (not checked)")
                continue
            lines.append(f"  {c['model']} ({c['source']}): pattern turns {c['turn_deg']:+.2f} deg per period, "
                         f"expected {c['expected_deg']:+.2f} (360/n, n = {c['n']}), tolerance {c['tolerance_deg']:g}: "
                         f"{'PASS' if c['ok'] else 'FAIL'}")
        return "\n".join(lines)


def check_options(frames: int, fps: float, periods: int = 1, formats=FORMATS, view: str = "iso") -> None:
    """Refuse bad animation options before any work (``CaseError``, one line naming the option and its range).

    Example
    -------
    >>> check_options(12, 20.0)
    Traceback (most recent call last):
    ...
    diskxval.errors.CaseError: --frames 12: expected an integer >= 24 (frames per period)
    """
    if isinstance(frames, bool) or int(frames) != frames or frames < MIN_FRAMES:
        raise CaseError(f"--frames {frames}: expected an integer >= {MIN_FRAMES} (frames per period)")
    if not 0 < float(fps) <= MAX_FPS:
        raise CaseError(f"--fps {fps}: expected a number > 0 and <= {MAX_FPS:g} (GIF players show at most 50)")
    if isinstance(periods, bool) or int(periods) != periods or periods < 1:
        raise CaseError(f"--periods {periods}: expected an integer >= 1")
    bad = [f for f in formats if f not in FORMATS]
    if bad or not formats:
        raise CaseError(f"formats {list(formats)}: expected one or more of {', '.join(FORMATS)}")
    if view not in ("iso", "top"):
        raise CaseError(f"--view {view!r}: expected iso or top")


def animation_name(system: str, mode: int, speed_rpm: float) -> str:
    """File stem ``animate_<system>_mode<k>_<rpm>rpm``.

    Example
    -------
    >>> animation_name("full", 3, 5400.0), animation_name("disk", 0, 2500.5)
    ('animate_full_mode3_5400rpm', 'animate_disk_mode0_2500.5rpm')
    """
    return f"animate_{system}_mode{int(mode)}_{float(speed_rpm):g}rpm"


def _mode_range(mode: int, modes, what: str) -> None:
    if not 0 <= int(mode) < len(modes):
        raise CaseError(f"--mode {mode}: expected a mode number 0..{len(modes) - 1} ({what}, system {modes.system} "
                        f"at {modes.speed_rpm:g} rpm; 'diskxval modes' lists them)")


def solve_columns(case, system: str, speed_rpm: float, mode: int, model: str = "both", progress=SILENT) -> tuple:
    """Solve the model(s) and return the animated columns: one model, or reduced (left) and FE (right) by MAC.

    Parameters
    ----------
    case : diskxval.Case
    system : str
    speed_rpm : float
    mode : int
        Mode number: of the reduced model for ``"both"`` (its MAC partner is the FE's), else of ``model``.
    model : str
        ``"reduced"``, ``"fem"`` or ``"both"``.
    progress : Progress

    Returns
    -------
    columns : list of AnimatedMode
    mac : float or None

    Raises
    ------
    CaseError
        An unknown system or model, a mode number out of range, a reduced mode without an FE partner.
    """
    from diskxval.compare.models import build_model, compare_both, shared_models
    case.check_system(system)
    if model not in ("reduced", "fem", "both"):
        raise CaseError(f"--model {model!r}: expected reduced, fem or both")
    if model != "both":
        modes = build_model(case, system, model, progress, [speed_rpm]).solve(speed_rpm)
        _mode_range(mode, modes, f"the {model} model")
        return [animated_mode(modes, int(mode))], None
    # the reduced model's modes are cheap: a mode number out of their range is refused before the FE is solved;
    # in one shared_models block the comparison's reduced solve is that one, not a second build and solve
    with shared_models(case):
        _mode_range(mode, build_model(case, system, "reduced", progress, [speed_rpm]).solve(speed_rpm),
                    "the reduced model, paired by MAC with the FE")
        cmp, _ = compare_both(case, system, speed_rpm, progress)
    pair = next((p for p in cmp.pairs if p.a_index == int(mode)), None)
    if pair is None:
        raise CaseError(f"--mode {mode}: reduced mode {mode} has no FE partner by MAC (paired: "
                        f"{', '.join(str(p.a_index) for p in cmp.pairs[:12])}...); use --model reduced")
    left = animated_mode(cmp.modes_a, int(mode))
    right = animated_mode(cmp.aligned_b(pair), 0, left.parts, frame0(left))
    return [left, right], float(pair.mac)


def _head(columns, mac, system: str, speed_rpm: float) -> str:
    a = columns[0]
    where = f"system {system} at {speed_rpm:g} rpm, space-fixed frame"
    if len(columns) == 1:
        return f"{a.label.text}: {a.frequency_hz:.2f} Hz\n{where}"
    fb = columns[1].frequency_hz
    diff = f" ({100 * (fb - a.frequency_hz) / a.frequency_hz:+.2f}%)" if a.frequency_hz > 0 else ""
    return f"{a.label.text}: {a.frequency_hz:.2f} Hz vs {fb:.2f} Hz{diff}\nMAC {mac:.3f}; {where}"


def _column_info(m: AnimatedMode) -> dict:
    return {"model": m.modes.model, "number": m.number, "frequency_hz": m.frequency_hz, "label": m.label.text,
            "whirl": m.label.whirl, "n": int(m.label.n)}


def animate_columns(columns, stem, frames: int = DEFAULT_FRAMES, fps: float = DEFAULT_FPS,
                    periods: int = DEFAULT_PERIODS, view: str = "iso", formats=FORMATS, head: str = "",
                    progress=SILENT, scale: float = 1.0) -> tuple:
    """Render the columns' frames, write ``<stem>.gif`` / ``<stem>.mp4`` and check the frames.

    Parameters
    ----------
    columns : list of AnimatedMode
        One model, or a pair (left reduced, right FE).
    stem : str or Path
        Output path without suffix.
    frames, fps, periods, view, formats, head
        See :func:`animate_mode`; ``head`` is the top-left panel's first line.
    progress : Progress
    scale : float
        Window size relative to the still images' layout (a report's GIFs: smaller, faster).

    Returns
    -------
    paths : list of Path
    checks : list of dict
        The frame check of every column from its fields, and for ``view="top"`` also from the frames' pixels.
    images : list of ndarray
        The rendered frames.
    """
    check_options(frames, fps, periods, formats, view)
    stem = Path(stem)
    with progress.step(f"rendering {frames} frames ({view})"):
        images = render_frames(columns, frames, view=view, head=head, scale=scale)
    paths = []
    with progress.step("writing " + " and ".join(formats)):
        if "gif" in formats:
            # on the writer thread inside png_writer.background_writes (validate's animations), else now
            paths.append(write_later(stem.with_name(stem.name + ".gif"), write_gif, images, fps))
        if "mp4" in formats:
            paths.append(write_mp4(stem.with_name(stem.name + ".mp4"), images, fps, periods))
    checks = []
    for col, m in enumerate(columns):
        if "disk" not in m.parts:  # a baseplate alone: no wave turns round an axis
            continue
        checks.append(dict(measure_fields(m, frames), model=m.modes.model))
        if view == "top":
            radius = ring_of_fields(m, frames)[2]
            checks.append(dict(measure_images(images, m, radius, pair=len(columns) == 2, column=col),
                               model=m.modes.model))
    return paths, checks, images


def animate_mode(case, system: str, mode: int, speed_rpm: float, out, model: str = "both",
                 frames: int = DEFAULT_FRAMES, fps: float = DEFAULT_FPS, periods: int = DEFAULT_PERIODS,
                 view: str = "iso", formats=FORMATS, progress=SILENT) -> Animation:
    """Animate mode ``mode`` of ``system`` at ``speed_rpm``: ``<out>/animate_<system>_mode<k>_<rpm>rpm.gif|.mp4``.

    Parameters
    ----------
    case : diskxval.Case
    system : str
        ``disk``, ``base``, ``rotor`` or ``full``.
    mode : int
        Mode number (0-based, frequency order as ``diskxval modes`` lists them; of the reduced model for ``both``).
    speed_rpm : float
    out : str or Path
        Output folder (created when the files are written).
    model : str
        ``"both"`` (reduced left, FE right, paired by MAC), ``"reduced"`` or ``"fem"``.
    frames : int
        Frames per period, >= :data:`MIN_FRAMES`.
    fps : float
        Frames per second, ``0 < fps <= 50``.
    periods : int
        Periods in the MP4.
    view : str
        ``"iso"`` (default) or ``"top"`` (unlit plan view; its frames are also checked from their pixels).
    formats : sequence of str
        ``"gif"`` and/or ``"mp4"``.
    progress : Progress

    Returns
    -------
    Animation

    Raises
    ------
    CaseError
        Bad options (checked before any work), an unknown system, a mode number out of range: nothing written.

    Example
    -------
    >>> res = animate_mode(case, "full", 3, 5400.0, "out", frames=24)    # doctest: +SKIP
    >>> res.checks[0]["turn_deg"], res.checks[0]["expected_deg"]          # doctest: +SKIP
    (360.0..., 360.0)
    """
    check_options(frames, fps, periods, formats, view)
    columns, mac = solve_columns(case, system, speed_rpm, mode, model, progress)
    t0 = time.perf_counter()
    stem = Path(out) / animation_name(system, mode, speed_rpm)
    paths, checks, _ = animate_columns(columns, stem, frames, fps, periods, view, formats,
                                       _head(columns, mac, system, speed_rpm), progress)
    return Animation(system, float(speed_rpm), int(mode), [_column_info(c) for c in columns], mac, int(frames),
                     float(fps), int(periods), view, paths, checks, time.perf_counter() - t0)


def lowest_disk_pair(modes) -> tuple:
    """The lowest forward and backward disk waves with the same ``(s, n)``, ``n >= 1``: ``(forward, backward)``.

    Disk waves are modes labelled ``disk`` (their largest kinetic-energy share in the disk's elastic motion); a
    backward wave past its critical speed (``backward (reflected)``) counts as backward.  None if there is none.

    Example
    -------
    >>> lowest_disk_pair(red)        # doctest: +SKIP
    (3, 0)
    """
    labs = modes.labels
    for i in range(len(modes)):
        a = labs[i]
        if a.part != "disk" or a.n < 1 or a.whirl not in ("forward", "backward") and not a.reflected:
            continue
        for j in range(len(modes)):
            b = labs[j]
            if j != i and b.part == "disk" and (b.s, b.n) == (a.s, a.n) and (b.whirl == "forward") != (
                    a.whirl == "forward") and (b.whirl in ("forward", "backward") or b.reflected):
                return (i, j) if a.whirl == "forward" else (j, i)
    return None


def _pair_of(cmp, i: int):
    return next((p for p in cmp.pairs if p.a_index == int(i)), None)


def _report_checks(measured: list, freqs: dict) -> list:
    """The report's check lines (fields of :class:`workflows.report.Check`) from the measurements."""
    judged = [m for m in measured if m["ok"] is not None]
    wrong = sum(not m["direction_ok"] for m in judged)
    out = [{"name": "animations turn the right way",
            "description": f"count: {wrong} of {len(judged)} measured turns (both models, both whirls"
                           f"{', fields and pixels' if any(m['source'] == 'pixels' for m in judged) else ''}) "
                           "against the sense of the label's whirl (forward = with the spin, +theta), required 0",
            "value": float(wrong), "tolerance": 0.0, "unit": ""}]
    for source, tol in (("fields", TURN_TOL_DEG), ("pixels", PIXEL_TOL_DEG)):
        errs = [abs(m["error_deg"]) for m in judged if m["source"] == source and m["amount_from"] == "fit"]
        if errs:
            out.append({"name": f"animations turn 360/n per period ({source})",
                        "description": f"largest |measured - expected| turn per period over {len(errs)} measurements "
                                       f"from the {'fields of the frames' if source == 'fields' else 'decoded top-view frames'}"
                                       f", required <= {tol:g} deg",
                        "value": float(max(errs)), "tolerance": float(tol), "unit": "deg"})
    bad = sum(f["forward_hz"] <= f["backward_hz"] for f in freqs.values())
    out.append({"name": "forward wave above backward at speed",
                "description": f"count: {bad} of {len(freqs)} models whose forward wave (measured turning with the "
                               "spin) is not above its backward partner, required 0",
                "value": float(bad), "tolerance": 0.0, "unit": ""})
    return out


def report_animations(case, folder, speed_rpm: float, progress=SILENT, system: str = "full",
                      frames: int = DEFAULT_FRAMES, fps: float = DEFAULT_FPS, subfolder: str = "animations",
                      readback: bool = True, comparison=None, scale: float = 1.0) -> dict:
    """The validate report's travelling waves: GIFs of the lowest forward/backward disk pair (n >= 1), both models.

    Parameters
    ----------
    case : diskxval.Case
    folder : str or Path
        The report's folder; the GIFs go to ``<folder>/<subfolder>/animate_<system>_mode<k>_<rpm>rpm.gif``.
    speed_rpm : float
        > 0: at rest a forward and a backward wave are one repeated pair.
    progress : Progress
    system : str
    frames, fps : int, float
    subfolder : str
    readback : bool
        Also render the disks' top view (in memory, not published) and measure the turn from decoded pixels.
    comparison : compare.run.Comparison, optional
        Reduced vs FE of ``system`` at ``speed_rpm`` if already solved (else solved here).
    scale : float
        The GIFs' window size relative to the still images' (:func:`animate_columns`).

    Returns
    -------
    dict
        ``figures`` (``(path relative to folder, caption)``, as :class:`workflows.report.Section` takes them),
        ``paths``, ``captions``, ``measurements`` (every :func:`workflows.animate_checks.judge` result, with
        ``model``, ``whirl``, ``mode``), ``checks`` (name, description, value, tolerance, unit: the fields of
        :class:`workflows.report.Check`), ``modes`` (the pair's mode numbers), ``note`` (why nothing was drawn).

    Example
    -------
    >>> rep = report_animations(case, "reports/paper/validate", 5400.0)    # doctest: +SKIP
    >>> [c["value"] for c in rep["checks"]]                                # doctest: +SKIP
    [0.0, 0.05, 0.8, 0.0]
    """
    from diskxval.compare.models import compare_both
    check_options(frames, fps)
    folder = Path(folder)
    if comparison is None:
        comparison, _ = compare_both(case, system, speed_rpm, progress)
    cmp = comparison
    found = lowest_disk_pair(cmp.modes_a)
    pairs = {w: _pair_of(cmp, k) for w, k in zip(("forward", "backward"), found or ())}
    out = {"figures": [], "paths": [], "captions": [], "measurements": [], "checks": [], "modes": {}, "note": ""}
    if float(speed_rpm) <= 0 or found is None or None in pairs.values():
        out["note"] = ("at rest a forward and a backward wave are one repeated pair" if float(speed_rpm) <= 0 else
                       f"no forward/backward disk pair with n >= 1 paired by MAC in system {system}")
        return out
    freqs = {}
    for whirl, k in zip(("forward", "backward"), found):
        p = pairs[whirl]
        left = animated_mode(cmp.modes_a, k)
        right = animated_mode(cmp.aligned_b(p), 0, left.parts, frame0(left))
        name = f"{subfolder}/{animation_name(system, k, speed_rpm)}"
        with progress.step(f"animation: {left.label.text}"):
            paths, checks, _ = animate_columns([left, right], folder / name, frames, fps, 1, "iso", ("gif",),
                                               _head([left, right], p.mac, system, speed_rpm), scale=scale)
            if readback:  # the disks' plan view, unlit: its colours read back to w, like the still images' check
                disks = [dataclasses.replace(m, parts=("disk",)) for m in (left, right)]
                top = render_frames(disks, frames, view="top")
                checks += [dict(measure_images(top, m, ring_of_fields(m, frames)[2], pair=True, column=c),
                                model=m.modes.model) for c, m in enumerate(disks)]
        for c in checks:
            out["measurements"].append(dict(c, whirl=whirl, mode=k))
            if c["source"] == "fields":
                freqs.setdefault(c["model"], {})[f"{whirl}_hz"] = (left if c["model"] == left.modes.model
                                                                   else right).frequency_hz
        turn = {c["model"]: c["turn_deg"] for c in checks if c["source"] == "fields"}
        cap = (f"{system} at {speed_rpm:g} rpm, space-fixed frame: {left.label.text}, reduced {left.frequency_hz:.1f} Hz"
               f", FE {right.frequency_hz:.1f} Hz, MAC {p.mac:.3f}; one period in {frames} frames. The pattern turns "
               + ", ".join(f"{v:+.1f} deg ({m})" for m, v in turn.items())
               + f" per period (expected {expected_turn_deg(left.label):+.1f} = {'+' if whirl == 'forward' else '-'}"
               f"360/{left.label.n}: {'with' if whirl == 'forward' else 'against'} the spin)")
        out["figures"].append((f"{name}.gif", cap))
        out["paths"] += paths
        out["captions"].append(cap)
        out["modes"][whirl] = {"reduced": k, "fem": p.b_index}
    out["checks"] = _report_checks(out["measurements"], freqs)
    return out
