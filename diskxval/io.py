"""Safe file output: nothing half-written, nothing of the user's ever deleted or hidden.

* :func:`atomic_write_bytes` / :func:`atomic_write_text` / :func:`atomic_path` write one file
  through a temporary file beside it and rename it into place;
* :func:`check_out_dir` / :func:`check_out_file` refuse an unusable output path (a regular file,
  an unwritable place, the working folder or one of its parents) *before* any work is done;
* :class:`OwnedFolder` publishes a set of files into a folder file by file and remembers them in a
  manifest, so the next run replaces (or removes) only files it wrote itself and a user's file in the
  folder survives;
* :func:`remove_stale` removes the temporaries of runs that were killed.

Temporaries are named ``.<name>.diskxval-tmp.<pid>.<random>``: a leftover is recognised by the prefix
and removed when its process is gone (or it is older than a day, in case the PID was reused).
File modes follow the umask, like any other program's output.

Example
-------
>>> import tempfile, pathlib
>>> with tempfile.TemporaryDirectory() as tmp:
...     atomic_write_text(pathlib.Path(tmp) / "a.txt", "hello").read_text()
'hello'
"""
from __future__ import annotations

import hashlib
import json
import os
import re
import shutil
import tempfile
import threading
import time
from contextlib import contextmanager
from pathlib import Path

from .errors import CaseError

TMP_TAG = "diskxval-tmp"
_TMP_RE = re.compile(rf"^\..*\.{TMP_TAG}\.(\d+)\.")
STALE_AGE_S = 86400.0   # a temporary older than a day is stale whatever its PID (PIDs are reused)


def _file_mode() -> int:
    """0666 minus the umask: the mode ``open()`` would give a new file."""
    return 0o666 & ~_umask()


_UMASK_LOCK = threading.Lock()
_UMASK: list = []  # the fallback's one reading, cached for the process


def _umask() -> int:
    """The process umask, read without changing it where the system allows.

    POSIX can only read the umask by setting it (``os.umask(0)``, then back): between the two calls
    every file any other thread of the process creates gets mode 0666, and two threads doing it at
    once can leave the umask at 0 for good (the second reads the first's 0 and restores it).  Linux
    (>= 4.7) reports it in ``/proc/self/status`` instead, read on each call (so a umask the caller
    changes later is followed).  Elsewhere the set-and-restore is done once per process, under a lock,
    and cached.
    """
    try:
        with open("/proc/self/status", "rb") as fh:
            for line in fh:
                if line.startswith(b"Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    with _UMASK_LOCK:
        if not _UMASK:
            mask = os.umask(0o077)  # restrictive while it is away, not 0
            os.umask(mask)
            _UMASK.append(mask)
        return _UMASK[0]


def _tmp_prefix(name: str) -> str:
    return f".{name}.{TMP_TAG}.{os.getpid()}."


def atomic_write_text(path, text: str) -> Path:
    """Write ``text`` (UTF-8) to a temporary file beside ``path`` and rename it into place.

    Parameters
    ----------
    path : str or Path
    text : str

    Returns
    -------
    Path
    """
    return atomic_write_bytes(path, text.encode())


def atomic_write_bytes(path, data: bytes) -> Path:
    """Write ``data`` to a temporary file beside ``path`` and rename it into place (mode from the umask).

    Parameters
    ----------
    path : str or Path
    data : bytes

    Returns
    -------
    Path
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=_tmp_prefix(path.name), suffix=".tmp")
    try:
        os.fchmod(fd, _file_mode())  # mkstemp creates 0600
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


@contextmanager
def atomic_path(path):
    """Yield a temporary file path beside ``path``; rename it into place on success.

    For writers that want a file name (matplotlib ``savefig``, meshio ``write``).
    The temporary name keeps the real suffix so format detection still works.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=_tmp_prefix(path.stem), suffix=path.suffix)
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, _file_mode())
        os.replace(tmp, path)
    finally:
        Path(tmp).unlink(missing_ok=True)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's live process
        return True
    return True


def remove_stale(folder) -> list:
    """Remove the temporaries (files or folders) of killed runs in ``folder`` (not recursive).

    A temporary is stale when the process in its name is gone, or it is older than a day.

    Returns
    -------
    list of Path
        What was removed.
    """
    folder = Path(folder)
    removed = []
    if not folder.is_dir():
        return removed
    now = time.time()
    for entry in folder.iterdir():
        m = _TMP_RE.match(entry.name)
        if not m:
            continue
        pid = int(m.group(1))
        try:
            old = now - entry.lstat().st_mtime > STALE_AGE_S
        except FileNotFoundError:
            continue
        if pid == os.getpid() or (_alive(pid) and not old):
            continue
        if entry.is_dir() and not entry.is_symlink():
            shutil.rmtree(entry, ignore_errors=True)
        else:
            entry.unlink(missing_ok=True)
        removed.append(entry)
    return removed


def _nearest_existing(path: Path) -> Path:
    p = path
    while not p.exists() and p != p.parent:
        p = p.parent
    return p


def _check_place(path: Path, option: str, shown: Path | None = None) -> None:
    anchor = _nearest_existing(path)
    shown = path if shown is None else shown  # what the user typed, for the message
    if not anchor.is_dir():
        raise CaseError(f"{option} {str(shown)!r}: {str(anchor)!r} is a file, not a folder")
    if not os.access(anchor, os.W_OK | os.X_OK):
        raise CaseError(f"{option} {str(shown)!r}: cannot write in {str(anchor)!r} (permission denied or read-only)")
    # permission bits are not enough (root passes os.access on /proc and on read-only mounts): create and remove
    # an empty folder there, the only sure test; it carries the temporary tag, so a kill in between leaves
    # nothing a later run keeps
    try:
        os.rmdir(tempfile.mkdtemp(dir=anchor, prefix=f".probe.{TMP_TAG}.{os.getpid()}."))
    except OSError as exc:
        raise CaseError(f"{option} {str(shown)!r}: cannot write in {str(anchor)!r} ({exc.strerror or exc})") from None


def check_out_dir(path, option: str = "--out") -> Path:
    """Refuse an unusable output folder before any work: exit 2 instead of a late traceback.

    Refused: an existing non-folder, a place that cannot be written, the working folder or one of its
    parents, the home folder and the file-system root (a report does not belong spread over them).
    Nothing is created here.

    Parameters
    ----------
    path : str or Path
    option : str
        How the user named it (for the message).

    Returns
    -------
    Path

    Raises
    ------
    CaseError
    """
    text = str(path)
    if not text.strip():
        raise CaseError(f"{option} {text!r}: expected a folder path")
    path = Path(text).expanduser()
    if path.exists() and not path.is_dir():
        raise CaseError(f"{option} {text!r}: is an existing file, expected a folder")
    real = path.resolve()
    cwd = Path.cwd().resolve()
    if real == cwd or real in cwd.parents or real == Path.home().resolve() or real == Path(real.anchor):
        raise CaseError(f"{option} {text!r}: is the working folder, one of its parents, home or root; "
                        "expected a folder of its own, e.g. reports/mine")
    _check_place(path, option)
    return path


def check_out_file(path, option: str, suffix: str) -> Path:
    """Refuse an unusable output file path (a folder, a wrong suffix, a missing folder, an unwritable place).

    A missing folder is refused rather than made: a file path is typed by hand, and a typo there would
    otherwise leave a tree of new folders behind.

    Parameters
    ----------
    path : str or Path
    option : str
    suffix : str
        Required suffix, e.g. ``".vtu"``.

    Returns
    -------
    Path

    Raises
    ------
    CaseError
    """
    text = str(path)
    path = Path(text).expanduser()
    if not text.strip() or path.name in ("", ".", ".."):
        raise CaseError(f"{option} {text!r}: expected a file path ending in {suffix}")
    if path.is_dir():
        raise CaseError(f"{option} {text!r}: is a folder, expected a file path ending in {suffix}")
    if path.suffix.lower() != suffix:
        raise CaseError(f"{option} {text!r}: expected a file name ending in {suffix}")
    if path.exists() and not os.access(path, os.W_OK):  # re-writing one's own earlier output is allowed
        raise CaseError(f"{option} {text!r}: cannot overwrite (permission denied or read-only)")
    _check_place(path.parent, option, shown=path)
    if not path.absolute().parent.is_dir():
        raise CaseError(f"{option} {text!r}: folder {str(path.parent)!r} does not exist (create it first)")
    return path


def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


class OwnedFolder:
    """A folder into which one command publishes its set of files, never touching anything else.

    Files are produced in a staging folder inside ``folder`` (``stage``), then :meth:`publish` moves
    each into place with one atomic rename, removes the files of the previous run's manifest that this
    run did not produce (only if still unchanged since written), and records the new set in the
    manifest ``.diskxval-<owner>.json``.  An interrupted run leaves the previous files intact and its
    staging folder is removed (or, if killed, by the next run).

    Parameters
    ----------
    folder : str or Path
    owner : str
        Names the manifest, e.g. ``"validate"``.

    Example
    -------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     with OwnedFolder(Path(tmp) / "validate", "validate") as own:
    ...         _ = (own.stage / "a.txt").write_text("a")
    ...         [p.name for p in own.publish()]
    ['a.txt']
    """

    def __init__(self, folder, owner: str):
        self.folder = Path(folder)
        self.manifest = self.folder / f".diskxval-{owner}.json"
        self.stage = None

    def __enter__(self) -> "OwnedFolder":
        missing = [p for p in (self.folder, *self.folder.parents) if not p.exists()]
        self._created = missing  # deepest first: removed again if the run fails before publishing
        prefix, before = _tmp_prefix(self.manifest.stem[1:]), None
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
            remove_stale(self.folder)
            before = {p.name for p in self.folder.iterdir() if p.name.startswith(prefix)}
            self.stage = Path(tempfile.mkdtemp(dir=self.folder, prefix=prefix))
        except BaseException:
            # an interrupt (Ctrl-C, SIGTERM) can land here, where no __exit__ follows: after mkdtemp made the staging
            # folder but before it was kept, say; this process's new staging folders and the folders made go too
            if before is not None and self.folder.is_dir():
                for entry in self.folder.iterdir():
                    if entry.name.startswith(prefix) and entry.name not in before:
                        shutil.rmtree(entry, ignore_errors=True)
            self.__exit__(BaseException)
            raise
        return self

    def __exit__(self, exc_type, *exc) -> None:
        if self.stage is not None and self.stage.exists():
            shutil.rmtree(self.stage, ignore_errors=True)
        if exc_type is not None:  # a failed run leaves no trace: not even the folders it made
            for folder in self._created:
                try:
                    folder.rmdir()
                except OSError:
                    break

    def _previous(self) -> dict:
        try:
            data = json.loads(self.manifest.read_text())
            return {str(k): str(v) for k, v in data.get("files", {}).items()}
        except (OSError, ValueError, AttributeError):
            return {}

    def publish(self) -> list:
        """Move the staged files into place; forget (and remove) the previous run's files not made again.

        Returns
        -------
        list of Path
            The published files.
        """
        mode = _file_mode()
        staged = sorted(p for p in self.stage.rglob("*") if p.is_file() and not _TMP_RE.match(p.name))
        files, out = {}, []
        for src in staged:
            rel = src.relative_to(self.stage)
            dst = self.folder / rel
            if dst.is_dir():
                raise CaseError(f"{dst}: a folder is in the way of an output file; move it elsewhere")
            dst.parent.mkdir(parents=True, exist_ok=True)
            os.chmod(src, mode)
            files[rel.as_posix()] = _digest(src)
            os.replace(src, dst)
            out.append(dst)
        for rel, digest in self._previous().items():
            old = self.folder / rel
            if rel in files or not old.is_file():
                continue
            if _digest(old) == digest:  # ours and unchanged since: remove; edited by the user: keep
                old.unlink()
                _prune_empty(old.parent, self.folder)
        atomic_write_text(self.manifest, json.dumps({"files": files}, indent=1, sort_keys=True))
        return out


def _prune_empty(folder: Path, top: Path) -> None:
    while folder != top and top in folder.parents:
        try:
            folder.rmdir()  # only if empty
        except OSError:
            return
        folder = folder.parent


def jsonable(obj):
    """Plain JSON types from nested dicts/lists/tuples of numpy scalars and arrays; NaN and inf -> None."""
    import math
    from collections.abc import Mapping

    import numpy as np
    if isinstance(obj, (str, int)) and not isinstance(obj, bool):  # the bulk of a case: no ABC checks
        return obj
    if isinstance(obj, dict) or isinstance(obj, Mapping):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


#: the one key under which a result object keeps its wall-clock times: a dict ``{what_s: seconds}`` (a value
#: may be a list of seconds, one per step). A result says which of its fields are timings by putting them
#: there; no other key is ever treated as a time, whatever its name (``growth_rate_per_s`` is a result).
TIMINGS_KEY = "timings"


def split_timings(obj, path: str = ""):
    """Separate wall-clock times from results, so results depend on the inputs alone.

    Exactly the entries named :data:`TIMINGS_KEY` of nested dicts are moved, whole; every other key
    stays, whatever its name.

    Parameters
    ----------
    obj : nested dicts and lists
    path : str
        Prefix of the keys in the returned timings.

    Returns
    -------
    clean : same structure without the :data:`TIMINGS_KEY` entries
    timings : dict
        ``{"a.b.timings": {...}}``: each removed entry under the path it was found at.

    Example
    -------
    >>> split_timings({"f": 1.0, "growth_rate_per_s": [0.0], "info": {"timings": {"eigen_s": 0.2}}})
    ({'f': 1.0, 'growth_rate_per_s': [0.0], 'info': {}}, {'info.timings': {'eigen_s': 0.2}})
    """
    timings = {}
    if isinstance(obj, dict):
        clean = {}
        for k, v in obj.items():
            key = f"{path}.{k}" if path else str(k)
            if k == TIMINGS_KEY:
                timings[key] = v
                continue
            clean[k], sub = split_timings(v, key)
            timings.update(sub)
        return clean, timings
    if isinstance(obj, list):
        clean = []
        for i, v in enumerate(obj):
            c, sub = split_timings(v, f"{path}[{i}]")
            clean.append(c)
            timings.update(sub)
        return clean, timings
    return obj, timings
