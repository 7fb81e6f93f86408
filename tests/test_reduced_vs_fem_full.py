"""The reduced model with the Legendre plate basis against the FE model (issue 14).

FE runs are the expensive part: each is built once per session (module-scope cache) at the case's
own FE settings (Argyris, 2 mm), which are converged well below the asserted tolerances: against
1 mm the full system's modes below 2.6 kHz move by <= 5.8e-5 at rest and 9.4e-5 at 10000 rpm (the
disk-dominated (0,4) waves), the FCFC and CFFF plates' six lowest by <= 4.7e-5 against 0.7 mm
(runs of 2026-12-16, docs/reduced.md section 5).
"""
from functools import lru_cache

import numpy as np
import pytest

from diskxval import fem
from diskxval import reduced
from diskxval.compare.run import compare_modes
from diskxval import load_case

BAND_HZ = 2600.0   # issue 14: every paired mode below 2.6 kHz


@lru_cache(maxsize=None)
def _fe_model(overrides: tuple, system: str):
    return fem.build(load_case("paper", list(overrides)), system)


@lru_cache(maxsize=None)
def _fe(overrides: tuple, system: str, rpm: float):
    return _fe_model(overrides, system).solve(rpm)


def _pairs(case, system, rpm, overrides=()):
    cmp = compare_modes(reduced.build(case, system).solve(rpm), _fe(tuple(overrides), system, rpm), case)
    return [p for p in cmp.pairs if max(p.freq_a, p.freq_b) < BAND_HZ], cmp


@pytest.mark.parametrize("rpm", [0.0, 10000.0])
def test_full_system_within_0p1_percent_of_fe_at_the_defaults(rpm):
    # issue 14 target: <= 0.1 % on every paired mode below 2.6 kHz at 117 DOFs (<= 137 of the old
    # default).  Measured against 1 mm: <= 2.3e-5 at both speeds; against these 2 mm runs <= 7.3e-5 at
    # rest and 1.1e-4 at 10000 rpm (disk-dominated (0,4) waves: the FE's own 2 mm error, docstring).
    # issue 14's fixed sizes (n <= 4, 8 radial, P = 40), before the "auto" sizes of issue 22 (test_auto_sizes)
    case = load_case("paper", ["reduced.diameters=4", "reduced.radial=8", "reduced.plate_modes=40", "fem.n_modes=20"])
    pairs, _ = _pairs(case, "full", rpm)
    assert reduced.build(case, "full").ndof <= 137
    assert len(pairs) >= 13   # all in-band FE modes but the (0,5) pair (diameters = 4) at 10000 rpm
    worst = max(abs(p.error_pct) for p in pairs)
    assert worst < 0.1, [(p.freq_a, p.freq_b) for p in pairs]


def test_beam_basis_at_the_old_default_misses_the_plate_coupled_modes():
    # the same FE run, the same DOFs with the beam products (plate_modes 60, 137 DOFs): the plate-coupled
    # rocking mode near 1045 Hz is 0.52 % high (measured), so the test above can fail
    case = load_case("paper", ["reduced.plate_basis=beam", "reduced.plate_modes=60"])
    pairs, _ = _pairs(case, "full", 0.0)
    assert max(abs(p.error_pct) for p in pairs) > 0.25


@pytest.mark.parametrize("edges", ["FCFC", "CFFF"])
def test_free_edge_plates_match_fe_to_1e_4(edges):
    # free edges meet clamped ones at Kirchhoff corner singularities: convergence is algebraic
    # (docs/reduced.md), 240 functions put the six lowest within 1e-4 of the FE (measured <= 5.1e-5
    # for FCFC, 2.8e-5 for CFFF against 2 mm; 9.6e-5 / 4.6e-5 against 0.7 mm)
    over = (f"baseplate.edges={edges}",)
    case = load_case("paper", [*over, "reduced.plate_modes=240"])
    f = np.sort(reduced.build(case, "base").eigen(0.0)[0].imag) / (2 * np.pi)
    f = f[f > 1.0]
    g = _fe(over, "base", 0.0).frequency_hz
    g = g[g > 1.0]
    np.testing.assert_allclose(f[:6], g[:6], rtol=1e-4)
