"""Observation grid: weights make the observed inner product physical."""
import math

import numpy as np
import pytest

from diskxval import load_case
from diskxval.compare.observe import make_grid
from toys import FieldObserver, annulus_modes, plate_modes
from diskxval.modes import make_modes


@pytest.fixture(scope="module")
def case():
    return load_case("paper")


def test_plate_gram_is_modal_mass(case):
    p = case.baseplate
    modes = plate_modes(case, 2, 2)
    g = make_grid(case, "base")
    G = g.observe(modes).conj().T @ g.observe(modes)
    # sum w_i^2 |phi|^2 = rho h * integral sin^2 sin^2 dA = rho h La Lb / 4 for every sine mode;
    # the midpoint rule on 24 x 18 cells is exact for these products up to round-off
    expected = p.rho * p.h * p.La * p.Lb / 4
    assert np.allclose(np.abs(np.diag(G)), expected, rtol=1e-9)
    # and distinct sine modes are orthogonal in the weighted space (off-diagonal < 1e-9 of the diagonal)
    assert np.abs(G - np.diag(np.diag(G))).max() < 1e-9 * expected


def test_disk_area_weight_integrates_annulus(case):
    d = case.disk
    g = make_grid(case, "disk", weighting="area")
    # a unit field: sum of squared weights = annulus area, exact for the midpoint rule in r (r is linear)
    assert np.sum(g.w_disk**2) == pytest.approx(math.pi * (d.b**2 - d.a**2), rel=1e-12)
    gm = make_grid(case, "disk")
    # mass weighting: the disk's mass (0.72 kg/m^2 x 1.567e-3 m^2 = 1.13 g)
    assert np.sum(gm.w_disk**2) == pytest.approx(d.mass, rel=1e-12)


def test_spindle_block_uses_hub_inertia_and_radius(case):
    d = case.disk
    hub = case.rotor.hub(d)
    # a pure tilt theta_x = 1 of the spindle, seen only through spindle_q (disk field zero)
    obs = FieldObserver(disk_fns=[None], spindle_map=np.array([[0.0], [0], [0], [1], [0]]))
    m = make_modes("toy", "rotor", case, 0.0, [1000j], np.ones((1, 1)), obs, [[0, 1, 0, 0]])
    g = make_grid(case, "rotor")
    o = g.observe(m)
    assert o.shape == (g.size, 1)
    # |b theta * sqrt(It_hub / b^2)|^2 = It_hub * theta^2: the hub's rotary inertia, as a kinetic-energy weight
    assert np.sum(np.abs(o) ** 2) == pytest.approx(hub["It"], rel=1e-12)
    shares = g.part_norms(o)
    assert shares[0, 2] == pytest.approx(1.0)        # all of it in the spindle block


def test_grid_rejects_other_system(case):
    with pytest.raises(ValueError, match="system"):
        make_grid(case, "base").observe(annulus_modes(case))
