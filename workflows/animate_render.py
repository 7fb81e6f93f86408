"""Frames of a mode animation rendered off-screen with pyvista, and their GIF and MP4 files.

The still images' pipeline, in one plotter kept open for all frames: the layout and window of
:func:`workflows.image_fields.layout`, the off-screen (EGL) window of :func:`workflows.image_backend.offscreen_plotter`,
the colour map, warp sizes, nodal lines (:func:`workflows.images.nodal_lines`) and plate marks of
:mod:`workflows.images` / :mod:`workflows.image_plate`.  What differs from a still:

* each panel is divided by its peak over the *whole* animation (:func:`workflows.animate_fields.panel_peaks`), so
  colours and warp are comparable from frame to frame (a still is divided by its own peak);
* the camera is fitted once, to every frame's warped points, and stays fixed;
* the disk's panel also draws the rigid hub (``r < a``) and the spindle's axis, tilted by the mode's
  ``theta_x, theta_y`` with the warp's exaggeration, and a grey arrow showing the spin's sense (+theta);
* a frame only moves points and values of the meshes already in the scene (nodal lines and plate marks are
  redrawn), with rendering suppressed until the frame is complete: one render per frame.

Example
-------
>>> frames = render_frames([left, right], 36)          # doctest: +SKIP
>>> write_gif("out/anim.gif", frames, 20.0)            # doctest: +SKIP
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from diskxval.io import atomic_path

from .animate_fields import NOISE_FLOOR, frame_phases, panel_peaks, relative_peaks, whirl_text
from .image_fields import disk_grid, general_plate, layout, plate_grid, plate_size, view_center, view_scale
from .image_plate import general_plate_marks, rectangle_marks
from .images import (BACKGROUND, CMAP, ISO_AZIMUTH, ISO_ELEVATION, ISO_MARGIN, N_COLORS, PLATE_WARP_FRACTION,
                     WARP_FRACTION, nodal_lines, offscreen_plotter)

SPINDLE_BELOW, SPINDLE_ABOVE = 0.55, 0.30  #: drawn spindle axis: below / above the disk's mid-plane, fractions of b
SPIN_ARROW_RADIUS = 1.12                   #: the spin arrow's arc, fraction of b (outside the rim)


def _lift(part: str, case) -> float:
    # nodal lines a little above the surface so it never hides them (the stills' rule)
    return 0.004 * (case.disk.b if part == "disk" else plate_size(case))


def _warp_size(part: str, case) -> float:
    return WARP_FRACTION * case.disk.b if part == "disk" else PLATE_WARP_FRACTION * plate_size(case)


def _px(size: float, scale: float) -> int:
    """A font size or line width [px] made for the stills' window, in a window ``scale`` times its size: the
    frame then looks as the full-size one shown at that scale (texts do not overlap in a smaller window)."""
    return max(1, int(round(size * scale)))


def _empty_line():
    import pyvista as pv
    # one segment of zero length: a line mesh that shows nothing (pyvista refuses to add an empty mesh, and the
    # scene's line meshes are added once and then overwritten frame by frame)
    return pv.PolyData(np.zeros((2, 3)), lines=np.array([2, 0, 1]))


class _Panel:
    """One part of one model in its subplot: meshes built once, their points and values moved per frame."""

    def __init__(self, pl, rc, part: str, mode, frames: int, peak: float, view: str, aspect: float, text: str,
                 window_scale: float = 1.0):
        import pyvista as pv
        self.pl, self.rc, self.part, self.mode, self.view = pl, rc, part, mode, view
        self.case = mode.modes.case
        self.phases = frame_phases(frames)
        self.scale = 1.0 / peak if peak > 0 else 0.0       # w -> w / peak of the animation
        self.size = _warp_size(part, self.case)
        self.transient = []                                # actors redrawn every frame
        self.window_scale = window_scale                   # fonts and line widths follow the window's size
        pl.subplot(*rc)
        lit = view != "top"
        style = dict(scalars="w", cmap=CMAP, n_colors=N_COLORS, clim=(-1.0, 1.0), lighting=lit,
                     show_scalar_bar=False, smooth_shading=lit, interpolate_before_map=True, reset_camera=False)
        self.meshes = {}
        for key, (X, Y) in self._grids().items():
            if isinstance(X, tuple):  # a general plate's triangles
                xy, tri = X
                faces = np.hstack([np.full((len(tri), 1), 3), tri]).ravel()
                mesh = pv.PolyData(np.column_stack([xy, np.zeros(len(xy))]), faces)
            else:
                mesh = pv.StructuredGrid(X, Y, np.zeros_like(X))
            mesh.point_data["w"] = np.zeros(mesh.n_points)
            self.meshes[key] = mesh
        self.actor = pl.add_mesh(self.meshes["surface"], **style)
        if "hub" in self.meshes:
            pl.add_mesh(self.meshes["hub"], **style)
        self.spindle = None
        if part == "disk" and mode.modes.has_part("spindle"):
            self.spindle = pv.Line((0, 0, 0), (0, 0, 1))
            pl.add_mesh(self.spindle, color="dimgray", line_width=_px(6, window_scale), lighting=False, reset_camera=False)
        if part == "disk":
            self._spin_arrow()
        self.lines = {key: _empty_line() for key in self.meshes}
        for line in self.lines.values():
            pl.add_mesh(line, color="black", line_width=_px(3, window_scale), lighting=False, show_scalar_bar=False,
                        reset_camera=False)
        txt = pl.add_text(text, position=(0.012, 0.985), viewport=True, font_size=_px(10, window_scale), color="black")
        txt.prop.justification_vertical = "top"
        self.camera = self._fit_camera(frames, aspect)

    def _grids(self) -> dict:
        case = self.case
        if self.part == "disk":
            from .animate_fields import hub_grid
            (R, T), (Rh, Th) = disk_grid(case), hub_grid(case)
            return {"surface": (R * np.cos(T), R * np.sin(T)), "hub": (Rh * np.cos(Th), Rh * np.sin(Th))}
        if general_plate(case):
            xy, tri, _ = self.mode.surface
            return {"surface": ((xy, tri), None)}
        return {"surface": plate_grid(case)}

    def _fields(self, k: int) -> dict:
        """Frame ``k``'s ``w / peak`` of each mesh, in the mesh's point order."""
        keys = {"surface": self.part, "hub": "hub"}
        out = {}
        for key in self.meshes:
            P = np.asarray(self.mode.drawn.get(keys[key], 0.0), complex)
            w = (P * self.phases[k]).real * self.scale
            out[key] = (w.ravel(order="F") if w.ndim == 2 else np.broadcast_to(w, (self.meshes[key].n_points,)))
        return out

    def _spindle_points(self, k: int) -> np.ndarray:
        """The axis from below to above the mid-plane: through the hub's drawn heave, normal to its drawn tilt."""
        q = (self.mode.spindle * self.phases[k]).real
        gain = self.size * self.scale  # the warp's exaggeration (drawn z per metre of w)
        # a disk point rises by y theta_x - x theta_y, drawn times gain: the drawn hub plane's normal is
        # (gain theta_y, -gain theta_x, 1), and the shaft stays normal to its hub
        axis = np.array([gain * q[4], -gain * q[3], 1.0])
        axis /= np.linalg.norm(axis)
        centre = np.array([0.0, 0.0, gain * q[0]])
        b = self.case.disk.b
        return np.array([centre - SPINDLE_BELOW * b * axis, centre + SPINDLE_ABOVE * b * axis])

    def _spin_arrow(self) -> None:
        import pyvista as pv
        b = self.case.disk.b
        t = np.radians(np.linspace(-60.0, -20.0, 30))  # in front of the iso camera (azimuth -65 degrees)
        r = SPIN_ARROW_RADIUS * b
        pts = np.c_[r * np.cos(t), r * np.sin(t), np.zeros_like(t)]
        self.pl.add_mesh(pv.lines_from_points(pts), color="gray", line_width=_px(3, self.window_scale), lighting=False,
                         reset_camera=False)
        tip = np.array([-math.sin(t[-1]), math.cos(t[-1]), 0.0])  # +theta direction at the arc's end
        cone = pv.Cone(center=pts[-1] + 0.04 * b * tip, direction=tip, height=0.08 * b, radius=0.03 * b,
                       resolution=12)
        self.pl.add_mesh(cone, color="gray", lighting=False, reset_camera=False)

    def _fit_camera(self, frames: int, aspect: float) -> dict:
        """Fixed camera: the top view from the geometry alone (as the stills), the iso view fitted to all frames."""
        cx, cy = view_center(self.part, self.case)
        focal = np.array([cx, cy, 0.0])
        if self.view == "top":
            return dict(focal=focal, direction=np.array([0.0, 0.0, 1.0]), up=(0.0, 1.0, 0.0),
                        scale=view_scale(self.part, self.case, aspect))
        el, az = math.radians(ISO_ELEVATION), math.radians(ISO_AZIMUTH)
        direction = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
        right = np.cross(-direction, (0.0, 0.0, 1.0))
        right /= np.linalg.norm(right)
        upv = np.cross(right, -direction)
        pts = [np.asarray(self.meshes["surface"].points)[:, :2]]
        env = np.max(np.abs(np.array([self._fields(k)["surface"] for k in range(frames)])), axis=0)
        rel = np.vstack([np.c_[p - focal[:2], s * self.size * env] for p in pts for s in (-1.0, 1.0)])
        if self.spindle is not None:
            rel = np.vstack([rel] + [self._spindle_points(k) - focal for k in range(frames)])
        ps = ISO_MARGIN * max(np.max(np.abs(rel @ upv)), np.max(np.abs(rel @ right)) / aspect)
        return dict(focal=focal, direction=direction, up=(0.0, 0.0, 1.0), scale=float(ps))

    def _apply_camera(self) -> None:
        c = self.camera
        cam = self.pl.camera  # the active subplot's (update selects it)
        d = 10 * c["scale"]
        # VTK's own setters: pyvista's position setter also resets the clipping range from every actor's bounds
        # (a third of a frame's update here), which the explicit range below replaces anyway
        cam.SetParallelProjection(True)
        cam.SetFocalPoint(*c["focal"])
        cam.SetPosition(*(c["focal"] + d * c["direction"]))
        cam.SetViewUp(*c["up"])
        cam.SetParallelScale(c["scale"])
        cam.SetClippingRange(d - 3 * c["scale"], d + 3 * c["scale"])

    def update(self, k: int) -> None:
        """Move the meshes to frame ``k`` and redraw its nodal lines and marks (rendering is suppressed)."""
        import pyvista as pv
        pl = self.pl
        pl.subplot(*self.rc)
        for actor in self.transient:
            pl.remove_actor(actor, render=False)
        self.transient = []
        for key, w in self._fields(k).items():
            mesh = self.meshes[key]
            mesh.points[:, 2] = self.size * w
            mesh.point_data["w"][:] = w
        if self.spindle is not None:
            self.spindle.points[:] = self._spindle_points(k)
        before = set(pl.renderer.actors)
        surf = self.meshes["surface"]
        # nodal lines of the annulus and of the hub (rigid: its tilt's zero line continues the disk's), not of a
        # hub that does not move (its FE values are rounding noise, whose zero line is a scribble); copied into
        # line meshes of the scene, not added as new actors (pyvista's add_mesh costs as much as a render here)
        hub = self.part == "disk" and np.max(np.abs(self.mode.drawn["hub"])) * self.scale > NOISE_FLOOR
        for key, target in self.lines.items():
            lines = nodal_lines(self.meshes[key], self.part, self.case) if self.scale > 0 and (
                key == "surface" or hub) else None
            if lines is None or lines.n_points == 0:
                target.copy_from(_empty_line())
                continue
            # the contour's line cells (an UnstructuredGrid) as the scene's PolyData, lifted
            pts = np.asarray(lines.points) + np.array([0.0, 0.0, _lift(self.part, self.case)])
            target.copy_from(pv.PolyData(pts, lines=np.asarray(lines.cells)))
        if self.part == "base" and general_plate(self.case):
            general_plate_marks(pl, self.case, surf, self.mode.surface, _lift("base", self.case))
        elif self.part == "base":
            rectangle_marks(pl, self.case, surf, _lift("base", self.case))
        self.transient = [pl.renderer.actors[name] for name in set(pl.renderer.actors) - before]
        self._apply_camera()


def panel_text(mode, part: str, rel: float, extra: str = "") -> str:
    """A panel's text: model, mode number, frequency, label; the part and its peak; the whirl's meaning.

    Example
    -------
    >>> panel_text(left, "disk", 1.0)          # doctest: +SKIP
    'reduced #3: 501.99 Hz   (0,1) disk forward\\ndisk, peak 100% of the mode's largest ...'
    """
    name = "disk" if part == "disk" else "baseplate"
    whirl = f"\n{whirl_text(mode.label)}" if part == "disk" and mode.label.n >= 1 else ""
    return (f"{mode.modes.model} #{mode.number}: {mode.frequency_hz:.2f} Hz{extra}   {mode.label.text}\n"
            f"{name}, peak {100 * rel:.0f}% of the mode's largest{whirl}")


def render_frames(columns, frames: int, view: str = "iso", head: str = "", progress=None, scale: float = 1.0) -> list:
    """Render the frames of one period of one mode: one model, or a pair side by side.

    Parameters
    ----------
    columns : sequence of AnimatedMode
        One (a single model) or two (left: reduced, right: FE); every column has the same ``parts``.
    frames : int
        Frames per period (``t_k = k T / frames``).
    view : str
        ``"iso"`` (lit, for people) or ``"top"`` (plan view, unlit: colours read back exactly).
    head : str
        First line of the top-left panel (the pair's label, frequencies and MAC).
    progress : diskxval.progress.Progress, optional
    scale : float
        The window relative to :func:`workflows.image_fields.layout`'s (even sides, for ffmpeg); the fonts and
        line widths follow, so a smaller window gives the same picture at a lower resolution.

    Returns
    -------
    list of ndarray
        ``(height, width, 3)`` ``uint8`` frames, window size of :func:`workflows.image_fields.layout` times ``scale``.

    Example
    -------
    >>> frames = render_frames([left, right], 36)        # doctest: +SKIP
    >>> len(frames), frames[0].shape                     # doctest: +SKIP
    (36, (1000, 1200, 3))
    """
    if view not in ("iso", "top"):
        raise ValueError(f"view = {view!r}: expected 'iso' or 'top'")
    parts = columns[0].parts
    pair = len(columns) == 2
    shape, window, where = layout(parts, pair=pair)
    # a smaller window for a report (software GL renders in time ~ pixels); even sides for ffmpeg's blocks
    window = tuple(max(2, 2 * int(round(v * scale / 2))) for v in window)
    aspect = (window[0] / shape[1]) / (window[1] / shape[0])
    pl = offscreen_plotter(shape=shape, window_size=list(window), border=False, lighting="light kit")
    try:
        # no multisampling: a third of the frames' time in software GL (24 paper frames: 4.3 -> 2.8 s), and a GIF's
        # palette (256 colours per frame) blurs the edges it would smooth; the stills keep it
        pl.disable_anti_aliasing(all_renderers=True)
        pl.set_background(BACKGROUND, all_renderers=True)
        panels = []
        for col, mode in enumerate(columns):
            peaks = panel_peaks(mode, frames)
            rel = relative_peaks(peaks)
            for part in parts:
                if rel[part] < NOISE_FLOOR:  # a part that does not move: flat grey, not its rounding noise scaled up
                    peaks[part] = 0.0
                extra = ""
                if col == 1 and columns[0].frequency_hz > 0:
                    extra = f" ({100 * (mode.frequency_hz - columns[0].frequency_hz) / columns[0].frequency_hz:+.2f}%)"
                text = panel_text(mode, part, rel[part], extra)
                if col == 0 and part == parts[0] and head:
                    text = head + "\n" + text
                panels.append(_Panel(pl, where[(part, col)], part, mode, frames, peaks[part], view, aspect, text,
                                     scale))
        bar = next(p for p in panels if p.rc == (0, shape[1] - 1))
        pl.subplot(0, shape[1] - 1)
        pl.add_scalar_bar(title="w / peak", n_labels=3, fmt="%.0f", vertical=True, position_x=0.93, position_y=0.3,
                          width=0.03, height=0.4, color="black", title_font_size=_px(11, scale),
                          label_font_size=_px(11, scale),
                          mapper=bar.actor.mapper)
        pl.subplot(*where[(parts[-1], 0)])  # bottom left: the clock
        clock = pl.add_text("", position=(0.012, 0.015), viewport=True, font_size=_px(10, scale), color="black")
        pl.screenshot(return_img=True)  # the window's first render (pyvista fits cameras there); ours follow
        out = []
        for k in range(frames):
            pl.suppress_rendering = True  # one render per frame, not one per added line
            for p in panels:
                p.update(k)
            clock.input = f"t = {k}/{frames} T   (spin: grey arrow, +theta)"
            pl.suppress_rendering = False
            pl.render()
            out.append(np.asarray(pl.screenshot(return_img=True, transparent_background=False))[..., :3].copy())
        return out
    finally:
        pl.close()


def write_gif(path, frames, fps: float) -> Path:
    """One period as a looping GIF (pillow through imageio), written atomically.

    Frame times are stored in 10 ms steps (the GIF format): ``1000 / fps`` ms, rounded by pillow.

    Parameters
    ----------
    path : str or Path
    frames : sequence of ndarray
        ``uint8`` RGB frames of one size.
    fps : float

    Returns
    -------
    Path

    Example
    -------
    >>> import tempfile, imageio.v3 as iio
    >>> f = [np.full((8, 8, 3), v, np.uint8) for v in (0, 255)]
    >>> iio.imread(write_gif(Path(tempfile.mkdtemp()) / "a.gif", f, 20.0)).shape[0]
    2
    """
    from PIL import Image
    path = Path(path)
    # each frame's own 256 colours by pillow's fast octree (no dithering: the same frames give the same bytes):
    # 1.4 levels of 255 from the rendered frame on the lit iso view, where pillow's default median cut per frame
    # is 0.3 but costs 8x the time and gives a 2x larger file (one paper pair, 24 frames)
    images = [Image.fromarray(np.asarray(f, np.uint8)).quantize(256, method=Image.Quantize.FASTOCTREE,
                                                                 dither=Image.Dither.NONE) for f in frames]
    with atomic_path(path) as tmp:
        images[0].save(tmp, format="GIF", save_all=True, append_images=images[1:], duration=1000.0 / float(fps),
                       loop=0)
    return path


def write_mp4(path, frames, fps: float, periods: int = 1) -> Path:
    """``periods`` periods as an H.264 MP4 (imageio-ffmpeg, yuv420p), written atomically.

    ``macro_block_size=2``: every layout's window has even sides, so ffmpeg keeps the frames' size
    (the default 16 would rescale 1000 px).  x264 is deterministic: the same frames give the same bytes.

    Parameters
    ----------
    path : str or Path
    frames : sequence of ndarray
        ``uint8`` RGB frames of one size, even sides.
    fps : float
    periods : int
        The frames are written this many times over.

    Returns
    -------
    Path

    Example
    -------
    >>> write_mp4("out/anim.mp4", frames, 20.0, periods=3)     # doctest: +SKIP
    PosixPath('out/anim.mp4')
    """
    import imageio.v2 as iio2
    path = Path(path)
    with atomic_path(path) as tmp:
        writer = iio2.get_writer(tmp, format="FFMPEG", mode="I", fps=float(fps), codec="libx264",
                                 pixelformat="yuv420p", macro_block_size=2, ffmpeg_log_level="error",
                                 output_params=["-preset", "veryfast"])  # 40 % less time than "medium", same size
        try:
            for _ in range(int(periods)):
                for f in frames:
                    writer.append_data(np.asarray(f, np.uint8))
        finally:
            writer.close()
    return path
