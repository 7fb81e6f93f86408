"""Output safety: a command owns only the files it writes (diskxval.io.OwnedFolder and friends)."""
import json
import os
import subprocess
import sys

import pytest

from diskxval.io import OwnedFolder, atomic_write_text, remove_stale


def _dead_pid():
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid  # reaped: no such process any more (reuse within the test is very unlikely)


def _publish(folder, files):
    with OwnedFolder(folder, "t") as own:
        for rel, text in files.items():
            (own.stage / rel).parent.mkdir(parents=True, exist_ok=True)
            (own.stage / rel).write_text(text)
        return own.publish()


def test_a_users_file_survives_and_own_stale_files_go(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "mine.txt").write_text("user")
    _publish(out, {"a.txt": "1", "images/p.png": "2", "b.txt": "3"})
    (out / "b.txt").write_text("edited by the user")  # once edited it is the user's: never removed
    _publish(out, {"a.txt": "1 again"})
    assert (out / "mine.txt").read_text() == "user"
    assert (out / "a.txt").read_text() == "1 again"
    assert not (out / "images").exists()  # our file gone, and the folder we made for it
    assert (out / "b.txt").read_text() == "edited by the user"
    manifest = json.loads((out / ".diskxval-t.json").read_text())
    assert sorted(manifest["files"]) == ["a.txt"]
    assert sorted(p.name for p in out.iterdir()) == [".diskxval-t.json", "a.txt", "b.txt", "mine.txt"]


def test_interrupted_run_keeps_the_previous_files(tmp_path):
    out = tmp_path / "out"
    _publish(out, {"a.txt": "old"})
    with pytest.raises(KeyboardInterrupt):
        with OwnedFolder(out, "t") as own:
            (own.stage / "a.txt").write_text("new, half done")
            raise KeyboardInterrupt
    assert (out / "a.txt").read_text() == "old"
    assert sorted(p.name for p in out.iterdir()) == [".diskxval-t.json", "a.txt"]  # staging removed


def test_an_interrupt_while_the_staging_folder_is_made_leaves_no_trace(tmp_path, monkeypatch):
    # a SIGTERM polled into a busy run once landed right after mkdtemp made the staging folder, inside __enter__,
    # where no __exit__ follows: the folder it had made stayed (tests/test_cli_contract.py's SIGTERM test, 1 in ~4
    # full runs under load). Here the interrupt comes exactly there; a user's own folder keeps its files
    import tempfile
    real = tempfile.mkdtemp

    def made_then_interrupted(*a, **k):
        real(*a, **k)
        raise KeyboardInterrupt
    monkeypatch.setattr(tempfile, "mkdtemp", made_then_interrupted)
    with pytest.raises(KeyboardInterrupt):
        with OwnedFolder(tmp_path / "new" / "out", "t"):
            pass
    assert os.listdir(tmp_path) == []
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "keep.txt").write_text("user")
    with pytest.raises(KeyboardInterrupt):
        with OwnedFolder(mine, "t"):
            pass
    assert os.listdir(mine) == ["keep.txt"]


def test_leftovers_of_killed_runs_are_removed(tmp_path):
    dead, live = _dead_pid(), os.getppid()
    stale_dir = tmp_path / f".diskxval-validate.diskxval-tmp.{dead}.abc"
    stale_dir.mkdir()
    (stale_dir / "results.json").write_text("{}")
    stale_file = tmp_path / f".results.json.diskxval-tmp.{dead}.x.tmp"
    stale_file.write_text("")
    running = tmp_path / f".other.diskxval-tmp.{live}.y.tmp"  # a live run's temporary is left alone
    running.write_text("")
    user = tmp_path / ".hidden-user-file"
    user.write_text("")
    assert sorted(p.name for p in remove_stale(tmp_path)) == sorted([stale_dir.name, stale_file.name])
    assert running.exists() and user.exists() and not stale_dir.exists()


@pytest.mark.parametrize("umask, mode", [(0o022, 0o644), (0o077, 0o600), (0o002, 0o664)])
def test_file_modes_follow_the_umask(tmp_path, umask, mode):
    old = os.umask(umask)
    try:
        a = atomic_write_text(tmp_path / "a.txt", "x")
        (b,) = _publish(tmp_path / "o", {"b.txt": "y"})
    finally:
        os.umask(old)
    assert a.stat().st_mode & 0o777 == mode and b.stat().st_mode & 0o777 == mode


def test_campbell_keeps_a_users_file_and_cleans_a_dead_runs_temporary(tmp_path, monkeypatch, capsys):
    from diskxval.workflows.cli import main
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "reports" / "paper-fit" / "campbell"
    out.mkdir(parents=True)
    (out / "notes.txt").write_text("mine")
    junk = out / f".campbell_full_reduced.csv.diskxval-tmp.{_dead_pid()}.q.tmp"
    junk.write_text("half")
    assert main(["campbell", "--case", "paper-fit", "--speeds", "0:1000:3", "--quiet"]) == 0
    names = sorted(p.name for p in out.iterdir())
    assert names == ["campbell_full_reduced.csv", "campbell_full_reduced.json", "campbell_full_reduced.png",
                     "notes.txt"], names
    assert "reports/paper-fit/campbell" in capsys.readouterr().out  # its own default folder
