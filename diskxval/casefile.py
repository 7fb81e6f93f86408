"""Reading case files: text decoding, ``base = ...`` inheritance, paths relative to the file.

A case file is UTF-8 TOML (a byte-order mark is accepted).  A complete file
gives every required field (``docs/cases.md``).  A partial file names the case
it extends, ``base = "paper"`` (an embedded case) or ``base = "../drive.toml"``
(a path relative to the file), and gives only what differs: each section's
fields are taken from the base and replaced field by field.  A partial file
without ``base`` is refused with a line saying how to start.

Rules that keep a derived case honest:

* ``name`` is never inherited: it is the file's own ``name`` or its stem
  (the name picks the default output folder ``reports/<name>/``);
* ``reference`` (published numbers of one physical drive) is inherited with the
  base's drive recorded in it (``reference.drive``); the case uses it only if
  its own ``disk``, ``rotor``, ``baseplate`` and ``joint`` equal that drive, else
  drops it with one sentence saying so (:mod:`diskxval.case_reference`);
* ``fem.mesh``, ``baseplate.mesh``, ``measured.test``, ``measured.geometry`` and ``reduced.plate_file`` given
  as relative paths are resolved from the folder of the file that gives them (on the command line,
  ``--set fem.mesh=...`` is relative to the working folder).

Example
-------
>>> import pathlib, tempfile
>>> from diskxval.case import load_case
>>> with tempfile.TemporaryDirectory() as tmp:
...     p = pathlib.Path(tmp, "soft.toml")
...     _ = p.write_text('base = "paper"\\n[disk]\\nE = 2.0e9\\n')
...     load_case(p).disk.E, load_case(p).name
(2000000000.0, 'soft')
"""
from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Mapping

try:  # Python >= 3.11
    import tomllib
except ModuleNotFoundError:  # pragma: no cover
    import tomli as tomllib

from .case_reference import stamp_drive
from .case_schema import OPTIONAL_SECTIONS, SECTIONS, is_required
from .errors import CaseError

CASES_DIR = Path(__file__).with_name("cases")
START_HINT = ('start from an embedded case: `diskxval case --case paper > mine.toml`, '
              'or add base = "paper" at the top to extend it')


def find_case(name_or_path) -> Path:
    """The file of an embedded case name or a path, checked to be a readable regular file.

    Parameters
    ----------
    name_or_path : str or Path

    Returns
    -------
    Path

    Raises
    ------
    CaseError
        No such case, a folder, or not readable.
    """
    path = Path(name_or_path)
    if not path.suffix and (CASES_DIR / f"{name_or_path}.toml").exists():
        return CASES_DIR / f"{name_or_path}.toml"
    embedded = ", ".join(sorted(p.stem for p in CASES_DIR.glob("*.toml")))
    if path.is_dir():
        raise CaseError(f"case = {str(name_or_path)!r}: is a folder, expected a TOML file or an embedded case "
                        f"({embedded})")
    if not path.exists():
        raise CaseError(f"case = {str(name_or_path)!r}: no such file; embedded cases: {embedded}")
    return path


def _read_toml(path: Path) -> dict:
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise CaseError(f"case = {str(path)!r}: cannot read ({exc.strerror or exc})") from None
    try:
        text = raw.decode("utf-8-sig")  # a BOM (as some editors write) is accepted
    except UnicodeDecodeError as exc:
        raise CaseError(f"{path}: not UTF-8 text (byte 0x{raw[exc.start]:02x} at offset {exc.start}); "
                        "save the case file as UTF-8") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CaseError(f"{path}: not valid TOML ({str(exc).splitlines()[0]})") from None


def _missing_required(data: Mapping) -> list:
    from dataclasses import fields

    out = []
    for sec, cls in SECTIONS.items():
        given = data.get(sec, {})
        given = given if isinstance(given, Mapping) else {}
        out += [f"{sec}.{f.name}" for f in fields(cls) if is_required(f) and f.name not in given]
    return out


def _refuse_unknown(data: Mapping) -> None:
    from dataclasses import fields

    every = {**SECTIONS, **OPTIONAL_SECTIONS}
    allowed = {"name", "description", "checks", "reference", "sweep", *every}  # [sweep]: workflows.sweep
    for key, val in data.items():
        if key not in allowed:
            raise CaseError(f"{key}: unknown section; allowed: {', '.join(sorted(allowed))}")
        if key in every and isinstance(val, Mapping):
            known = [f.name for f in fields(every[key])]
            for name in val:
                if name not in known:
                    raise CaseError(f"{key}.{name}: unknown field; allowed: {', '.join(known)}")


#: (section, field) holding a file path: relative to the case file that gives it
PATH_FIELDS = (("fem", "mesh"), ("measured", "test"), ("measured", "geometry"), ("reduced", "plate_file"),
               ("baseplate", "mesh"))


def _relative_paths(data: dict, folder: Path) -> dict:
    for sec, key in PATH_FIELDS:
        table = data.get(sec)
        if isinstance(table, dict) and isinstance(table.get(key), str) and table[key]:
            path = Path(table[key]).expanduser()
            if not path.is_absolute():  # a file's paths are relative to the file, not the working folder
                table[key] = os.path.normpath(folder.absolute() / path)
    return data


#: [baseplate] fields that belong to one plate shape (rectangle: La, Lb, edges; outline: outline, holes, regions,
#: supports; mesh: mesh, regions, supports, whose regions and supports name the file's groups)
SHAPE_FIELDS = ("La", "Lb", "edges", "outline", "holes", "regions", "supports", "mesh")


def _merge(base: dict, top: dict) -> dict:
    out = {k: (dict(v) if isinstance(v, dict) else v) for k, v in base.items() if k not in ("name", "reference")}
    for key, val in top.items():
        if isinstance(val, dict) and isinstance(out.get(key), dict) and key != "reference":
            if key == "baseplate" and val.get("shape", "rectangle") != out[key].get("shape", "rectangle"):
                # another plate shape: the base's shape-specific fields (La, Lb, edges; outline, ...) do not apply
                for name in SHAPE_FIELDS:
                    out[key].pop(name, None)
            out[key].update(val)
        else:
            out[key] = val
    if "reference" not in top and "reference" in base:
        # the base's numbers travel with the base's drive: case_from_dict keeps them only on that drive
        out["reference"] = stamp_drive(base["reference"], base)
    return out


def _resolve(path: Path, chain: tuple, data: dict | None = None) -> dict:
    real = path.resolve()
    if real in chain:
        raise CaseError(f"{path}: base cycle ({' -> '.join(str(p) for p in (*chain, real))})")
    if len(chain) > 8:
        raise CaseError(f"{path}: base chain deeper than 8 files")
    data = _relative_paths(_read_toml(path) if data is None else data, path.parent)
    if "base" not in data:
        return data
    base = data.pop("base")
    if not isinstance(base, str) or not base.strip():
        raise CaseError(f"{path}: base = {base!r}: expected an embedded case name or a path to a TOML file")
    embedded = CASES_DIR / f"{base}.toml"
    target = embedded if (not Path(base).suffix and embedded.exists()) else path.parent / Path(base).expanduser()
    if not target.is_file():
        names = ", ".join(sorted(p.stem for p in CASES_DIR.glob("*.toml")))
        raise CaseError(f"{path}: base = {base!r}: no such embedded case ({names}) or file "
                        f"(relative to {path.parent})")
    merged = _merge(_resolve(target, (*chain, real)), data)
    merged.setdefault("description", f"Extends case {base!r}.")
    return merged


def read_case_file(path) -> dict:
    """The case dict of a file with its ``base`` chain merged in (not yet validated).

    Parameters
    ----------
    path : Path
        From :func:`find_case`.

    Returns
    -------
    dict
        Ready for :func:`diskxval.case.case_from_dict`; ``name`` defaults to the file stem.

    Raises
    ------
    CaseError
        Unreadable, not UTF-8, not TOML, a bad ``base``, or a partial file without ``base``.
    """
    path = Path(path)
    top = _read_toml(path)
    has_base, empty = "base" in top, not top
    data = _resolve(path, (), top)
    _refuse_unknown(data)  # a misspelled key is a clearer message than the fields it leaves missing
    if not has_base:
        missing = _missing_required(data)
        if missing:
            what = "is empty" if empty else (f"misses {len(missing)} required field"
                                                f"{'s' if len(missing) > 1 else ''} ({', '.join(missing[:4])}"
                                                f"{', ...' if len(missing) > 4 else ''})")
            raise CaseError(f"case file {str(path)!r} {what} and names no base; {START_HINT}")
    if "name" not in data:  # the stem, made a valid name (it becomes the folder reports/<name>/)
        data["name"] = re.sub(r"^[.]", "_", re.sub(r"[^A-Za-z0-9_.+-]", "_", path.stem))[:64] or "custom"
    return data
