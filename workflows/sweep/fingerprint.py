"""The model's fingerprint: a hash of every source file of the installed diskxval, what a stored point
was computed with.

A sweep store is only as good as the code that filled it: a point computed before a change to the
reduced model's basis, the FE's mesh or the pairing rule is not a point of today's model, though its
case and settings are the same.  A hand-bumped version number is forgotten (it was: the record
version never moved with a model change), so the store keys each point by this fingerprint instead,
and refuses a store written by another one (:mod:`workflows.sweep.engine`, ``--recompute``).

What is hashed: every ``*.py`` file of the ``diskxval`` package tree *as installed* -- the folder of
``diskxval/__init__.py`` and the folder each mapped sub-package (``diskxval.fem`` is ``fem/`` in an
editable install, ``diskxval/fem/`` in a wheel) is found at, without importing it -- each file's
module name and bytes, in the order of the module names (so the file system's listing order does not
matter).  The whole tree, not only ``reduced/`` and ``fem/``: the pairing (``compare/``), the band
(``workflows/sweep/measures.py``) and the record layout decide a point's numbers too; a change to a
report module also changes it, and costs a recompute, never a wrong number.  Read once per process.

Example
-------
>>> fp = model_fingerprint()
>>> len(fp), fp == model_fingerprint(), len(short(fp))
(64, True, 12)
"""
from __future__ import annotations

import functools
import hashlib
import importlib.util
from pathlib import Path

#: the folders setup.py installs under ``diskxval.`` (its ``SUBPACKAGE_ROOTS``; a test keeps them equal)
SUBPACKAGES = ("reduced", "fem", "compare", "meshes", "workflows", "measured")
SHORT = 12  #: hex digits of a fingerprint in messages


def short(fingerprint: str | None) -> str:
    """The first :data:`SHORT` hex digits (``"unrecorded"`` for a store written before fingerprints)."""
    return fingerprint[:SHORT] if fingerprint else "unrecorded"


def package_roots() -> dict:
    """``{package name: folder}`` of ``diskxval`` and of each mapped sub-package, as installed.

    Found with :func:`importlib.util.find_spec`, which locates a sub-package without running its
    ``__init__`` (no scipy or scikit-fem import for a hash).

    Returns
    -------
    dict
    """
    import diskxval
    roots = {"diskxval": Path(diskxval.__file__).resolve().parent}
    for name in SUBPACKAGES:
        spec = importlib.util.find_spec(f"diskxval.{name}")
        for loc in (spec.submodule_search_locations or []) if spec is not None else []:
            roots.setdefault(f"diskxval.{name}", Path(loc).resolve())
    return roots


def source_files(roots: dict) -> dict:
    """``{module name: path}`` of every ``*.py`` under the roots (``__pycache__`` and hidden folders
    skipped; a sub-package inside the root's folder, as in a wheel, gets the same name either way)."""
    out = {}
    for pkg, folder in roots.items():
        folder = Path(folder)
        for path in folder.rglob("*.py"):
            rel = path.relative_to(folder)
            if any(part == "__pycache__" or part.startswith(".") for part in rel.parts[:-1]):
                continue
            parts = rel.with_suffix("").parts
            name = ".".join((pkg,) + (parts[:-1] if parts[-1] == "__init__" else parts))
            out.setdefault(name, path)
    return out


def source_fingerprint(roots: dict) -> str:
    """SHA-256 over the module names and bytes of the roots' source files, in module-name order.

    Parameters
    ----------
    roots : dict
        ``{package name: folder}`` (:func:`package_roots`).

    Returns
    -------
    str
        64 hex digits; changes when any file's bytes, name or presence does.
    """
    h = hashlib.sha256()
    for name, path in sorted(source_files(roots).items()):
        data = path.read_bytes()
        # name, length, bytes: no concatenation of two files can pass for another pair
        h.update(f"{name}\0{len(data)}\0".encode())
        h.update(data)
    return h.hexdigest()


@functools.lru_cache(maxsize=1)
def model_fingerprint() -> str:
    """This process's diskxval fingerprint (:func:`source_fingerprint` of :func:`package_roots`),
    computed on first use and kept for the life of the process."""
    return source_fingerprint(package_roots())
