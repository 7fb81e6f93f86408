"""Off-screen mode-shape images: rendered headless, read back, checked.

Synthetic modes (an analytic observer, no model needed):

* disk ``W = R(r) cos(n theta)`` with ``R = ((r - a)/(b - a))^2`` (clamped at
  ``a``, no nodal circle), n = 0..3, and the travelling wave
  ``R(r) (cos n theta - i sin n theta)``;
* baseplate ``sin(m pi x / La) sin(k pi y / Lb)``.

Every check reads the PNG back (``workflows.image_checks``) and compares numbers
with a stated tolerance.
"""
from __future__ import annotations

import os

import numpy as np
import pytest

from diskxval import load_case, make_modes

from diskxval.workflows import image_checks as ic
from diskxval.workflows import images

# Colour read-back error: 256-entry colour map (step 2/256 = 0.008), 8-bit PNG
# and nearest-pixel sampling give ~0.015 measured; 0.03 leaves a factor 2.
DECODE_TOL = 0.03


@pytest.fixture(scope="module")
def backend():
    ok, detail = images.rendering_available()
    if not ok:
        import ctypes.util
        # CI (.ci/run) installs Mesa's EGL, so these tests run there: with libEGL present a failed render is
        # a failure, not a skip; only a machine without libEGL at all (no off-screen GL to test) skips
        assert ctypes.util.find_library("EGL") is None, f"libEGL installed, off-screen rendering failed: {detail}"
        pytest.skip(f"off-screen rendering impossible here: {detail} "
                    "(needs Debian libegl1 libegl-mesa0 libgl1-mesa-dri libgbm1)")
    return detail


class AnalyticObserver:
    """DOF k has disk shape ``fd[k](r, theta)`` and plate shape ``fb[k](x, y)``."""

    def __init__(self, fd, fb):
        self.fd, self.fb = fd, fb
        self.ndof = len(fd)

    def disk(self, r, t):
        return np.stack([f(r, t) for f in self.fd], axis=1)

    def base(self, x, y):
        return np.stack([f(x, y) for f in self.fb], axis=1)

    def spindle(self):
        return np.zeros((5, self.ndof))


def synthetic(system="disk", ns=(0, 1, 2, 3), plate=(), travelling=False, model="reduced", fscale=1.0,
              nodal_circle=None, phase=0.0):
    """Modes: disk harmonics ``ns`` then plate modes ``plate`` [(m, k), ...] at 100, 200, ... Hz.

    ``nodal_circle``: radius / b of one nodal circle in the radial profile (s = 1).
    ``phase``: standing disk shapes ``cos(n theta - phase)`` (``pi / 2``: ``sin n theta``, a nodal
    diameter on the grid's seam ``theta = 0``).
    """
    case = load_case("paper")
    a, b = case.disk.a, case.disk.b
    La, Lb = case.baseplate.La, case.baseplate.Lb

    def R(r):
        xi = (r - a) / (b - a)
        if nodal_circle is None:
            return xi**2
        return xi**2 * (xi - (nodal_circle * b - a) / (b - a))

    fd, fb, kin = [], [], []
    for n in ns:
        if travelling:
            fd.append(lambda r, t, n=n: R(r) * (np.cos(n * t) - 1j * np.sin(n * t)))
        else:
            fd.append(lambda r, t, n=n: R(r) * np.cos(n * t - phase) + 0j)
        fb.append(lambda x, y: 0.0 * x)
        kin.append([1, 0, 0, 0])
    for m, k in plate:
        fd.append(lambda r, t: 0.0 * r)
        fb.append(lambda x, y, m=m, k=k: np.sin(m * np.pi * x / La) * np.sin(k * np.pi * y / Lb))
        kin.append([0, 0, 0, 1])
    nm = len(fd)
    lam = 2j * np.pi * fscale * 100.0 * np.arange(1, nm + 1)
    return make_modes(model, system, case, 0.0, lam, np.eye(nm), AnalyticObserver(fd, fb), kin)


@pytest.fixture(scope="module")
def disk_modes():
    return synthetic("disk")


@pytest.fixture(scope="module")
def top_images(backend, disk_modes, tmp_path_factory):
    out = tmp_path_factory.mktemp("top")
    return images.render_modes(disk_modes, out, view="top")


def test_backend_is_egl_without_display(backend):
    if os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"):
        pytest.skip("a display is present; VTK may choose X")
    assert backend == "vtkEGLRenderWindow"


def test_render_modes_writes_one_png_per_mode(top_images, disk_modes):
    assert [p.name for p in top_images] == [f"reduced_mode{i:02d}.png" for i in range(4)]
    out = top_images[0].parent
    assert sorted(p.name for p in out.iterdir()) == sorted(p.name for p in top_images)  # no temp files left
    img = ic.read_png(top_images[0])
    assert img.shape == (600, 800, 3)


@pytest.mark.parametrize("n", [0, 1, 2, 3])
def test_disk_image_not_blank_and_shows_n_diameters(top_images, disk_modes, n):
    path = top_images[n]
    st = ic.blank_stats(path)
    a, b = disk_modes.case.disk.a, disk_modes.case.disk.b
    px_per_m = 300 / (images.DISK_VIEW_SCALE * b)  # 800 x 600 image, half height 300 px
    annulus = np.pi * (b**2 - a**2) * px_per_m**2 / (800 * 600)  # 0.264
    assert not ic.is_blank(path)
    # text and colour bar add ~0.01 of non-background pixels
    assert st["fraction"] == pytest.approx(annulus + 0.01, abs=0.015)
    assert ic.nodal_diameters_from_image(path, disk_modes.case) == n  # exact integer
    assert disk_modes.labels[n].n == n


@pytest.mark.parametrize("n", [0, 2, 3])
def test_decoded_colours_equal_the_field(top_images, disk_modes, n):
    case = disk_modes.case
    a, b = case.disk.a, case.disk.b
    t, v = ic.disk_circle_values(top_images[n], case, radius=0.8)
    ok = np.isfinite(v)
    assert ok.mean() > 0.95  # nodal lines and anti-aliasing reject < 5 % of the samples
    expected = ((0.8 * b - a) / (b - a)) ** 2 * np.cos(n * t)  # w / max|w|, max at r = b
    assert np.max(np.abs(v[ok] - expected[ok])) < DECODE_TOL


def test_travelling_wave_reads_back_n(backend, tmp_path):
    modes = synthetic("disk", ns=(3,), travelling=True)
    assert modes.labels[0].whirl == "forward"
    p = images.render_mode(modes, 0, tmp_path / "tw.png", view="top")
    assert ic.nodal_diameters_from_image(p, modes.case) == 3
    _, v = ic.disk_circle_values(p, modes.case)
    a, b = modes.case.disk.a, modes.case.disk.b
    assert np.nanmax(np.abs(v)) == pytest.approx(((0.8 * b - a) / (b - a)) ** 2, abs=DECODE_TOL)


@pytest.mark.parametrize("mk", [(2, 1), (1, 3)])
def test_plate_mode_reads_back_half_waves(backend, tmp_path, mk):
    modes = synthetic("full", ns=(2,), plate=(mk,))
    assert modes.labels[1].plate_mn == mk
    p = images.render_mode(modes, 1, tmp_path / "plate.png", view="top")
    assert ic.read_png(p).shape == (600, 1200, 3)  # disk | plate
    assert ic.plate_half_waves_from_image(p, modes.case, parts=("disk", "base")) == mk
    X, Y, V = ic.plate_values(p, modes.case, parts=("disk", "base"))
    La, Lb = modes.case.baseplate.La, modes.case.baseplate.Lb
    ref = np.sin(mk[0] * np.pi * X / La) * np.sin(mk[1] * np.pi * Y / Lb)
    ok = np.isfinite(V)
    assert ok.mean() > 0.9  # the nodal lines and the grey foot/disk outlines are rejected
    assert np.max(np.abs(V[ok] - ref[ok])) < DECODE_TOL


def test_pair_side_by_side_aligned(backend, tmp_path):
    red = synthetic("full", ns=(2,), plate=((2, 1),))
    fem = synthetic("full", ns=(2,), plate=((2, 1),), travelling=True, model="fem", fscale=1.01)
    paths = images.render_pairs(red, fem, [(0, 0)], tmp_path, view="top")
    assert [p.name for p in paths] == ["pair_00_00.png"]
    img = ic.read_png(paths[0])
    assert img.shape == (1000, 1200, 3)  # (2, 2): disk row, plate row
    where = dict(parts=("disk", "base"), pair=True)
    for col in (0, 1):
        assert ic.nodal_diameters_from_image(paths[0], red.case, column=col, **where) == 2
    # the FE travelling wave is phase-rotated onto the reduced standing wave: same picture
    _, va = ic.disk_circle_values(paths[0], red.case, column=0, **where)
    _, vb = ic.disk_circle_values(paths[0], red.case, column=1, **where)
    ok = np.isfinite(va) & np.isfinite(vb)
    assert ok.mean() > 0.95
    assert np.max(np.abs(va[ok] - vb[ok])) < 2 * DECODE_TOL


def test_iso_pair_not_blank_and_deterministic(backend, tmp_path):
    red = synthetic("disk", ns=(1, 2))
    fem = synthetic("disk", ns=(1, 2), model="fem", fscale=1.02)
    p1 = images.render_pair(red, 1, fem, 1, tmp_path / "a.png", title="(0,2) check")
    p2 = images.render_pair(red, 1, fem, 1, tmp_path / "b.png", title="(0,2) check")
    assert ic.read_png(p1).shape == (600, 1200, 3)
    assert not ic.is_blank(p1)
    assert ic.blank_stats(p1)["coloured"] > 0.1  # measured 0.17: the coloured parts of two disks
    assert np.array_equal(ic.read_png(p1), ic.read_png(p2))  # bit-identical pixels


def test_pooled_window_draws_the_pictures_of_new_windows(backend, tmp_path):
    """validate lends one window per layout (plotter_pool): every picture drawn into a window that drew another one
    before (other parts, texts, colour bar, camera) is the same PNG, byte for byte, as from a new window; a clear
    that forgot the colour bar or a stale screenshot (no render) would differ."""
    red = synthetic("full", ns=(1, 2), plate=((2, 1),))
    fem = synthetic("full", ns=(1, 2), plate=((2, 1),), travelling=True, model="fem", fscale=1.01)
    disk_r, disk_f = synthetic("disk", ns=(2, 3)), synthetic("disk", ns=(2, 3), model="fem", fscale=1.02)
    jobs = [(red, 0, fem, 0), (disk_r, 0, disk_f, 0), (red, 2, fem, 2), (disk_r, 1, disk_f, 1), (red, 1, fem, 1)]
    views = (("iso", True), ("top", False))
    for k, (a, i, b, j) in enumerate(jobs):
        for view, aa in views:
            images.render_pair(a, i, b, j, tmp_path / f"new_{k}_{view}.png", view=view, antialias=aa)
    with images.plotter_pool() as pool:
        for k, (a, i, b, j) in enumerate(jobs):
            for view, aa in views:
                images.render_pair(a, i, b, j, tmp_path / f"lent_{k}_{view}.png", view=view, antialias=aa)
        assert len(pool) == 4  # two layouts (disk pair, full pair) x multisampled or not: four windows drew ten
    for k in range(len(jobs)):
        for view, _ in views:
            assert (tmp_path / f"lent_{k}_{view}.png").read_bytes() == (tmp_path / f"new_{k}_{view}.png").read_bytes()


def test_verify_picks_a_circle_off_the_nodal_circle(backend, tmp_path):
    modes = synthetic("disk", ns=(2,), nodal_circle=0.8)  # nodal circle right on the default 0.8 b
    assert (modes.labels[0].s, modes.labels[0].n) == (1, 2)
    p = images.render_mode(modes, 0, tmp_path / "s1n2.png", view="top")
    _, v = ic.disk_circle_values(p, modes.case, radius=0.8)
    assert np.isfinite(v).mean() < 0.2  # the circle runs along the black nodal line: nothing to read
    assert ic.nodal_diameters_from_image(p, modes.case, radius=None) == 2
    res = ic.verify_mode_image(p, modes, 0)
    assert res.pop("harmonic_share") > 0.99  # a pure annulus mode: one harmonic carries the disk
    assert res == {"blank": False, "n_image": 2, "n_label": 2, "ok": True}


def test_verify_pair_and_plate(backend, tmp_path):
    red = synthetic("full", ns=(3,), plate=((2, 1),))
    fem = synthetic("full", ns=(3,), plate=((2, 1),), travelling=True, model="fem")
    p = images.render_pair(red, 1, fem, 1, tmp_path / "pair.png", view="top")
    for col, m in ((0, red), (1, fem)):
        res = ic.verify_mode_image(p, m, 1, pair=True, column=col, other=red if col else fem)
        assert res == {"blank": False, "mn_image": (2, 1), "mn_label": (2, 1), "ok": True}
    p = images.render_pair(red, 0, fem, 0, tmp_path / "pair0.png", view="top")
    res = ic.verify_mode_image(p, fem, 0, pair=True, column=1, other=red)
    assert res.pop("harmonic_share") > 0.99  # a pure annulus mode: one harmonic carries the disk
    assert res == {"blank": False, "n_image": 3, "n_label": 3, "ok": True}
    # a wrong picture is caught: the n = 3 image checked against the plate mode's label
    assert ic.verify_mode_image(p, fem, 1, pair=True, column=1, other=red)["ok"] is False


def test_a_plan_view_kept_in_memory_reads_back_as_its_file(backend, tmp_path):
    # validate's plan views are only read back: render_pair(path=None) returns the pixels, never a file, and the
    # checks read them exactly as they read the PNG (lossless: the same floats, the same verdict)
    from diskxval.workflows.image_pixels import read_png
    red = synthetic("full", ns=(3,), plate=((2, 1),))
    fem = synthetic("full", ns=(3,), plate=((2, 1),), travelling=True, model="fem")
    path = images.render_pair(red, 0, fem, 0, tmp_path / "pair0.png", view="top", antialias=False)
    pixels = images.render_pair(red, 0, fem, 0, None, view="top", antialias=False)
    assert pixels.dtype == np.uint8 and pixels.shape[2] == 3 and list(tmp_path.iterdir()) == [path]
    assert np.array_equal(read_png(pixels), read_png(path))
    assert ic.verify_mode_image(pixels, fem, 0, pair=True, column=1, other=red) == \
        ic.verify_mode_image(path, fem, 0, pair=True, column=1, other=red)
    with pytest.raises(ValueError, match="uint8"):
        read_png(pixels.astype(float))


def test_uniform_and_text_only_images_are_blank(tmp_path):
    import matplotlib.image as mpimg
    white = np.ones((60, 80, 3))
    mpimg.imsave(tmp_path / "white.png", white)
    grey = np.full((60, 80, 3), 0.4)
    mpimg.imsave(tmp_path / "grey.png", grey)
    text = white.copy()
    text[5:8, 5:30] = 0.0  # a "title" covering 1.6 % of the image
    mpimg.imsave(tmp_path / "text.png", text)
    for name in ("white", "grey", "text"):
        assert ic.is_blank(tmp_path / f"{name}.png"), name
    assert ic.blank_stats(tmp_path / "text.png")["fraction"] == pytest.approx(75 / 4800, abs=1e-9)


def test_sign_change_counter():
    t = 2 * np.pi * np.arange(360) / 360
    for n in range(5):
        assert ic.count_sign_changes(np.cos(n * t + 0.1), cyclic=True) == 2 * n
    v = np.cos(2 * t)
    v[::7] = np.nan
    assert ic.count_sign_changes(v, cyclic=True) == 4


def test_real_shapes_phase_rules():
    t = np.linspace(0, 2 * np.pi, 73)
    w = {"disk": (-1j * np.cos(2 * t))[None, :]}  # standing wave with a phase of -90 degrees
    out = images.real_shapes(w)["disk"][0]
    assert np.max(np.abs(out - np.cos(2 * t))) < 1e-12  # rotated real, largest value positive
    tw = {"disk": np.exp(-2j * t)[None, :]}
    ref = {"disk": np.sin(2 * t)[None, :]}
    aligned = images.real_shapes(tw, reference=ref)["disk"][0]
    assert np.max(np.abs(aligned - np.sin(2 * t))) < 1e-12


def test_bad_view_rejected(disk_modes, tmp_path):
    with pytest.raises(ValueError, match="view"):
        images.render_mode(disk_modes, 0, tmp_path / "x.png", view="side")
    assert not (tmp_path / "x.png").exists()


def _nodal_angles(modes, i, radius=0.7):
    """Angles [rad] where the drawn (real) disk shape of mode i changes sign on a circle, from the field."""
    case = modes.case
    r = case.disk.a + radius * (case.disk.b - case.disk.a)
    t = 2 * np.pi * (np.arange(1440) + 0.5) / 1440  # half-step offset: no sample on an exact zero
    w = images.real_shapes({"disk": modes.disk_w(np.full_like(t, r), t)[:, i]})["disk"]
    k = np.flatnonzero(np.sign(w) != np.sign(np.roll(w, -1)))
    t1 = np.where(k + 1 < len(t), t[(k + 1) % len(t)], t[0] + 2 * np.pi)
    return t[k] + (t1 - t[k]) * w[k] / (w[k] - w[(k + 1) % len(t)])


def _assert_diameters_drawn_across(path, modes, i, min_cover=0.9):
    # every nodal diameter is a black line from hub to rim on BOTH sides of the hub: each sign change
    # of the field on a circle starts a ray that must be covered by dark pixels over 10-90 % of a..b
    # (measured >= 0.99 along a drawn line; a missing half reads ~0)
    angles = _nodal_angles(modes, i)
    assert len(angles) == 2 * modes.labels[i].n
    cover = [ic.nodal_ray_coverage(path, modes.case, th) for th in angles]
    assert min(cover) > min_cover, (modes.labels[i].text, np.degrees(angles).round(1), cover)
    return cover


@pytest.mark.parametrize("n", [1, 2])
def test_nodal_diameter_on_the_seam_is_drawn_on_both_sides(backend, tmp_path, n, monkeypatch):
    # sin(n theta) has a nodal diameter along theta = 0 = 2 pi, where the polar grid's seam is repeated
    modes = synthetic("disk", ns=(n,), phase=np.pi / 2)
    p = images.render_mode(modes, 0, tmp_path / "seam.png", view="top")
    _assert_diameters_drawn_across(p, modes, 0)
    # without merging the seam (the old drawing) the theta = 0 half is missing: the check sees it
    monkeypatch.setattr(images, "_periodic", lambda grid: grid)
    q = images.render_mode(modes, 0, tmp_path / "seam_old.png", view="top")
    assert ic.nodal_ray_coverage(q, modes.case, 0.0) < 0.2


@pytest.mark.parametrize("model", ["reduced", "fem"])
def test_real_models_draw_nodal_diameters_across_the_disk(backend, tmp_path, model):
    # both models' own (0,1) and (0,2) pairs, whatever orientation each solver picked for them
    from diskxval.compare.models import build_model
    case = load_case("paper", ["reduced.radial=4", "fem.element=morley", "fem.mesh_size=4e-3"])
    modes = build_model(case, "disk", model).solve(0.0)
    picked = [i for i, lab in enumerate(modes.labels) if lab.s == 0 and lab.n in (1, 2)]
    assert len(picked) == 4
    for i in picked:
        p = images.render_mode(modes, i, tmp_path / f"{model}_{i}.png", view="top")
        _assert_diameters_drawn_across(p, modes, i)


def test_no_stray_nodal_marks_at_clamped_plate_corners(backend, tmp_path, monkeypatch):
    # a real FE plate (CCCC): w ~ x^2 y^2 at a corner, where the FE field's sign is noise; no dark
    # (nodal-line) pixel may appear in a 6 % corner square, while the (2,1) mode's real nodal line
    # x = La/2 is drawn across the plate
    from diskxval import fem
    case = load_case("paper", ["fem.element=argyris", "fem.mesh_size=4e-3"])
    assert case.baseplate.edges.upper() == "CCCC"
    modes = fem.build(case, "base").solve(0.0, n_modes=3)
    k = next(i for i, lab in enumerate(modes.labels) if lab.plate_mn == (2, 1))
    p = images.render_mode(modes, k, tmp_path / "plate21.png", view="top")
    assert sum(ic.plate_corner_dark_pixels(p, case).values()) == 0
    img = ic.read_png(p)
    g = ic.panel_geometry(img.shape, case, "base", parts=("base",))
    cy, cx = g["center"]
    px = g["px_per_m"]
    half = int(0.4 * case.baseplate.Lb * px)  # the middle 80 % of the line
    band = ic.dark_pixels(img)[int(cy) - half:int(cy) + half, int(cx) - 4:int(cx) + 5]
    assert band.any(axis=1).mean() > 0.95  # measured 1.0
    # without the corner rule (the old drawing) the marks are there, so the check can fail
    monkeypatch.setattr(images, "CORNER_FRACTION", 0.0)
    q = images.render_mode(modes, k, tmp_path / "plate21_old.png", view="top")
    assert sum(ic.plate_corner_dark_pixels(q, case).values()) > 0


def test_harmonic_share_weighs_a_heave_tilt_mix():
    # w = 1 + cos(theta): mean-square energies 1 (n = 0) and 1/2 (n = 1), so n = 1 carries 1/3
    from diskxval.workflows.image_checks import PURE_HARMONIC, harmonic_share
    th = np.linspace(0, 2 * np.pi, 181)
    W = np.outer(np.linspace(0.2, 1, 5), 1 + np.cos(th))
    assert abs(harmonic_share(W, 1) - 1 / 3) < 1e-12 and abs(harmonic_share(W, 0) - 2 / 3) < 1e-12
    assert harmonic_share(W, 1) < PURE_HARMONIC <= harmonic_share(np.outer(np.ones(3), np.sin(3 * th)), 3)


def test_kept_segments_of_a_contour_and_of_a_polyline_alike():
    # the vectorised path (a contour's two-point segments) keeps exactly the cells the per-cell loop keeps:
    # a cell goes only when every one of its points is dropped
    import pyvista as pv
    pts = np.c_[np.arange(6.0), np.zeros(6), np.zeros(6)]
    drop = np.array([True, True, False, True, True, False])
    segments = pv.PolyData(pts, lines=np.array([2, 0, 1, 2, 1, 2, 2, 3, 4, 2, 4, 5]))
    kept = images._keep_cells(segments, drop)   # (0,1) and (3,4) go, (1,2) and (4,5) stay
    assert kept.n_cells == 2 and sorted(np.asarray(kept.points)[:, 0].tolist()) == [1.0, 2.0, 4.0, 5.0]
    mixed = pv.PolyData(pts, lines=np.array([3, 0, 1, 2, 2, 3, 4, 2, 4, 5]))
    kept = images._keep_cells(mixed, drop)   # the per-cell loop: a three-point polyline is not a segment
    assert kept.n_cells == 2 and sorted(np.asarray(kept.points)[:, 0].tolist()) == [0.0, 1.0, 2.0, 4.0, 5.0]
    assert images._keep_cells(segments, np.ones(6, bool)) is None
