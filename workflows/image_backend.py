"""The off-screen render window of the images: EGL without a display, set per window, nothing on import.

VTK (>= 9.4) picks its OpenGL window class when a render window is created, from the environment
variable ``VTK_DEFAULT_OPENGL_WINDOW`` (VTK's "Runtime settings" documentation); without it, and with
no display, it first tries X, logs "bad X server connection" and falls back to EGL.  pyvista creates
its window inside ``Plotter()`` and takes no window class, so the variable is the one way to ask for
EGL -- but a library must not leave it in the caller's environment (child processes, a later GUI
plot in the same notebook would inherit it).  :func:`ensure_offscreen` sets it only around the
creation of one window and restores the environment right after; the window keeps its class.

Example
-------
>>> import os
>>> before = dict(os.environ)
>>> with ensure_offscreen():
...     pass
>>> dict(os.environ) == before
True
"""
from __future__ import annotations

import contextvars
import os
import threading
from contextlib import contextmanager
from pathlib import Path

WINDOW_VARIABLE = "VTK_DEFAULT_OPENGL_WINDOW"
EGL_WINDOW = "vtkEGLRenderWindow"
_ENV_LOCK = threading.Lock()  # our own threads never see each other's temporary variable half-restored


@contextmanager
def ensure_offscreen():
    """Inside the block, VTK's new render windows are EGL ones when there is no display.

    Sets ``VTK_DEFAULT_OPENGL_WINDOW=vtkEGLRenderWindow`` if neither ``DISPLAY`` nor
    ``WAYLAND_DISPLAY`` is set and the user has not chosen a window class, and removes it again on
    leaving (also on an error).  Create the plotter inside the block; render after it.

    Yields
    ------
    None
    """
    with _ENV_LOCK:
        headless = not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY")
        added = headless and WINDOW_VARIABLE not in os.environ
        if added:
            os.environ[WINDOW_VARIABLE] = EGL_WINDOW
        try:
            yield
        finally:
            if added:
                os.environ.pop(WINDOW_VARIABLE, None)


def offscreen_plotter(**kwargs):
    """A ``pyvista.Plotter(off_screen=True, **kwargs)`` whose window is EGL when there is no display.

    Returns
    -------
    pyvista.Plotter
    """
    import pyvista as pv
    with ensure_offscreen():
        return pv.Plotter(off_screen=True, **kwargs)


_POOL: contextvars.ContextVar = contextvars.ContextVar("diskxval_plotter_pool", default=None)


@contextmanager
def plotter_pool():
    """Inside the block, :func:`drawing_plotter` lends one window per layout again and again instead of a new one.

    A new window compiles its shaders and fits its buffers on its first render: in software GL that first
    render costs several times a later one (docs/images.md).  The windows are closed on leaving.

    Example
    -------
    >>> with plotter_pool():        # doctest: +SKIP
    ...     render_pairs(red, fem, [(0, 0), (1, 1)], "out")
    """
    pool: dict = {}
    token = _POOL.set(pool)
    try:
        yield pool
    finally:
        _POOL.reset(token)
        for pl in pool.values():
            pl.close()


def clear_plotter(pl) -> None:
    """Every actor, text and colour bar off every panel of ``pl``, its window, lights and cameras kept: the
    next picture drawn into it is the picture a new window would give (tests/test_images.py compares them)."""
    for ren in pl.renderers:
        ren.clear_actors()  # pyvista's bookkeeping of named actors too
        ren.RemoveAllViewProps()
    pl.scalar_bars.clear()


@contextmanager
def drawing_plotter(tag: str = "", **kwargs):
    """A ``pyvista.Plotter(off_screen=True, **kwargs)`` to draw one picture in: the pool's (cleared) window of
    these arguments and ``tag`` (what the caller changes in a new window, e.g. its multisampling) inside
    :func:`plotter_pool`, else a new one, closed after the block.

    Drawing does not render (pyvista would render once per added actor into a window that rendered before);
    call :func:`save_png` or ``render_now`` for the picture.

    Yields
    ------
    pyvista.Plotter
    """
    pool = _POOL.get()
    key = repr((tag, sorted(kwargs.items())))
    pl = pool.pop(key, None) if pool is not None else None
    if pl is None:
        pl = offscreen_plotter(**kwargs)
    else:
        clear_plotter(pl)
    pl.suppress_rendering = True
    try:
        yield pl
    except BaseException:
        pl.close()
        raise
    pl.suppress_rendering = False
    if pool is None:
        pl.close()
    else:
        pool[key] = pl


def render_now(pl) -> None:
    """Render ``pl``'s scene: a window that rendered before does not on a screenshot (pyvista renders only a first
    time there); a new one renders on its screenshot (pyvista fits the cameras not set, once, then)."""
    pl.suppress_rendering = False
    pl.render()


_PROBE = """
from diskxval.workflows.image_backend import offscreen_plotter
import pyvista as pv
pl = offscreen_plotter(window_size=[64, 48])
pl.add_mesh(pv.Sphere(), color="red")
img = pl.screenshot(return_img=True)
name = pl.render_window.GetClassName()
pl.close()
assert img.shape == (48, 64, 3) and img.std() > 0, "empty picture"
print(name)
"""


def rendering_available(timeout: float = 120.0) -> tuple:
    """Try a tiny off-screen render in a child process (a broken GL stack may crash it).

    Parameters
    ----------
    timeout : float
        Seconds allowed for the child process.

    Returns
    -------
    ok : bool
        Whether a picture was rendered.
    detail : str
        The VTK render-window class used (e.g. ``"vtkEGLRenderWindow"``), or
        the reason it failed (last lines of the child's stderr).

    Example
    -------
    >>> rendering_available()          # doctest: +SKIP
    (True, 'vtkEGLRenderWindow')
    """
    import re
    import subprocess
    import sys
    try:
        res = subprocess.run([sys.executable, "-c", _PROBE], capture_output=True, text=True, timeout=timeout,
                             env=dict(os.environ))
    except subprocess.TimeoutExpired:
        return False, f"off-screen render probe timed out after {timeout:g} s"
    if res.returncode != 0:
        err = re.sub(r"\x1b\[[0-9;]*m", "", res.stderr).strip().splitlines()
        tail = " | ".join(dict.fromkeys(line.strip() for line in err[-3:]))
        return False, f"off-screen render probe failed (exit {res.returncode}): {tail}"
    return True, res.stdout.strip().splitlines()[-1] if res.stdout.strip() else "unknown"


def picture(pl):
    """The plotter's render window as ``uint8`` RGB pixels ``(height, width, 3)``, rendered now (a copy)."""
    import numpy as np
    render_now(pl)
    img = pl.screenshot(None, transparent_background=False, return_img=True)
    return np.array(img[..., :3], dtype=np.uint8, copy=True)


def save_png(pl, path, read_back: bool = False) -> Path:
    """The plotter's render window to a PNG, written atomically: PIL's default zlib level (as pyvista's
    ``screenshot(file)``: the same bytes), or level 1 for a picture only read back (the same pixels, larger)."""
    from .png_writer import write_png
    # on the writer thread inside png_writer.background_writes, else here
    return write_png(path, picture(pl), 1 if read_back else None)
