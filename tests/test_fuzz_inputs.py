"""Property tests (hypothesis) over case dicts, case files, ``--set`` values and CLI options.

The properties, for any input: no traceback (only :class:`CaseError` from the library, or an exit
code from the CLI), exit 0 or 2 (3 cannot arise on these validation-only paths) with one line naming
what was wrong, and nothing written on exit 2.  1050 examples in all; every path used is cheap
(case validation, argument parsing, the size guards) so the file runs in seconds.
"""
import math
import os
from dataclasses import fields

import tomli_w
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from diskxval.case import CHECK_NAMES, SECTIONS, Case, CaseError, case_from_dict, load_case
from diskxval.workflows.cli import main

PAPER = load_case("paper").to_dict()
FIELDS = [(sec, f.name) for sec, cls in SECTIONS.items() for f in fields(cls)]
# derandomize: the suite (and CI) sees the same inputs every run; DISKXVAL_FUZZ_RANDOM=1 explores new ones
# (that is how the overflow of disk.b = 1e135 was found: run it so now and then, and pin what it finds below)
FAST = dict(deadline=None, database=None,  # no .hypothesis/ folder written into the checkout
            derandomize=os.environ.get("DISKXVAL_FUZZ_RANDOM", "") != "1",
            suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])

scalars = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True), st.floats(-1.0, 1.0), st.floats(1e-6, 0.1),
    st.integers(-10**6, 10**6), st.booleans(), st.text(max_size=12),
    st.sampled_from(["CCCC", "SSSS", "CFXC", "morley", "argyris", "", "0:10000:201", "5:1:3"]),
)
values = st.one_of(scalars, st.lists(scalars, max_size=3), st.dictionaries(st.text(max_size=5), scalars, max_size=2))
keys = st.one_of(st.sampled_from(FIELDS), st.tuples(st.sampled_from(list(SECTIONS) + ["checks", "nope"]),
                                                    st.text(min_size=1, max_size=10)),
                 st.tuples(st.just("checks"), st.sampled_from(CHECK_NAMES)))


def _one_line(message: str) -> None:
    assert message.strip() and "\n" not in message.strip() and "Traceback" not in message, message


def _mutated(edits, deletions):
    data = {k: (dict(v) if isinstance(v, dict) else v) for k, v in PAPER.items()}
    for (sec, name), value in edits:
        if isinstance(data.get(sec), dict):
            data[sec][name] = value
        else:
            data[sec] = {name: value}
    for sec, name in deletions:
        if isinstance(data.get(sec), dict):
            data[sec].pop(name, None)
    return data


@settings(max_examples=500, **FAST)
@given(edits=st.lists(st.tuples(keys, values), max_size=4), deletions=st.lists(st.sampled_from(FIELDS), max_size=2))
def test_case_dicts_validate_or_refuse_in_one_line(edits, deletions):
    data = _mutated(edits, deletions)
    try:
        case = case_from_dict(data)
    except CaseError as exc:
        _one_line(str(exc))
        return
    assert isinstance(case, Case)
    # what is accepted is usable: finite geometry, and the TOML of it loads back to the same case
    assert math.isfinite(case.disk.b - case.disk.a) and case.disk.b > case.disk.a
    assert case_from_dict(case.to_dict()) == case


toml_texts = st.builds(
    lambda base, edits: (f'base = "{base}"\n' if base else "") + tomli_w.dumps(
        {sec: {name: v} for (sec, name), v in edits if sec != "nope"} if edits else {}),
    st.sampled_from(["paper", "paper-fit", "", "nope"]),
    st.lists(st.tuples(st.sampled_from(FIELDS), st.one_of(st.floats(allow_nan=False, allow_infinity=False),
                                                        st.integers(-5, 5), st.booleans(),
                                                        st.sampled_from(["CCCC", "x", "argyris"]))), max_size=3),
)
file_bytes = st.one_of(st.binary(max_size=80), toml_texts.map(str.encode),
                       toml_texts.map(lambda t: b"\xef\xbb\xbf" + t.encode()),
                       st.text(max_size=60).map(lambda t: t.encode("utf-8", "surrogatepass")))


@settings(max_examples=200, **FAST)
@given(content=file_bytes)
def test_case_files_load_or_refuse_in_one_line(content, tmp_path_factory):
    path = tmp_path_factory.mktemp("f") / "c.toml"
    path.write_bytes(content)
    try:
        case = load_case(path)
    except CaseError as exc:
        _one_line(str(exc))
        return
    assert isinstance(case, Case) and case.name == "c"  # accepted only with a base or complete


@pytest.mark.parametrize("content", [b'base="paper"\n[disk]\nb=1e135', b'base="paper"\n[disk]\nb=100e153'])
def test_values_whose_derived_quantities_overflow_are_refused_by_name(content, tmp_path):
    # found by the fuzz test above (an OverflowError traceback from b^4 in the hub's inertia): each field is in its
    # own range (> 0), the disk's mass or inertia is not; a CaseError naming the disk's fields, not a traceback
    path = tmp_path / "c.toml"
    path.write_bytes(content)
    with pytest.raises(CaseError, match=r"disk\.b = .*floating-point range"):
        load_case(path)


set_values = st.one_of(st.text(max_size=15), scalars.map(lambda v: repr(v) if not isinstance(v, str) else v),
                       st.sampled_from(["nan", "inf", "-inf", "1e-4", "true", "[1, 2]", "{a = 1}", "'q'", '"CCCC"']))


@settings(max_examples=200, **FAST)
@given(key=keys, value=set_values)
def test_set_values_exit_0_or_2_in_one_line(key, value, tmp_path_factory, capsys, monkeypatch):
    folder = tmp_path_factory.mktemp("s")
    monkeypatch.chdir(folder)
    code = main(["case", "--set", f"{key[0]}.{key[1]}={value}"])
    out, err = capsys.readouterr()
    assert code in (0, 2), code
    if code == 2:
        _one_line(err)
        assert out == ""
    else:
        # a drive field changed drops the paper's reference: said in one line (tests/test_reference_drive.py)
        dropped = load_case("paper", [f"{key[0]}.{key[1]}={value}"]).reference_dropped
        assert out.startswith('name = "paper"') and err == (f"{dropped}\n" if dropped else "")
    assert os.listdir(folder) == []  # `case` prints, never writes


option_values = st.one_of(st.text(max_size=8), st.sampled_from(["0", "-1", "1", "3", "nan", "inf", "1e9", "2.5", ""]),
                          st.integers(-3, 10**5).map(str), st.floats().map(repr))


@settings(max_examples=150, **FAST)
@given(opts=st.lists(st.tuples(st.sampled_from(["--count", "--fmax", "--speed", "--system", "--model", "--vtu",
                                                "--max-dofs"]), option_values), max_size=4))
def test_modes_options_exit_2_in_one_line_and_write_nothing(opts, tmp_path_factory, capsys, monkeypatch):
    # --max-dofs 1 last: every well-formed combination ends at a size guard, so each example stays cheap
    folder = tmp_path_factory.mktemp("o")
    monkeypatch.chdir(folder)
    argv = ["modes", "--case", "paper-fit"] + [t for kv in opts for t in kv] + ["--max-dofs", "1"]
    code = main(argv)
    out, err = capsys.readouterr()
    assert code == 2, (argv, code, err)
    _one_line(err)
    assert os.listdir(folder) == []
