"""Issue 23 part 4: the reduced model with a modal baseplate (component mode synthesis + residual flexibility).

The modal file comes from the FE (diskxval.fem.modal_export); the reduced model reads it and couples it at the
foot.  Checked against the independent FE model of the full system: the error falls with the kept mode count
N, the residual flexibility helps at small N (it restores the left-out modes' static share), and with enough
modes every pair below 3 kHz is within 0.1 % with MAC >= 0.99.  Bad files: one line, exit 2.
"""
from functools import lru_cache

import numpy as np
import pytest

from diskxval import CaseError, fem, load_case, reduced
from diskxval.compare.run import compare_modes
from diskxval.fem.modal_export import write_baseplate_modal

BAND = 3000.0


@pytest.fixture(scope="module")
def plate_file(tmp_path_factory):
    return write_baseplate_modal(load_case("paper"), tmp_path_factory.mktemp("modal") / "plate.nc", 40, grid=50)


@lru_cache(maxsize=None)
def _fe(rpm):
    return fem.build(load_case("paper"), "full").solve(rpm)


def _worst(plate_file, n, residual, rpm=0.0):
    case = load_case("paper", ["reduced.plate=modal", f"reduced.plate_file={plate_file}", f"reduced.plate_modes={n}",
                               f"reduced.residual={'true' if residual else 'false'}"])
    cmp = compare_modes(reduced.build(case, "full", [rpm]).solve(rpm), _fe(rpm), case)
    pairs = [p for p in cmp.pairs if max(p.freq_a, p.freq_b) <= BAND]
    return max(abs(p.error_pct) for p in pairs), min(p.mac for p in pairs), len(pairs)


def test_error_falls_with_n_and_the_residual_helps(plate_file):
    # measured (paper drive, rest): N = 4: 24.5 % without the residual, 1.2 % with it; N = 10: 10.2 % / 0.16 %
    rows = {(n, r): _worst(plate_file, n, r)[0] for n in (4, 10, 30) for r in (False, True)}
    assert rows[(4, True)] < 0.2 * rows[(4, False)] and rows[(10, True)] < 0.2 * rows[(10, False)]
    assert rows[(4, True)] > rows[(10, True)] > rows[(30, True)]


@pytest.mark.parametrize("rpm", [0.0, 10000.0])
def test_modal_baseplate_matches_the_fe_full_system(plate_file, rpm):
    # issue 23: every mode below 3 kHz paired with MAC >= 0.99 and |df| <= 0.1 % (measured at N = 30 with the
    # residual: 0.0085 %, MAC 0.9998 at rest)
    worst, mac, n = _worst(plate_file, 30, True, rpm)
    assert n >= 15 and worst <= 0.1 and mac >= 0.99, (worst, mac, n)


def test_residual_flexibility_in_series_with_the_bearing():
    # a foot compliance G_ww in series with k_z: the condensed axial stiffness is 1 / (1/k_z + G_ww) exactly
    from diskxval.reduced.joint import relative_motion
    from diskxval.reduced.modal_plate import residual_stiffness
    joint = load_case("paper").joint
    k = np.array([6.27e6, 7.6e6, 7.6e6, 25.7, 25.7])
    G = np.diag([2e-7, 0.0, 0.0])
    Ja = relative_motion(joint, np.zeros((3, 0)))
    dK = residual_stiffness(Ja, relative_motion(joint, np.eye(3))[:, 5:], k, G)
    assert k[0] + dK[0, 0] == pytest.approx(1 / (1 / k[0] + 2e-7), rel=1e-12)
    assert np.allclose(residual_stiffness(Ja, relative_motion(joint, np.eye(3))[:, 5:], k, np.zeros((3, 3))), 0)


def test_bad_modal_files_are_one_line(plate_file, tmp_path):
    import xarray as xr
    base = ["reduced.plate=modal", "reduced.plate_modes=8"]

    def refused(path, words, extra=()):
        case = load_case("paper", base + [f"reduced.plate_file={path}", *extra])
        with pytest.raises(CaseError) as exc:
            reduced.build(case, "full")
        for w in words:
            assert w in str(exc.value), (w, str(exc.value))
    ds = xr.open_dataset(plate_file, engine="scipy").load()
    wrong = ds.copy()
    wrong.attrs["version"] = 99
    wrong.to_netcdf(tmp_path / "v.nc", engine="scipy")
    refused(tmp_path / "v.nc", ["version", "expected"])
    scaled = ds.copy()
    scaled["modal_mass"] = scaled["modal_mass"] * 1.01
    scaled.to_netcdf(tmp_path / "m.nc", engine="scipy")
    refused(tmp_path / "m.nc", ["modal mass", "mass-normalised"])
    refused(plate_file, ["holds 40 modes"], ["reduced.plate_modes=50"])
    refused(tmp_path / "none.nc", ["no such file"])
    refused(plate_file, ["foot_xi", "the case's foot"], ["joint.xi=0.03"])


IRREGULAR = ["baseplate.shape=outline",
             "baseplate.outline=[[0, 0], [0.074, 0], [0.074, 0.040], [0.060, 0.053], [0, 0.053]]",
             "baseplate.holes=[{circle = [0.058, 0.030, 0.006]}, {polygon = [[0.005, 0.042], [0.018, 0.042], "
             "[0.018, 0.049], [0.005, 0.049]]}]",
             "baseplate.regions=[{circle = [0.0265, 0.0265, 0.012], h = 0.8e-3}]",
             'baseplate.supports=[{kind = "point", at = [0.004, 0.004]}, {kind = "point", at = [0.070, 0.004]}, '
             '{kind = "point", at = [0.004, 0.049], kz = 5e6}, {kind = "point", at = [0.056, 0.049], kz = 5e6}, '
             '{kind = "clamped", on = "edge:0"}]']


def test_irregular_plate_cms_matches_the_fe(tmp_path):
    # a notched outline, two cut-outs, a 0.8 mm boss, two rigid and two sprung screws and one clamped edge: the
    # reduced model with 30 of the FE plate's modes + residual against the FE full system (measured 0.022 %,
    # MAC 0.9985 at rest and 0.9987 at 10000 rpm); with 10 modes and no residual it is visibly worse
    case = load_case("paper", IRREGULAR + ["fem.mesh_size=3e-3"])   # the file and the reference: one FE mesh
    path = write_baseplate_modal(case, tmp_path / "irregular.nc", 40, grid=80)
    for rpm in (0.0, 10000.0):
        fe_modes = fem.build(case, "full").solve(rpm)
        cm = case.with_overrides(["reduced.plate=modal", f"reduced.plate_file={path}", "reduced.plate_modes=30"])
        cmp = compare_modes(reduced.build(cm, "full", [rpm]).solve(rpm), fe_modes, cm)
        pairs = [p for p in cmp.pairs if max(p.freq_a, p.freq_b) <= BAND]
        assert len(pairs) >= 20
        assert max(abs(p.error_pct) for p in pairs) <= 0.1 and min(p.mac for p in pairs) >= 0.99


def test_a_file_of_another_plate_is_refused(plate_file):
    # the file records its plate: a thicker plate with the same file would be wrong silently
    case = load_case("paper", ["reduced.plate=modal", f"reduced.plate_file={plate_file}", "reduced.plate_modes=8",
                               "baseplate.h=0.5e-3"])
    with pytest.raises(CaseError, match="another \\[baseplate\\]"):
        reduced.build(case, "full")


def test_the_grid_field_does_not_fade_at_a_free_edge():
    # the file's grid is NaN off the plate: a point on the plate within a cell of its edge must read the plate's
    # field. A linear w = 1 + x on a disc: nearest-node filling errs by at most the gradient times a cell's diagonal
    # (1.4 h: measured 0.020 here); counting the off-plate nodes as 0 erred by up to 1.52 (w faded towards 0)
    from diskxval.reduced.modal_plate import ModalPlate
    g = np.linspace(0.0, 1.0, 41)                       # h = 0.025
    X, Y = np.meshgrid(g, g, indexing="ij")
    w = np.where(np.hypot(X - 0.5, Y - 0.5) < 0.4, 1 + X, np.nan)[:, :, None]
    plate = ModalPlate(np.array([100.0]), np.zeros((3, 1)), np.zeros((3, 3)), (g, g, w))
    t = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    x, y = 0.5 + 0.395 * np.cos(t), 0.5 + 0.395 * np.sin(t)   # on the plate, within a cell of its edge
    err = np.abs(plate.evaluate_on(x, y)[:, 0] - (1 + x))
    assert err.max() < 1.5 * 0.025
