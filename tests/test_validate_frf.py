"""validate's frf step: the head's receptance to a plate force, reduced vs FE, and its checks (issue 24, part 3)."""
import pytest

from diskxval import load_case
from diskxval.progress import SILENT
from diskxval.workflows.validate_frf import head_station, plate_station, step_frf


@pytest.fixture(scope="module")
def paper_step(tmp_path_factory):
    folder = tmp_path_factory.mktemp("frf")
    return folder, step_frf(load_case("paper", ["fem.mesh_size=4e-3"]), SILENT, folder, {})


def test_head_receptance_agrees_on_the_paper_drive(paper_step):
    # the bar for the paper drive: FRAC >= 0.95 at the head, peak frequencies within 0.2 %. Measured on the
    # 4 mm mesh: 1 - FRAC 6.5e-5 / 5.1e-5 (rest / 5400 rpm), peaks 0.017 % / 0.021 % (default 2 mm: 3e-6, 0.005 %)
    folder, (sections, results) = paper_step
    for rpm in ("0", "5400"):
        r = results["frf"][rpm]
        assert r["frac"] >= 0.95
        errs = [abs(p["frequency_error_pct"]) for p in r["peaks"]]
        assert len(errs) >= 4 and max(errs) <= 0.2
    checks = sections[0].checks
    assert len(checks) == 4 and all(c.passed for c in checks)
    assert {f for f, _ in sections[0].figures} == {"frf_head_0rpm.png", "frf_head_5400rpm.png"}
    assert all((folder / f).stat().st_size > 10_000 for f, _ in sections[0].figures)


def test_a_poor_reduced_plate_fails_the_peak_check(tmp_path):
    # six plate functions: the baseplate's peak moves by 1.04 %, past the 1 % tolerance; FRAC stays above 0.99, so
    # the peak check is what catches it
    sections, results = step_frf(load_case("paper", ["fem.mesh_size=4e-3", "reduced.plate_modes=6"]), SILENT,
                                 tmp_path, {})
    assert not [c for c in sections[0].checks if "peak" in c.name][0].passed
    assert results["frf"]["0"]["frac"] > 0.99
    worst = max(abs(p["frequency_error_pct"]) for p in results["frf"]["0"]["peaks"])
    assert worst > 1.0


def test_stations_are_on_the_structure():
    from diskxval.plate_geometry import on_plate
    case = load_case("hdd35-cast")
    x, y = (float(v) for v in plate_station(case).split(":")[1].split(","))
    assert bool(on_plate(case.baseplate, [x], [y])[0])
    r = float(head_station(case).split(":")[1].split(",")[0])
    assert case.disk.a < r < case.disk.b
