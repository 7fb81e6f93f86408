"""Issue 23 part 3: the FE model on a general baseplate (gmsh mesh, supports as constraints, per-cell properties).

Checked against what the code was not built from: the rectangle model on its own tensor mesh (a rectangle
entered as an outline), Navier's SSSS plate, the exact clamped and simply supported circular plates
(Bessel: J_n I_{n+1} + I_n J_{n+1} = 0; J_{n+1}/J_n + I_{n+1}/I_n = 2 lambda / (1 - nu)), the h-scaling of a
plate's frequencies, and the limits of a spring support.
"""
import math
from functools import lru_cache

import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.special import iv, jv

from diskxval import fem, load_case
from diskxval.exact import ss_plate_frequency

RECT = "[[0, 0], [0.074, 0], [0.074, 0.053], [0, 0.053]]"
R = 0.04


def _outline(*over):
    return load_case("paper", ["baseplate.shape=outline", *over])


@lru_cache(maxsize=None)
def _solve(overrides: tuple, system="base", rpm=0.0):
    return np.asarray(fem.build(load_case("paper", list(overrides)), system).solve(rpm).frequency_hz)


def _roots(f, count, hi=20.0):
    x = np.linspace(0.3, hi, 20000)
    v = f(x)
    out = [brentq(f, x[i], x[i + 1]) for i in range(len(x) - 1)
           if np.isfinite(v[i] + v[i + 1]) and v[i] * v[i + 1] < 0 and max(abs(v[i]), abs(v[i + 1])) < 50]
    return out[:count]


def _circle_exact(p, kind, count=8):
    nu = p.nu
    eq = {"clamped": lambda n: lambda l: jv(n, l) * iv(n + 1, l) + iv(n, l) * jv(n + 1, l),
          "simply": lambda n: lambda l: jv(n + 1, l) / jv(n, l) + iv(n + 1, l) / iv(n, l) - 2 * l / (1 - nu)}[kind]
    lam = [l for n in range(4) for l in _roots(eq(n), 2) for _ in ((1,) if n == 0 else (1, 2))]
    return np.sort([l**2 / R**2 * math.sqrt(p.D / (p.rho * p.h)) / (2 * math.pi) for l in lam])[:count]


@pytest.mark.parametrize("edges, kind", [("SSSS", "simply"), ("CCCC", "clamped")])
def test_rectangle_as_outline_is_the_rectangle_model(edges, kind):
    # the same plate through the general route (gmsh mesh, constraint rows on the exact edges) and the
    # rectangle's (tensor mesh, fixed DOFs): Argyris 2 mm is converged to ~1e-6 on these modes, so 1e-5
    over = ("baseplate.shape=outline", f"baseplate.outline={RECT}",
            f'baseplate.supports=[{{kind = "{kind}", on = "outline"}}]', "fem.n_modes=8")
    a, b = _solve(over), _solve((f"baseplate.edges={edges}", "fem.n_modes=8"))
    np.testing.assert_allclose(a[:8], b[:8], rtol=1e-5)
    if edges == "SSSS":
        p = load_case("paper").baseplate
        exact = np.sort([ss_plate_frequency(p, m, n) for m in range(1, 8) for n in range(1, 8)])[:8]
        np.testing.assert_allclose(a[:8], exact, rtol=1e-4)


def test_full_system_on_an_outline_is_the_rectangle_s_at_rest_and_spinning():
    over = ("baseplate.shape=outline", f"baseplate.outline={RECT}", 'baseplate.supports=[{kind = "clamped", on = "outline"}]',
            "fem.n_modes=12")
    for rpm in (0.0, 6000.0):
        a, b = _solve(over, "full", rpm), _solve(("fem.n_modes=12",), "full", rpm)
        np.testing.assert_allclose(a[:12], b[:12], rtol=1e-5)   # measured <= 1e-6


@pytest.mark.parametrize("kind", ["clamped", "simply"])
def test_circular_plate_matches_bessel(kind):
    # the curved edge: nodes on the exact circle, Argyris's second-derivative rows with the curvature vector
    # (fem/plate_supports.py); 3 mm with the boundary at h/8: measured 1.2e-5 (clamped), 4e-6 (simply)
    case = _outline(f"baseplate.outline={{circle = [0.03, 0.03, {R}]}}",
                    f'baseplate.supports=[{{kind = "{kind}", on = "outline"}}]', "fem.mesh_size=3e-3", "fem.n_modes=8")
    f = np.asarray(fem.build(case, "base").solve().frequency_hz)[:8]
    np.testing.assert_allclose(f, _circle_exact(case.baseplate, kind), rtol=1e-4)


def test_dropping_the_curvature_term_is_caught():
    # the simply supported circle without kappa in d2w/ds2 (a straight-edge rule on a curve): measured 1.6e-4,
    # against 4e-6 with it -- over the tolerance above, so that test can fail
    from diskxval.fem import plate_supports
    case = _outline(f"baseplate.outline={{circle = [0.03, 0.03, {R}]}}", 'baseplate.supports=[{kind = "simply", on = "outline"}]',
                    "fem.mesh_size=4e-3", "fem.n_modes=4")
    from diskxval import cache
    exact = _circle_exact(case.baseplate, "simply", 4)
    right = np.max(np.abs(np.asarray(fem.build(case, "base").solve().frequency_hz)[:4] / exact - 1))
    real = plate_supports.curve_frame
    try:
        plate_supports.curve_frame = lambda shape, xy: real(shape, xy)[:2] + (np.zeros(2),)
        with cache.disabled():   # a fresh build: no cached reduction of the right rows
            f = np.asarray(fem.build(case, "base").solve().frequency_hz)[:4]
    finally:
        plate_supports.curve_frame = real
    wrong = np.max(np.abs(f / exact - 1))
    assert wrong > 1e-4 and wrong > 10 * right, (wrong, right)


def test_morley_converges_at_second_order_on_the_circle():
    errs = []
    for h in (4e-3, 2e-3):
        case = _outline(f"baseplate.outline={{circle = [0.03, 0.03, {R}]}}", 'baseplate.supports=[{kind = "clamped", on = "outline"}]',
                        "fem.element=morley", f"fem.mesh_size={h}", "fem.n_modes=4")
        f = np.asarray(fem.build(case, "base").solve().frequency_hz)[0]
        errs.append(abs(f / _circle_exact(case.baseplate, "clamped", 1)[0] - 1))
    order = math.log(errs[0] / errs[1]) / math.log(2)
    assert 1.5 <= order <= 2.6, (errs, order)   # Morley: O(h^2) for frequencies


def test_a_region_carries_its_thickness():
    # one region covering the whole plate at twice the thickness: D / (rho h) ~ h^2, so every frequency doubles
    # (the same mesh: round-off only, 1e-9); a boss (part of the plate) lands in between
    base = ("baseplate.shape=outline", f"baseplate.outline={RECT}", 'baseplate.supports=[{kind = "clamped", on = "outline"}]',
            "fem.n_modes=6", "fem.element=morley", "fem.mesh_size=4e-3")
    f1 = _solve(base)
    f2 = _solve(base + (f"baseplate.regions=[{{polygon = {RECT}, h = 0.8e-3}}]",))
    boss = _solve(base + ("baseplate.regions=[{circle = [0.0265, 0.0265, 0.015], h = 0.8e-3}]",))
    np.testing.assert_allclose(f2[:6], 2 * f1[:6], rtol=1e-9)
    assert np.all(f1[:6] < boss[:6]) and np.all(boss[:6] < f2[:6])


def test_point_supports_and_springs():
    corners = "[0.005, 0.005], [0.069, 0.005], [0.069, 0.048], [0.005, 0.048]"
    pts = [f'{{kind = "point", at = [{x}]}}' for x in corners.split("], [")]
    pts = [p.replace("[[", "[").replace("]]", "]") for p in pts]
    rigid = ("baseplate.shape=outline", f"baseplate.outline={RECT}", f"baseplate.supports=[{', '.join(pts)}]", "fem.n_modes=6")
    f_rigid = _solve(rigid)

    def spring(k):
        sp = [p.replace("}", f", kz = {k}}}") for p in pts]
        return _solve(rigid[:2] + (f"baseplate.supports=[{', '.join(sp)}]", "fem.n_modes=6"))
    stiff, soft = spring(1e12), spring(1.0)
    np.testing.assert_allclose(stiff[:6], f_rigid[:6], rtol=1e-4)    # a stiff spring is a rigid support
    # a soft one (1 N/m on a 12.8 g plate: rigid-body bounce sqrt(4 k / m) / 2 pi = 2.8 Hz) leaves three
    # near-rigid modes far below the supported plate's first
    assert soft[2] < 0.05 * f_rigid[0]
    free = _solve(rigid[:2] + ("baseplate.supports=[]", "fem.n_modes=6"))
    assert np.all(free[:3] == 0.0) and free[3] > 100.0                # free-free: three rigid-body modes


def test_a_dropped_support_changes_the_answer():
    over = ("baseplate.shape=outline", f"baseplate.outline={RECT}", "fem.n_modes=4", "fem.element=morley", "fem.mesh_size=4e-3")
    both = _solve(over + ('baseplate.supports=[{kind = "clamped", on = "edge:0"}, {kind = "clamped", on = "edge:2"}]',))
    one = _solve(over + ('baseplate.supports=[{kind = "clamped", on = "edge:0"}]',))
    assert one[0] < 0.8 * both[0]
