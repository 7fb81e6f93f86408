"""Plate labels read from the shape's nodal lines: right on free edges too, in both models (issue 22, item 3)."""
import warnings

import numpy as np
import pytest

from diskxval import load_case
from diskxval.compare.models import build_model
from diskxval.modes import PLATE_GRID, UnsupportedPlateWarning, plate_half_waves


def _plate_labels(edges, model, extra=()):
    """``{(m, n): [f, ...]}`` of the base system's modes below 5 kHz."""
    # reduced: 160 plate functions, converged to <= 2e-4 on these plates (issue 22); FE: the default Argyris mesh
    sets = [f"baseplate.edges={edges}", "reduced.plate_modes=160", *extra]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UnsupportedPlateWarning)
        modes = build_model(load_case("paper", sets), "base", model).solve(0.0)
    out = {}
    for f, lab in zip(modes.frequency_hz, modes.labels):
        if f < 5000 and not lab.rigid:
            out.setdefault(lab.plate_mn, []).append(float(f))
    return out


@pytest.mark.parametrize("model", ["reduced", "fem"])
def test_fcfc_labels_count_half_waves_across_the_free_direction(model):
    lab = _plate_labels("FCFC", model)
    # free at x = 0 and x = La: (m, 1) for m = 1..6 rise in frequency; the modes the sine projection called
    # (2,1) #2, (3,1) #2, (2,2) #2 and (4,1) are (4,1) 1762, (5,1) 2743, (4,2) 3263 and (6,1) 4098 Hz (FE)
    assert [len(lab[(m, 1)]) for m in range(1, 7)] == [1] * 6
    f_m1 = [lab[(m, 1)][0] for m in range(1, 7)]
    assert f_m1 == sorted(f_m1)
    # each label names one mode only (no '#2' needed): the shape decides, not a projection's tie
    assert all(len(v) == 1 for v in lab.values())
    # the FE values (4,1), (5,1), (4,2), (6,1); 1 % covers the two models' difference (measured <= 0.6 %)
    for mn, f in (((4, 1), 1761.85), ((5, 1), 2743.07), ((4, 2), 3262.52), ((6, 1), 4097.79)):
        assert lab[mn][0] == pytest.approx(f, rel=1e-2), mn


@pytest.mark.parametrize("edges, expected", [
    # SSSS: the exact order of sin(m pi x/La) sin(n pi y/Lb) frequencies, La/Lb = 74/53
    ("SSSS", [(1, 1), (2, 1), (1, 2), (3, 1), (2, 2), (3, 2), (4, 1), (1, 3), (2, 3), (4, 2), (3, 3), (5, 1)]),
    ("CCCC", [(1, 1), (2, 1), (1, 2), (3, 1), (2, 2), (3, 2), (4, 1), (1, 3), (2, 3)]),
])
@pytest.mark.parametrize("model", ["reduced", "fem"])
def test_supported_plate_labels_unchanged(edges, expected, model):
    lab = _plate_labels(edges, model)
    order = sorted(lab, key=lambda mn: lab[mn][0])
    assert order == expected and all(len(v) == 1 for v in lab.values())


def test_free_plate_elastic_labels_and_rigid_modes():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UnsupportedPlateWarning)
        modes = build_model(load_case("paper", ["baseplate.edges=FFFF", "reduced.plate_modes=160"]),
                            "base", "reduced").solve(0.0)
    texts = [l.text for l in modes.labels]
    # three rigid-body modes, then the twist (one nodal line each way: (2,2)) and the first x-bending
    # (two nodal lines across x: (3,1)) of the free 74 x 53 mm plate
    assert texts[:5] == ["rigid-body"] * 3 + ["(2,2) baseplate", "(3,1) baseplate"]


def test_half_wave_count_ignores_tiny_lobes_and_reads_complex_fields():
    x = np.linspace(0, 1, PLATE_GRID)
    X, Y = np.meshgrid(x, x, indexing="ij")
    w = np.sin(3 * np.pi * X) * np.sin(np.pi * Y)
    # a 5 % lobe of the wrong sign next to an edge (below the 10 % floor: an FE wiggle at a clamp) adds no
    # crossing, though it is a sign change on every line; a complex phase changes nothing
    ripple = w.copy()
    ripple[1] = -0.05 * np.sin(np.pi * x)
    cols = np.column_stack([w.ravel(), (1j * ripple).ravel(), np.zeros(PLATE_GRID**2)])
    assert plate_half_waves(cols) == [(3, 1), (3, 1), None]
    # a real 4 x 2 pattern reads (4, 2): the count is not limited to the old 8-wave projection either
    assert plate_half_waves((np.sin(4 * np.pi * X) * np.sin(2 * np.pi * Y)).reshape(-1, 1)) == [(4, 2)]
