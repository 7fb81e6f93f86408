"""A mode's JSON ``index`` is its mode number; the label's repeat counter is ``label_repeat``."""
import dataclasses
import json

import pytest

from diskxval import load_case, reduced
from diskxval.workflows.cli import main


@pytest.fixture(scope="module")
def full():
    # paper-fit's full system (reduced) has two repeated texts: modes 10 and 12 read "... #2"
    return reduced.build(load_case("paper-fit"), "full").solve(0.0)


def test_index_is_the_mode_number_and_label_repeat_the_counter(full):
    items = full.to_dict()["modes"]
    assert [m["index"] for m in items] == list(range(len(full)))
    repeats = [m["label_repeat"] for m in items]
    # the counter agrees with the text: "#k" -> k, no suffix -> 1
    assert repeats == [int(m["label"].rsplit("#", 1)[1]) if "#" in m["label"] else 1 for m in items]
    assert max(repeats) >= 2  # the case has repeats, so an overwritten index would show


def test_modes_json_on_the_command_line(capsys):
    assert main(["modes", "--case", "paper-fit", "--system", "full", "--json"]) == 0
    items = json.loads(capsys.readouterr().out)["modes"]
    assert [m["index"] for m in items] == list(range(len(items))) and len(items) >= 13
    # three "#2": the plate-split (0,1) pair (414.9 / 417.8 Hz, distinct modes since issue 22) and two rocking
    assert [m["label_repeat"] for m in items if "#2" in m["label"]] == [2, 2, 2]


def test_exact_values_keyed_by_mode_index_reach_that_mode(full):
    # compare.tables documents a mapping exact keyed by the a-mode index: it read the label counter before
    from diskxval.compare.run import compare_modes
    from diskxval.compare.tables import build_rows
    rows = build_rows(compare_modes(full, full, full.case), exact={10: 1234.0}, reference=False)
    hit = [r for r in rows if r["exact"] is not None]
    assert [r["a_index"] for r in hit] == [10] and hit[0]["exact"] == 1234.0


def test_a_label_field_can_never_overwrite_a_mode_field(full):
    @dataclasses.dataclass(frozen=True)
    class Clashing:
        text: str = "x"

        def to_dict(self):
            return {"index": 1, "label": self.text}
    bad = dataclasses.replace(full, labels=(Clashing(),) * len(full))
    with pytest.raises(ValueError, match="index"):
        bad.mode_dict(3)
