"""``diskxval correlate``: a modal test beside both models -- tables, MAC plots, the report section.

The test file (UFF or CSV, geometry TOML beside it) is read and mapped first, so a bad file stops the
command (exit 2) before any model is built or any file written.  Then both models are solved at the
test's speed and paired with the test on its DOFs (:mod:`measured.correlation`).  Written into
``--out`` (default ``reports/<case>/correlate/``), each file atomically: ``correlate.json`` (what
``--json`` prints), ``correlate.md`` (the report section), ``correlate.txt``, ``mac_reduced.png``,
``mac_fem.png`` and ``automac_test.png``.

A test of FRFs (UFF datasets 58 or the FRF CSV, docs/measured_forced.md) is first identified (LSCF poles, the stable
ones chosen automatically, LSFD residues: :mod:`measured.frf_ident`; ``--band``, ``--max-order``) and then
correlated exactly as measured modes; it adds ``stability.png`` (the stability diagram), ``frf_overlay.png`` (the
test's and the models' FRFs at the test's DOFs, ``--overlay``), ``frf_overlay.csv`` and, in the JSON, the
identification (under ``test``) and the overlay's FRAC per DOF, CSAC and CSF (``frf_overlay``).

Example
-------
>>> from diskxval.workflows.cli import main
>>> from diskxval.measured import SYNTHETIC
>>> import tempfile
>>> main(["correlate", "--test", str(SYNTHETIC), "--system", "disk", "--set", "fem.element=morley",
...       "--set", "fem.mesh_size=4e-3", "--out", tempfile.mkdtemp(), "--quiet", "--json"])  # doctest: +ELLIPSIS
{...
0
"""
from __future__ import annotations

import json
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from diskxval.errors import CaseError
from diskxval.io import OwnedFolder, atomic_path, atomic_write_text, check_out_dir
from diskxval.progress import Progress

from .args import case_from_args, check_input, check_sizes, number
from .notebook import ResultMixin
from .figure_agg import tight_layout

MODELS = ("reduced", "fem")


def _plot_mac(mac, f_rows, f_cols, title, xlabel, ylabel, path) -> Path:
    from .figure_agg import subplots  # no pyplot: the caller's backend and figure list are untouched
    fig, ax = subplots(figsize=(1.2 + 0.42 * len(f_cols), 1.2 + 0.42 * len(f_rows)), dpi=110)
    im = ax.imshow(mac, vmin=0, vmax=1, cmap="viridis", origin="upper")
    ax.set_xticks(range(len(f_cols)), [f"{f:.0f}" for f in f_cols], rotation=90, fontsize=7)
    ax.set_yticks(range(len(f_rows)), [f"{f:.0f}" for f in f_rows], fontsize=7)
    for i in range(mac.shape[0]):
        for j in range(mac.shape[1]):
            if mac[i, j] >= 0.1:
                ax.text(j, i, f"{mac[i, j]:.2f}", ha="center", va="center", fontsize=5,
                        color="black" if mac[i, j] > 0.6 else "white")
    ax.set_xlabel(xlabel, fontsize=8)
    ax.set_ylabel(ylabel, fontsize=8)
    ax.set_title(title, fontsize=8)
    fig.colorbar(im, ax=ax, fraction=0.046, pad=0.04)
    tight_layout(fig)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, metadata={"Software": None})
    return Path(path)


def mac_figures(cor, data: dict, folder, files: dict) -> list:
    """The cross-MAC figure of the test against each model (the model's modes up to
    ``measured.correlation.CROSS_MAC_BAND`` x the test's highest frequency) and the test AutoMAC.

    Parameters
    ----------
    cor : measured.correlation.Correlation
    data : dict
        ``cor.to_dict()`` (its ``cross_mac_model_index`` picks each model's columns).
    folder : Path
    files : dict
        File name per model name and for ``"automac"``.

    Returns
    -------
    list of Path
        The written figures, the models' first, then the AutoMAC.
    """
    ft = cor.test.modes.frequency_hz
    paths = []
    for name, cmp in cor.comparisons.items():
        cols = data[name]["cross_mac_model_index"]
        paths.append(_plot_mac(cmp.mac[:, cols], ft, cmp.modes_b.frequency_hz[cols], f"cross-MAC test vs {name} "
                               "(test DOFs)", f"{name} [Hz]", "test [Hz]", Path(folder) / files[name]))
    paths.append(_plot_mac(cor.automac, ft, ft, "test AutoMAC", "test [Hz]", "test [Hz]", Path(folder) / files["automac"]))
    return paths


def result_dict(cor, overlay=None) -> dict:
    """The JSON of the command: the correlation's, and the FRF overlay's summary for a test of FRFs."""
    data = cor.to_dict()
    if overlay is not None:
        data["frf_overlay"] = overlay.to_dict()
    return data


def write_outputs(cor, out: Path, rows=None, overlay=None) -> list:
    """Write JSON, the report section, the text table and the MAC plots (and for a test of FRFs the stability
    diagram and the overlay); return the paths."""
    out = Path(out)
    data = result_dict(cor, overlay)
    rows = model_rows(cor) if rows is None else rows
    models_md = models_table(cor, "md", rows)
    paths = [atomic_write_text(out / "correlate.json", json.dumps(data, indent=2) + "\n"),
             atomic_write_text(out / "correlate.txt", cor.table("text") + "\n\n" + models_table(cor, "text", rows)
                               + "\n")]
    paths += mac_figures(cor, data, out, {**{n: f"mac_{n}.png" for n in cor.comparisons}, "automac": "automac_test.png"})
    s = data["test"]
    lines = [f"## Test-analysis correlation: {Path(s['file']).name}", "",
             f"Test `{s['file']}` ({s['format']}, {s['units']}): {s['nodes']} nodes, {s['dofs']} DOFs on system "
             f"{data['system']} (disk {s['dofs_by_part']['disk']}, baseplate {s['dofs_by_part']['base']}, "
             f"spindle {s['dofs_by_part']['spindle']}), {len(s['modes'])} modes, {data['speed_rpm']:g} rpm. "
             f"Paired on the test DOFs ({cor.test.grid.weighting} weights) with the case's gates "
             f"(MAC >= {next(iter(cor.comparisons.values())).settings['mac_floor']:g}).", ""]
    if s["unmapped_points"] or s["off_system_points"]:
        lines += [f"Points left out: on no part {s['unmapped_points'] or 'none'}; on parts outside the system "
                  f"{s['off_system_points'] or 'none'}.", ""]
    lines += [cor.table("md"), ""]
    if models_md:
        lines += ["The two models paired on the standard grid, with the test's frequency in the experiment column:",
                  "", models_md, ""]
    for name in cor.comparisons:
        d = data[name]
        miss = [f"{u['label']} at {u['frequency_hz']:.1f} Hz ({u['side']} #{u['index']})" for u in d["unpaired"]]
        lines.append(f"- {name}: {d['summary']['n_pairs']} pairs, largest |error| "
                     f"{_fmt(d['summary']['max_abs_error_pct'], '.2f')} %, lowest MAC {_fmt(d['summary']['min_mac'], '.3f')}; "
                     f"unpaired: {'; '.join(miss) or 'none'}.")
    lines += [f"- Test AutoMAC: largest off-diagonal {data['automac_max_offdiag']:.3f} (near 1: these sensors "
              "cannot tell two modes apart).", ""]
    lines += [f"![cross-MAC {n}](mac_{n}.png)" for n in cor.comparisons] + ["![test AutoMAC](automac_test.png)", ""]
    if cor.test.frf is not None:
        paths += frf_outputs(cor.test.frf.identification, overlay, out)
        lines += frf_lines(cor.test.frf.identification, overlay)
    paths.insert(1, atomic_write_text(out / "correlate.md", "\n".join(lines)))
    return paths


def frf_outputs(ident, overlay, out: Path) -> list:
    """``stability.png``, and with an overlay ``frf_overlay.png`` and ``frf_overlay.csv`` (frequency, then re, im,
    |H| of the test and each model per DOF)."""
    from diskxval.measured.frf_plots import overlay_figure, save_png, stability_figure
    from .frf import write_complex_csv
    paths = [save_png(stability_figure(ident), out / "stability.png")]
    if overlay is not None:
        paths.append(save_png(overlay_figure(overlay), out / "frf_overlay.png"))
        cols = {f"test {n}": overlay.measured[k] for k, n in enumerate(overlay.names)}
        cols.update({f"{m} {n}": H[k] for m, H in overlay.models.items() for k, n in enumerate(overlay.names)})
        write_complex_csv(out / "frf_overlay.csv", "frequency_hz", overlay.lines_hz, cols)
        paths.append(out / "frf_overlay.csv")
    return paths


def frf_lines(ident, overlay) -> list:
    """The report's paragraphs on the identification and the overlay (markdown lines)."""
    d = ident.to_dict()
    scale = (f"mass-normalised (driving point {d['driving_point']})" if d["mass_normalised"] else
             "to a common factor (no driving point)")
    lines = ["### Identification of the FRFs", "",
             f"{len(d['modes'])} modes from {d['points']} FRFs ({d['kind']}, fixed DOF {d['fixed_dof']}, roving "
             f"{d['roving']}): {d['method']}, orders up to {2 * d['max_order']} over {d['band_hz'][0]:g}-"
             f"{d['band_hz'][1]:g} Hz ({d['lines']} lines); the modes and residual terms rebuild the FRFs with FRAC >= "
             f"{d['synthesis_frac_min']:.4f}; shapes {scale}.",
             "", "| mode | frequency [Hz] | damping [%] | stable in orders | from order |", "|---|---|---|---|---|"]
    lines += [f"| {m['mode_id']} | {m['frequency_hz']:.2f} | {100 * m['damping_ratio']:.3f} | {m['stable_orders']} | "
              f"{m['first_order']} |" for m in d["modes"]]
    lines += ["", "![stability diagram](stability.png)", ""]
    if overlay is None:
        return lines + ["No FRF overlay (--overlay none, or the fixed DOF lands on no part of the system).", ""]
    o = overlay.to_dict()
    names = list(o["models"])
    lines += ["### Test and model FRFs at the test's DOFs", "",
              f"{o['kind']} [{o['units']}], {o['lines']} lines in {o['band_hz'][0]:g}-{o['band_hz'][1]:g} Hz; "
              + "; ".join(f"{m}: {o['models'][m]['damping']}" for m in names) + ".", "",
              "| DOF | " + " | ".join(f"FRAC {m}" for m in names) + " |", "|---|" + "---|" * len(names)]
    lines += [f"| {p} | " + " | ".join(f"{o['models'][m]['frac'][p]:.4f}" for m in names) + " |" for p in overlay.names]
    lines += [""] + [f"- {m}: lowest FRAC {v['frac_min']:.4f}, CSAC lowest {v['csac_min']:.4f} (median "
                     f"{v['csac_median']:.4f}), CSF lowest {v['csf_min']:.4f} (median {v['csf_median']:.4f})."
                     for m, v in o["models"].items()]
    return lines + ["", "![FRF overlay](frf_overlay.png)", ""]


def model_rows(cor) -> list:
    """Reduced-vs-FE table rows (standard grid, modes near the test band) with the test's experiment column.

    Both models are cut at 1.5 x the test's highest frequency before pairing (cheaper, and a partner just
    above the shown band is still there); rows are shown up to 1.25 x.  Empty without both models.
    """
    from diskxval.compare.run import compare_modes
    from diskxval.measured.correlation import fill_experiment
    if not {"reduced", "fem"} <= set(cor.comparisons):
        return []
    top = float(cor.test.modes.frequency_hz.max())
    red, fe = (cor.comparisons[n].modes_b for n in ("reduced", "fem"))
    keep_r, keep_f = (np.flatnonzero(m.frequency_hz <= 1.5 * top) for m in (red, fe))
    rows = compare_modes(red.select(keep_r), fe.select(keep_f), cor.case).rows(reference=False)
    for r in rows:  # indices back to the full mode sets the correlation paired
        r["a_index"] = None if r["a_index"] is None else int(keep_r[r["a_index"]])
        r["b_index"] = None if r["b_index"] is None else int(keep_f[r["b_index"]])
    fill_experiment(rows, cor)
    return [r for r in rows if min(f for f in (r["f_a"], r["f_b"]) if f is not None) <= 1.25 * top]


def models_table(cor, fmt: str, rows=None) -> str:
    """:func:`model_rows` rendered (``text``, ``md``, ...); "" without both models."""
    from diskxval.compare.tables import render
    rows = model_rows(cor) if rows is None else rows
    if not rows:
        return ""
    m = cor.comparisons["reduced"].modes_b
    return render(rows, fmt, "reduced", "fem", f"reduced vs fem, system {m.system}, {m.speed_rpm:g} rpm; "
                  "experiment from the test")


def _fmt(v, f):
    return "-" if v is None else format(v, f)


def run_correlate(case, system: str, test_path, geometry=None, weighting: str = "unit", models=MODELS,
                  progress: Progress | None = None, identification=None, built: dict | None = None):
    """Load the test (identifying a test of FRFs with ``identification``, :class:`measured.frf_ident.IdentSettings`),
    solve the models at its speed and correlate; returns a :class:`Correlation`.  ``built``: a dict that receives
    each built model (for the FRF overlay)."""
    from diskxval.compare.models import build_model
    from diskxval.measured.correlation import correlate
    from diskxval.measured.source import load_test
    progress = progress or Progress(True)
    with progress.step(f"test {Path(test_path).name}: read (a test of FRFs: identify)"):
        test = load_test(test_path, case, system, geometry, weighting, identification)
    try:
        case.omega(test.modes.speed_rpm)
    except CaseError as exc:   # the speed came from the geometry TOML: name it
        raise CaseError(f"{test.geometry.source}: speed_rpm: {exc}") from None
    solved = {}
    built = {} if built is None else built
    for name in models:
        with progress.step(f"{name} {system}: build and solve at {test.modes.speed_rpm:g} rpm"):
            built[name] = build_model(case, system, name, progress, [test.modes.speed_rpm])
            solved[name] = built[name].solve(test.modes.speed_rpm)
    return correlate(test, solved, case)


#: ``--overlay`` -> the models whose FRFs are overlaid
OVERLAY = {"reduced": ("reduced",), "fem": ("fem",), "both": MODELS, "none": ()}


def overlay_damping(spec: str, case, test=None):
    """``--overlay-damping``: ``identified`` (the median of the test's identified damping ratios as a modal ratio on
    every mode), ``case`` (the case's ``[damping]``) or :func:`diskxval.receptance.parse_damping`'s forms.
    Without ``test`` only checks the spec (before any work) and returns None for ``identified``."""
    from diskxval.receptance import Damping, parse_damping
    if spec == "identified":
        return None if test is None else Damping(zeta=float(np.median(test.modes.damping_ratio)))
    if spec == "case":
        from diskxval.receptance import damping_of
        return damping_of(case.damping)
    return parse_damping(spec, "--overlay-damping")


def run_frf_overlay(cor, case, built: dict, overlay: str, spec: str, lines: int, progress: Progress):
    """The overlay of a test of FRFs with the ``overlay`` models (``--overlay``), damped by ``spec``
    (``--overlay-damping``) on at most ``lines`` lines; None for measured modes, ``none``, or a fixed DOF on no part
    of the system (which is said as a warning)."""
    from diskxval.measured.frf_overlay import run_overlay
    test = cor.test
    names = OVERLAY[overlay]
    if test.frf is None or not names:
        return None
    if test.frf.fixed is None:
        warnings.warn(f"{test.data.source}: the fixed DOF {test.frf.measured.fixed_name} is a rotation or on no part of "
                      f"system {test.modes.system}: no FRF overlay", CorrelateWarning, stacklevel=2)
        return None
    d = overlay_damping(spec, case, test)
    with progress.step(f"FRF overlay: {', '.join(names)} at {test.grid.size} DOFs"):
        return run_overlay(case, test, {m: d for m in names}, built, lines)


class CorrelateWarning(UserWarning):
    """Test points left out, or no FRF overlay: the correlation ran, on less than the file holds."""


def correlate_test(case, system: str, test, geometry=None, weighting: str = "unit", band=None, max_order: int = 40,
                   overlay: str = "reduced", overlay_spec: str = "identified", overlay_lines: int = 400,
                   progress: Progress | None = None) -> "CorrelateResult":
    """``correlate``'s work: check the inputs, read (and identify) the test, solve both models, correlate, overlay.

    Parameters
    ----------
    case : Case
    system : str
    test : str or Path
    geometry, weighting, band, max_order, overlay, overlay_spec, overlay_lines
        ``--geometry``, ``--weighting``, ``--band``, ``--max-order``, ``--overlay``, ``--overlay-damping``,
        ``--overlay-lines``.
    progress : Progress, optional

    Returns
    -------
    CorrelateResult
    """
    from diskxval.measured.frf_ident import IdentSettings, parse_band
    from .validate_text import tolerance
    check_input(test, "--test", "a UFF (.uff, .unv, .uf) or CSV modal test")
    check_input(geometry, "--geometry", "the test's geometry TOML")
    case.check_system(system)
    if overlay not in OVERLAY:
        raise CaseError(f"--overlay {overlay!r}: expected one of {', '.join(OVERLAY)}")
    check_sizes(case, (system,), MODELS)
    ident = IdentSettings(parse_band(band) if band is not None else None, max_order)
    overlay_damping(overlay_spec, case)          # a bad spec stops the command before any work
    built, progress = {}, progress or Progress(True)
    cor = run_correlate(case, system, test, geometry, weighting, progress=progress, identification=ident,
                        built=built)
    frf = run_frf_overlay(cor, case, built, overlay, overlay_spec, overlay_lines, progress)
    s = cor.test.summary()
    if s["unmapped_points"]:
        warnings.warn(f"{test}: points on no part of the case were left out: "
                      f"{', '.join(map(str, s['unmapped_points']))}", CorrelateWarning, stacklevel=2)
    if s["off_system_points"]:
        warnings.warn(f"{test}: points on parts outside system {system} were left out: "
                      f"{', '.join(map(str, s['off_system_points']))}", CorrelateWarning, stacklevel=2)
    return CorrelateResult(cor, frf, tuple(model_rows(cor)),
                           (tolerance(case, "test_reduced_pct"), tolerance(case, "test_mac")))


@dataclass(frozen=True)
class CorrelateResult(ResultMixin):
    """``dx.correlate``: the :class:`~diskxval.measured.correlation.Correlation`, the FRF overlay (a test of FRFs),
    the reduced-vs-FE rows with the test's column, and validate's ``(test_reduced_pct, test_mac)`` tolerances."""
    correlation: object = field(repr=False)
    overlay: object = field(default=None, repr=False)
    rows: tuple = field(default=(), repr=False)
    tolerances: tuple = (None, None)

    def to_dict(self) -> dict:
        return result_dict(self.correlation, self.overlay)

    def to_json(self, timings: bool = False) -> str:
        return json.dumps(self.to_dict(), indent=2) + "\n"

    def summary(self) -> str:
        """What ``diskxval correlate`` prints: the test-analysis table, the models' table, the unpaired modes."""
        cor = self.correlation
        lines = [cor.table("text"), "", models_table(cor, "text", list(self.rows))]
        if cor.test.frf is not None:
            lines.append(frf_summary(cor.test.frf.identification, self.overlay))
        lines += [f"unpaired ({name}, {u['side']} #{u['index']}, {u['frequency_hz']:.1f} Hz {u['label']}): "
                  f"{u['reason']}" for name in cor.comparisons for u in cor.model_dict(name)["unpaired"]]
        return "\n".join(lines)

    def pairs(self, model: str) -> list:
        """The test's modes paired with one model's (``test_hz`` against ``model_hz``)."""
        return self.correlation.model_dict(model)["pairs"]

    def to_dataframe(self):
        """One row per test-model pair, for every model."""
        import pandas as pd
        return pd.DataFrame([{"model": m, **p} for m in self.correlation.comparisons for p in self.pairs(m)])

    def plot(self):
        """The cross-MAC of the test against each model on the test DOFs (the figures ``save`` writes)."""
        from .figure_agg import subplots
        cor, data = self.correlation, self.to_dict()
        fig, axes = subplots(1, len(cor.comparisons), figsize=(5 * len(cor.comparisons), 4), squeeze=False)
        for ax, (name, cmp) in zip(axes[0], cor.comparisons.items()):
            im = ax.imshow(cmp.mac[:, data[name]["cross_mac_model_index"]], vmin=0, vmax=1, cmap="viridis")
            ax.set(title=f"cross-MAC test vs {name}", xlabel=f"{name} mode", ylabel="test mode")
            fig.colorbar(im, ax=ax, fraction=0.046, pad=0.04)
        tight_layout(fig)
        return fig

    def save(self, folder) -> list:
        """``correlate.json``, ``.md``, ``.txt`` and the MAC plots (a test of FRFs: the stability diagram and the
        overlay), replacing only this command's own files of an earlier run in ``folder``."""
        with OwnedFolder(folder, "correlate") as own:
            write_outputs(self.correlation, own.stage, list(self.rows), self.overlay)
            return own.publish()

    def html(self) -> str:
        from .notebook import page, pairs_table
        err, mac = self.tolerances
        tables = [pairs_table([{"label": p["model_label"], "f_a": p["test_hz"], "f_b": p["model_hz"],
                                "error_pct": p["error_pct"], "mac": p["mac"], "note": f"test {p['test_mode_id']}"}
                               for p in self.pairs(name)], ("test", name), err, mac, caption=f"test vs {name}")
                  for name in self.correlation.comparisons]
        return page(f"test-analysis correlation: {Path(self.to_dict()['test']['file']).name}", *tables)


def cmd_correlate(args) -> int:
    from .args import default_out, print_result
    case = case_from_args(args)
    out = check_out_dir(default_out(args, case, "correlate"))
    result = correlate_test(case, args.system, args.test, args.geometry, args.weighting, args.band, args.max_order,
                            args.overlay, args.overlay_damping, args.overlay_lines, Progress(args.quiet))
    print_result(args, result, result.save(out))
    return 0


def frf_summary(ident, overlay) -> str:
    """A few lines on the identification and the overlay for the terminal."""
    d = ident.to_dict()
    lines = [f"identified {len(d['modes'])} modes ({d['method']}, {d['band_hz'][0]:g}-{d['band_hz'][1]:g} Hz, orders "
             f"to {2 * d['max_order']}): " + ", ".join(f"{m['frequency_hz']:.1f} Hz {100 * m['damping_ratio']:.2f} %"
                                                     for m in d["modes"])]
    if overlay is not None:
        for m, v in overlay.to_dict()["models"].items():
            lines.append(f"FRF overlay {m}: lowest FRAC {v['frac_min']:.4f}, lowest CSAC {v['csac_min']:.4f} "
                         f"({v['damping']})")
    return "\n".join(lines)


def register(sub, common) -> None:
    """Add ``correlate`` to the CLI."""
    p = sub.add_parser("correlate", help="correlate a modal test (UFF/CSV) with both models: MAC, errors, AutoMAC",
                       description="Read a modal test (UFF or CSV, geometry TOML beside it), solve both models at "
                                   "its speed and pair\nthem with it by MAC on the test DOFs: frequency errors, "
                                   "cross-MAC and AutoMAC plots, the report\nsection (docs/measured.md). The test is "
                                   "read and checked before any model is built.",
                       epilog="examples:\n"
                              "  diskxval correlate --test measured/examples/synthetic.uff --system full\n"
                              "  diskxval correlate --test mine.csv --geometry mine_frame.toml --weighting mass --json\n"
                              "  diskxval correlate --test hammer.uff --system base --band 600:3400 --max-order 40\n"
                              "writes correlate.json, correlate.md, correlate.txt, mac_reduced.png, mac_fem.png and\n"
                              "  automac_test.png (a test of FRFs also stability.png, frf_overlay.png and\n"
                              "  frf_overlay.csv); replaces only its own files of an earlier run")
    common(p)
    p.add_argument("--test", required=True, metavar="FILE",
                   help="UFF (.uff/.unv/.uf) or CSV test: modes (UFF 55, modal CSV) or FRFs (UFF 58, FRF CSV), "
                        "which are identified first (docs/measured_forced.md)")
    p.add_argument("--geometry", default=None, metavar="TOML", help="geometry TOML (default <test stem>.toml beside it)")
    p.add_argument("--weighting", default="unit", choices=("unit", "mass"), help="sensor weights in the MAC")
    p.add_argument("--out", default=None, help="output folder (default reports/<case>/correlate)")
    p.add_argument("--json", action="store_true", help="print the JSON result")
    g = p.add_argument_group("tests of FRFs (identification and overlay)")
    g.add_argument("--band", default=None, metavar="LO:HI",
                   help="frequency band [Hz] the modes are identified in (default: the file's lines above 0 Hz); "
                        "end it between resonances, the residual terms stand for the modes outside")
    g.add_argument("--max-order", type=number(int, 4, 200), default=40, metavar="N",
                   help="highest LSCF order: N complex pole pairs, polynomial degree 2N (default %(default)s; at most "
                        "a quarter of the band's lines)")
    g.add_argument("--overlay", default="reduced", choices=tuple(OVERLAY),
                   help="models whose FRFs are overlaid on the test's at its DOFs (default %(default)s; the FE "
                        "factorises once per line)")
    g.add_argument("--overlay-damping", default="identified", metavar="SPEC",
                   help="damping of the overlaid model FRFs: identified (the test's median identified ratio on every "
                        "mode; default), case, rayleigh:alpha,beta, modal:zeta or none, added to the model's dampers")
    g.add_argument("--overlay-lines", type=number(int, 2, 100000), default=400, metavar="N",
                   help="model FRFs on at most N of the band's lines, evenly spread (default %(default)s)")
    p.set_defaults(func=cmd_correlate)
