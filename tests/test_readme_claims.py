"""Issue 22 item 9: the README's numbers are those of the committed validate run (reports/examples/paper/results.json).

tools/readme_claims.py writes the README's reference table and its marked claims from the run; this test
regenerates them and compares, so a README number that no run produced (or a run whose numbers moved) fails.
"""
import copy
import importlib.util
import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _tool():
    spec = importlib.util.spec_from_file_location("readme_claims", ROOT / "tools" / "readme_claims.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_readme_numbers_are_the_committed_runs():
    tool = _tool()
    readme = (ROOT / "README.md").read_text()
    results = json.loads((ROOT / "reports" / "examples" / "paper" / "results.json").read_text())
    assert tool.render(readme, results) == readme, "run: python tools/readme_claims.py"
    # the claims quote the band the run checked, not a band nobody computed
    assert f"<!-- claim:band_hz -->{results['results']['at_rest']['full']['band_hz']:g} Hz" in readme


def test_a_moved_number_is_caught():
    tool = _tool()
    readme = (ROOT / "README.md").read_text()
    results = json.loads((ROOT / "reports" / "examples" / "paper" / "results.json").read_text())
    moved = copy.deepcopy(results)
    moved["results"]["at_rest"]["full"]["max_abs_error_pct"] *= 2
    assert tool.render(readme, moved) != readme
    moved = copy.deepcopy(results)
    row = next(t for t in moved["results"]["at_rest"]["disk"]["comparison"]["table"] if t.get("ref_row") is not None)
    row["f_a"] += 1.0
    assert tool.render(readme, moved) != readme
