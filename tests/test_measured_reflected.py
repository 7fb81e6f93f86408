"""A test at speed gets the models' reflected-wave labels (issue 25, loose ends)."""
from diskxval import load_case
from diskxval.measured.source import load_test
from diskxval.workflows.cli import main


def test_measured_labels_name_the_reflected_backward_waves(tmp_path, capsys):
    # the reduced disk's modes at 30000 rpm (past the (0,2) and (0,3) critical speeds) written as a UFF test and
    # read back: the six lowest labels of the test equal the model's, the two reflected ones included; without the
    # rule those two would read "forward" (their space-frame whirl). (Higher waves, n >= 6, alias on the test's
    # 24 points: not compared.)
    uff = tmp_path / "t.uff"
    assert main(["export", "--system", "disk", "--model", "reduced", "--speed", "30000", "--format", "uff",
                 "--out", str(uff)]) == 0
    (tmp_path / "t.toml").write_text("speed_rpm = 30000.0\n")
    test = load_test(uff, load_case("paper"), "disk", geometry=tmp_path / "t.toml")
    from diskxval import reduced
    model = reduced.build(load_case("paper"), "disk", [30000.0]).solve(30000.0)
    want = [lab.text for lab in model.labels[:6]]
    got = [lab.text for lab in test.modes.labels[:6]]
    assert got == want and sum("(reflected)" in t for t in got) == 2
