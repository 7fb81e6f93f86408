"""The ``[reference]`` table of a case: its ``conditions`` in one form, each field checked by name.

``reference.conditions`` (and a row's own ``conditions``) names the case fields the published values
hold for.  TOML gives two spellings of the same thing: the quoted dotted key
``{ "baseplate.edges" = "CCCC" }`` and a nested table, ``{ baseplate = { edges = "CCCC" } }`` (which
is also what an unquoted ``{ baseplate.edges = "CCCC" }`` parses to).  Both are accepted and stored as
dotted keys, the form :func:`diskxval.compare.tables.condition_mismatches` reads.  A key that is not
``section.field`` of a known section and field, or a value outside the field's range, is refused
with one line naming it.

Example
-------
>>> normalise_reference({"conditions": {"baseplate": {"edges": "CCCC"}}})
{'conditions': {'baseplate.edges': 'CCCC'}}
>>> normalise_reference({"conditions": {"baseplate": {"edge": "CCCC"}}})
Traceback (most recent call last):
...
diskxval.errors.CaseError: reference.conditions.baseplate.edge: unknown field; allowed in [baseplate]: La, Lb, h, rho, E, nu, edges
"""
from __future__ import annotations

from dataclasses import fields
from typing import Mapping

from .case_schema import OPTIONAL_SECTIONS, SECTIONS, check_value
from .errors import CaseError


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
        A copy; everything but ``conditions`` unchanged.

    Raises
    ------
    CaseError
    """
    if not isinstance(ref, Mapping):
        raise CaseError(f"[reference]: expected a table, got {ref!r}")
    out = dict(ref)
    if "conditions" in out:
        out["conditions"] = normalise_conditions(out["conditions"], "reference.conditions")
    rows = out.get("rows")
    if isinstance(rows, list):
        out["rows"] = [dict(row, conditions=normalise_conditions(row["conditions"], f"reference.rows[{i}].conditions"))
                       if isinstance(row, Mapping) and "conditions" in row else row for i, row in enumerate(rows)]
    return out
