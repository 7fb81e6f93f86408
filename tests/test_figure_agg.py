"""workflows.figure_agg: pyplot-free figures, and a tight layout that leaves nothing for ``savefig`` to redo."""
import io

import numpy as np

from diskxval.workflows.figure_agg import subplots, tight_layout


def _figure():
    # log axes with a title and a two-line label: the text extents decide the layout
    fig, ax = subplots(figsize=(4.0, 3.0), dpi=80)
    ax.loglog([10, 100, 1000], [1e-2, 1e-4, 1e-7], "o-", label="a")
    ax.set_title("a title\non two lines")
    ax.set_ylabel("relative error")
    ax.legend()
    return fig


def _png_and_draws(fig) -> tuple:
    draws = []
    original = type(fig).draw

    def counted(self, renderer):
        draws.append(renderer)
        return original(self, renderer)
    fig.draw = counted.__get__(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", metadata={"Software": None})
    return buf.getvalue(), len(draws)


def test_tight_layout_same_parameters_and_pixels_from_one_draw():
    mine, theirs = _figure(), _figure()
    tight_layout(mine, rect=(0, 0.05, 1, 1))
    theirs.tight_layout(rect=(0, 0.05, 1, 1))
    params = ("left", "right", "bottom", "top", "wspace", "hspace")
    # the same subplot parameters as matplotlib's own tight_layout, to the last bit (the same engine computes them)
    assert [getattr(mine.subplotpars, k) for k in params] == [getattr(theirs.subplotpars, k) for k in params]
    assert mine.subplotpars.left > 0.1  # the y label moved the axes in: a layout was made at all
    assert mine.get_layout_engine() is None
    png_mine, n_mine = _png_and_draws(mine)
    png_theirs, n_theirs = _png_and_draws(theirs)
    assert png_mine == png_theirs
    # savefig draws a figure with a (placeholder) layout engine twice: once to lay it out, once to save it
    assert (n_mine, n_theirs) == (1, 2)


def test_convergence_figure_laid_out_at_the_png_dpi(tmp_path):
    from diskxval.workflows.convergence import FIGURE_DPI
    from diskxval.workflows.image_checks import read_png
    from test_convergence_studies import _study
    study = _study([("(0,2) disk standing", (1010.0, 1002.0, 1000.5))], (1138, 1599, 2801), exact=1000.0)
    fig = study.figure()
    # measured where drawn: the text extents tight_layout used are those of the PNG (one mathtext parse per label)
    assert fig.dpi == FIGURE_DPI and fig.get_layout_engine() is None
    study.plot(tmp_path / "c.png")
    img = read_png(tmp_path / "c.png")
    assert img.shape[:2] == (round(4.6 * FIGURE_DPI), round(6.4 * FIGURE_DPI))
    assert np.ptp(img) > 0.5  # drawn, not blank
