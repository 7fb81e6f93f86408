"""Sweep store integrity: the model fingerprint, ``--recompute``, the retry rule, the size guard, the import
direction and the summary's counts.

Small on purpose (the disk system, a coarse Morley mesh, reduced-only where the FE is not the point): what
is tested is what the sweep stores, refuses and solves again, not the physics.
"""
from __future__ import annotations

import ast
import json
import os
import shutil
import sys
import time

from diskxval.workflows.sweep.engine import recorded_modes
from pathlib import Path
from types import SimpleNamespace

import pytest

from diskxval import CaseError, load_case
from diskxval.workflows.cli import main
from diskxval.workflows.sweep import SweepDefinition, run_sweep, store
from diskxval.workflows.sweep import cluster, fingerprint, point, sizing
from diskxval.workflows.sweep.fingerprint import short

COARSE = ["fem.element=morley", "fem.mesh_size=6e-3", "fem.n_modes=8"]
SWEEP_DIR = Path(point.__file__).resolve().parent
REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def coarse():
    return load_case("paper", COARSE)


@pytest.fixture
def change_model(tmp_path, monkeypatch):
    """``change()``: from now on this process's model is the installed tree copied with one model file
    changed -- what a resume after an edit to ``reduced/model.py`` sees; returns ``(old, new)``."""
    def change():
        old = fingerprint.model_fingerprint()
        roots = {}
        for name, folder in fingerprint.package_roots().items():
            dest = tmp_path / "tree" / name
            shutil.copytree(folder, dest, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
            roots[name] = dest
        model_py = roots["diskxval.reduced"] / "model.py"
        model_py.write_bytes(model_py.read_bytes() + b"\n# a change to the reduced model\n")
        monkeypatch.setattr(fingerprint, "package_roots", lambda: roots)
        fingerprint.model_fingerprint.cache_clear()
        return old, fingerprint.model_fingerprint()
    yield change
    fingerprint.model_fingerprint.cache_clear()  # back to the real tree for the tests after this one


def _copy_py(src: Path, dest: Path, reverse: bool = False) -> None:
    files = sorted(src.rglob("*.py"), reverse=reverse)  # creation order differs between the two copies
    for f in files:
        if "__pycache__" in f.parts:
            continue
        out = dest / f.relative_to(src)
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_bytes(f.read_bytes())


def test_a_changed_model_file_changes_the_fingerprint_and_nothing_else_does(tmp_path, monkeypatch):
    src = fingerprint.package_roots()["diskxval.reduced"]
    a, b = tmp_path / "a", tmp_path / "b"
    _copy_py(src, a)
    _copy_py(src, b, reverse=True)
    fa = fingerprint.source_fingerprint({"diskxval.reduced": a})
    # the same bytes written in another order: the same fingerprint (sorted by module name, not listing)
    assert fingerprint.source_fingerprint({"diskxval.reduced": b}) == fa
    (b / "__pycache__").mkdir(exist_ok=True)
    (b / "__pycache__" / "stray.py").write_text("x = 1\n")  # compiled caches are not the source
    assert fingerprint.source_fingerprint({"diskxval.reduced": b}) == fa
    target = b / "model.py"
    target.write_bytes(target.read_bytes().replace(b"def ", b"def  ", 1))  # one byte more in one file
    assert fingerprint.source_fingerprint({"diskxval.reduced": b}) != fa
    # this process's fingerprint is that of the installed tree, every mapped sub-package in it, read once
    roots = fingerprint.package_roots()
    assert set(roots) == {"diskxval"} | {f"diskxval.{n}" for n in fingerprint.SUBPACKAGES}
    assert "diskxval.reduced.model" in fingerprint.source_files(roots)
    fingerprint.model_fingerprint.cache_clear()  # read now: others edit this work tree during a session
    fp = fingerprint.model_fingerprint()
    assert fp == fingerprint.source_fingerprint(roots)
    monkeypatch.setattr(fingerprint, "source_fingerprint", lambda roots: pytest.fail("the tree was read twice"))
    assert fingerprint.model_fingerprint() == fp


def test_the_hashed_sub_packages_are_the_ones_setup_py_installs():
    tree = ast.parse((REPO / "setup.py").read_text())
    roots = next(ast.literal_eval(n.value) for n in ast.walk(tree) if isinstance(n, ast.Assign)
                 and any(getattr(t, "id", "") == "SUBPACKAGE_ROOTS" for t in n.targets))
    assert tuple(roots) == fingerprint.SUBPACKAGES  # a new root must be hashed too, or its edits go unseen


def _cli(tmp_path, *extra):
    return main(["sweep", "--case", "paper", *sum((["--set", s] for s in COARSE), []), "--system", "disk",
                 "--param", "disk.h=0.5e-3,0.6e-3", "--fe", "none", "--modes", "3", "--workers", "0",
                 "--out", str(tmp_path / "o"), "--quiet", *extra])


def test_a_store_of_another_model_is_refused_then_recomputed_never_mixed(coarse, tmp_path, change_model, capsys):
    zpath = tmp_path / "o" / "sweep.zarr"
    assert _cli(tmp_path) == 0  # the store as today's model writes it: two points
    first = json.loads((tmp_path / "o" / "sweep.json").read_text())
    old_keys = set(store.read_log(zpath))
    old, new = change_model()  # then a model file changes
    assert old != new and len(old_keys) == 2
    capsys.readouterr()
    # resumed by the changed model: refused, one line naming both short fingerprints, store untouched
    assert _cli(tmp_path) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"model {short(old)}, this is {short(new)}" in err[0] and "--recompute" in err[0]
    assert set(store.read_log(zpath)) == old_keys
    # --recompute over an extended sweep: the 2 stale points solved again, the new one solved, none reused
    res = run_sweep(coarse, SweepDefinition.from_specs(["disk.h=0.5e-3,0.6e-3,0.7e-3"], fe="none"), "disk",
                    workers=0, n_modes=3, out=tmp_path / "o", recompute=True, quiet=False)
    assert (res.computed, res.recomputed, res.reused) == (3, 2, 0)
    assert "3 solved, 2 recomputed (the store was of model " + short(old) in res.summary()
    assert "discarded its 2 points; 2 of them are points of this sweep" in capsys.readouterr().err
    log = store.read_log(zpath)
    new_keys = {point.point_key(c, "disk", 0.0, False, 3, None)
                for c in (coarse.with_overrides([f"disk.h={h!r}"]) for h in (0.5e-3, 0.6e-3, 0.7e-3))}
    assert set(log) == new_keys and not set(log) & old_keys  # never mixed: only this model's rows
    import zarr
    assert zarr.open_group(str(zpath), mode="r").attrs["model_fingerprint"] == new
    assert "--recompute" in (tmp_path / "o" / "sweep.log").read_text()
    # the same code computed both: the numbers of the recomputed points are the old ones, bit for bit
    assert [p["reduced_hz"] for p in res.to_dict()["points"][:2]] == [p["reduced_hz"] for p in first["points"]]


def test_a_store_without_a_fingerprint_is_refused(coarse, tmp_path):
    d = SweepDefinition.from_specs(["disk.h=0.5e-3"], fe="none")
    run_sweep(coarse, d, "disk", workers=0, n_modes=3, out=tmp_path)
    import zarr
    g = zarr.open_group(str(tmp_path / "sweep.zarr"), mode="r+")
    del g.attrs["model_fingerprint"]  # what a diskxval before fingerprints wrote
    with pytest.raises(CaseError, match="written by diskxval model unrecorded, this is"):
        run_sweep(coarse, d, "disk", workers=0, n_modes=3, out=tmp_path)
    assert run_sweep(coarse, d, "disk", workers=0, n_modes=3, out=tmp_path, recompute=True).computed == 1


def test_an_unexpected_failure_is_not_stored_and_is_solved_on_resume(coarse, tmp_path, monkeypatch, capsys):
    real, calls = point._solve, []

    def flaky(case, system, speed_rpm, fe, n_modes, fmax):  # the second point's first solve: not its fault
        calls.append(case.disk.h)
        if case.disk.h == 0.6e-3 and calls.count(0.6e-3) == 1:
            raise RuntimeError("worker process lost")
        return real(case, system, speed_rpm, fe, n_modes, fmax)
    monkeypatch.setattr(point, "_solve", flaky)
    argv = ["--param", "disk.h=0.5e-3,0.6e-3,0.7e-3"]
    assert main(["sweep", *sum((["--set", s] for s in COARSE), []), "--system", "disk", *argv, "--fe", "none",
                 "--modes", "3", "--workers", "0", "--out", str(tmp_path), "--quiet", "--json"]) == 3
    out = json.loads(capsys.readouterr().out)  # the results of this run are still reported
    assert [p["status"] for p in out["points"]] == ["ok", "retry", "ok"]
    assert (out["n_failed"], out["n_unfinished"]) == (0, 1)
    log = store.read_log(tmp_path / "sweep.zarr")
    assert sorted(r["status"] for r in log.values()) == ["ok", "ok"]  # the lost point is not a stored result
    text = (tmp_path / "sweep.log").read_text()
    assert "Traceback" in text and "RuntimeError: worker process lost" in text and "point 1 (disk.h=0.0006)" in text
    # the next run solves that point alone, and now it succeeds
    res = run_sweep(coarse, SweepDefinition.from_specs(argv[1:], fe="none"), "disk", workers=0, n_modes=3,
                    out=tmp_path)
    assert (res.computed, res.reused) == (1, 2) and not res.unfinished() and not res.failed()
    assert calls.count(0.6e-3) == 2


def test_the_retry_is_one_stderr_line_and_the_exit_code_3(tmp_path, monkeypatch, capsys):
    def broken(*args):
        raise KeyError("bug")
    monkeypatch.setattr(point, "_solve", broken)
    assert main(["sweep", *sum((["--set", s] for s in COARSE), []), "--system", "disk", "--param",
                 "disk.h=0.5e-3", "--fe", "none", "--modes", "3", "--workers", "0", "--out", str(tmp_path),
                 "--quiet"]) == 3
    err = capsys.readouterr().err.strip().splitlines()
    # one line for the point (with where its traceback is), one for the exit: nothing else, no traceback
    assert len(err) == 2, err
    assert "point 0 (disk.h=0.0005): KeyError: 'bug'; not stored" in err[0] and "sweep.log" in err[0]
    assert err[1].startswith("diskxval: numerical failure: 1 of the 1 points not finished")
    assert not (tmp_path / "sweep.zarr").exists()  # nothing final to store


def test_a_refused_input_is_still_a_stored_failure(coarse):
    # CaseError / NumericalError are the point's own answer: a "failed" record, not a retry
    rec = point.attempt(coarse.with_overrides(["fem.n_modes=500", "fem.mesh_size=8e-3"]), "disk", 0.0, True, 3)
    assert rec["status"] == "failed" and "n_modes = 500" in rec["message"] and "traceback" not in rec
    with pytest.raises(AttributeError):
        point.solve_point(None, "disk", 0.0, False, 3)  # anything else propagates out of solve_point


def _die_once(items, system, n_modes, fmax):
    """A Dask task whose worker process dies the first time (a segfault, the OOM killer)."""
    marker = Path(os.environ["DISKXVAL_TEST_DIE_ONCE"])
    if not marker.exists():
        marker.write_text("died")
        os._exit(1)
    from diskxval.workflows.sweep.cluster import solve_batch
    return solve_batch(items, system, n_modes, fmax)


def test_a_killed_dask_worker_leaves_its_points_to_the_next_run(coarse, tmp_path, monkeypatch):
    import cloudpickle
    import dask
    cloudpickle.register_pickle_by_value(sys.modules[__name__])  # the worker need not import this test file
    monkeypatch.setenv("DISKXVAL_TEST_DIE_ONCE", str(tmp_path / "died"))
    monkeypatch.setattr(cluster, "solve_batch", _die_once)
    d = SweepDefinition.from_specs(["disk.h=0.5e-3,0.6e-3"], fe="none")
    try:
        with dask.config.set({"distributed.scheduler.allowed-failures": 0}):  # the first death is final
            res = run_sweep(coarse, d, "disk", workers=1, n_modes=3, out=tmp_path / "o")
            lost = [p.flat for p, _ in res.unfinished()]
            assert lost and all("KilledWorker" in m for _, m in res.unfinished())
            assert len(store.read_log(tmp_path / "o" / "sweep.zarr")) == 2 - len(lost)
            assert "KilledWorker" in (tmp_path / "o" / "sweep.log").read_text()
            again = run_sweep(coarse, d, "disk", workers=1, n_modes=3, out=tmp_path / "o")
    finally:
        cloudpickle.unregister_pickle_by_value(sys.modules[__name__])
    assert again.computed == len(lost) and again.reused == 2 - len(lost) and not again.unfinished()
    serial = run_sweep(coarse, d, "disk", workers=0, n_modes=3)
    assert again.to_dict()["points"] == serial.to_dict()["points"]


def test_a_task_of_another_model_is_refused_and_a_failed_task_is_a_retry():
    ok = SimpleNamespace(status="finished", result=lambda: {"model": "f" * 64, "records": []})
    with pytest.raises(CaseError, match="a Dask worker runs diskxval model ffffffffffff, this process 000000000000"):
        cluster.task_records(ok, 0, 3, "0" * 64)
    exc = RuntimeError("worker gone")
    bad = SimpleNamespace(status="error", exception=lambda: exc, traceback=lambda: None)
    recs = cluster.task_records(bad, 2, 3, "0" * 64)
    assert [r["status"] for r in recs] == ["retry", "retry"] and recs[0]["message"] == "RuntimeError: worker gone"


BIG = ["--param", "baseplate.h=0.3e-3:1e-3:10000", "--param", "disk.h=0.4e-3:1e-3:10000", "--fe", "none"]


def test_a_1e8_point_grid_is_refused_at_once_with_one_line(tmp_path, capsys):
    out = tmp_path / "o"
    main(["sweep", *BIG, "--out", str(out), "--quiet"])  # warm: the parser and imports are built once
    capsys.readouterr()
    t0 = time.perf_counter()
    code = main(["sweep", *BIG, "--out", str(out), "--quiet"])
    seconds = time.perf_counter() - t0
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1
    case = load_case("paper")
    d = SweepDefinition.from_specs(BIG[1:4:2], fe="none")
    per = sizing.memory_bytes_per_point(d, case, recorded_modes(case))
    limit = int(0.5 * sizing.machine_memory() // per)
    assert "sweep of 100000000 points: about " in err[0]
    # the per-point estimate measures Python objects (deep_size): equal to a few hundred bytes, not bit for bit
    said = int(err[0].split("the limit is ")[1].split(" points")[0])
    assert abs(said - limit) <= 0.005 * limit, (said, limit)
    assert not out.exists()  # nothing written
    # building the grid would take minutes and tens of GB; the refusal (a count and one sample point) does not
    assert seconds < 1.0, seconds


def test_max_points_and_the_store_limit(coarse, tmp_path, monkeypatch):
    d = SweepDefinition.from_specs(["disk.h=0.5e-3,0.6e-3,0.7e-3"], fe="none")
    with pytest.raises(CaseError, match=r"sweep of 3 points: .*the limit is 2 points \(--max-points\)"):
        run_sweep(coarse, d, "disk", workers=0, n_modes=3, max_points=2)
    assert run_sweep(coarse, d, "disk", workers=0, n_modes=3, max_points=3).computed == 3
    with pytest.raises(CaseError, match=r"--max-points = 0: expected an integer >= 1"):
        run_sweep(coarse, d, "disk", workers=0, n_modes=3, max_points=0)
    # the store's estimate against the free disk: 3 points of ~0.3 KiB do not fit in 100 bytes
    monkeypatch.setattr(sizing, "_free_disk", lambda folder: 200)
    with pytest.raises(CaseError, match=r"the store limit is 100 B \(50% of the free disk at "):
        run_sweep(coarse, d, "disk", workers=0, n_modes=3, out=tmp_path, max_points=10)
    assert not (tmp_path / "sweep.zarr").exists()
    assert 3 * sizing.store_bytes_per_point(3) > 100
    # the grid is counted, not built
    big = SweepDefinition.from_specs(BIG[1:4:2], fe="none")
    assert big.n_points == 10**8 and next(big.iter_points()).index == (0, 0)


def test_no_sweep_module_imports_the_studies():
    # data flows studies -> sweep: not even a function-level import back (the old circle)
    for path in SWEEP_DIR.glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import) else
                     [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
            assert not any("studies" in n for n in names), (path.name, names)
    from diskxval.workflows import studies
    from diskxval.workflows.sweep import measures
    assert studies.band_limit is measures.band_limit and studies.coupling_measure is measures.coupling_measure


def test_adaptive_points_are_counted_once(coarse, tmp_path):
    # 5 thicknesses, coarse FE at 0, 2, 4, then 1 adaptive FE point: 5 points solved, one of them twice
    d = SweepDefinition.from_specs(["disk.h=0.5e-3:0.9e-3:5"], fe="adaptive:2:1")
    res = run_sweep(coarse, d, "disk", workers=0, n_modes=4, out=tmp_path)
    assert (res.computed, res.refined, res.reused) == (5, 1, 0)
    assert sum(p.fe for p in res.points) == 4
    assert "5 points over 5 disk.h (5 solved, 1 of them again with the FE (adaptive); 0 from the store" in \
        res.summary()
    again = run_sweep(coarse, d, "disk", workers=0, n_modes=4, out=tmp_path)
    assert "(0 solved, 5 from the store, 0 failed)" in again.summary()


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="glibc's mallopt: Linux only")
def test_local_cluster_workers_get_the_entry_point_settings(monkeypatch):
    # the workers diskxval starts are its own processes: glibc's thresholds set (Dask's own
    # MALLOC_TRIM_THRESHOLD_ is not passed on, or keep_freed_memory would defer to it) and MKL's layer chosen
    import contextlib
    from diskxval.workflows.sweep.cluster import dask_client
    monkeypatch.delenv("MALLOC_TRIM_THRESHOLD_", raising=False)
    monkeypatch.delenv("MALLOC_MMAP_THRESHOLD_", raising=False)

    def settings():
        import os
        from diskxval import memory, threads
        return memory.keep_freed_memory(), threads.mkl_sequential_preferred(), "MALLOC_TRIM_THRESHOLD_" in os.environ

    with contextlib.ExitStack() as stack:
        client = dask_client(stack, 1, None)
        got = list(client.run(settings).values())
    assert got == [(True, True, False)]
