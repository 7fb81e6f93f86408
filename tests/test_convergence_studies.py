"""Convergence studies on real models: the reported orders match theory."""
import math

import numpy as np

from diskxval.workflows.cli import main
from diskxval.workflows.convergence import run_convergence
from diskxval.case import load_case
from diskxval.exact import annulus_frequency


def _exact(case):
    return lambda lab: annulus_frequency(case.disk, lab.n, lab.s) if lab.part == "disk" else None


def test_morley_eigenvalues_converge_at_order_two():
    # Morley: eigenvalue error O(h^2) (conforming-in-the-limit, Rannacher 1979); on the mesh ladder
    # the observed order of the lowest disk modes sits within 2 +- 0.5 (pre-asymptotic scatter)
    case = load_case("paper")
    h0 = 3e-3
    study = run_convergence(case, "disk", "fem", [["fem.element=morley", f"fem.mesh_size={h0 * f!r}"]
                                                  for f in (1.0, 0.71, 0.5)], n_track=7, exact=_exact(case))
    orders = [m.order for m in study.modes if math.isfinite(m.order)]
    assert len(orders) >= 5
    assert abs(float(np.median(orders)) - 2) < 0.5
    # Richardson moves every tracked value towards the exact one
    for m in study.modes:
        assert abs(m.extrapolated - m.exact) < abs(m.values[-1] - m.exact)


def test_reduced_radial_basis_converges_spectrally():
    # Jacobi radial basis: the error falls faster than any power of S; from S = 2 to S = 12 it drops
    # by more than five orders of magnitude for the lowest modes (4e-2 -> 6e-8 measured)
    case = load_case("paper")
    study = run_convergence(case, "disk", "reduced", [[f"reduced.radial={s}"] for s in (2, 4, 8, 12)], n_track=5,
                            exact=_exact(case))
    for m in study.modes:
        err = m.error_to_exact
        assert all(e1 < e0 for e0, e1 in zip(err, err[1:]))
        assert err[-1] < 1e-5 * err[0]


def test_converge_and_shapes_commands_write_their_files(tmp_path, capsys):
    assert main(["converge", "--case", "paper-fit", "--system", "disk", "--model", "reduced", "--modes", "3",
                 "--out", str(tmp_path / "c"), "--quiet"]) == 0
    assert (tmp_path / "c" / "disk_reduced_0.json").is_file()
    assert (tmp_path / "c" / "disk_reduced_0_dofs.png").is_file()
    assert main(["shapes", "--case", "paper-fit", "--system", "disk", "--model", "reduced", "--count", "2",
                 "--out", str(tmp_path / "s"), "--quiet"]) == 0
    assert len(list((tmp_path / "s").glob("*.png"))) == 2


def _study(values_by_label, dofs, exact=None):
    from diskxval.workflows.convergence import Convergence, ModeSequence
    modes = tuple(ModeSequence(lab, (), tuple(v), 2.0, float(v[-1]), 0.0, exact) for lab, v in values_by_label)
    return Convergence("fem", "disk", "fem.mesh_size", tuple(() for _ in dofs), tuple(dofs),
                       tuple(0.01 * d for d in dofs), 2, modes)


def _overlapping(texts, renderer):
    boxes = [t.get_window_extent(renderer) for t in texts if t.get_visible() and t.get_text()]
    return [(a, b) for i, a in enumerate(boxes) for b in boxes[i + 1:] if a.overlaps(b)]


def test_convergence_plot_ticks_readable_and_legend_only_for_drawn_lines(tmp_path):
    import matplotlib.colors as mcolors
    from matplotlib.figure import Figure
    from diskxval.workflows.image_checks import read_png
    # the report's FE-disk ladder (1138, 1599, 2801 DOFs: less than half a decade) and a cos/sin pair;
    # two modes equal their reference on every rung (error zero: nothing to draw on a log axis)
    dofs = (1138, 1599, 2801)
    study = _study([("(0,1) disk standing", (1030.0, 1020.0, 1013.0)), ("(0,1) disk standing", (1031.0, 1021.0, 1014.0)),
                    ("(0,0) disk", (1018.0, 1013.0, 1008.0)), ("(0,2) disk standing", (1000.0, 1000.0, 1000.0)),
                    ("(0,3) disk standing", (1000.0, 1000.0, 1000.0))], dofs, exact=1000.0)
    fig = study.figure()
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    ax = fig.axes[0]
    # no two tick labels on either axis overlap (their rendered boxes)
    assert not _overlapping(ax.get_xticklabels() + ax.get_xticklabels(minor=True), r)
    assert not _overlapping(ax.get_yticklabels() + ax.get_yticklabels(minor=True), r)
    # ... which matplotlib's default log ticks do on this ladder (the old figure): the check can fail
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    old = Figure(figsize=(6.4, 4.6))
    FigureCanvasAgg(old)
    oax = old.subplots()
    oax.loglog(dofs, [3e-2, 2e-2, 1.3e-2])
    old.tight_layout()
    old.canvas.draw()
    assert _overlapping(oax.get_xticklabels() + oax.get_xticklabels(minor=True), old.canvas.get_renderer())
    # legend: one entry per drawn label (the pair shares one, "x2"), none for the undrawn modes,
    # which are named under the axes instead
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert texts == ["(0,1) disk standing x2", "(0,0) disk"]
    assert any("(0,2) disk standing, (0,3) disk standing" in t.get_text() for t in fig.texts)
    # image content: every legend colour is present in the plot area outside the legend box (drawn),
    # and the number of distinct line colours there equals the number of legend entries
    study.plot(tmp_path / "conv.png")
    img = read_png(tmp_path / "conv.png")
    H = img.shape[0]
    scale = img.shape[1] / fig.bbox.width
    x0, y0, x1, y1 = (ax.get_window_extent(r).extents * scale).round().astype(int)
    lx0, ly0, lx1, ly1 = (ax.get_legend().get_window_extent(r).extents * scale).round().astype(int)
    area = np.zeros(img.shape[:2], bool)
    area[H - y1:H - y0, x0:x1] = True
    area[H - ly1:H - ly0, lx0:lx1] = False
    colours = [mcolors.to_rgb(h.get_color()) for h in ax.get_legend().legend_handles]
    for c in colours:
        near = np.abs(img - np.array(c)).max(axis=2) < 0.02
        assert (near & area).sum() > 50  # measured > 400 pixels of each line
    for k in range(len(colours), 10):  # no other line colour of the cycle is drawn
        assert ((np.abs(img - np.array(mcolors.to_rgb(f"C{k}"))).max(axis=2) < 0.02) & area).sum() == 0
    import matplotlib.pyplot as plt
    plt.close(fig)
