"""Convergence studies on real models: the reported orders match theory."""
import math

import numpy as np

from workflows.cli import main
from workflows.convergence import run_convergence
from diskxval.case import load_case
from diskxval.exact import annulus_frequency


def _exact(case):
    return lambda lab: annulus_frequency(case.disk, lab.n, lab.s) if lab.part == "disk" else None


def test_morley_eigenvalues_converge_at_order_two():
    # Morley: eigenvalue error O(h^2) (conforming-in-the-limit, Rannacher 1979); on the mesh ladder
    # the observed order of the lowest disk modes sits within 2 +- 0.5 (pre-asymptotic scatter)
    case = load_case("paper")
    h0 = 3e-3
    study = run_convergence(case, "disk", "fem", [["fem.element=morley", f"fem.mesh_size={h0 * f!r}"]
                                                  for f in (1.0, 0.71, 0.5)], n_track=7, exact=_exact(case))
    orders = [m.order for m in study.modes if math.isfinite(m.order)]
    assert len(orders) >= 5
    assert abs(float(np.median(orders)) - 2) < 0.5
    # Richardson moves every tracked value towards the exact one
    for m in study.modes:
        assert abs(m.extrapolated - m.exact) < abs(m.values[-1] - m.exact)


def test_reduced_radial_basis_converges_spectrally():
    # Jacobi radial basis: the error falls faster than any power of S; from S = 2 to S = 12 it drops
    # by more than five orders of magnitude for the lowest modes (4e-2 -> 6e-8 measured)
    case = load_case("paper")
    study = run_convergence(case, "disk", "reduced", [[f"reduced.radial={s}"] for s in (2, 4, 8, 12)], n_track=5,
                            exact=_exact(case))
    for m in study.modes:
        err = m.error_to_exact
        assert all(e1 < e0 for e0, e1 in zip(err, err[1:]))
        assert err[-1] < 1e-5 * err[0]


def test_converge_and_shapes_commands_write_their_files(tmp_path, capsys):
    assert main(["converge", "--case", "paper-fit", "--system", "disk", "--model", "reduced", "--modes", "3",
                 "--out", str(tmp_path / "c"), "--quiet"]) == 0
    assert (tmp_path / "c" / "disk_reduced_0.json").is_file()
    assert (tmp_path / "c" / "disk_reduced_0_dofs.png").is_file()
    assert main(["shapes", "--case", "paper-fit", "--system", "disk", "--model", "reduced", "--count", "2",
                 "--out", str(tmp_path / "s"), "--quiet"]) == 0
    assert len(list((tmp_path / "s").glob("*.png"))) == 2
