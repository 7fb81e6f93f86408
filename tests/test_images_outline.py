"""Mode-shape images of a general (non-rectangular) baseplate: drawn as the plate is, read back, checked.

One small plate, built once for the module: the paper drive's 74 x 53 mm plate entered as an outline with
one corner cut off (a pentagon), a circular hole, two clamped edges, a rigid point support and a spring
(coarse Morley 5 mm FE; the reduced model's modal baseplate is written from that FE, as the commands do).
Every check reads the PNG back (``workflows.image_checks``); each is shown to fail on a wrong picture --
the plate drawn over its bounding box, or two different modes side by side.
"""
from __future__ import annotations

import numpy as np
import pytest

from diskxval import load_case
from diskxval.errors import CaseError
from diskxval.workflows import image_checks as ic
from diskxval.workflows import image_fields as fields
from diskxval.workflows import image_plate, images

OUTLINE = "[[0, 0], [0.074, 0], [0.074, 0.035], [0.055, 0.053], [0, 0.053]]"   # the corner x > 0.055, y > 0.035 cut
HOLE = (0.058, 0.020, 0.008)
RIGID, SPRING = (0.068, 0.032), (0.045, 0.048)


@pytest.fixture(scope="module")
def backend():
    ok, detail = images.rendering_available()
    if not ok:
        import ctypes.util
        # as tests/test_images.py: with libEGL installed a failed render is a failure, not a skip
        assert ctypes.util.find_library("EGL") is None, f"libEGL installed, off-screen rendering failed: {detail}"
        pytest.skip(f"off-screen rendering impossible here: {detail} "
                    "(needs Debian libegl1 libegl-mesa0 libgl1-mesa-dri libgbm1)")
    return detail


@pytest.fixture(scope="module")
def case():
    return load_case("paper", [
        "baseplate.shape=outline", f"baseplate.outline={OUTLINE}",
        f"baseplate.holes=[{{circle = [{HOLE[0]}, {HOLE[1]}, {HOLE[2]}]}}]",
        'baseplate.supports=[{kind = "clamped", on = "edge:0"}, {kind = "clamped", on = "edge:4"}, '
        f'{{kind = "point", at = [{RIGID[0]}, {RIGID[1]}]}}, {{kind = "point", at = [{SPRING[0]}, {SPRING[1]}], kz = 1e6}}]',
        "fem.element=morley", "fem.mesh_size=5e-3", "reduced.radial=4", "compare.band_hz=3000"])


@pytest.fixture(scope="module")
def compared(case):
    """Both models of each system at rest, paired (reduced = ``a``, FE = ``b``)."""
    from diskxval.compare.models import compare_both
    return {system: compare_both(case, system, 0.0)[0] for system in ("disk", "base", "full")}


@pytest.fixture(scope="module")
def base_top(backend, compared, tmp_path_factory):
    """Plan views of the lowest base mode: each model alone, and the pair."""
    out = tmp_path_factory.mktemp("outline")
    cmp = compared["base"]
    p = cmp.pairs[0]
    fe = cmp.aligned_b(p)
    return {"reduced": images.render_mode(cmp.modes_a, p.a_index, out / "red.png", view="top"),
            "fem": images.render_mode(fe, 0, out / "fem.png", view="top"),
            "pair": images.render_pair(cmp.modes_a, p.a_index, fe, 0, out / "pair.png", view="top"),
            "modes": (cmp.modes_a, p.a_index, fe)}


def _world_to_px(img, case, x, y, **where):
    g = ic.panel_geometry(img.shape, case, "base", parts=where.pop("parts", ("base",)), **where)
    cy, cx = g["center"]
    x0, y0 = fields.view_center("base", case)
    k = g["px_per_m"]
    return (np.round(cy - 0.5 - (np.asarray(y) - y0) * k).astype(int),
            np.round(cx - 0.5 + (np.asarray(x) - x0) * k).astype(int))


def _hole_and_corner_pixels(img, case):
    """Pixels well inside the hole (0.8 of its radius) and in the cut-off corner (2 mm from the cut)."""
    t = np.linspace(0, 2 * np.pi, 60)
    rr = np.linspace(0, 0.8 * HOLE[2], 8)
    hx, hy = (HOLE[0] + np.outer(rr, np.cos(t))).ravel(), (HOLE[1] + np.outer(rr, np.sin(t))).ravel()
    cx, cy = np.meshgrid(np.linspace(0.066, 0.074, 9), np.linspace(0.047, 0.053, 7))
    keep = cx + cy > 0.074 + 0.053 - 0.004  # beyond the cut x + y = 0.109 by > 2.8 mm
    rows, cols = _world_to_px(img, case, np.r_[hx, cx[keep]], np.r_[hy, cy[keep]])
    return img[rows, cols]


def test_nothing_is_drawn_in_the_hole_or_outside_the_outline(base_top, case):
    for model in ("reduced", "fem"):
        img = ic.read_png(base_top[model])
        px = _hole_and_corner_pixels(img, case)
        assert np.all(px == 1.0), model  # exactly the white background (unlit top view, no blending there)
        assert ic.off_plate_coloured(base_top[model], case) == 0.0
        # and the plate itself is drawn: its samples decode to colours
        x, y = ic.plate_sample_points(img.shape, case)
        assert np.isfinite(ic.plate_values_at(base_top[model], case, x, y)).mean() > 0.9  # lines, marks: < 10 %


def test_the_plate_drawn_over_its_box_is_caught(backend, base_top, case, tmp_path, monkeypatch):
    # the old drawing's geometry: a grid over the bounding box (a rectangle), hole and cut corner included
    red, i, _ = base_top["modes"]
    X, Y = fields.plate_grid(case, 40)
    nx, ny = X.shape
    k = np.arange(nx * ny).reshape(nx, ny, order="C")
    quads = np.c_[k[:-1, :-1].ravel(), k[1:, :-1].ravel(), k[1:, 1:].ravel(), k[:-1, 1:].ravel()]
    box = (np.c_[X.ravel(), Y.ravel()], np.r_[quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]], True)
    monkeypatch.setattr(image_plate, "plate_surface", lambda modes: box)
    p = images.render_mode(red, i, tmp_path / "box.png", view="top")
    assert not np.all(_hole_and_corner_pixels(ic.read_png(p), case) == 1.0)
    # measured 0.90 (the rest lie under black w = 0 lines the box drawing puts where the reduced field is 0);
    # the plate drawn as it is reads exactly 0, so any clear majority tells them apart
    assert ic.off_plate_coloured(p, case) > 0.5
    res = ic.verify_mode_image(p, red, i)
    assert res["ok"] is False and res["off_plate_coloured"] > ic.OFF_PLATE_MAX


def test_foot_patch_and_point_supports_are_marked(base_top, case):
    j = case.joint
    for model in ("reduced", "fem"):
        img = ic.read_png(base_top[model])
        # the foot square's sides, 40 points each: its thin grey line (blended with the surface colour by VTK's
        # line smoothing) is off the colour map, so a pixel within 1 px of every sample decodes to nan, while
        # the same square shrunk by 1.5 mm lies on the coloured surface
        decoded = ic.colours_to_values(img)

        def marked(half):
            s = np.linspace(-half, half, 40)
            xs = np.r_[j.xi + s, j.xi + s, np.full(40, j.xi - half), np.full(40, j.xi + half)]
            ys = np.r_[np.full(40, j.zeta - half), np.full(40, j.zeta + half), j.zeta + s, j.zeta + s]
            rows, cols = _world_to_px(img, case, xs, ys)
            near = np.zeros(len(rows), bool)
            for dr in (-1, 0, 1):
                for dc in (-1, 0, 1):
                    near |= np.isnan(decoded[rows + dr, cols + dc])
            return near.mean()
        assert marked(j.foot / 2) > 0.9, model         # measured 1.0
        assert marked(j.foot / 2 - 1.5e-3) < 0.2, model  # only where a nodal line crosses (measured <= 0.1)
        # the supports: a filled green disc at the rigid one, a green ring (hollow) at the spring
        green = np.all(np.abs(img - np.array([50, 205, 50]) / 255) < 0.02, axis=-1)
        r = images.SUPPORT_RADIUS * fields.plate_size(case)
        (r0,), (c0,) = _world_to_px(img, case, [RIGID[0]], [RIGID[1]])
        assert green[r0, c0], model
        (r1,), (c1,) = _world_to_px(img, case, [SPRING[0]], [SPRING[1]])
        (r2,), (c2,) = _world_to_px(img, case, [SPRING[0] + 0.75 * r], [SPRING[1]])
        assert green[r2, c2] and not green[r1, c1], model


def test_pair_renders_and_reads_back(backend, base_top, case, tmp_path):
    red, i, fe = base_top["modes"]
    assert red.labels[i].text == "baseplate" and red.labels[i].plate_mn is None
    iso = images.render_pair(red, i, fe, 0, tmp_path / "iso.png")
    assert ic.read_png(iso).shape == (600, 1200, 3) and not ic.is_blank(iso)
    for col, (m, k, o) in enumerate(((red, i, fe), (fe, 0, red))):
        res = ic.verify_mode_image(base_top["pair"], m, k, pair=True, column=col, other=o)
        assert res["ok"] is True, res
        assert "mn_image" not in res and "no half-wave count" in res["plate_count"]
        assert res["off_plate_coloured"] == 0.0
        # 0.9 leaves room for the reduced field fading at the edges; measured 1.0 on >= 1000 samples
        assert res["plate_sign_agreement"] >= ic.SIGN_AGREEMENT and res["plate_sign_samples"] >= ic.MIN_SIGN_SAMPLES
        assert res["pair_sign_agreement"] >= ic.SIGN_AGREEMENT
    # a wrong picture is caught: two different modes side by side, and an image checked against another mode
    other = i + 1  # the next plate mode: another sign pattern
    bad = images.render_pair(red, other, fe, 0, tmp_path / "wrong.png", view="top")
    res = ic.verify_mode_image(bad, red, other, pair=True, column=0, other=fe)
    assert res["pair_sign_agreement"] < ic.SIGN_AGREEMENT and res["ok"] is False
    res = ic.verify_mode_image(base_top["reduced"], red, other)
    assert res["plate_sign_agreement"] < ic.SIGN_AGREEMENT and res["ok"] is False


def test_full_system_disk_mode_counts_its_diameters(backend, compared, tmp_path):
    cmp = compared["full"]
    p = next(p for p in cmp.pairs if cmp.modes_a.labels[p.a_index].part == "disk"
             and cmp.modes_a.labels[p.a_index].n == 1)
    fe = cmp.aligned_b(p)
    top = images.render_pair(cmp.modes_a, p.a_index, fe, 0, tmp_path / "full.png", view="top")
    assert ic.read_png(top).shape == (1000, 1200, 3)  # (2, 2): disk row, plate row
    for col, (m, k, o) in enumerate(((cmp.modes_a, p.a_index, fe), (fe, 0, cmp.modes_a))):
        res = ic.verify_mode_image(top, m, k, pair=True, column=col, other=o)
        assert res["harmonic_share"] >= ic.PURE_HARMONIC  # a disk wave: its diameters are counted
        assert res["n_image"] == res["n_label"] == 1 and res["ok"] is True


def test_rectangle_plate_checks_refuse_a_general_plate(base_top, case):
    for check in (ic.plate_half_waves_from_image, ic.plate_corner_dark_pixels):
        with pytest.raises(CaseError, match="baseplate.shape"):
            check(base_top["fem"], case)


def test_step_images_on_a_general_plate(backend, case, compared, tmp_path):
    # the validate step as validate runs it, on a narrower band per system (a few pairs, for time): the
    # lowest pair of disk and base, the two lowest of full
    from diskxval.progress import SILENT
    from diskxval.workflows import studies
    from diskxval.workflows.validate_steps import step_images
    bands = {"disk": 1, "base": 1, "full": 2}
    state = {"at_rest": {s: studies.AtRest(s, compared[s], max(max(p.freq_a, p.freq_b) for p in compared[s].pairs[:n]))
                         for s, n in bands.items()}}
    (tmp_path / "images").mkdir()
    secs, res = step_images(case, SILENT, tmp_path, state)
    checked = res["images"]
    expected = [s for s in ("disk", "base", "full") for _ in state["at_rest"][s].in_band()]
    assert [c["system"] for c in checked] == expected and expected.count("full") >= 2
    assert all(c["ok"] for c in checked), checked
    assert all((tmp_path / c["image"]).is_file() for c in checked)
    base = checked[expected.index("base")]
    assert "no half-wave count" in base["plate_count"] and base["pair_sign_agreement"] >= ic.SIGN_AGREEMENT
    full = [c for c in checked if c["system"] == "full"]
    assert any(c.get("n_image") == c.get("n_label") == 1 for c in full)  # a full-system disk wave counted
    (check,) = secs[0].checks
    assert check.value == 0.0 and "other panel" in check.description
    assert "baseplate #k" in secs[0].text
