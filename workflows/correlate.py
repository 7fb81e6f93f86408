"""``diskxval correlate``: a modal test beside both models -- tables, MAC plots, the report section.

The test file (UFF or CSV, geometry TOML beside it) is read and mapped first, so a bad file stops the
command (exit 2) before any model is built or any file written.  Then both models are solved at the
test's speed and paired with the test on its DOFs (:mod:`measured.correlation`).  Written into
``--out`` (default ``reports/<case>/correlate/``), each file atomically: ``correlate.json`` (what
``--json`` prints), ``correlate.md`` (the report section), ``correlate.txt``, ``mac_reduced.png``,
``mac_fem.png`` and ``automac_test.png``.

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
import sys
from pathlib import Path

import numpy as np

from diskxval.errors import CaseError
from diskxval.io import OwnedFolder, atomic_path, atomic_write_text, check_out_dir
from diskxval.progress import Progress

from .args import case_from_args, check_input, check_sizes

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
    fig.tight_layout()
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


def write_outputs(cor, out: Path, rows=None) -> list:
    """Write JSON, the report section, the text table and the MAC plots; return the paths."""
    out = Path(out)
    data = cor.to_dict()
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
    paths.insert(1, atomic_write_text(out / "correlate.md", "\n".join(lines)))
    return paths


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
                  progress: Progress | None = None):
    """Load the test, solve the models at its speed and correlate; returns a :class:`Correlation`."""
    from diskxval.compare.models import build_model
    from diskxval.measured.correlation import correlate
    from diskxval.measured.source import load_test
    progress = progress or Progress(True)
    test = load_test(test_path, case, system, geometry, weighting)
    try:
        case.omega(test.modes.speed_rpm)
    except CaseError as exc:   # the speed came from the geometry TOML: name it
        raise CaseError(f"{test.geometry.source}: speed_rpm: {exc}") from None
    solved = {}
    for name in models:
        with progress.step(f"{name} {system}: build and solve at {test.modes.speed_rpm:g} rpm"):
            solved[name] = build_model(case, system, name, progress, [test.modes.speed_rpm]).solve(test.modes.speed_rpm)
    return correlate(test, solved, case)


def cmd_correlate(args) -> int:
    case = case_from_args(args)
    check_input(args.test, "--test", "a UFF (.uff, .unv, .uf) or CSV modal test")
    check_input(args.geometry, "--geometry", "the test's geometry TOML")
    check_sizes(case, (args.system,), MODELS)
    out = check_out_dir(args.out if args.out is not None else Path("reports") / case.name / "correlate")
    cor = run_correlate(case, args.system, args.test, args.geometry, args.weighting, progress=Progress(args.quiet))
    s = cor.test.summary()
    if s["unmapped_points"]:
        print(f"diskxval: warning: {args.test}: points on no part of the case were left out: "
              f"{', '.join(map(str, s['unmapped_points']))}", file=sys.stderr)
    if s["off_system_points"]:
        print(f"diskxval: warning: {args.test}: points on parts outside system {args.system} were left out: "
              f"{', '.join(map(str, s['off_system_points']))}", file=sys.stderr)
    rows = model_rows(cor)
    with OwnedFolder(out, "correlate") as own:   # replaces only this command's own earlier files
        write_outputs(cor, own.stage, rows)
        paths = own.publish()
    if args.json:
        print(json.dumps(cor.to_dict(), indent=2))
    else:
        print(cor.table("text"))
        print()
        print(models_table(cor, "text", rows))
        for name in cor.comparisons:
            for u in cor.model_dict(name)["unpaired"]:
                print(f"unpaired ({name}, {u['side']} #{u['index']}, {u['frequency_hz']:.1f} Hz {u['label']}): "
                      f"{u['reason']}")
    for p in paths:
        print(f"wrote {p}", file=sys.stderr if args.json else sys.stdout)
    return 0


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
                              "writes correlate.json, correlate.md, correlate.txt, mac_reduced.png, mac_fem.png and\n"
                              "  automac_test.png; replaces only its own files of an earlier run")
    common(p)
    p.add_argument("--test", required=True, metavar="FILE", help="UFF (.uff/.unv/.uf) or CSV modal test")
    p.add_argument("--geometry", default=None, metavar="TOML", help="geometry TOML (default <test stem>.toml beside it)")
    p.add_argument("--weighting", default="unit", choices=("unit", "mass"), help="sensor weights in the MAC")
    p.add_argument("--out", default=None, help="output folder (default reports/<case>/correlate)")
    p.add_argument("--json", action="store_true", help="print the JSON result")
    p.set_defaults(func=cmd_correlate)
