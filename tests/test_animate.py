"""Mode animations (``diskxval animate``): frames rendered off-screen, GIF and MP4 decoded, the wave's turn measured.

The paper case at 5400 rpm with a coarse FE mesh (``fem.mesh_size=6e-3``, 4.8k DOFs, 2 s) so the file runs in under a
minute.  Its lowest forward/backward disk pair is (0,1): backward #0 at 325.8 Hz, forward #3 at 502.0 Hz (both models
within 0.05 %).  Every tolerance below states where it comes from.
"""
from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from diskxval import CaseError, load_case
from diskxval.workflows import animate as an
from diskxval.workflows.animate_checks import judge
from diskxval.workflows.animate_render import render_frames, write_gif
from diskxval.workflows.cli import main

SPEED = 5400.0
COARSE = ["--set", "fem.mesh_size=6e-3"]
FRAMES = 24                 # the minimum: the cheapest animation the command accepts
#: a pure travelling wave measures 360/n to rounding; the paper's (0,1) waves, slightly elliptical on the
#: rectangular plate, within 0.0022 deg (docs/images.md "Animations"); the library's own tolerance is 0.1
FIELD_TOL = an.TURN_TOL_DEG
#: from decoded pixels: measured within 0.003 deg (colour-map step 2/256, nearest-pixel ring samples)
PIXEL_TOL = an.PIXEL_TOL_DEG


@pytest.fixture(scope="module")
def backend():
    from diskxval.workflows.images import rendering_available
    ok, detail = rendering_available()
    if not ok:
        import ctypes.util
        # as tests/test_images.py: with libEGL installed a failed render is a failure, not a skip
        assert ctypes.util.find_library("EGL") is None, f"libEGL installed, off-screen rendering failed: {detail}"
        pytest.skip(f"off-screen rendering impossible here: {detail}")
    return detail


@pytest.fixture(scope="module")
def paper():
    from diskxval.compare.models import compare_both
    case = load_case("paper", ["fem.mesh_size=6e-3"])
    cmp, _ = compare_both(case, "full", SPEED)
    return cmp


def _pair(cmp, k):
    p = next(p for p in cmp.pairs if p.a_index == k)
    left = an.animated_mode(cmp.modes_a, k)
    return left, an.animated_mode(cmp.aligned_b(p), 0, left.parts, an.frame0(left))


def _ring(n, k_sign, frames=FRAMES, samples=180):
    """Synthetic ring values ``cos(n theta - k_sign 2 pi k / frames)``: k_sign +1 forward, -1 backward."""
    th = 2 * np.pi * np.arange(samples) / samples
    return th, np.array([np.cos(n * th - k_sign * 2 * np.pi * k / frames) for k in range(frames)])


@pytest.mark.wheel
def test_turn_measurement_on_synthetic_waves():
    # exact travelling waves: the measured turn is 360/n to rounding (1e-9 deg), its sign the wave's sense
    for n in (1, 2, 3):
        th, fwd = _ring(n, +1)
        r = an.turn_per_period(fwd, th, n)
        assert r["turn_deg"] == pytest.approx(360.0 / n, abs=1e-9) and r["winding"] == -1
        _, bwd = _ring(n, -1)
        assert an.turn_per_period(bwd, th, n)["turn_deg"] == pytest.approx(-360.0 / n, abs=1e-9)
        # the same frames played backwards turn the other way
        assert an.turn_per_period(fwd[::-1], th, n)["turn_deg"] == pytest.approx(-360.0 / n, abs=1e-9)
    # an elliptical whirl (forward plus 20 % backward) turns unevenly but still 360/n on average
    th, f = _ring(2, +1)
    _, b = _ring(2, -1)
    r = an.turn_per_period(f + 0.2 * b, th, 2)
    assert r["winding"] == -1 and r["unevenness_deg"] > 5.0
    assert r["turn_deg"] == pytest.approx(180.0, abs=0.5)  # 0.13 measured: the fit's twice-per-period term
    # a standing wave does not turn (winding 0): a label expecting a turn fails the check
    from diskxval.modes import ModeLabel
    r = an.turn_per_period(f + b, th, 2)
    assert r["winding"] == 0
    assert an.expected_turn_deg(ModeLabel(2, 0, "standing", "disk")) is None
    bad = judge(dict(r), 180.0, 0.1)
    assert bad["ok"] is False and bad["direction_ok"] is False


def test_options_and_names():
    assert an.animation_name("full", 3, 5400.0) == "animate_full_mode3_5400rpm"
    for kwargs, option in (({"frames": 23, "fps": 20.0}, "--frames 23"), ({"frames": 24, "fps": 0.0}, "--fps 0"),
                           ({"frames": 24, "fps": 60.0}, "--fps 60"), ({"frames": 24, "fps": 20, "periods": 0},
                                                                        "--periods 0")):
        with pytest.raises(CaseError, match=option):
            an.check_options(**kwargs)


def test_paper_forward_and_backward_turn_the_right_way(paper):
    forward, backward = an.lowest_disk_pair(paper.modes_a)
    assert (forward, backward) == (3, 0)
    for k, sign in ((forward, +1), (backward, -1)):
        for m in _pair(paper, k):
            assert m.label.text == f"(0,1) disk {'forward' if sign > 0 else 'backward'}"
            r = an.measure_fields(m, 36)
            assert r["ok"] and r["direction_ok"] and r["winding"] == -sign
            assert r["turn_deg"] == pytest.approx(sign * 360.0, abs=FIELD_TOL)
    # independent of the labels: at speed the forward wave (measured turning with the spin) is the higher one
    for left_f, right_f in zip(_pair(paper, forward), _pair(paper, backward)):
        assert left_f.frequency_hz > right_f.frequency_hz + 100.0  # 502.0 vs 325.8 Hz


def test_a_reversed_mode_fails_the_check(paper):
    # conjugating the mode (the wave's sense reversed, the label kept) reverses the measured turn: the check fails
    m = an.animated_mode(paper.modes_a, 3)
    flipped = dataclasses.replace(paper.modes_a, vectors=paper.modes_a.vectors.conj())
    r = an.measure_fields(an.animated_mode(flipped, 3), 36)
    assert r["turn_deg"] == pytest.approx(-an.measure_fields(m, 36)["turn_deg"], abs=1e-9)
    assert r["direction_ok"] is False and r["ok"] is False


def test_backward_wave_frames_read_back_and_gif_keeps_them(backend, paper, tmp_path):
    # the disks' plan view (unlit): their colours decode to w and the pattern turns -360 deg per period
    disks = [dataclasses.replace(m, parts=("disk",)) for m in _pair(paper, 0)]
    frames = render_frames(disks, FRAMES, view="top")
    assert len(frames) == FRAMES and frames[0].shape == (600, 1200, 3) and frames[0].dtype == np.uint8
    for col, m in enumerate(disks):
        r = an.measure_images(frames, m, an.ring_of_fields(m, FRAMES)[2], pair=True, column=col)
        assert r["decoded"] > 0.95  # nodal lines and anti-aliasing reject 2 % of the ring (measured 0.98)
        assert r["ok"] and r["turn_deg"] == pytest.approx(-360.0, abs=PIXEL_TOL)
    # the GIF holds the frames in order: each decoded frame is nearest its own rendered frame (palette error
    # ~1 level of 255) and far from the next one
    gif = write_gif(tmp_path / "b.gif", frames, 20.0)
    import imageio.v3 as iio
    back = iio.imread(gif)[..., :3].astype(float)
    assert back.shape[0] == FRAMES
    own = [np.abs(back[k] - frames[k]).mean() for k in range(FRAMES)]
    nxt = [np.abs(back[k] - frames[(k + 1) % FRAMES]).mean() for k in range(FRAMES)]
    assert max(own) < 2.0 and min(n - o for n, o in zip(nxt, own)) > 0.3


def test_cli_writes_gif_and_mp4_that_decode_and_move(backend, tmp_path, capsys):
    out = tmp_path / "anim"
    argv = ["animate", "--system", "full", "--mode", "3", "--speed", "5400", *COARSE, "--frames", str(FRAMES),
            "--periods", "2", "--view", "top", "--out", str(out), "--json", "--quiet"]
    assert main(argv) == 0
    res = json.loads(capsys.readouterr().out)
    gif, mp4 = out / "animate_full_mode3_5400rpm.gif", out / "animate_full_mode3_5400rpm.mp4"
    assert res["paths"] == [str(gif), str(mp4)] and sorted(p.name for p in out.iterdir()) == [gif.name, mp4.name]
    assert [c["label"] for c in res["columns"]] == ["(0,1) disk forward"] * 2 and res["mac"] > 0.99
    # forward: +360 deg per period, from the fields and from the rendered frames' pixels, both models
    checks = {(c["model"], c["source"]): c for c in res["checks"]}
    assert set(checks) == {(m, s) for m in ("reduced", "fem") for s in ("fields", "pixels")}
    for (model, source), c in checks.items():
        assert c["ok"] and c["turn_deg"] == pytest.approx(360.0, abs=FIELD_TOL if source == "fields" else PIXEL_TOL)
    import imageio.v2 as iio2
    import imageio.v3 as iio
    frames = iio.imread(gif)[..., :3].astype(int)
    assert frames.shape == (FRAMES, 1000, 1200, 3)
    # not static: inside the disks (0.3-0.9 b, below the panel text) a quarter period changes most pixels
    case = load_case("paper")
    yy, xx = np.mgrid[0:500, 0:600]
    px = 250 / (1.45 * case.disk.b)
    rho = np.hypot(xx - 300, yy - 250) / px
    mask = (rho > 0.3 * case.disk.b) & (rho < 0.9 * case.disk.b) & (yy > 120)
    moved = (np.abs(frames[FRAMES // 4, :500, :600] - frames[0, :500, :600]).max(axis=-1) > 10)[mask].mean()
    assert moved > 0.3  # a quarter turn of a one-diameter wave recolours ~half the disk (static: 0)
    reader = iio2.get_reader(mp4, format="FFMPEG")
    try:
        meta = reader.get_meta_data()
        count = sum(1 for _ in reader)
    finally:
        reader.close()
    assert meta["size"] == (1200, 1000) and meta["fps"] == 20.0 and meta["codec"] == "h264"
    assert count == 2 * FRAMES


@pytest.mark.parametrize("extra, needle", [
    (["--frames", "12"], "--frames 12: expected an integer >= 24"),
    (["--fps", "0"], "--fps"),
    (["--system", "nope"], "--system"),
    (["--mode", "999", "--model", "reduced"], "--mode 999: expected a mode number 0.."),
    (["--mode", "-1"], "--mode -1"),
])
def test_cli_bad_input_is_one_line_exit_2_nothing_written(tmp_path, capsys, extra, needle):
    out = tmp_path / "o"
    argv = ["animate", "--mode", "3", "--speed", "5400", *COARSE, "--out", str(out), "--quiet", *extra]
    assert main(argv) == 2
    err = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
    assert len(err) == 1 and needle in err[0] and "Traceback" not in err[0], err
    assert not out.exists()


def test_cli_refuses_an_existing_file_as_out(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("mine")
    assert main(["animate", "--mode", "0", "--out", str(f), "--quiet"]) == 2
    assert "--out" in capsys.readouterr().err and f.read_text() == "mine"


def test_a_smaller_window_scales_the_frames():
    # render_frames(scale=...): the window relative to the still images' layout, even sides kept for ffmpeg; a
    # disk-only reduced mode (fast), 24 frames at 1 and 0.5: the frames' sides halve, the pattern still moves,
    # and the texts halve with them
    from diskxval import reduced
    modes = reduced.build(load_case("paper"), "disk", [5400.0]).solve(5400.0)
    col = an.animated_mode(modes, 2)
    full, half = (render_frames([col], 24, scale=s) for s in (1.0, 0.5))
    H, W = full[0].shape[:2]
    assert half[0].shape[:2] == (2 * round(H / 4), 2 * round(W / 4)) and half[0].shape[0] % 2 == 0
    assert np.abs(half[0].astype(int) - half[6]).mean() > 0.5

    def text_box(frame):  # the panel text's dark pixels, top left (the drawing starts lower)
        h, w = frame.shape[:2]
        dark = frame[: int(0.2 * h), : int(0.6 * w)].max(axis=2) < 80
        rows, cols = np.flatnonzero(dark.any(axis=1)), np.flatnonzero(dark.any(axis=0))
        return rows.max() - rows.min(), cols.max() - cols.min()
    # the texts shrink with the window (10 px -> 5 px fonts), so a smaller window is the same picture, not one
    # whose texts overlap: measured 0.49 and 0.51; 0.05 allows the glyphs' hinting at whole-pixel sizes
    (h1, w1), (h2, w2) = text_box(full[0]), text_box(half[0])
    assert abs(h2 / h1 - 0.5) < 0.05 and abs(w2 / w1 - 0.5) < 0.05, (h1, w1, h2, w2)


def test_a_mode_out_of_range_is_refused_before_the_fe_is_built(tmp_path, capsys, monkeypatch):
    # with both models the mode number is the reduced model's: it is checked on the reduced modes, before the FE
    # (the expensive model) is built or solved -- a typo costs no FE solve
    import diskxval.fem as fem_package
    import diskxval.compare.models as models
    def no_fe(*args, **kwargs):
        raise AssertionError("the FE was built or compared for a mode number out of range")
    monkeypatch.setattr(fem_package, "build", no_fe)
    monkeypatch.setattr(models, "compare_both", no_fe)
    out = tmp_path / "o"
    assert main(["animate", "--mode", "999", "--speed", "5400", *COARSE, "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "--mode 999: expected a mode number 0.." in err and "Traceback" not in err
    assert not out.exists()
