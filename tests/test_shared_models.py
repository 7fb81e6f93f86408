"""validate's steps share one drive's models (compare.models.shared_models): sharing changes the time, not the
numbers. The FE's rest basis is sized by the request and the case alone (FEModel.basis_size), so a spinning solve
gives the same bits on a fresh model and on one that solved other speeds and windows before."""
import threading

import numpy as np
import pytest

from diskxval import fem
from diskxval.case import load_case
from diskxval.compare.models import SharedModel, build_model, compare_both, shared_models

#: a coarse Morley mesh: the property is exact equality, which any mesh shows
COARSE = ["fem.element=morley", "fem.mesh_size=6e-3"]


@pytest.fixture(scope="module")
def case():
    return load_case("paper", COARSE)


def test_a_spinning_solve_does_not_depend_on_what_the_model_solved_before(case):
    # a Campbell window (fmax below the band) asks for fewer modes than the default solve at speed; with a basis
    # kept at "at least the largest request so far", the window's result would depend on whether the default
    # solve came first. Exact equality: the same basis gives the same dense eigenproblem, bit for bit.
    fresh = fem.build(case, "full")
    first = fresh.solve(3000.0, fmax=1500.0)
    used = fem.build(case, "full")
    used.solve(5400.0)                      # the default band first: the larger basis exists already
    used.solve(0.0)
    again = used.solve(3000.0, fmax=1500.0)
    assert np.array_equal(first.frequency_hz, again.frequency_hz)
    assert np.array_equal(first.vectors, again.vectors)
    assert fresh.basis_size(1) == used.basis_size(1) > 10   # one size for every request below the band's own


def test_models_and_solves_are_shared_inside_the_block_only(case):
    with shared_models(case):
        a = build_model(case, "rotor", "fem")
        assert isinstance(a, SharedModel) and build_model(case, "rotor", "fem") is a
        assert a.solve(0.0) is a.solve(0.0) and a.solve(0.0) is not a.solve(100.0)
        with shared_models(load_case("hdd35")):   # nested: the outer block's drive and models
            assert build_model(case, "rotor", "fem") is a
        seen = []
        t = threading.Thread(target=lambda: seen.append(build_model(case, "rotor", "fem")))
        t.start()
        t.join()
        assert seen[0] is not a and not isinstance(seen[0], SharedModel)  # other threads build their own
    assert not isinstance(build_model(case, "rotor", "fem"), SharedModel)


def test_a_sweep_point_inside_the_block_keeps_no_model_past_it(case):
    # the sweep engine's own per-process cache of built models would hold the block's models (and their solves)
    # after the block ends; inside a block the block keeps them
    from diskxval.workflows.sweep import point
    point._CACHE.clear()
    with shared_models(case):
        m = point._built(case, "disk", "reduced")
        assert isinstance(m, SharedModel) and point._built(case, "disk", "reduced") is m
    assert len(point._CACHE) == 0
    assert point._built(case, "disk", "reduced") is point._built(case, "disk", "reduced")  # outside: its own cache


def test_variants_of_the_drive_keep_only_the_last_few(case):
    thick = [case.with_overrides([f"baseplate.h={h}"]) for h in (0.003, 0.004, 0.005)]
    with shared_models(case):
        first = build_model(thick[0], "base", "reduced")
        assert build_model(thick[0], "base", "reduced") is first     # the thickness study's thickest plate again
        for c in thick[1:]:
            build_model(c, "base", "reduced")
        assert build_model(thick[0], "base", "reduced") is not first  # two later variants pushed it out


def test_an_fe_model_serves_cases_that_differ_in_reduced_settings_only(case):
    # the thickness study sizes its reduced model once (other [reduced] settings) for the drive's own plate: the FE
    # never reads [reduced], so that case gets the drive's FE model and solve, its modes carrying the asking case
    sized = case.with_overrides(["reduced.radial=4", "reduced.plate_modes=20"])
    with shared_models(case):
        a = build_model(case, "base", "fem")
        rest = a.solve(0.0)
        b = build_model(sized, "base", "fem")
        again = b.solve(0.0)
        assert b.case == sized and again.case == sized and rest.case == case
        assert again.vectors is rest.vectors                          # the same solve, not a second one
        assert build_model(sized, "base", "reduced") is not build_model(case, "base", "reduced")
        other = build_model(case.with_overrides(["fem.mesh_size=5e-3"]), "base", "fem")
        assert other._model is not a._model                           # an FE setting is another model
    fresh = fem.build(sized, "base").solve(0.0)
    assert np.array_equal(fresh.frequency_hz, again.frequency_hz) and np.array_equal(fresh.vectors, again.vectors)


def test_shared_comparison_is_the_fresh_one(case):
    fresh, _ = compare_both(case, "full", 5400.0)
    with shared_models(case):
        compare_both(case, "full", 0.0)
        shared, _ = compare_both(case, "full", 5400.0)
    for x, y in ((fresh.modes_a, shared.modes_a), (fresh.modes_b, shared.modes_b)):
        assert np.array_equal(x.frequency_hz, y.frequency_hz) and np.array_equal(x.vectors, y.vectors)
    assert [(p.a_index, p.b_index, p.mac) for p in fresh.pairs] == [(p.a_index, p.b_index, p.mac) for p in shared.pairs]


def test_validate_gives_the_same_bytes_with_one_or_two_processes(tmp_path):
    # with --jobs 1 the Campbell step reuses the at-rest step's FE model and its rest solve; with --jobs 2 it runs
    # in another process and builds its own: results.json must not tell them apart (timings are kept apart; both
    # run BLAS on one thread, else the sums' order alone changes the last digits)
    from diskxval.workflows.validate import run_validate
    case = load_case("paper", ["fem.element=morley", "fem.mesh_size=8e-3", "speeds.campbell=0:8000:5"])
    for jobs in (1, 2):
        run_validate(case, tmp_path / f"jobs{jobs}", jobs=jobs, steps=("at_rest", "campbell"))
    assert (tmp_path / "jobs1" / "results.json").read_bytes() == (tmp_path / "jobs2" / "results.json").read_bytes()
