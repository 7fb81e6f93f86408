"""Case files: loading, overrides, validation (one clear line per mistake)."""
import math

import pytest

from diskxval.case import CaseError, case_from_dict, embedded_cases, load_case, parse_speed_range


def test_embedded_cases_load_and_round_trip(tmp_path):
    assert {"paper", "paper-fit"} <= set(embedded_cases())
    for name in ("paper", "paper-fit"):
        case = load_case(name)
        path = tmp_path / f"{name}.toml"
        path.write_text(case.to_toml())
        again = load_case(path)
        assert again == case  # frozen dataclasses compare field by field: exact round trip


def test_eq1_tilt_stiffness_from_bearing_distances():
    # eq. 1: k_theta = k_r (d1^2 + d2^2) = 7.6e6 * 2 * 1.3e-3^2 = 25.688 N m/rad; paper prints 25.7
    case = load_case("paper", ["rotor.ktheta=nan"]) if False else None
    data = load_case("paper").to_dict()
    del data["rotor"]["ktheta"]
    case = case_from_dict(data)
    assert math.isclose(case.rotor.k_theta, 7.6e6 * 2 * 1.3e-3**2, rel_tol=1e-12)
    assert abs(case.rotor.k_theta - 25.7) / 25.7 < 1e-3  # printed value is eq. 1 rounded to 3 digits


def test_overrides_parse_toml_literals_and_bare_strings():
    case = load_case("paper", ["baseplate.edges=SSSS", "reduced.radial=10", "joint.foot=0",
                               "rotor.includes_disk=false"])
    assert case.baseplate.edges == "SSSS"
    assert case.reduced.radial == 10 and isinstance(case.reduced.radial, int)
    assert case.joint.foot == 0.0
    assert case.rotor.includes_disk is False


def test_hub_properties_remove_the_disk():
    case = load_case("paper")
    hub = case.rotor.hub(case.disk)
    # disk mass rho h pi (b^2 - a^2) = 1.128 g of the printed 5.96 g total
    assert math.isclose(case.rotor.mass - hub["mass"], 1200 * 0.6e-3 * math.pi * (0.023**2 - 0.0055**2),
                        rel_tol=1e-12)


@pytest.mark.parametrize("override, words", [
    ("baseplate.edges=CCXC", ["baseplate.edges", "'CCXC'", "S, C, F"]),
    ("reduced.radial=0", ["reduced.radial", "0", ">= 1"]),
    ("disk.nu=0.6", ["disk.nu", "0.6", "< 0.5"]),
    ("disk.E=-1", ["disk.E", "-1", "> 0"]),
    ("disk.b=0.005", ["disk.b", "disk.a"]),
    ("joint.xi=1", ["joint.xi", "1.0", "La"]),
    ("fem.element=quad", ["fem.element", "'quad'", "morley, argyris"]),
    ("rotor.mass=0.001", ["rotor.mass", "includes_disk"]),
    ("disk.zz=1", ["disk.zz", "unknown field"]),
    ("nosection.x=1", ["nosection.x", "section"]),
    ("reduced.radial", ["reduced.radial", "section.key=value"]),
    ("speeds.campbell=0:1e9:3", ["speeds.campbell", "40000 rpm"]),
    ("reduced.diameters=2.5", ["reduced.diameters", "integer"]),
])
def test_bad_values_name_field_value_and_range(override, words):
    with pytest.raises(CaseError) as err:
        load_case("paper", [override])
    msg = str(err.value)
    assert "\n" not in msg
    for w in words:
        assert w in msg, (w, msg)


def test_bad_files(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[disk\na = 1")
    with pytest.raises(CaseError, match="not valid TOML"):
        load_case(bad)
    bad.write_text("[dsk]\na = 1\n")
    with pytest.raises(CaseError, match="dsk: unknown section"):
        load_case(bad)
    with pytest.raises(CaseError, match="no such file"):
        load_case(tmp_path / "missing.toml")


def test_speed_range():
    speeds = parse_speed_range("0:10000:201")
    assert len(speeds) == 201 and speeds[1] == 50.0
    with pytest.raises(CaseError):
        parse_speed_range("10:0:5")
