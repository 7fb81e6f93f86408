"""diskxval.run_files: what one process of a run built, its other processes read back, bit for bit.

validate --jobs 2's animations read the full system's rest basis that the Campbell step's process built.  The read
value must be the built value exactly (a bit off would show in the animation's numbers), a changed input must be a
different file, and the scratch folder must leave nothing behind.
"""
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import pytest

from diskxval import fem
from diskxval.case import load_case
from diskxval.fem.gyroscopic import RestBasis
from diskxval.run_files import fetch, run_files
from diskxval.threads import single_threaded_blas


def _never():
    raise AssertionError("built again: the value on file was not read")


def test_a_value_is_built_once_per_key_and_read_back_exactly(tmp_path):
    rng = np.random.default_rng(1)
    value = {"x": rng.standard_normal((5, 3)), "z": rng.standard_normal(4) + 1j * rng.standard_normal(4)}
    with run_files() as folder:
        first = fetch("demo", ["k", np.arange(3)], lambda: value)
        again = fetch("demo", ["k", np.arange(3)], _never)
        other = fetch("demo", ["k", np.arange(3.0)], lambda: {"x": np.zeros(1)})  # another dtype: another key
        assert len(list(folder.glob("demo-*.npz"))) == 2 and not list(folder.glob("*.part"))
    assert first is value
    assert all(np.array_equal(again[k], value[k]) and again[k].dtype == value[k].dtype for k in value)
    assert other["x"].tolist() == [0.0]
    assert not folder.exists()   # the block made the folder, and removed it
    # outside a block nothing is kept: every call builds
    assert fetch("demo", ["k"], lambda: {"x": np.ones(1)})["x"].tolist() == [1.0]


def _basis_arrays(case, folder):
    """In another process: the full system solved at speed, its rest basis kept in ``folder``."""
    with run_files(folder):
        model = fem.build(case, "full")
        model.solve(5400.0)
    rb, = model._bases.values()
    return {name: getattr(rb, name) for name in RestBasis.FIELDS}


def test_a_rest_basis_built_in_another_process_is_read_back_with_the_same_bits():
    # BLAS on one thread on both sides, as validate runs (a threaded BLAS sums in another order)
    case = load_case("paper", ["fem.element=morley", "fem.mesh_size=8e-3"])
    with run_files() as folder, single_threaded_blas():
        with ProcessPoolExecutor(max_workers=1) as pool:
            built = pool.submit(_basis_arrays, case, folder).result()
        assert len(list(Path(folder).glob("rest-basis-*.npz"))) == 1
        model = fem.build(case, "full")
        spun = model.solve(5400.0)   # its rest basis from the file: the other process's arrays
        read, = model._bases.values()
        assert len(list(Path(folder).glob("rest-basis-*.npz"))) == 1   # read, not built and written again
    with single_threaded_blas():
        fresh_model = fem.build(case, "full")   # no block: built here
        ref = fresh_model.solve(5400.0)
    fresh, = fresh_model._bases.values()
    for name in RestBasis.FIELDS:
        assert np.array_equal(getattr(read, name), built[name]), name
        assert np.array_equal(getattr(read, name), getattr(fresh, name)), name   # as this process builds it
    assert np.array_equal(spun.frequency_hz, ref.frequency_hz) and np.array_equal(spun.vectors, ref.vectors)


def test_a_different_matrix_is_a_different_basis():
    import scipy.sparse as sp
    M = sp.identity(4, format="csr")
    Z = sp.csr_matrix((4, 4))
    K = sp.diags([4.0, 9.0, 16.0, 25.0]).tocsr()
    with run_files():
        a = RestBasis.shared(M, Z, K, Z, Z, 1)
        b = RestBasis.shared(M, Z, (2.0 * K).tocsr(), Z, Z, 1)
    assert a.solve(0.0, 1)[0].imag.tolist() == pytest.approx([2.0])          # sqrt(4)
    assert b.solve(0.0, 1)[0].imag.tolist() == pytest.approx([np.sqrt(8.0)])  # not the first file's


def test_a_basis_asked_for_before_any_solve_gives_the_solves_of_a_fresh_model():
    # found while writing the test above: a forced response asks for the rest basis before any solve, outside the
    # solve's one-thread BLAS block; a basis built with a threaded BLAS moved the later solves by 1e-10 (measured)
    case = load_case("paper", ["fem.element=morley", "fem.mesh_size=8e-3"])
    early = fem.build(case, "full")
    early.rest_basis(early.basis_size(1))   # no block around it: the caller's BLAS threads
    spun = early.solve(5400.0)
    ref = fem.build(case, "full").solve(5400.0)
    assert np.array_equal(spun.frequency_hz, ref.frequency_hz) and np.array_equal(spun.vectors, ref.vectors)
