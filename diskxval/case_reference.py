"""The ``[reference]`` table of a case: its ``conditions`` in one form, each field checked by name.

``reference.conditions`` (and a row's own ``conditions``) names the case fields the published values
hold for.  TOML gives two spellings of the same thing: the quoted dotted key
``{ "baseplate.edges" = "CCCC" }`` and a nested table, ``{ baseplate = { edges = "CCCC" } }`` (which
is also what an unquoted ``{ baseplate.edges = "CCCC" }`` parses to).  Both are accepted and stored as
dotted keys, the form :func:`diskxval.compare.tables.condition_mismatches` reads.  A key that is not
``section.field`` of a known section and field, or a value outside the field's range, is refused
with one line naming it.

A reference holds for ONE drive: ``reference.drive`` records it, as ``{section: {field: value}}`` of
the drive's sections (:data:`DRIVE_SECTIONS`; a field left out of a recorded section is one the drive
leaves unset).  A ``[reference]`` without ``drive`` is stamped with the drive of the file (or dict)
that gives it, so ``diskxval case`` writes it out and a copied file carries it.  Whenever the case's
resolved drive differs from the recorded one in a recorded section -- by an edited copy, ``base =``,
``--set`` or :meth:`diskxval.case.Case.with_overrides` -- :func:`resolve_reference` drops the
reference and says why in one sentence (:attr:`~diskxval.case.Case.reference_dropped`; the case's
dict writes it as ``reference.dropped``, informative only: reading it back compares the drives
again).  Settings sections (``reduced``, ``fem``, ``compare``, ``speeds``, ``checks``) are not part
of the drive.

Example
-------
>>> normalise_reference({"conditions": {"baseplate": {"edges": "CCCC"}}})
{'conditions': {'baseplate.edges': 'CCCC'}}
>>> normalise_reference({"conditions": {"baseplate": {"edge": "CCCC"}}})
Traceback (most recent call last):
...
diskxval.errors.CaseError: reference.conditions.baseplate.edge: unknown field; allowed in [baseplate]: La, Lb, h, rho, E, nu, edges, shape, outline, holes, regions, supports, mesh
"""
from __future__ import annotations

import math
from dataclasses import fields
from typing import Mapping

from .case_schema import OPTIONAL_SECTIONS, SECTIONS, absent_field, build_section, check_value
from .errors import CaseError

#: sections that describe the physical drive: a reference holds only while they are unchanged
DRIVE_SECTIONS = ("disk", "rotor", "baseplate", "joint")
#: at most this many differing fields are named in the sentence of a dropped reference
NAMED_FIELDS = 6


def _flatten(table: Mapping, where: str, prefix: str = "") -> dict:
    out = {}
    for key, value in table.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            out.update(_flatten(value, where, f"{name}."))
        else:
            out[name] = value
    return out


def normalise_conditions(conds, where: str) -> dict:
    """``conditions`` as ``{"section.field": value}``, every field known and its value in range.

    Parameters
    ----------
    conds : mapping
        Dotted keys, nested tables, or a mix.
    where : str
        Its name in messages, e.g. ``"reference.conditions"``.

    Returns
    -------
    dict

    Raises
    ------
    CaseError
        Not a table, a key that is not ``section.field``, an unknown section or field, a bad value.
    """
    if not isinstance(conds, Mapping):
        raise CaseError(f"{where} = {conds!r}: expected a table of case fields, e.g. "
                        '{ "baseplate.edges" = "CCCC" }')
    every = {**SECTIONS, **OPTIONAL_SECTIONS}
    out = {}
    for key, value in _flatten(conds, where).items():
        sec, _, name = key.partition(".")
        if sec not in every or not name or "." in name:
            raise CaseError(f"{where}.{key}: expected section.field with section one of {', '.join(every)}")
        known = {f.name: f for f in fields(every[sec])}
        if name not in known:
            raise CaseError(f"{where}.{key}: unknown field; allowed in [{sec}]: {', '.join(known)}")
        out[key] = check_value(f"{where}.{sec}", known[name], value)
    return out


def normalise_reference(ref) -> dict:
    """``case.reference`` with its own and every row's ``conditions`` in dotted form (see the module).

    Parameters
    ----------
    ref : mapping

    Returns
    -------
    dict
        A copy; ``conditions`` and ``drive`` checked field by field, ``dropped`` (the reason a
        written-out case gives) left out, as it is decided again; everything else unchanged.

    Raises
    ------
    CaseError
    """
    if not isinstance(ref, Mapping):
        raise CaseError(f"[reference]: expected a table, got {ref!r}")
    out = dict(ref)
    if "dropped" in out and not isinstance(out.pop("dropped"), str):  # written by to_dict; recomputed on reading
        raise CaseError(f"reference.dropped = {ref['dropped']!r}: expected a string (why the reference was dropped)")
    if "drive" in out:
        out["drive"] = _normalise_drive(out["drive"])
    if "conditions" in out:
        out["conditions"] = normalise_conditions(out["conditions"], "reference.conditions")
    rows = out.get("rows")
    if isinstance(rows, list):
        out["rows"] = [dict(row, conditions=normalise_conditions(row["conditions"], f"reference.rows[{i}].conditions"))
                       if isinstance(row, Mapping) and "conditions" in row else row for i, row in enumerate(rows)]
    return out


def _normalise_drive(drive) -> dict:
    if not isinstance(drive, Mapping) or not all(isinstance(v, Mapping) for v in drive.values()):
        raise CaseError(f"reference.drive = {drive!r}: expected a table of drive sections "
                        f"({', '.join(DRIVE_SECTIONS)}), each a table of its fields")
    out = {}
    for sec, table in drive.items():
        if sec not in DRIVE_SECTIONS:
            raise CaseError(f"reference.drive.{sec}: not a drive section; allowed: {', '.join(DRIVE_SECTIONS)}")
        known = {f.name: f for f in fields(SECTIONS[sec])}
        for name in table:
            if name not in known:
                raise CaseError(f"reference.drive.{sec}.{name}: unknown field; allowed in [{sec}]: {', '.join(known)}")
        out[sec] = {k: check_value(f"reference.drive.{sec}", known[k], v) for k, v in table.items()}
    return out


def drive_of(sections: Mapping) -> dict:
    """The drive of a case as ``reference.drive`` records it: ``{section: {field: value}}``, unset fields left out.

    Parameters
    ----------
    sections : mapping
        Section name -> the built section object (a :class:`~diskxval.case_schema.Disk`, ...) or its
        raw table (validated here, defaults filled in).

    Returns
    -------
    dict
    """
    out = {}
    for sec in DRIVE_SECTIONS:
        obj = sections.get(sec, {})
        obj = build_section(sec, SECTIONS[sec], obj) if isinstance(obj, Mapping) else obj
        # NaN marks an unset optional field (e.g. rotor.ktheta given by d1, d2): left out, as in Case.to_dict
        out[sec] = {f.name: getattr(obj, f.name) for f in fields(obj) if not absent_field(f, getattr(obj, f.name))}
    return out


def _same(a, b) -> bool:
    numbers = all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in (a, b))
    if numbers:
        return math.isclose(a, b, rel_tol=1e-12, abs_tol=0.0)  # a TOML round trip is exact; 1e-12 spares a re-typed 1e-3
    return a == b


def drive_differences(recorded: Mapping, current: Mapping) -> list:
    """``section.field`` names where ``current`` differs from ``recorded`` (only the sections ``recorded`` has).

    Parameters
    ----------
    recorded, current : mapping
        As :func:`drive_of` returns; a field missing from a section is unset.

    Returns
    -------
    list of str
        In the order of the sections and fields.
    """
    out = []
    for sec in DRIVE_SECTIONS:
        if sec not in recorded:
            continue
        rec, cur = recorded[sec], current.get(sec, {})
        names = [f.name for f in fields(SECTIONS[sec])]
        out += [f"{sec}.{k}" for k in names if (k in rec) != (k in cur) or (k in rec and not _same(rec[k], cur[k]))]
    return out


def resolve_reference(ref: Mapping, sections: Mapping) -> tuple:
    """The reference a case with these drive sections may use, and why it was dropped ("" if it was not).

    Parameters
    ----------
    ref : mapping
        From :func:`normalise_reference`.
    sections : mapping
        The case's built sections (see :func:`drive_of`).

    Returns
    -------
    tuple
        ``(reference, dropped, other)``: the reference stamped with the drive it records (``{}`` if
        dropped or none); the one-sentence reason when it was dropped; the dropped reference itself
        (``{}`` if none was dropped: a fit to published values starts from another drive on purpose).

    Examples
    --------
    >>> from diskxval.case import load_case
    >>> load_case("paper", ["disk.b=0.025"]).reference_dropped
    "reference dropped: the case's drive differs from the drive the paper measured (disk.b)"
    """
    if not ref:
        return {}, "", {}
    current = drive_of(sections)
    if "drive" not in ref:  # a reference given with this drive: it records it
        return {**ref, "drive": current}, "", {}
    diff = drive_differences(ref["drive"], current)
    if not diff:
        return dict(ref), "", {}
    names = ", ".join(diff[:NAMED_FIELDS]) + (f", ... ({len(diff)} fields)" if len(diff) > NAMED_FIELDS else "")
    src = str(ref.get("source", "reference"))
    return {}, f"reference dropped: the case's drive differs from the drive the {src} measured ({names})", dict(ref)


def stamp_drive(ref, data: Mapping):
    """``ref`` recording the drive of the case dict ``data`` (unchanged if it records one already).

    Used by :mod:`diskxval.casefile` when a file inherits its base's reference: the reference keeps
    the base's drive, so the merged case's own drive is compared with it.

    Parameters
    ----------
    ref : mapping
        The base's ``[reference]`` as read.
    data : mapping
        The base's case dict (its drive sections are validated here, defaults filled in).

    Returns
    -------
    mapping
    """
    if not isinstance(ref, Mapping) or not ref or "drive" in ref:
        return ref
    return {**ref, "drive": drive_of({sec: data.get(sec, {}) for sec in DRIVE_SECTIONS})}
