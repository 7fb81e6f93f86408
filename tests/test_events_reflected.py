"""Crossings of tracked branches use the signed frequencies: a reflected backward wave is no crossing (issue 25)."""
import numpy as np

from diskxval.compare.events import find_crossings


def test_reflected_branch_crosses_only_where_the_signed_frequencies_meet():
    # branch 0: a backward wave, signed 200 - 0.04 s Hz (through 0 Hz at 5000 rpm, reported as |f| with sign -1
    # after); branch 1: 50 Hz. |f0| meets 50 Hz at 3750 and 6250 rpm, the eigenvalues only at 3750 (f0 = +50):
    # without the sign rule the second is a false crossing
    S = np.linspace(0.0, 10000.0, 41)
    f0 = 200.0 - 0.04 * S
    freq = np.vstack([np.abs(f0), np.full_like(S, 50.0)])
    sign = np.vstack([np.where(f0 >= 0, 1, -1), np.ones_like(S, int)])
    shapes = [np.eye(2) for _ in S]
    labels = [["(0,2) backward"] * S.size, ["(1,1) baseplate"] * S.size]
    mac = np.ones_like(freq)
    kw = dict(mac_min=0.9, verified={}, tie_tol=1e-6)
    found = find_crossings(S, freq, mac, shapes, labels, sign=sign, **kw)
    assert [round(c.speed_rpm) for c in found] == [3750]
    assert [round(c.speed_rpm) for c in find_crossings(S, freq, mac, shapes, labels, **kw)] == [3750, 6250]
