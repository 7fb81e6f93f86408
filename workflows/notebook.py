"""What every result of the Python API shares: its JSON text (the CLI's ``--json``), and its notebook view.

:class:`ResultMixin` gives a result with ``to_dict()`` and ``html()`` its ``to_json()`` (the bytes the command's
``--json`` prints, final newline included: the CLI prints this very text) and ``_repr_html_`` (Jupyter).  The
HTML pieces are small and self-contained: :func:`table` (cells marked ``ok``/``bad`` against a check's
tolerance), :func:`pairs_table` (paired modes with their error and MAC), :func:`figure_img` (a figure as an
inline base64 PNG) and :func:`page` (one block with its own style, no external files).

Example
-------
>>> t = pairs_table([{"label": "(0,1) disk", "f_a": 427.9, "f_b": 427.8, "error_pct": 0.02, "mac": 0.999}],
...                 ("reduced", "fem"), error_tol_pct=1.0, mac_tol=0.1)
>>> "dx-ok" in t and "(0,1) disk" in t and "<table" in t
True
>>> json_text({"a": 1.0, "timings": {"solve_s": 0.1}})
'{\\n  "a": 1.0\\n}'
"""
from __future__ import annotations

import base64
import html
import io
import json
import math

from diskxval.io import split_timings

#: the style of every result's HTML block (scoped to it: a notebook's other cells are left alone)
STYLE = (".dx-result table{border-collapse:collapse;font-size:85%;margin:0.4em 0}"
         ".dx-result td,.dx-result th{border:1px solid #ccc;padding:2px 6px;text-align:right}"
         ".dx-result th{background:#f0f0f0}.dx-result td.dx-text{text-align:left}"
         ".dx-result td.dx-ok{background:#e3f3e3}.dx-result td.dx-bad{background:#f8dcdc;font-weight:bold}"
         ".dx-result caption{text-align:left;font-style:italic}.dx-result img{max-width:100%}")


def json_text(data, timings: bool = False) -> str:
    """JSON text; wall-clock times left out unless asked for (identical inputs, identical bytes)."""
    return json.dumps(data if timings else split_timings(data)[0], indent=2)


class ResultMixin:
    """``to_json`` and ``_repr_html_`` of a result with ``to_dict()`` and ``html()``."""

    def to_json(self, timings: bool = False) -> str:
        """The command's ``--json`` output, byte for byte (final newline included).

        Parameters
        ----------
        timings : bool
            Keep the wall-clock times (``modes --json --timings``); left out by default, so identical inputs
            give identical text.

        Returns
        -------
        str
        """
        return json_text(self.to_dict(), timings) + "\n"

    def _repr_html_(self) -> str:
        return self.html()


def fmt(value, spec: str = ".4g") -> str:
    """``value`` formatted, ``-`` for None or a non-finite number."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    return format(value, spec) if isinstance(value, (int, float)) else str(value)


def mark(value, limit, worse_above: bool = True) -> str:
    """``"ok"`` or ``"bad"``: ``value`` against a check's ``limit`` (``""`` when either is missing)."""
    if value is None or limit is None or (isinstance(value, float) and not math.isfinite(value)):
        return ""
    return "bad" if (value > limit if worse_above else value < limit) else "ok"


def table(header, rows, marks=None, caption: str = "", text_columns=(0,)) -> str:
    """An HTML table; ``marks[i][j]`` (``"ok"``, ``"bad"`` or ``""``) colours cell ``(i, j)``.

    Parameters
    ----------
    header : sequence of str
    rows : sequence of sequence
        Cells, already formatted (escaped here).
    marks : sequence of sequence of str, optional
    caption : str
    text_columns : sequence of int
        Columns aligned left (names, labels).

    Returns
    -------
    str
    """
    head = "".join(f"<th>{html.escape(str(h))}</th>" for h in header)
    body = []
    for i, row in enumerate(rows):
        cells = []
        for j, c in enumerate(row):
            cls = [f"dx-{marks[i][j]}"] if marks and marks[i][j] else []
            cls += ["dx-text"] if j in text_columns else []
            attr = f" class='{' '.join(cls)}'" if cls else ""
            cells.append(f"<td{attr}>{html.escape(str(c))}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    cap = f"<caption>{html.escape(caption)}</caption>" if caption else ""
    return f"<table>{cap}<thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>"


def pairs_table(pairs, names=("reduced", "fem"), error_tol_pct=None, mac_tol=None, caption: str = "",
                unit: str = "Hz", spec: str = ".2f", first: str = "mode") -> str:
    """Paired modes: label, both frequencies, the error (against ``error_tol_pct``) and the MAC (against
    ``1 - mac_tol``), as a check of validate judges them.

    Parameters
    ----------
    pairs : sequence of dict
        ``label``, ``f_a``, ``f_b``, ``error_pct``, ``mac`` (None where a side has no partner), ``note`` optional.
    names : (str, str)
        The two sides, for the headers.
    error_tol_pct, mac_tol : float, optional
    caption : str
    unit, spec : str
        The values' unit and format (frequencies by default).
    first : str
        The first column's header.

    Returns
    -------
    str
    """
    mac_floor = None if mac_tol is None else 1.0 - mac_tol
    rows, marks = [], []
    for p in pairs:
        err = p.get("error_pct")
        rows.append([p.get("label", ""), fmt(p.get("f_a"), spec), fmt(p.get("f_b"), spec), fmt(err, "+.3f"),
                     fmt(p.get("mac"), ".4f"), p.get("note") or ""])
        marks.append(["", "", "", mark(None if err is None else abs(err), error_tol_pct),
                      mark(p.get("mac"), mac_floor, worse_above=False), ""])
    tol = []
    if error_tol_pct is not None:
        tol.append(f"|error| <= {error_tol_pct:g} %")
    if mac_floor is not None:
        tol.append(f"MAC >= {mac_floor:g}")
    cap = caption + (f" (green: {', '.join(tol)})" if tol else "")
    return table([first, f"{names[0]} [{unit}]", f"{names[1]} [{unit}]", "error [%]", "MAC", "note"], rows, marks, cap,
                 text_columns=(0, 5))


def figure_png(fig, dpi: int = 80) -> bytes:
    """The figure as PNG bytes (no metadata: identical figures, identical bytes)."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, metadata={"Software": None})
    return buf.getvalue()


def png_img(png: bytes, alt: str = "figure") -> str:
    """An ``<img>`` holding ``png`` inline (base64): the HTML needs no file beside it."""
    return f"<img alt='{html.escape(alt)}' src='data:image/png;base64,{base64.b64encode(png).decode('ascii')}'>"


def figure_img(fig, alt: str = "figure", dpi: int = 80) -> str:
    """:func:`png_img` of a matplotlib figure."""
    return png_img(figure_png(fig, dpi), alt)


def page(title: str, *parts: str) -> str:
    """One result's HTML block: a heading, then ``parts`` (tables, figures, paragraphs)."""
    return (f"<div class='dx-result'><style>{STYLE}</style><h4>{html.escape(title)}</h4>" + "".join(parts)
            + "</div>")


def paragraph(text: str) -> str:
    return f"<p>{html.escape(text)}</p>"


def png_figure(png: bytes):
    """A matplotlib Figure showing a PNG at its own size (for a picture only a drawing function writes)."""
    from matplotlib.image import imread
    from .figure_agg import subplots
    img = imread(io.BytesIO(png), format="png")
    dpi = 100
    fig, ax = subplots(figsize=(img.shape[1] / dpi, img.shape[0] / dpi), dpi=dpi)
    fig.subplots_adjust(0, 0, 1, 1)
    ax.imshow(img)
    ax.set_axis_off()
    return fig
