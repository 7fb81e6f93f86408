"""Case files: base inheritance, required fields, converged defaults, paths relative to the file."""
import dataclasses
import math
from pathlib import Path

import pytest

from diskxval.case import (CHECK_NAMES, SECTIONS, CaseError, FemSettings, ReducedSettings, case_from_dict,
                           load_case)


def test_check_names_are_the_validation_checks():
    # the case layer keeps its own copy of the names (it never imports workflows); they must agree
    from diskxval.workflows.validate import DEFAULT_CHECKS
    assert set(CHECK_NAMES) == set(DEFAULT_CHECKS)


def test_setting_defaults_are_the_converged_paper_settings():
    # the defaults left in the code are the embedded paper case's converged settings, not the paper-fit reading
    paper = load_case("paper")
    for cls, section in ((ReducedSettings, paper.reduced), (FemSettings, paper.fem)):
        for f in dataclasses.fields(cls):
            assert f.default == getattr(section, f.name), (cls.__name__, f.name)
    # issue 22: sizes chosen from the band, not fixed numbers tuned to one drive
    assert (paper.reduced.radial, paper.reduced.plate_modes, paper.fem.n_modes, paper.fem.element) == (
        "auto", "auto", "auto", "argyris")


def test_every_drive_field_is_required():
    data = load_case("paper").to_dict()
    for sec in ("disk", "baseplate", "joint"):
        for name in list(data[sec]):
            trimmed = {k: (dict(v) if isinstance(v, dict) else v) for k, v in data.items()}
            del trimmed[sec][name]
            with pytest.raises(CaseError, match=rf"{sec}\.{name}: required field missing"):
                case_from_dict(trimmed)
    for name in ("mass", "It", "Ip", "includes_disk", "kz", "kr"):
        trimmed = {k: (dict(v) if isinstance(v, dict) else v) for k, v in data.items()}
        del trimmed["rotor"][name]
        with pytest.raises(CaseError, match=rf"rotor\.{name}: required field missing"):
            case_from_dict(trimmed)


def test_ktheta_from_eq1_or_required():
    data = load_case("paper").to_dict()
    del data["rotor"]["ktheta"]
    # eq. 1: k_theta = k_r (d1^2 + d2^2) = 7.6e6 * 2 * (1.3e-3)^2 = 25.688 N m/rad (round-off only)
    assert math.isclose(case_from_dict(data).rotor.k_theta, 7.6e6 * 2 * 1.3e-3**2, rel_tol=1e-12)
    del data["rotor"]["d1"]
    with pytest.raises(CaseError, match="rotor.ktheta: required.*rotor.d1 and rotor.d2"):
        case_from_dict(data)


def test_partial_file_extends_its_base(tmp_path):
    path = tmp_path / "soft disk.toml"
    path.write_text('base = "paper"\n[disk]\nE = 2.0e9\n[reduced]\nradial = 4\n')
    case, paper = load_case(path), load_case("paper")
    assert case.disk.E == 2.0e9 and case.reduced.radial == 4
    assert case.disk.a == paper.disk.a and case.rotor == paper.rotor and case.reduced.plate_modes == "auto"
    assert case.name == "soft_disk"  # never the base's name: the name picks reports/<name>/
    assert case.reference == {}  # a different disk: the paper's published numbers do not apply


def test_settings_only_change_keeps_the_reference(tmp_path):
    path = tmp_path / "finer.toml"
    path.write_text('base = "paper"\n[fem]\nmesh_size = 1.5e-3\n')
    assert load_case(path).reference == load_case("paper").reference


def test_base_by_relative_path_and_chain(tmp_path):
    (tmp_path / "drives").mkdir()
    (tmp_path / "drives" / "a.toml").write_text('base = "paper"\nname = "a"\n[baseplate]\nedges = "SSSS"\n')
    (tmp_path / "b.toml").write_text('base = "drives/a.toml"\n[joint]\nfoot = 0.0\n')
    case = load_case(tmp_path / "b.toml")
    assert (case.baseplate.edges, case.joint.foot, case.name) == ("SSSS", 0.0, "b")


def test_relative_mesh_path_resolves_from_the_case_file(tmp_path, monkeypatch):
    from diskxval.meshes.ladder import ladder_path
    mesh = Path(ladder_path("disk", 6e-3))
    (tmp_path / "cases").mkdir()
    (tmp_path / "cases" / "m.vtu").write_bytes(mesh.read_bytes())
    (tmp_path / "cases" / "c.toml").write_text('base = "paper"\n[fem]\nelement = "morley"\nmesh = "m.vtu"\n')
    monkeypatch.chdir(tmp_path)  # the working folder has no m.vtu: only the file's folder does
    case = load_case("cases/c.toml")
    assert Path(case.fem.mesh) == (tmp_path / "cases" / "m.vtu").absolute()
    from diskxval import fem
    assert fem.build(case, "disk").info["mesh"] == case.fem.mesh


def test_dict_level_messages_name_the_field():
    data = load_case("paper").to_dict()
    data["disk"]["a"] = 0.03
    with pytest.raises(CaseError, match=r"disk.a = 0.03, disk.b = 0.023: expected disk.a < disk.b"):
        case_from_dict(data)
    data = load_case("paper").to_dict()
    data["joint"]["foot"] = 0.06
    with pytest.raises(CaseError, match=r"joint.foot = 0.06: expected 0 <= foot < min\(baseplate.La, "
                                        r"baseplate.Lb\) = 0.053"):
        case_from_dict(data)


def test_sections_round_trip_through_toml(tmp_path):
    for name in ("paper", "paper-fit"):
        case = load_case(name)
        p = tmp_path / f"{name}.toml"
        p.write_text(case.to_toml())
        assert load_case(p) == case and set(case.to_dict()) >= set(SECTIONS)


@pytest.mark.parametrize("name", ["diskxval.case", "diskxval.casefile", "diskxval.io", "diskxval.limits",
                                  "diskxval.modes", "diskxval.cache", "diskxval.memory", "diskxval.fem.estimate", "diskxval.reduced.estimate"])
def test_docstring_examples(name):
    import doctest
    import importlib
    res = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert res.attempted > 0 and res.failed == 0  # every example runs and gives what it shows
