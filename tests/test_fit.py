"""``diskxval fit`` (issue 13): recovery, sensitivities, determinism, identifiability, bad input.

Small and fast: the paper-fit reading's reduced disk (7 DOFs) and rotor systems, the FE check off.
"""
from __future__ import annotations

import json

import numpy as np
import pytest

from diskxval.compare.models import build_model
from diskxval import load_case
from diskxval.errors import CaseError
from diskxval.workflows.cli import main
from diskxval.workflows.fit.cli import run_fit
from diskxval.workflows.fit.params import parse_params
from diskxval.workflows.fit.residuals import Problem
from diskxval.workflows.fit.solve import best_start, fit
from diskxval.workflows.fit.targets import TargetSet


def _model_targets(case, system, overrides):
    """Targets made by the reduced model itself at known parameter values (noiseless), paired by MAC."""
    modes = build_model(case.with_overrides(overrides), system, "reduced").solve(0.0)
    return TargetSet("fem", [lab.text for lab in modes.labels], np.array(modes.frequency_hz), 0.0, True,
                     "reduced model at known values", case, system, modes)


def test_noiseless_disk_E_recovered():
    case = load_case("paper-fit")
    prob = Problem(case, "disk", "reduced", parse_params("disk.E", case),
                   _model_targets(case, "disk", ["disk.E=2.6e9"]))
    res = fit(prob, starts=1)
    # noiseless targets from the same model: only the solver's tolerance (xtol 1e-12) and round-off remain
    assert abs(res.values[0] / 2.6e9 - 1) < 1e-6
    assert res.cost < 1e-20 and res.converged


def test_noiseless_two_parameters_recovered():
    case = load_case("paper-fit")
    prob = Problem(case, "rotor", "reduced", parse_params("disk.E,rotor.kr", case),
                   _model_targets(case, "rotor", ["disk.E=2.2e9", "rotor.kr=9e6"]))
    res = fit(prob, starts=1)
    # both identifiable (disk modes fix E, the rocking mode kr): recovered to the solver's tolerance
    assert np.max(np.abs(res.values / np.array([2.2e9, 9e6]) - 1)) < 1e-6
    assert res.identifiability["unidentifiable"] == []


def test_analytic_sensitivities_equal_differences():
    case = load_case("paper", ["reduced.radial=4"])   # several radial functions: clusters and coupled n = 0, 1 modes
    prob = Problem(case, "rotor", "reduced", parse_params("disk.E,rotor.kr,rotor.ktheta", case),
                   _model_targets(case, "rotor", []))
    assert prob.jacobian_method == "analytic"
    x = [p.start for p in prob.params]
    D = prob.frequency_derivatives(x)
    Dfd, _ = prob.difference_derivatives(x)
    scale = np.abs(Dfd).max(axis=0)
    # central differences at h = 1e-4: truncation ~1e-8, eigenvalue round-off / h ~1e-9; so 1e-5 is a wide margin
    assert np.max(np.abs(D - Dfd) / scale) < 1e-5


def test_same_inputs_same_fit():
    case = load_case("paper-fit", ["disk.E=2.5e9"])
    a, b = (json.dumps(run_fit(case, "disk", "reduced", "disk.E", "paper:analytical", starts=2, fe_check=False))
            for _ in range(2))
    assert a == b


def test_paper_analytical_gives_about_2_4_GPa():
    d = run_fit(load_case("paper-fit", ["disk.E=2.5e9"]), "disk", "reduced", "disk.E", "paper:analytical",
                starts=1, fe_check=False)
    p = d["params"]["disk.E"]
    # the hand reading is 2.4 GPa; the printed values are rounded to 1 Hz (~0.2 %, i.e. ~0.5 % in E)
    assert abs(p["value"] / 2.4e9 - 1) < 0.005
    assert p["ci95"][0] < p["value"] < p["ci95"][1] and p["stderr"] < 0.01 * p["value"]
    assert d["pairs"] == 7 and d["unpaired"] == []
    # closed form for f ~ sqrt(E) (relative sensitivity 1/2 for every mode): J_i = f_i / (2 E f_target,i), so
    # stderr = s / |J| with s^2 = sum r^2 / (m - 1) -- the J^T J covariance must reproduce it
    t = [r for r in d["targets"] if r["fitted"]]
    r = np.array([(x["fit_hz"] - x["target_hz"]) / x["target_hz"] for x in t])
    J = np.array([x["fit_hz"] / (2 * p["value"] * x["target_hz"]) for x in t])
    assert abs(p["stderr"] / (np.sqrt(r @ r / (len(r) - 1)) / np.linalg.norm(J)) - 1) < 1e-6


def test_E_rho_flagged_unidentifiable():
    d = run_fit(load_case("paper-fit"), "disk", "reduced", "disk.E,disk.rho", "paper:analytical", starts=1,
                fe_check=False)
    assert d["unidentifiable"] == ["disk.E*disk.rho"]
    assert d["identifiability"]["determined"] == ["disk.E*disk.rho^-1.00"]   # only E / rho is fixed
    # f ~ sqrt(E / rho) exactly on the fixed-hub disk: the second singular value is round-off, far below 1e-3
    assert d["identifiability"]["relative_singular_values"][1] < 1e-6
    assert d["params"]["disk.E"]["stderr"] is None and d["params"]["disk.rho"]["stderr"] is None


@pytest.mark.parametrize("extra, needle", [
    (["--params", "baseplate.edges"], "baseplate.edges"),
    (["--params", "disk.Q"], "disk.Q"),
    (["--params", "disk.nu", "--bounds", "disk.nu=0.1:0.6"], "disk.nu"),
    (["--params", "disk.E,disk.rho", "--weights", "1,0,0,0,0,0,0"], "fewer than the 2 parameters"),
    (["--params", "disk.E", "--workers", "-1"], "--workers = -1: expected an integer >= 0"),
    (["--params", "disk.E", "--scheduler", "localhost"], "--scheduler = 'localhost': expected an address like"),
])
def test_bad_input_exit_2_nothing_written(tmp_path, capsys, extra, needle):
    out = tmp_path / "out"
    code = main(["fit", "--case", "paper-fit", "--system", "disk", "--to", "paper:analytical", "--no-fe-check",
                 "--quiet", "--out", str(out), *extra])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1 and needle in err
    assert not out.exists()


def test_bounds_outside_valid_range_names_range():
    with pytest.raises(CaseError, match=r"disk.nu = 0.6: expected >= 0 and < 0.5"):
        parse_params("disk.nu", load_case("paper-fit"), "disk.nu=0.1:0.6")


@pytest.mark.parametrize("name", ["params", "targets", "sensitivity", "residuals", "solve", "report", "cli"])
def test_fit_doctests(name):
    import doctest
    import importlib
    mod = importlib.import_module(f"diskxval.workflows.fit.{name}")
    res = doctest.testmod(mod, optionflags=doctest.ELLIPSIS)
    # every module's runnable example runs and prints what its docstring says
    assert res.attempted > 0 and res.failed == 0


def test_model_form_error_flagged():
    from diskxval.workflows.fit import report
    # the paper-fit reading has one radial function per n: 1.8 % stiffer than the FE at the fitted E (docs/fit.md);
    # Argyris 4 mm is within 0.1 % of the converged disk, so the flag is the reduced model's, not the mesh's
    case = load_case("paper-fit", ["fem.mesh_size=4e-3"])
    prob = Problem(case, "disk", "reduced", parse_params("disk.E", case),
                   _model_targets(case, "disk", []))
    form = report.model_form(prob, [case.disk.E], 1.0)
    assert not form["agree"] and 1.5 < form["max_abs_error_pct"] < 2.2
    res = fit(prob, starts=1)      # the targets are this model's own modes: a perfect fit that hides nothing ...
    d = report.to_dict(prob, res, form)
    # ... but the FE says otherwise: the verdict names a good fit with a model-form error
    assert d["model_form"]["fit_good"] and d["model_form"]["verdict"].startswith("the fit is good")


@pytest.mark.parametrize("failure, code, line", [("numerical", 3, "diskxval: numerical failure: fit: every start"),
                                                 ("ctrl-c", 130, "diskxval: interrupted")])
def test_exit_3_and_130_nothing_left(failure, code, line, monkeypatch, tmp_path, capsys):
    import diskxval.workflows.fit.solve as solve
    from diskxval.errors import NumericalError

    def boom(*args, **kwargs):
        if failure == "numerical":
            raise NumericalError("fit: every start failed (singular matrix)")
        raise KeyboardInterrupt
    monkeypatch.setattr(solve, "fit", boom)
    monkeypatch.chdir(tmp_path)
    assert main(["fit", "--case", "paper-fit", "--system", "disk", "--params", "disk.E", "--to", "paper:analytical",
                 "--quiet"]) == code
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith(line)
    assert list(tmp_path.iterdir()) == []   # the default reports/<case>/fit/ was never created


def test_help_states_contract(capsys):
    assert main(["fit", "--help"]) == 0
    text = capsys.readouterr().out
    assert "exit codes: 0 success" in text and "paper:analytical" in text


def test_noiseless_test_file_recovered(tmp_path):
    """The measured-test path: a CSV test exported from the reduced model at a known E, read back by measured/."""
    from diskxval.measured.csvio import write_csv
    from diskxval.measured.planning import default_points, model_data
    case = load_case("paper-fit")
    known = case.with_overrides(["disk.E=2.55e9"])
    modes = build_model(known, "disk", "reduced").solve(0.0)
    ids, xyz = default_points(known, "disk")
    data, _ = model_data(modes, known, ids, xyz)
    path = write_csv(tmp_path / "t.csv", data)
    d = run_fit(case, "disk", "reduced", "disk.E", str(path), starts=1, fe_check=False)
    # CSV keeps every float's repr, so the test is the model to round-off: E back to the solver's tolerance
    assert abs(d["params"]["disk.E"]["value"] / 2.55e9 - 1) < 1e-6
    assert d["pairs"] == len(modes) and all(r["mac"] > 0.999999 for r in d["targets"])


class _FailsHigh(Problem):
    """A model that cannot be solved above E_FAIL: starts there fail at their first evaluation."""
    E_FAIL = 2.9e9

    def residuals(self, values):
        if values[0] > self.E_FAIL:
            raise np.linalg.LinAlgError("singular test matrix")
        return super().residuals(values)


@pytest.fixture(scope="module")
def two_workers():
    """The scheduler address of a 2-worker LocalCluster as the sweep engine makes it (``fit --workers 2``)."""
    from contextlib import ExitStack

    from diskxval.workflows.sweep.engine import dask_client
    with ExitStack() as stack:
        yield dask_client(stack, 2, None).scheduler.address


def test_dask_multistart_equals_serial(two_workers):
    """One Dask task per start on a 2-worker LocalCluster: the same fit.json bytes as in process."""
    case = load_case("paper-fit", ["disk.E=2.5e9"])
    kw = dict(starts=3, fe_check=False)
    serial = json.dumps(run_fit(case, "disk", "reduced", "disk.E", "paper:analytical", workers=0, **kw))
    dask2 = json.dumps(run_fit(case, "disk", "reduced", "disk.E", "paper:analytical", scheduler=two_workers, **kw))
    # each start depends on its arguments only and the workers round like this process (one BLAS thread):
    # identical bytes, not merely close (a tolerance would hide a start that ran differently)
    assert dask2 == serial
    d = json.loads(serial)
    # all three starts (2.5 GPa and two Latin-hypercube points) end at the paper-fit E within the solver's xtol
    vals = [s["value"][0] for s in d["starts"]]
    assert len(vals) == 3 and max(vals) / min(vals) - 1 < 1e-9 and abs(d["params"]["disk.E"]["value"] / 2.3914e9 - 1) < 1e-4


def test_failed_starts_reported_others_go_on(capsys, two_workers):
    """A start that fails is recorded with its message, in process and on Dask alike; the best of the rest wins."""
    from diskxval.progress import Progress
    from diskxval.workflows.fit.solve import start_points
    from diskxval.workflows.fit.targets import load_targets
    case = load_case("paper-fit", ["disk.E=2.5e9"])
    prob = _FailsHigh(case, "disk", "reduced", parse_params("disk.E", case), load_targets("paper:analytical", case,
                                                                                           "disk"),
                      progress=Progress(False))
    points, _, _, scale = start_points(prob, 4)
    high = [k for k, u in enumerate(points) if u[0] * scale[0] > _FailsHigh.E_FAIL]
    assert 0 < len(high) < 4            # the Latin hypercube over 1.67 .. 3.75 GPa puts a start above 2.9 GPa
    a = fit(prob, starts=4)
    b = fit(prob, starts=4, scheduler=two_workers)
    for res in (a, b):
        failed = [k for k, r in enumerate(res.starts) if r["value"] is None]
        assert failed == high and all(res.starts[k]["message"] == "singular test matrix" for k in failed)
        assert best_start(res.starts) not in high and res.converged
    assert a.starts == b.starts and a.values.tobytes() == b.values.tobytes()
    err = capsys.readouterr().err
    # one progress line per finished start and per run, failures with their message
    assert err.count("[diskxval] fit start ") == 8 and err.count("failed: singular test matrix") == 2 * len(high)


def test_best_start_ties_go_to_lower_index():
    recs = [{"cost": None}, {"cost": 2.0}, {"cost": 1.0}, {"cost": 1.0 * (1 + 1e-16)}, {"cost": 1.0}]
    # 1e-16 relative is below the 1e-15 tie band: the lowest index of the tied starts wins
    assert best_start(recs) == 2 and best_start([{"cost": None}]) is None
