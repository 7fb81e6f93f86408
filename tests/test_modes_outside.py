"""``Modes`` evaluated outside a part: the rigid hub inside r < a, a clear error off the disk or plate."""
import numpy as np
import pytest

from diskxval import reduced
from diskxval import load_case

CASE = load_case("paper-fit")  # cheap reduced settings: the rule tested does not depend on convergence
TH = np.linspace(0.0, 2 * np.pi, 9)


@pytest.fixture(scope="module")
def rotor():
    return reduced.build(CASE, "rotor").solve(3000.0)


def test_fixed_hub_is_exactly_zero():
    modes = reduced.build(CASE, "disk").solve(0.0)
    W = modes.disk_w(np.array([0.0, 1e-3, 5e-3, CASE.disk.a * 0.999]), np.array([0.0, 1.0, 2.0, 3.0]))
    assert np.all(W == 0)  # the hub of system 'disk' is clamped to the ground: no motion at all


def test_moving_hub_is_the_spindle_rigid_motion(rotor):
    r = np.full_like(TH, 0.5 * CASE.disk.a)
    q = rotor.spindle_q()
    expect = q[0] + (r * np.sin(TH))[:, None] * q[3] - (r * np.cos(TH))[:, None] * q[4]
    # the defining formula (docs/physics.md): rigid heave plus tilt, exact to round-off
    assert np.abs(rotor.disk_w(r, TH) - expect).max() <= 1e-12 * np.abs(expect).max()


def test_hub_meets_the_disk_at_the_clamp(rotor):
    a = CASE.disk.a
    inside, on = rotor.disk_w(np.full_like(TH, a * (1 - 1e-6)), TH), rotor.disk_w(np.full_like(TH, a), TH)
    # W is continuous at r = a (the clamp); a step of 1e-6 a moves W by about slope * 1e-6 a: measured
    # 6.6e-7 of the largest value, so 1e-5 leaves margin and still catches a hub that does not move
    assert np.abs(inside - on).max() <= 1e-5 * np.abs(on).max()


@pytest.mark.parametrize("r, theta", [(0.0231, 0.0), (-1e-3, 0.0), (np.nan, 0.0), (0.01, np.inf), (np.inf, 1.0)])
def test_off_the_disk_raises(rotor, r, theta):
    with pytest.raises(ValueError, match="off the disk.*disk.b = 0.023"):
        rotor.disk_w([r], [theta])


def test_rim_within_round_off_is_accepted(rotor):
    b = CASE.disk.b
    W = rotor.disk_w([b * (1 + 1e-12)], [0.3])  # a mesh node at hypot(x, y) just past b is still the rim
    assert np.allclose(W, rotor.disk_w([b], [0.3]), rtol=1e-9, atol=0)


@pytest.mark.parametrize("x, y", [(-1e-3, 0.01), (0.075, 0.01), (0.01, 0.054), (np.nan, 0.01)])
def test_off_the_plate_raises(x, y):
    modes = reduced.build(CASE, "base").solve(0.0)
    with pytest.raises(ValueError, match="off the baseplate"):
        modes.base_w([x], [y])
    corner = modes.base_w([0.0, CASE.baseplate.La], [0.0, CASE.baseplate.Lb])
    assert corner.shape == (2, len(modes))  # the edges themselves are on the plate
