"""Morley and Argyris against the exact annulus and the simply supported plate.

Convergence orders are fitted as the slope of log(error) against log(h) over
three meshes, each halving h.
"""
import numpy as np
import pytest
from skfem import MeshTri

from diskxval import fem
from diskxval import load_case
from diskxval.exact import annulus_frequency, ss_plate_frequency
from diskxval.fem import eigen
from diskxval.fem.baseplate import BasePart
from diskxval.meshes.rectangle import rectangle

CASE = load_case("paper")


def _order(hs, errors):
    return float(np.polyfit(np.log(hs), np.log(errors), 1)[0])


def _disk_errors(element, sizes):
    """Signed relative errors of the (0,1) pair and the (0,0) mode."""
    d = CASE.disk
    ref = np.array([annulus_frequency(d, 1, 0)] * 2 + [annulus_frequency(d, 0, 0)])
    out = []
    for h in sizes:
        model = fem.build(CASE.with_overrides([f"fem.element={element}", f"fem.mesh_size={h}"]), "disk")
        out.append(model.solve(0.0, n_modes=3).frequency_hz[:3] / ref - 1)
    return np.array(out)


def test_morley_disk_converges_from_below_at_order_about_two():
    sizes = [2e-3, 1e-3, 0.5e-3]
    err = _disk_errors("morley", sizes)
    # Morley is softer than the plate: every frequency below the exact one (DESIGN 3.8)
    assert np.all(err < 0)
    # O(h^2) for Morley eigenvalues; on these pre-asymptotic meshes the fit gives 1.6 (ratios 2.9, 3.2 -> 4)
    assert _order(sizes, np.abs(err[:, 2])) > 1.4
    # finest mesh: within 0.2 % (measured -0.15 %, -0.09 %)
    assert np.abs(err[-1]).max() < 2e-3


def test_argyris_disk_converges_from_above_at_order_two():
    sizes = [6e-3, 3e-3, 1.5e-3]
    err = _disk_errors("argyris", sizes)
    # Argyris is conforming (stiffer than the exact plate): every frequency above (DESIGN 3.8)
    assert np.all(err > 0)
    # the polygonal circles cap the order at 2 (the graded boundary rings halve with h); measured 2.1
    assert _order(sizes, np.abs(err[:, 2])) == pytest.approx(2.0, abs=0.4)
    # finest mesh (1.5 mm, clamp rings at 0.19 mm): within 5e-5 (measured 2.5e-5)
    assert np.abs(err[-1]).max() < 5e-5


def _ss_plate_errors(element: str, divisions):
    """Element sizes and signed relative errors of the SSSS plate's (1,1) frequency."""
    plate = CASE.with_overrides(["baseplate.edges=SSSS"]).baseplate
    ref = ss_plate_frequency(plate, 1, 1)
    hs, err = [], []
    for n in divisions:
        p, t = rectangle(plate.La, plate.Lb, plate.La / n)
        part = BasePart(MeshTri(p, t), plate, element)
        f = part.free
        w2, _ = eigen.solve_symmetric(part.K[f][:, f], part.M[f][:, f], 3)
        hs.append(plate.La / n)
        err.append(np.sqrt(w2[0]) / (2 * np.pi) / ref - 1)
    return hs, np.array(err)


def test_morley_ss_plate_converges_at_order_two():
    hs, err = _ss_plate_errors("morley", (10, 20, 40))
    assert np.all(err < 0)  # Morley: from below
    # Morley eigenvalues converge at O(h^2) (measured 1.95 on these meshes)
    assert _order(hs, np.abs(err)) == pytest.approx(2.0, abs=0.25)


def test_argyris_ss_plate_converges_at_high_order():
    hs, err = _ss_plate_errors("argyris", (2, 4, 8))
    err = np.abs(err)
    # quintic elements on straight edges: eigenvalue error O(h^8) asymptotically; the fit
    # over 2, 4, 8 elements gives 4.8 (ratios 9, 89), still far above Morley's 2
    assert _order(hs, err) > 4.0
    assert err[-1] < 1e-7  # 8 x 6 elements: 5.6e-9 measured
