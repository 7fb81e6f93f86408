"""Order and extrapolation arithmetic on sequences with known behaviour."""
import math

import numpy as np

from diskxval.workflows.convergence import fitted_order, observed_order, richardson


def test_observed_order_and_richardson_recover_a_known_power_law():
    # f(h) = 100 + 3 h^2 + 0 ... exactly: order 2, limit 100, to round-off
    h = np.array([0.4, 0.25, 0.13])  # uneven ratios on purpose
    f = 100 + 3 * h**2
    p = observed_order(h, f)
    assert abs(p - 2) < 1e-9
    assert abs(richardson(h, f, p) - 100) < 1e-9


def test_observed_order_with_a_higher_order_term():
    # f = 1 + h^4 + 5 h^6: asymptotic order 4; three rungs at h = 0.1, 0.05, 0.025 see ~4.0 to 2 %
    h = np.array([0.1, 0.05, 0.025])
    p = observed_order(h, 1 + h**4 + 5 * h**6)
    assert abs(p - 4) < 0.08


def test_non_monotone_sequence_has_no_order():
    assert math.isnan(observed_order([0.3, 0.2, 0.1], [1.0, 0.9, 0.95]))


def test_fitted_order():
    h = np.array([0.2, 0.1, 0.05, 0.025])
    assert abs(fitted_order(h, 7 * h**3) - 3) < 1e-12
