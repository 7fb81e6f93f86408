"""Results and wall-clock times are apart by construction: each result object puts its times under one
``"timings"`` key, and only those entries leave ``results.json`` (for ``timings.json``), whatever other keys
are called (``growth_rate_per_s`` is a Campbell result, not a time)."""
import json

import pytest

from diskxval import load_case
from diskxval.io import TIMINGS_KEY, jsonable, split_timings
from diskxval.workflows import validate

#: small and coarse (a few seconds): paper-fit, Morley FE on a 6 mm mesh, a 21-speed Campbell sweep
FAST = ["fem.element=morley", "fem.mesh_size=6e-3", "speeds.campbell=0:10000:21"]
STEPS = ("at_rest", "campbell", "convergence")
#: the names timings had before they were declared (the old pattern matched these); none may reach results.json
OLD_TIMING_NAMES = {"seconds", "t_eigen", "t_assembly", "assembly_s", "solve_s", "eigen_s", "rung_s"}


def _strip_timings(obj):
    """The expected results.json: the raw dict with every ``"timings"`` entry removed and nothing else."""
    if isinstance(obj, dict):
        return {k: _strip_timings(v) for k, v in obj.items() if k != "timings"}
    if isinstance(obj, list):
        return [_strip_timings(v) for v in obj]
    return obj


def _leaf_paths(obj, path=""):
    """Every key path down to a leaf (list items as ``[i]``)."""
    if isinstance(obj, dict):
        if not obj:
            return {path}
        return set().union(*(_leaf_paths(v, f"{path}.{k}" if path else k) for k, v in obj.items()))
    if isinstance(obj, list) and obj:
        return set().union(*(_leaf_paths(v, f"{path}[{i}]") for i, v in enumerate(obj)))
    return {path}


def _keys(obj) -> set:
    if isinstance(obj, dict):
        return set(obj).union(*(_keys(v) for v in obj.values()))
    if isinstance(obj, list):
        return set().union(*(_keys(v) for v in obj))
    return set()


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("timings") / "rep"
    report = validate.run_validate(load_case("paper-fit", FAST), out, steps=STEPS)
    raw = json.loads(json.dumps(jsonable(report.to_dict())))  # what the writer starts from, as JSON types
    results = json.loads((out / "results.json").read_text())
    timings = json.loads((out / "timings.json").read_text())
    return raw, results, timings, report


def test_split_timings_moves_the_timings_key_and_nothing_else():
    obj = {"growth_rate_per_s": [0.5], "t_first": 1, "seconds": 2, "solve_time": 3, "decay_s": 4,
           "timings": {"solve_s": 0.1},
           "models": [{"n_seconds": 5, "timings": {"eigen_s": 0.2}}, {"timings_note": "kept"}]}
    clean, moved = split_timings(obj)
    # every lookalike name stays; exactly the two "timings" entries move, under their paths
    assert clean == {"growth_rate_per_s": [0.5], "t_first": 1, "seconds": 2, "solve_time": 3, "decay_s": 4,
                     "models": [{"n_seconds": 5}, {"timings_note": "kept"}]}
    assert moved == {"timings": {"solve_s": 0.1}, "models[0].timings": {"eigen_s": 0.2}}
    assert TIMINGS_KEY == "timings"


def test_results_json_is_the_raw_results_without_exactly_the_timings_entries(run):
    raw, results, timings, _ = run
    raw_results = {k: v for k, v in raw.items() if k != "timings"}  # top level: the step times (-> "steps")
    # a non-timing key moved (or dropped) makes results.json differ from this
    assert results == _strip_timings(raw_results)
    moved = timings["results"]
    assert moved and all(p.endswith(".timings") for p in moved), sorted(moved)
    # key sets: results.json leaves + moved timings leaves == the raw dict's leaves, disjoint
    kept = _leaf_paths(results)
    gone = set().union(*(_leaf_paths(v, p) for p, v in moved.items()))
    assert kept.isdisjoint(gone)
    assert kept | gone == _leaf_paths(raw_results)


def test_timings_json_holds_every_wall_clock_time(run):
    raw, results, timings, report = run
    assert set(timings["steps"]) == set(STEPS) | {"total"} and timings["steps"] == report.timings
    n_studies = len(results["results"]["convergence"])
    expected = ({f"results.at_rest.{s}.timings" for s in ("disk", "base", "rotor", "full")}
                | {f"results.convergence[{i}].timings" for i in range(n_studies)})
    assert set(timings["results"]) == expected and n_studies >= 1
    for s in ("disk", "base", "rotor", "full"):
        t = timings["results"][f"results.at_rest.{s}.timings"]
        assert set(t) == {"reduced_s", "fem_s"} and all(v >= 0 for v in t.values())
    for i, study in enumerate(results["results"]["convergence"]):
        rungs = timings["results"][f"results.convergence[{i}].timings"]["rung_s"]
        assert len(rungs) == len(study["dofs"]) and all(v > 0 for v in rungs)  # one time per rung
    # and no time is left in the results, under the new key or any old name
    assert not (_keys(results) & ({TIMINGS_KEY} | OLD_TIMING_NAMES))


def test_campbell_growth_rates_stay_in_results_json(run):
    _, results, timings, _ = run
    models = results["results"]["campbell"]["models"]
    assert [m["model"] for m in models] == ["reduced", "fem"]
    for m in models:
        assert m["branches"]
        for b in m["branches"]:  # one decay rate per tracked speed, on every branch
            assert len(b["growth_rate_per_s"]) == len(m["speeds_rpm"])
    assert "growth_rate_per_s" not in json.dumps(timings)


def test_model_infos_declare_their_timings():
    from diskxval import fem, reduced
    case = load_case("paper-fit", FAST)
    red = reduced.build(case, "rotor").solve(0.0)
    fe = fem.build(case, "disk").solve(0.0)
    assert set(red.info["timings"]) == {"assembly_s", "solve_s"}
    assert set(fe.info["timings"]) == {"assembly_s", "eigen_s"}
    for modes in (red, fe):
        assert all(v >= 0 for v in modes.info["timings"].values())
        d = modes.to_dict()
        clean, moved = split_timings(d)
        assert moved == {"info.timings": d["info"]["timings"]}
        # every other info field (ndof, settings, solver, n_requested, ...) stays
        assert clean["info"] == {k: v for k, v in d["info"].items() if k != "timings"} and len(clean["info"]) >= 3
    assert {"ndof", "n_requested", "solver", "element"} <= set(split_timings(fe.to_dict())[0]["info"])


def test_campbell_json_keeps_growth_rates(tmp_path, capsys):
    # `campbell --json` goes through the same split: it dropped every growth rate while names decided
    from diskxval.workflows.cli import main
    assert main(["campbell", "--case", "paper-fit", "--system", "disk", "--speeds", "0:3000:4", "--json",
                 "--out", str(tmp_path / "c"), "--quiet"]) == 0
    model = json.loads(capsys.readouterr().out)["models"][0]
    assert model["branches"] and all(len(b["growth_rate_per_s"]) == len(model["speeds_rpm"]) == 4
                                     for b in model["branches"])
