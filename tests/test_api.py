"""The Python API (``import diskxval as dx``) is the command line's: the same JSON, byte for byte, and per result
a notebook view, a figure and files.

Each command runs twice on small settings: once as ``dx.<command>(...)``, once through the CLI in this process
(``diskxval.workflows.cli.main``), and ``to_json()`` must equal what ``--json`` printed on stdout.
"""
import json
from html.parser import HTMLParser
from pathlib import Path

import pytest
from matplotlib.figure import Figure

import diskxval as dx
from diskxval.measured import SYNTHETIC
from diskxval.workflows.cli import main

# the synthetic test measures the full drive: on system disk its plate and hub points are left out, with a warning
pytestmark = pytest.mark.filterwarnings("ignore::diskxval.workflows.correlate.CorrelateWarning")

FAST_FE = ["fem.element=morley", "fem.mesh_size=6e-3"]
SETS = [a for o in FAST_FE for a in ("--set", o)]

# name -> (the API call, the CLI's argv without --json/--quiet/--out, does the CLI write into --out)
CASES = {
    "modes": (lambda out: dx.modes("paper-fit", "disk"), ["modes", "--case", "paper-fit", "--system", "disk"], False),
    "compare": (lambda out: dx.compare("paper-fit", "disk", overrides=FAST_FE),
                ["compare", "--case", "paper-fit", "--system", "disk", *SETS], False),
    "campbell": (lambda out: dx.campbell("paper-fit", "disk", speeds="0:3000:3"),
                 ["campbell", "--case", "paper-fit", "--system", "disk", "--speeds", "0:3000:3"], True),
    "converge": (lambda out: dx.converge("paper-fit", "disk", "reduced", modes=3),
                 ["converge", "--case", "paper-fit", "--system", "disk", "--model", "reduced", "--modes", "3"], True),
    "sweep": (lambda out: dx.sweep("paper", "disk", ["disk.E=2e9,3e9"], workers=0, modes=4, out=out,
                                   overrides=FAST_FE),
              ["sweep", "--system", "disk", "--param", "disk.E=2e9,3e9", "--workers", "0", "--modes", "4", *SETS],
              True),
    "correlate": (lambda out: dx.correlate("paper", "disk", test=SYNTHETIC, overrides=FAST_FE),
                  ["correlate", "--system", "disk", "--test", str(SYNTHETIC), *SETS], True),
    "fit": (lambda out: dx.fit("paper-fit", "disk", params="disk.E", to="paper:analytical", starts=1, fe_check=False),
            ["fit", "--case", "paper-fit", "--system", "disk", "--params", "disk.E", "--to", "paper:analytical",
             "--starts", "1", "--no-fe-check"], True),
    "validate": (lambda out: dx.validate("paper-fit", out, steps="paper"),
                 ["validate", "--case", "paper-fit", "--steps", "paper"], True),
    "frf": (lambda out: dx.frf("paper", "base", "reduced", inputs=["base:0.037,0.026"], outputs=["base:0.03,0.02"],
                               freqs="100:2000:40"),
            ["frf", "--system", "base", "--model", "reduced", "--input", "base:0.037,0.026", "--output",
             "base:0.03,0.02", "--freqs", "100:2000:40"], True),
    "unbalance": (lambda out: dx.unbalance("paper", "rotor", "reduced", "1000:5000:3", outputs=["hub:x"]),
                  ["unbalance", "--system", "rotor", "--model", "reduced", "--speeds", "1000:5000:3", "--output",
                   "hub:x"], True),
    "shock": (lambda out: dx.shock("paper", "base", "reduced", outputs=["base:0.037,0.026"], t_end_s=5e-3),
              ["shock", "--system", "base", "--model", "reduced", "--output", "base:0.037,0.026", "--t-end", "5e-3"],
              True),
}


@pytest.fixture(scope="module")
def computed(tmp_path_factory):
    """Each command once through the API; sweep and validate write where the CLI will write too (their JSON names
    the folder), so the CLI's run of them is a re-run of the same folder."""
    out = {}
    for name, (call, _, _) in CASES.items():
        folder = tmp_path_factory.mktemp(name)
        out[name] = (call(folder / "out"), folder / "out")
    return out


@pytest.mark.parametrize("name", sorted(CASES))
def test_to_json_is_the_cli_json_byte_for_byte(name, computed, capsys, tmp_path, monkeypatch):
    result, out = computed[name]
    _, argv, writes = CASES[name]
    monkeypatch.chdir(tmp_path)
    capsys.readouterr()
    code = main(argv + ["--json", "--quiet"] + (["--out", str(out if name in ("sweep", "validate") else tmp_path / "o")]
                                                 if writes else []))
    cli = capsys.readouterr()
    assert code == 0, cli.err
    assert result.to_json() == cli.out
    json.loads(cli.out)                       # the JSON alone on stdout
    assert cli.err == ""                      # --quiet: not even the "wrote" lines


class _Tags(HTMLParser):
    def __init__(self):
        super().__init__()
        self.tags, self.open = [], []

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        if tag not in ("img", "br", "meta"):
            self.open.append(tag)

    def handle_endtag(self, tag):
        assert self.open and self.open.pop() == tag, (tag, self.open)


@pytest.mark.parametrize("name", sorted(CASES))
def test_notebook_view_plot_and_save(name, computed, tmp_path):
    result = computed[name][0]
    page = result._repr_html_()
    parser = _Tags()
    parser.feed(page)
    parser.close()
    assert parser.open == [] and parser.tags.count("table") >= 1 and "td" in parser.tags
    assert isinstance(result.plot(), Figure)
    paths = result.save(tmp_path / "saved")
    assert paths and all(Path(p).is_file() or Path(p).is_dir() for p in paths)


def test_pair_tables_are_marked_by_the_checks_tolerance(computed):
    # a paired mode within validate's at-rest tolerance is green; the MAC column carries its own mark
    page = computed["compare"][0]._repr_html_()
    assert "dx-ok" in page and "MAC" in page and "(green: |error| &lt;= 1 %, MAC &gt;= 0.9)" in page
    camp = computed["campbell"][0]._repr_html_()
    assert "data:image/png;base64," in camp and "critical speed" in camp and "7 branches" in camp


def test_tabular_views(computed):
    assert list(computed["compare"][0].to_dataframe().columns[:3]) == ["label", "reduced_hz", "fem_hz"]
    assert computed["frf"][0].to_xarray()["reduced"].dims == ("output", "input", "frequency")
    assert "frequency_hz_reduced" in computed["campbell"][0].to_xarray()
    assert computed["sweep"][0].to_xarray().sizes["disk.E"] == 2
    assert set(computed["validate"][0].to_dataframe()["passed"]) == {True}


def test_case_may_be_a_case_a_name_or_a_path(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text(dx.load_case("paper-fit").to_toml())
    by = [dx.modes(c, "disk").frequency_hz[:4].tolist() for c in (dx.load_case("paper-fit"), "paper-fit", path)]
    assert by[0] == by[1] == by[2]


def test_bad_input_is_the_commands_one_line(tmp_path):
    with pytest.raises(dx.CaseError, match="--speeds = '5:1:3'"):
        dx.campbell("paper", "disk", speeds="5:1:3")
    with pytest.raises(dx.CaseError, match="--model 'quad'"):
        dx.modes("paper", "disk", "quad")
    with pytest.raises(dx.CaseError, match="--jobs 3"):
        dx.validate("paper", tmp_path, jobs=3)


def test_import_is_lazy_and_the_names_are_commands():
    import subprocess
    import sys
    code = ("import sys, diskxval as dx; assert 'numpy' not in sys.modules and 'diskxval.workflows' not in sys.modules;"
            "import diskxval.modes, diskxval.compare.models; assert callable(dx.modes) and callable(dx.compare);"
            "assert dx.modes.Modes is dx.Modes and dx.compare.models.build_model; print('ok')")
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True).stdout.strip() == "ok"


def test_every_command_is_documented_in_docs_api_md():
    from diskxval.workflows import api
    from diskxval.workflows.api_doc import markdown
    text = (Path(__file__).resolve().parents[1] / "docs" / "api.md").read_text()
    for name in dx.COMMANDS:
        assert f"## dx.{name}(" in text, name
        assert getattr(api, name).__doc__.strip().splitlines()[0] in text, name
    # generated from the docstrings, and not stale: python -m diskxval.workflows.api_doc rewrites it
    assert text == markdown()
