"""The visual loose ends of issue 25 (part 7), each with the measurement that shows it fixed.

* a mode-shape panel whose motion is round-off is drawn grey (its pixels unsaturated), not at full colour
  scale, while a panel with real motion stays coloured;
* convergence titles stay inside their figure; the error-vs-seconds figures are opt-in (``--timings``);
* trust maps: log axes for log-spaced parameters (also in 2-D and for listed values), units on the axes, the
  MAC axis without offset notation, both panels of a 2-D row over the same extent, no overlapping tick
  labels; the page's interactive figures carry the same axes, plotly.js from the page's folder, the same bytes
  twice.
"""
from __future__ import annotations

import re

import numpy as np
import pytest

from diskxval import load_case, make_modes
from diskxval.workflows.convergence import Convergence, ModeSequence
from diskxval.workflows.sweep import SweepDefinition, run_sweep
from diskxval.workflows.sweep.trustmap import trust_map_figures, write_trust_map
from diskxval.workflows.sweep.trustmap_axes import (axis_label, cell_edges, field_unit, is_log_spaced,
                                                    overlapping_ticks)
from diskxval.workflows.sweep.trustmap_interactive import trust_figures

COARSE = ["fem.element=morley", "fem.mesh_size=6e-3", "fem.n_modes=8"]


# ----------------------------------------------------------------------------- images
class _Observer:
    """DOF 0: disk ``R(r) cos 2 theta`` with the plate moving ``share`` x a (1,1) half-sine."""

    def __init__(self, case, share):
        self.case, self.share, self.ndof = case, share, 1

    def disk(self, r, t):
        a, b = self.case.disk.a, self.case.disk.b
        return (((r - a) / (b - a)) ** 2 * np.cos(2 * t) + 0j)[:, None]

    def base(self, x, y):
        p = self.case.baseplate
        return (self.share * np.sin(np.pi * x / p.La) * np.sin(np.pi * y / p.Lb) + 0j)[:, None]

    def spindle(self):
        return np.zeros((5, 1))


def _disk_mode(model, share):
    case = load_case("paper")
    return make_modes(model, "full", case, 0.0, np.array([2j * np.pi * 500.0]), np.eye(1), _Observer(case, share),
                      [[1.0, 0.0, 0.0, share]])


def _saturated(path, column: int) -> float:
    """Share of strongly coloured pixels in the plate panel (row 1) of a pair's ``column``."""
    from diskxval.workflows.image_checks import read_png
    img = read_png(path)[..., :3].astype(float)
    h, w = img.shape[:2]
    panel = img[h // 2 + 60:, column * w // 2:(column + 1) * w // 2]   # below the panel's two text lines
    hi, lo = panel.max(-1), panel.min(-1)
    sat = np.where(hi > 0, (hi - lo) / np.maximum(hi, 1e-9), 0.0)
    return float((sat > 0.3).mean())


@pytest.fixture(scope="module")
def backend():
    from diskxval.workflows import images
    ok, detail = images.rendering_available()
    if not ok:
        pytest.skip(f"off-screen rendering impossible here: {detail}")


def test_a_round_off_panel_is_drawn_grey_and_a_real_one_in_colour(backend, tmp_path):
    from diskxval.workflows import images
    red = _disk_mode("reduced", 0.0)          # the reduced plate does not move: grey already
    fem = _disk_mode("fem", 1e-7)             # the FE's plate at round-off (the mesh's asymmetry)
    p = images.render_pair(red, 0, fem, 0, tmp_path / "roundoff.png", view="top")
    assert _saturated(p, 0) < 0.002 and _saturated(p, 1) < 0.002   # measured 0 and 0 (0.2 before the fix)
    coupled = _disk_mode("fem", 0.05)         # 5 % of the mode's largest: a shape, drawn in colour
    p = images.render_pair(red, 0, coupled, 0, tmp_path / "coupled.png", view="top")
    assert _saturated(p, 1) > 0.05


# ----------------------------------------------------------------------------- convergence figures
def _study(parameter="fem.mesh_size h0 x (2, 1.41, 1), argyris"):
    modes = (ModeSequence("(0,1) disk", (), (100.3, 100.1, 100.02), 2.0, 100.0, 0.01, 100.0),
             ModeSequence("(0,2) disk", (), (200.5, 200.2, 200.04), 2.0, 200.0, 0.01, 200.0))
    return Convergence("fem", "disk", parameter, ((), (), ()), (1000, 2000, 4000), (0.11, 0.23, 0.52), 2, modes)


def test_a_long_convergence_title_stays_inside_its_figure():
    fig = _study().figure()
    fig.canvas.draw()
    box = fig.axes[0].title.get_window_extent(fig.canvas.get_renderer())
    assert box.x0 >= 0 and box.x1 <= fig.bbox.width, (box.x0, box.x1, fig.bbox.width)  # was -40 .. 800 of 768
    assert box.y1 <= fig.bbox.height


def test_timing_figures_are_opt_in(tmp_path):
    study = _study()
    assert [p.name for p in study.write_figures(tmp_path / "a", "s")] == ["s_dofs.png"]
    assert sorted(p.name for p in (tmp_path / "a").iterdir()) == ["s_dofs.png"]
    assert [p.name for p in study.write_figures(tmp_path / "b", "s", timings=True)] == ["s_dofs.png",
                                                                                       "s_seconds.png"]
    study.write_figures(tmp_path / "c", "s")
    assert (tmp_path / "a" / "s_dofs.png").read_bytes() == (tmp_path / "c" / "s_dofs.png").read_bytes()


def test_the_converge_command_writes_no_seconds_figure_unless_asked(tmp_path, capsys):
    from diskxval.workflows.cli import main
    argv = ["converge", "--case", "paper-fit", "--system", "disk", "--model", "reduced", "--modes", "3", "--quiet"]
    assert main(argv + ["--out", str(tmp_path / "c")]) == 0
    assert sorted(p.name for p in (tmp_path / "c").glob("*.png")) == ["disk_reduced_0_dofs.png"]
    assert "disk_reduced_0_seconds.png" not in capsys.readouterr().out


# ----------------------------------------------------------------------------- trust maps
@pytest.fixture(scope="module")
def sweeps():
    case = load_case("paper", COARSE)
    one = run_sweep(case, SweepDefinition.from_specs(["disk.h=0.2e-3,0.4e-3,0.8e-3"], fe="all"), "disk", workers=0,
                    n_modes=3)   # listed values with a constant ratio: log-spaced without "log:"
    two = run_sweep(case, SweepDefinition.from_specs(["disk.h=log:0.2e-3:1e-3:4", "speed=0:6000:4"], fe="every:2"),
                    "disk", workers=0, n_modes=3)   # FE on 2 x 2 of 4 x 4: its cells stop short of the grid's end
    return one, two


def test_axis_units_and_log_spacing_rules():
    assert (field_unit("baseplate.h"), field_unit("rotor.kr"), field_unit("speed_rpm")) == ("m", "N/m", "rpm")
    assert axis_label("fem.n_modes") == "fem.n_modes"   # a count: no unit to state
    assert is_log_spaced([1e6, 1e7, 1e8]) and is_log_spaced([5.0, 6.0], "log:5:6:2")
    assert not is_log_spaced([0.0, 3000.0, 6000.0]) and not is_log_spaced([1.0, 1.5, 2.0])
    assert cell_edges([1e-4, 1e-3, 1e-2], True) == pytest.approx([10 ** -4.5, 10 ** -3.5, 10 ** -2.5, 10 ** -1.5])


def test_the_1d_trust_map_has_a_log_axis_units_and_a_plain_mac_axis(sweeps):
    fig = trust_map_figures(sweeps[0])[0]
    err_ax, mac_ax = fig.axes[:2]
    assert mac_ax.get_xscale() == "log" and err_ax.get_xscale() == "log"
    assert mac_ax.get_xlabel() == "disk.h [m]" and mac_ax.get_ylabel() == "lowest MAC [-]"
    assert err_ax.get_ylabel().endswith("[%]")
    fig.canvas.draw()
    assert mac_ax.yaxis.get_offset_text().get_text() == ""   # no "+0.9987" offset notation
    assert overlapping_ticks(fig) == []


def test_2d_panels_share_the_whole_grid_extent_on_log_axes_with_units(sweeps):
    res = sweeps[1]
    fig = trust_map_figures(res)[0]
    panels = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]
    assert len(panels) >= 2
    h = np.asarray(res.definition.grid[0].values)
    want_y = tuple(cell_edges(h, True)[[0, -1]])
    for ax in panels:
        assert ax.get_yscale() == "log" and ax.get_xscale() == "linear"
        assert (ax.get_ylabel(), ax.get_xlabel()) == ("disk.h [m]", "speed [rpm]")
        assert ax.get_ylim() == pytest.approx(want_y) and ax.get_xlim() == pytest.approx((-1000.0, 7000.0))
    assert overlapping_ticks(fig) == []


def test_the_trust_map_page_is_interactive_offline_and_the_same_twice(sweeps, tmp_path):
    one, two = sweeps
    figs = dict(trust_figures(one))
    layout = figs["trust-1d"].layout
    assert layout.xaxis2.type == "log" and layout.xaxis2.title.text == "disk.h [m]"
    custom = figs["trust-1d"].data[0].customdata[0]
    assert custom[0] == "disk" and re.fullmatch(r"\(\d,\d\) disk.*", custom[3]) and custom[4] != ""
    fig2 = dict(trust_figures(two))["trust-2d-0-disk"]
    assert fig2.layout.yaxis.type == "log" and fig2.layout.xaxis.range == pytest.approx([-1000.0, 7000.0])
    write_trust_map(two, tmp_path / "a")
    write_trust_map(two, tmp_path / "b")
    page = (tmp_path / "a" / "index.html").read_text()
    assert page == (tmp_path / "b" / "index.html").read_text()
    assert 'id="trust-2d-0-disk"' in page
    assert re.findall(r"<script[^>]*\bsrc\s*=\s*['\"]([^'\"]+)", page) == ["plotly.min.js"]   # beside the page
    assert (tmp_path / "a" / "plotly.min.js").stat().st_size > 1_000_000
    assert '<a href="trust_2d_0.png"><img src="trust_2d_0.png"' in page


@pytest.mark.parametrize("name", ["diskxval.workflows.sweep.trustmap_axes",
                                  "diskxval.workflows.sweep.trustmap_interactive", "diskxval.workflows.images",
                                  "diskxval.workflows.convergence"])
def test_docstring_examples(name):
    import doctest
    import importlib
    res = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert res.attempted > 0 and res.failed == 0
