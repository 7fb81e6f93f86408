"""``diskxval fit``: update a model's parameters to a test, the FE model, or a paper column.

Every input is checked first (parameters, bounds, weights, the target file, at least as many
paired targets as parameters at the start), then ``--out`` (default ``reports/<case>/fit/``), so a
bad input stops the command with one line and exit 2 before anything is written.  Written into the
folder, each file atomically: ``fit.json`` (what ``--json`` prints), ``fit.md``, ``sensitivity.png``,
``fit.png``.

Example
-------
>>> from diskxval.workflows.cli import main
>>> import tempfile
>>> main(["fit", "--case", "paper-fit", "--system", "disk", "--params", "disk.E", "--to", "paper:analytical",
...       "--no-fe-check", "--starts", "1", "--out", tempfile.mkdtemp(), "--quiet"])  # doctest: +ELLIPSIS
fit reduced disk to paper analytical: 7 pairs, ...
0
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

from diskxval.errors import CaseError
from diskxval.io import OwnedFolder, atomic_write_text, check_out_dir
from diskxval.progress import Progress
from diskxval.workflows.args import (POSITIVE, POSITIVE_INT, SPEED, case_from_args, check_input,
                                    check_sizes)
from diskxval.workflows.notebook import ResultMixin
from diskxval.workflows.sweep.engine import check_dask_args

from .params import parse_params
from .sensitivity import SV_THRESHOLD


def _weights(text, n=None):
    """``--weights`` as floats >= 0; with ``n``, exactly one per target (``n`` is known once the targets are)."""
    if text is None:
        return None
    try:
        w = [float(v) for v in text.split(",")]
    except ValueError:
        raise CaseError(f"--weights {text!r}: expected comma-separated numbers, one per target") from None
    if (n is not None and len(w) != n) or any(not (0 <= v < float("inf")) for v in w):
        raise CaseError(f"--weights {text!r}: expected {'' if n is None else f'{n} '}finite numbers >= 0 "
                        "(one per target)")
    return w


def _check_target(to: str) -> None:
    """``--to`` names ``fem``, ``paper:COLUMN`` or an existing file: a missing file is said as such."""
    from .targets import PAPER_PREFIX
    if to != "fem" and not to.startswith(PAPER_PREFIX):
        check_input(to, "--to", "a test file .uff/.unv/.uf/.csv, or fem, or paper:COLUMN")


def run_fit(case, system: str, model: str, params: str, to: str, bounds=None, weights=None, mac_weight=0.0,
            starts: int = 4, threshold: float = SV_THRESHOLD, fe_check: bool = True, geometry=None, progress=None,
            workers: int | None = 0, scheduler: str | None = None):
    """Fit and report: returns the JSON-able result dict (see :mod:`workflows.fit.report`).

    Parameters
    ----------
    case : Case
        Start values.
    system, model : str
    params : str
        ``--params`` text.
    to : str
        ``--to``: a test file, ``fem`` or ``paper:<column>``.
    bounds, weights : str, optional
        ``--bounds``, ``--weights`` texts.
    mac_weight : float
    starts : int
    threshold : float
    fe_check : bool
        Re-compare reduced and FE at the fitted values.
    geometry : str, optional
    progress : Progress, optional
    workers : int, optional
        0: the starts in this process; N: one Dask task per start on a LocalCluster of N workers
        (None: ``min(cores, starts)``, in this process for one start).
    scheduler : str, optional
        ``tcp://HOST:PORT`` of an existing Dask scheduler.

    Returns
    -------
    dict
    """
    from diskxval.workflows.validate import tolerance
    from . import report
    from .residuals import Problem
    from .solve import fit
    from .targets import load_targets
    progress = progress or Progress(True)
    case.check_system(system)
    if model not in ("reduced", "fem"):
        raise CaseError(f"--model {model!r}: expected reduced or fem")
    plist = parse_params(params, case, bounds)          # bad parameters: refused before any model is built
    _check_target(to)
    check_input(geometry, "--geometry", "the test's geometry TOML")
    if bounds is not None and not bounds.strip():   # "" is not "no bounds": that is leaving it out
        raise CaseError(f"--bounds {bounds!r}: expected KEY=LO:HI,... (leave the option out for the defaults)")
    _weights(weights)                                 # their count is checked once the targets are known
    check_dask_args(workers, scheduler)
    fe = fe_check or to == "fem" or model == "fem"
    check_sizes(case, (system,), ("reduced", "fem") if fe else ("reduced",))
    with progress.step(f"targets {to}"):
        targets = load_targets(to, case, system, geometry, progress)
    with progress.bar(starts, "fit", "start") as bar:   # solve.fit says one line per finished start
        prob = Problem(case, system, model, plist, targets, _weights(weights, len(targets)), mac_weight, bar.ticker())
        res = fit(prob, starts, threshold, workers, scheduler)
    form = None
    if fe_check:
        with progress.step("model-form check: reduced vs FE at the fitted values"):
            form = report.model_form(prob, res.values, tolerance(case, "at_rest_error_pct"))
    return report.to_dict(prob, res, form)


@dataclass(frozen=True)
class FitOutcome(ResultMixin):
    """``dx.fit``: the fit's JSON-able result (``data``, what ``fit.json`` holds) with the API's interface."""
    data: dict = field(repr=False)

    def to_dict(self) -> dict:
        return self.data

    def to_json(self, timings: bool = False) -> str:
        return json.dumps(self.data, indent=2) + "\n"

    def summary(self) -> str:
        from . import report
        return "\n".join(report.summary_lines(self.data))

    def to_dataframe(self):
        """One row per parameter: start, fitted value, standard error, 95 % interval, bounds."""
        import pandas as pd
        return pd.DataFrame([{"param": k, "start": p["start"], "value": p["value"], "stderr": p["stderr"],
                              "ci95_lo": None if p["ci95"] is None else p["ci95"][0],
                              "ci95_hi": None if p["ci95"] is None else p["ci95"][1],
                              "bound_lo": p["bounds"][0], "bound_hi": p["bounds"][1]}
                             for k, p in self.data["params"].items()])

    def save(self, folder) -> list:
        """``fit.json``, ``fit.md``, ``sensitivity.png`` and ``fit.png``, replacing only this command's own files."""
        from . import report
        with OwnedFolder(folder, "fit") as own:
            atomic_write_text(own.stage / "fit.json", self.to_json())
            atomic_write_text(own.stage / "fit.md", report.markdown(self.data))
            report.plots(self.data, own.stage)
            return own.publish()

    def plot(self):
        """The targets' errors before and after the fit (``fit.png``)."""
        import tempfile
        from diskxval.workflows.notebook import png_figure
        from . import report
        with tempfile.TemporaryDirectory(prefix="diskxval-fit-") as tmp:   # the report draws into files
            return png_figure(report.plots(self.data, Path(tmp))[1].read_bytes())

    def html(self) -> str:
        from diskxval.workflows.notebook import fmt, page, pairs_table, table
        d = self.data
        tol = (d["model_form"] or {}).get("tolerance_pct")
        rows = [{"label": t["label"], "f_a": t["fit_hz"], "f_b": t["target_hz"], "error_pct": t["error_pct"],
                 "mac": t["mac"], "note": f"start {fmt(t['error_start_pct'], '+.3f')} %" + ("" if t["fitted"] else
                                                                                          ", not fitted")}
                for t in d["targets"]]
        params = table(["parameter", "start", "fitted", "stderr", "95 % interval"],
                       [[k, fmt(p["start"], ".5g"), fmt(p["value"], ".6g"), fmt(p["stderr"], ".3g"),
                         "-" if p["ci95"] is None else f"{p['ci95'][0]:.5g} .. {p['ci95'][1]:.5g}"]
                        for k, p in d["params"].items()])
        return page(self.summary().splitlines()[0], params,
                    pairs_table(rows, (d["model"], "target"), tol, None, caption="targets at the fitted values"))


def cmd_fit(args) -> int:
    from diskxval.workflows.args import default_out, print_result
    case = case_from_args(args)
    out = check_out_dir(default_out(args, case, "fit"))
    result = FitOutcome(run_fit(case, args.system, args.model, args.params, args.to, args.bounds, args.weights,
                                args.mac_weight, args.starts, args.sv_threshold, not args.no_fe_check, args.geometry,
                                Progress(args.quiet), args.workers, args.scheduler))
    print_result(args, result, result.save(out))
    return 0


def register(sub, common) -> None:
    """Add ``fit`` to the CLI."""
    p = sub.add_parser("fit", help="update parameters to a test, the FE model or a paper column (sensitivities, "
                                   "identifiability, intervals)",
                       description="Model updating: bounded multi-start least squares on MAC-paired relative "
                                   "frequency errors,\nwith sensitivities, identifiability, standard errors and a "
                                   "model-form check (docs/fit.md).",
                       epilog="examples:\n"
                              "  diskxval fit --case paper-fit --system disk --params disk.E --to paper:analytical\n"
                              "  diskxval fit --system full --params disk.E,joint.foot --to measured/examples/synthetic.uff\n"
                              "  diskxval fit --system disk --params disk.E,disk.rho --to fem --json")
    common(p)
    p.add_argument("--params", required=True, metavar="KEYS", help="comma-separated numeric fields, e.g. "
                   "disk.E,rotor.kr,joint.foot")
    p.add_argument("--bounds", default=None, metavar="KEY=LO:HI,...", help="bounds in SI units inside each field's "
                   "valid range (default start/1.5 .. start*1.5, cut to the valid range)")
    p.add_argument("--to", required=True, metavar="TARGET", help="a test file (.uff/.unv/.csv), fem (the FE model "
                   "of the case), or paper:analytical | paper:fem | paper:experiment")
    p.add_argument("--model", default="reduced", choices=("reduced", "fem"), help="the model that is updated")
    p.add_argument("--geometry", default=None, metavar="TOML", help="test geometry (default <test stem>.toml)")
    p.add_argument("--weights", default=None, metavar="W1,W2,...", help="one weight per target (default 1; 0 leaves "
                   "a target out)")
    p.add_argument("--mac-weight", type=SPEED, default=0.0, metavar="W", help="weight of 1 - MAC residual terms "
                   "(test and fem targets)")
    p.add_argument("--starts", type=POSITIVE_INT, default=4, help="starts: the case's values + Latin-hypercube points")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--workers", type=int, default=0, help="LocalCluster workers, one Dask task per start (default 0: "
                   "the starts one after the other in this process; the cluster pays off only when a start takes "
                   "longer than its start-up, docs/fit.md)")
    g.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT", help="run the starts on an existing Dask "
                   "cluster")
    p.add_argument("--sv-threshold", type=POSITIVE, default=SV_THRESHOLD, help="relative singular value below which "
                   "a direction is unidentifiable")
    p.add_argument("--no-fe-check", action="store_true", help="skip the model-form check (reduced vs FE at the fit)")
    p.add_argument("--out", default=None, help="output folder (default reports/<case>/fit)")
    p.add_argument("--json", action="store_true", help="print the JSON result")
    p.set_defaults(func=cmd_fit)
