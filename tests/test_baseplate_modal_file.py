"""Issue 23 part 4 (FE side): the baseplate's modal model written from the FE for the reduced model's CMS.

Checked against identities the writer does not use: the foot averages of the written shapes equal the
Modes' own plate field averaged over the foot patch; the static flexibility is symmetric positive definite
and equals the modal sum to truncation (the residual ``G - sum phi phi^T / omega^2`` is positive
semidefinite and shrinks as modes are added: MacNeal's residual flexibility); the file reads back equal.
"""
import numpy as np
import pytest
import xarray as xr

from diskxval import CaseError, load_case
from diskxval.fem.modal_export import FORMAT, VERSION, baseplate_modal, write_baseplate_modal

CASE = ["fem.mesh_size=4e-3"]


def _residual(ds, n):
    phi = ds["foot_shape"].values[:, :n]
    w = 2 * np.pi * ds["frequency_hz"].values[:n]
    return ds["static_flexibility"].values - (phi / w**2) @ phi.T


def test_modal_file_holds_the_fe_modes_and_a_shrinking_residual(tmp_path):
    case = load_case("paper", CASE)
    ds = baseplate_modal(case, 24, grid=20)
    assert ds.attrs["format"] == FORMAT and ds.attrs["version"] == VERSION
    np.testing.assert_allclose(ds["modal_mass"].values, 1.0, rtol=1e-9)     # mass-normalised (round-off)
    G = ds["static_flexibility"].values
    assert np.allclose(G, G.T) and np.all(np.linalg.eigvalsh(G) > 0)
    traces = []
    for n in (4, 12, 24):
        ev = np.linalg.eigvalsh(_residual(ds, n))
        assert ev.min() >= -1e-9 * ev.max()          # the left-out modes' share: positive semidefinite
        traces.append(np.trace(_residual(ds, n) / np.diag(G)))
    assert traces[0] > traces[1] > traces[2] > 0     # shrinks as modes are kept
    path = write_baseplate_modal(case, tmp_path / "plate.nc", 8, grid=10)
    back = xr.open_dataset(path, engine="scipy")
    np.testing.assert_array_equal(back["frequency_hz"].values, baseplate_modal(case, 8, grid=10)["frequency_hz"].values)


def test_foot_shape_is_the_plate_field_averaged_over_the_foot():
    # the w-row of foot_shape against a direct average of Modes.base_w over the 10 mm patch (midpoint rule on
    # 40 x 40 points: second order, 1e-3 of the shape's scale)
    from diskxval import fem
    case = load_case("paper", CASE)
    ds = baseplate_modal(case, 4, grid=10)
    modes = fem.build(case, "base").solve(0.0, n_modes=4)
    j = case.joint
    s = (np.arange(40) + 0.5) / 40 - 0.5
    X, Y = np.meshgrid(j.xi + j.foot * s, j.zeta + j.foot * s, indexing="ij")
    avg = np.real(modes.base_w(X.ravel(), Y.ravel())).mean(axis=0)[:4]
    scale = np.abs(ds["foot_shape"].values[0]).max()
    np.testing.assert_allclose(np.abs(ds["foot_shape"].values[0]), np.abs(avg), atol=1e-3 * scale)


def test_a_free_plate_has_no_static_flexibility():
    with pytest.raises(CaseError, match="no supports"):
        baseplate_modal(load_case("paper", CASE + ["baseplate.edges=FFFF"]), 4)
