"""Design sweeps: exact parameter effects, resume, failures, Dask == serial, the store and the CLI interface.

Small on purpose: the disk system with a coarse Morley mesh (the physics of the models is tested
elsewhere; here what is tested is that the sweep carries the numbers faithfully).
"""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from diskxval import CaseError, load_case
from diskxval.workflows.cli import main
from diskxval.workflows.sweep import SweepDefinition, parse_param, run_sweep
from diskxval.workflows.sweep.definition import from_section
from diskxval.workflows.sweep import store

COARSE = ["fem.element=morley", "fem.mesh_size=6e-3", "fem.n_modes=8"]


@pytest.fixture(scope="module")
def coarse():
    return load_case("paper", COARSE)


def test_disk_modulus_scales_every_frequency_by_sqrt_e(coarse):
    # K is linear in E and M does not depend on it, so every disk-system frequency goes as sqrt(E)
    # exactly; 1e-6 (the issue's bound) is far above the eigen-solvers' ~1e-12 round-off
    e0 = coarse.disk.E
    d = SweepDefinition.from_specs([f"disk.E={0.5 * e0!r},{e0!r},{3.0 * e0!r}"], fe="all")
    res = run_sweep(coarse, d, "disk", workers=0, n_modes=6)
    ds = res.dataset
    assert (ds["status"].values == "ok").all()
    for name in ("reduced_hz", "fem_hz"):
        f = ds[name].values  # (E, mode)
        ratio = f / f[1]
        expect = np.sqrt(ds["disk.E"].values / e0)[:, None]
        assert np.max(np.abs(ratio / expect - 1)) < 1e-6, name
    # the paired error is a ratio of two sqrt(E) frequencies: it must not move with E (same 1e-6 reason);
    # sorted per point, since which reduced member of a degenerate (cos, sin) pair takes which FE member
    # is arbitrary
    err = np.sort(ds["error_pct"].values, axis=1)
    assert np.max(np.abs(err - err[1])) < 1e-6 * 100


def test_a_killed_sweep_resumes_without_recomputing_a_finished_point(coarse, tmp_path):
    d = SweepDefinition.from_specs(["disk.h=0.5e-3,0.6e-3,0.7e-3", "speed=0,2000"], fe="every:2")
    full = run_sweep(coarse, d, "disk", workers=0, n_modes=4).to_dict()

    class Killed(BaseException):  # stands for SIGKILL: nothing after it runs in the sweep
        pass

    def kill_after_two(point, rec):
        if len(done) == 2:
            raise Killed
        done.append(rec["key"])
    done = []
    with pytest.raises(Killed):
        run_sweep(coarse, d, "disk", workers=0, n_modes=4, out=tmp_path, on_point=kill_after_two)
    import zarr
    g = zarr.open_group(str(tmp_path / "sweep.zarr"), mode="r+")
    for name in ("reduced_hz", "status"):  # as if the kill had hit an append half-way: some arrays longer
        g[name].resize((4,) + g[name].shape[1:])
    stored = store.read_log(tmp_path / "sweep.zarr")
    assert len(stored) == 3 and set(done) < set(stored)  # 3rd point was stored before the "kill"

    again = []
    res = run_sweep(coarse, d, "disk", workers=0, n_modes=4, out=tmp_path,
                    on_point=lambda p, rec: again.append(rec["key"]))
    assert res.reused == 3 and res.computed == 3 and len(again) == 3
    assert not set(again) & set(stored)  # no finished point solved twice
    assert res.to_dict()["points"] == full["points"]  # resumed numbers equal an uninterrupted run's
    # a third run solves nothing
    assert run_sweep(coarse, d, "disk", workers=0, n_modes=4, out=tmp_path).computed == 0


def test_a_failing_point_is_recorded_and_the_rest_completes(tmp_path):
    # fem.n_modes = 500 is a valid case value, but the 8 mm mesh has only 441 DOFs: that point's FE
    # solve refuses it at run time; the two others must complete with their numbers
    case = load_case("paper", ["fem.element=morley", "fem.mesh_size=8e-3"])
    d = SweepDefinition.from_specs(["fem.n_modes=6,500,8"], fe="all")
    res = run_sweep(case, d, "disk", workers=0, n_modes=4, out=tmp_path)
    pts = res.to_dict()["points"]
    assert [p["status"] for p in pts] == ["ok", "failed", "ok"]
    assert "n_modes = 500" in pts[1]["message"] and pts[1]["reduced_hz"] == []
    assert len(pts[0]["pairs"]) == 4 and len(pts[2]["pairs"]) == 4
    # the failure is in the store too (it is a result, not recomputed on resume)
    log = store.read_log(tmp_path / "sweep.zarr")
    assert sorted(r["status"] for r in log.values()) == ["failed", "ok", "ok"]


def test_two_worker_local_cluster_equals_the_serial_run(coarse):
    # same inputs, same numbers, bit for bit: the point tasks are independent and BLAS runs on one
    # thread in both (exact equality, no tolerance)
    d = SweepDefinition.from_specs(["disk.h=0.5e-3,0.7e-3", "speed=0,3000"], fe="all")
    serial = run_sweep(coarse, d, "disk", workers=0, n_modes=5).to_dict()
    dask2 = run_sweep(coarse, d, "disk", workers=2, n_modes=5).to_dict()
    assert dask2 == serial
    assert all(p["status"] == "ok" and len(p["pairs"]) == 5 for p in serial["points"])


def test_store_records_case_definition_version_and_netcdf_round_trip(coarse, tmp_path):
    import xarray as xr
    d = SweepDefinition.from_specs(["disk.h=0.5e-3,0.6e-3"], fe="none")
    res = run_sweep(coarse, d, "disk", workers=0, n_modes=3, out=tmp_path, netcdf=True)
    grid = xr.open_zarr(tmp_path / "sweep.zarr", group="grid", consolidated=False)
    assert load_case("paper", COARSE).to_toml() == grid.attrs["case_toml"]
    assert json.loads(grid.attrs["definition"])["params"] == [{"key": "disk.h", "spec": "0.5e-3,0.6e-3"}]
    assert grid.attrs["diskxval_version"]
    nc = xr.open_dataset(tmp_path / "sweep.nc", engine="scipy")
    # the file stores the same doubles: exact
    np.testing.assert_array_equal(nc["reduced_hz"].values, res.dataset["reduced_hz"].values)
    assert list(nc["reduced_label"].values[0]) == list(res.dataset["reduced_label"].values[0])


def test_grids_lists_logs_and_sampled_designs():
    assert parse_param("baseplate.h=1e-3:2e-3:3").values == (1e-3, 1.5e-3, 2e-3)
    np.testing.assert_allclose(parse_param("rotor.kr=log:1e6:1e8:5").values, np.logspace(6, 8, 5), rtol=1e-12)
    assert parse_param("speed=0,3000").values == (0.0, 3000.0)
    d = SweepDefinition.from_specs(["rotor.kz=lhs:1e6:1e7", "joint.l=lhs:1e-3:9e-3"], samples=8, seed=3)
    kz = d.coords()["rotor.kz"][1]
    assert d.dims == ("sample",) and len(kz) == 8 and kz.min() >= 1e6 and kz.max() <= 1e7
    # a Latin hypercube puts exactly one sample in each of the 8 equal strata of every range
    assert sorted(np.floor((kz - 1e6) / (9e6 / 8)).astype(int).tolist()) == list(range(8))
    again = SweepDefinition.from_specs(["rotor.kz=lhs:1e6:1e7", "joint.l=lhs:1e-3:9e-3"], samples=8, seed=3)
    np.testing.assert_array_equal(again.coords()["rotor.kz"][1], kz)  # same seed, same design
    sob = SweepDefinition.from_specs(["rotor.kz=sobol:1e6:1e7"], samples=8)
    assert sob.shape == (8,)
    # every:4 on a 20 x 20 grid is the 5 x 5 sub-grid
    g = SweepDefinition.from_specs(["disk.h=0.4e-3:0.8e-3:20", "disk.E=1e9:3e9:20"], fe="every:4")
    assert sum(p.fe for p in g.points()) == 25


@pytest.mark.parametrize("specs, kw, text", [
    (["disk.Q=1,2"], {}, "not a numeric case field"),
    (["disk.h=1:2"], {}, "expected start:stop:count"),
    (["disk.h=log:0:1:3"], {}, "log grid"),
    (["disk.h=1,1"], {}, "repeated"),
    (["disk.h=1,2", "disk.h=3,4"], {}, "given twice"),
    (["rotor.kz=lhs:1:2", "rotor.kr=sobol:1:2"], {}, "one sampled design"),
    (["disk.h=1,2"], {"fe": "every:0"}, "every:K"),
    (["disk.h=1,2"], {"fe": "adaptive:1:2"}, "adaptive:K:N"),
    (["disk.h=lhs:1:2"], {"fe": "adaptive:2:2"}, "adaptive FE needs grid"),
    (["joint.diagonal=0,0.5", "joint.xi=0.02,0.03"], {}, "joint.diagonal"),
])
def test_bad_definitions_are_refused(specs, kw, text):
    with pytest.raises(CaseError, match=text):
        SweepDefinition.from_specs(specs, **kw)


def test_invalid_point_is_refused_before_anything_runs_naming_point_and_field(coarse, tmp_path):
    d = SweepDefinition.from_specs(["baseplate.h=0.4e-3,0.02"], fe="all")
    with pytest.raises(CaseError, match=r"sweep point 1 \(baseplate.h=0.02\): baseplate.h = 0.02"):
        run_sweep(coarse, d, "full", workers=0, out=tmp_path)
    assert not (tmp_path / "sweep.zarr").exists()  # nothing ran, nothing written
    # with skip_invalid the refusal is a recorded failed point (reduced only keeps this cheap)
    d = SweepDefinition.from_specs(["baseplate.h=0.4e-3,0.02"], fe="none")
    res = run_sweep(coarse, d, "full", workers=0, n_modes=3, skip_invalid=True)
    assert [p["status"] for p in res.to_dict()["points"]] == ["ok", "failed"]


def test_sweep_section_of_a_case_file_and_json_interface(tmp_path, capsys):
    case = tmp_path / "mine.toml"
    case.write_text('base = "paper"\n[fem]\nelement = "morley"\nmesh_size = 6e-3\n'
                    '[sweep]\nfe = "every:2"\n[sweep.params]\n"disk.h" = "0.5e-3:0.7e-3:3"\n')
    assert from_section({"params": {"disk.h": "0.5e-3:0.7e-3:3"}, "fe": "every:2"}).shape == (3,)
    assert main(["sweep", "--case", str(case), "--system", "disk", "--modes", "3", "--workers", "0",
                 "--out", str(tmp_path / "o"), "--json", "--quiet"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["store"].endswith("sweep.zarr")
    pts = out["points"]
    assert [p["params"] for p in pts] == [{"disk.h": 0.0005}, {"disk.h": 0.0006}, {"disk.h": 0.0007}]
    assert [("fem_hz" in p, "pairs" in p) for p in pts] == [(True, True), (False, False), (True, True)]
    pair = pts[0]["pairs"][0]
    assert sorted(pair) == ["error_pct", "fem_hz", "label", "mac", "reduced_hz"]
    # error % is (reduced - FE) / FE, recomputable from the reported numbers to round-off
    assert math.isclose(pair["error_pct"], 100 * (pair["reduced_hz"] - pair["fem_hz"]) / pair["fem_hz"],
                        rel_tol=1e-12)
    assert pts[0]["reduced_hz"] == sorted(pts[0]["reduced_hz"]) and len(pts[0]["reduced_hz"]) == 3
    assert (tmp_path / "o" / "index.html").exists() and (tmp_path / "o" / "trust_1d.png").exists()


def test_a_store_of_another_record_layout_is_refused_and_left_alone(coarse, tmp_path):
    import zarr
    d = SweepDefinition.from_specs(["disk.h=0.5e-3,0.6e-3"], fe="none")
    run_sweep(coarse, d, "disk", workers=0, n_modes=3, out=tmp_path)
    g = zarr.open_group(str(tmp_path / "sweep.zarr"), mode="r+")
    g.attrs["record_version"] = -1  # what an older diskxval would have written
    with pytest.raises(CaseError, match="another record layout"):
        run_sweep(coarse, d, "disk", workers=0, n_modes=3, out=tmp_path)
    assert len(store.read_log(tmp_path / "sweep.zarr")) == 2  # untouched


def test_out_that_is_a_file_is_refused_with_exit_2(tmp_path, capsys):
    f = tmp_path / "f"
    f.write_text("x")
    assert main(["sweep", "--param", "disk.E=1e9,2e9", "--out", str(f)]) == 2
    assert "existing file" in capsys.readouterr().err
    assert f.read_text() == "x"


@pytest.mark.parametrize("name", ["diskxval.workflows.sweep", "diskxval.workflows.sweep.definition", "diskxval.workflows.sweep.point",
                                  "diskxval.workflows.sweep.adaptive",
                                  "diskxval.workflows.sweep.store", "diskxval.workflows.sweep.engine", "diskxval.workflows.sweep.result",
                                  "diskxval.workflows.sweep.trustmap", "diskxval.workflows.sweep.embedded", "diskxval.workflows.sweep.cli",
                                  "diskxval.workflows.sweep.cluster", "diskxval.workflows.sweep.fingerprint",
                                  "diskxval.workflows.sweep.measures", "diskxval.workflows.sweep.sizing"])
def test_docstring_examples(name):
    import doctest
    import importlib
    res = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    # every example runs (attempted > 0) and none fails: they are the API's documentation
    assert res.attempted > 0 and res.failed == 0


@pytest.mark.parametrize("argv, text", [
    (["--embedded", "pivot", "--param", "disk.h=1e-3,2e-3"], "give one of them"),
    ([], "no parameter"),
    (["--param", "disk.E=1e9,2e9", "--scheduler", "localhost"], "tcp://HOST:PORT"),
    (["--param", "disk.E=1e9,2e9", "--modes", "0"], "--modes"),
])
def test_cli_refusals_exit_2_with_one_line(argv, text, tmp_path, capsys):
    assert main(["sweep", "--out", str(tmp_path / "o"), "--quiet"] + argv) == 2
    err = capsys.readouterr().err
    assert text in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "o" / "sweep.zarr").exists()  # refused before any work


def test_exact_values_and_listed_points(coarse):
    # a study's computed values are its points to the last bit (SPEC text is rounded to 15 digits)
    h = 0.0008607830756036509
    d = SweepDefinition.from_values({"baseplate.h": [h, 2 * h]}, fe="none")
    assert [p.values["baseplate.h"] for p in d.points()] == [h, 2 * h]
    assert d.points()[0].overrides(coarse) == [f"baseplate.h={h!r}"]
    assert parse_param(f"baseplate.h={h!r}").values == (float(f"{h:.15g}"),) != (h,)
    # listed parameters move together (one point per position), crossed with the grid ones
    d = SweepDefinition.from_values({"speed": [0.0, 5000.0]}, listed={"joint.xi": [0.037, 0.03],
                                                                     "joint.zeta": [0.0265, 0.02]})
    assert d.dims == ("sample", "speed_rpm") and d.shape == (2, 2)
    assert [(p.values["joint.xi"], p.values["joint.zeta"], p.speed_rpm) for p in d.points()] == [
        (0.037, 0.0265, 0.0), (0.037, 0.0265, 5000.0), (0.03, 0.02, 0.0), (0.03, 0.02, 5000.0)]
    for grid, listed, text in (({}, {"joint.xi": [0.03, 0.02], "joint.zeta": [0.02]}, "different lengths"),
                               ({"disk.colour": [1.0]}, None, "not a numeric case field"),
                               ({"disk.h": [1e-3, float("nan")]}, None, "finite")):
        with pytest.raises(CaseError, match=text):
            SweepDefinition.from_values(grid, listed)


def test_solve_points_returns_records_in_order_and_raises_on_a_failed_point():
    from diskxval.errors import NumericalError
    from diskxval.workflows.sweep.engine import solve_points
    case = load_case("paper", ["fem.element=morley", "fem.mesh_size=8e-3"])
    rows = solve_points(case, SweepDefinition.from_values({"disk.E": [2e9, 8e9]}, fe="none"), "disk", n_modes=3)
    # K ~ E, M independent of it: 4 x E doubles every frequency (1e-9: solver round-off is ~1e-12)
    f0, f1 = (np.array(rec["reduced_hz"]) for _, rec in rows)
    assert [p.values["disk.E"] for p, _ in rows] == [2e9, 8e9]
    assert np.max(np.abs(f1 / f0 - 2)) < 1e-9
    # the 8 mm mesh has 441 DOFs: n_modes = 500 fails at run time; a study is not given half a result
    with pytest.raises(NumericalError, match=r"sweep point 1 \(fem.n_modes=500\).*n_modes = 500"):
        solve_points(case, SweepDefinition.from_values({"fem.n_modes": [6, 500]}), "disk", n_modes=4)


def test_cheap_points_are_batched_and_every_point_is_in_exactly_one_task():
    from types import SimpleNamespace

    from diskxval.workflows.sweep.engine import BATCH_MAX, batches
    todo = [(SimpleNamespace(flat=i, fe=(i % 10 == 0)), None, f"k{i}") for i in range(100)]
    tasks = batches(todo, {}, n_workers=2)
    flat = [item[2] for task in tasks for item in task]
    # each point once, in the sweep's order: nothing lost or solved twice
    assert flat == [f"k{i}" for i in range(100)]
    # an FE point (seconds) is a task alone; 90 reduced points / (4 tasks per worker x 2) -> runs of up to 11,
    # cut at each FE point (runs of 9 here)
    assert all(len(t) == 1 for t in tasks if t[0][0].fe)
    cheap = [len(t) for t in tasks if not t[0][0].fe]
    assert max(cheap) == 9 <= BATCH_MAX and sum(cheap) == 90
    # a run never spans two preferred workers
    home = {i: ("a" if i < 55 else "b") for i in range(100)}
    for t in batches(todo, home, n_workers=2):
        assert len({home[item[0].flat] for item in t}) == 1
    # few points: one per task, so that both workers get work
    assert all(len(t) == 1 for t in batches(todo[:7], {}, n_workers=2))
