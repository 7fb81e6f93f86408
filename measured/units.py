"""Length units of test files, converted to SI metres.

UFF dataset 164 gives a units code and factors "to convert from universal file units to SI divide by
the factor"; a CSV names its length unit (``m``, ``mm``, ``cm``, ``in``, ``ft``).  Mode-shape values are
displacements in the file's length unit and are converted with the same factor (the MAC does not
care, but SI everywhere keeps exported and imported numbers comparable).

Example
-------
>>> uff_length_factor(5, 1000.0, "demo.uff")   # code 5 = mm (milli newton)
1000.0
>>> length_factor("in")
39.37007874015748
"""
from __future__ import annotations

import math

from diskxval.errors import CaseError

#: file units per metre, by name
LENGTH_UNITS = {"m": 1.0, "mm": 1000.0, "cm": 100.0, "in": 1 / 0.0254, "ft": 1 / 0.3048}

#: UFF 164 codes: (name, length unit, length factor, force factor, temperature factor, offset)
UFF_CODES = {
    1: ("SI: Meter (newton)", "m", 1.0, 1.0, 1.0, 0.0),
    2: ("BG: Foot (pound f)", "ft", 1 / 0.3048, 1 / 4.4482216152605, 1.8, 459.67),
    3: ("MG: Meter (kilogram f)", "m", 1.0, 1 / 9.80665, 1.0, 0.0),
    4: ("BA: Foot (poundal)", "ft", 1 / 0.3048, 1 / 0.138254954376, 1.8, 459.67),
    5: ("MM: mm (milli newton)", "mm", 1000.0, 1000.0, 1.0, 0.0),
    6: ("CM: cm (centi newton)", "cm", 100.0, 100.0, 1.0, 0.0),
    7: ("IN: Inch (pound f)", "in", 1 / 0.0254, 1 / 4.4482216152605, 1.8, 459.67),
    8: ("GM: mm (kilogram f)", "mm", 1000.0, 1 / 9.80665, 1.0, 0.0),
    9: ("US: USER_DEFINED", "", None, None, None, None),
}
#: unit name -> the UFF code written on export
UFF_CODE_OF = {"m": 1, "mm": 5, "in": 7, "ft": 2, "cm": 6}


def length_factor(name: str, where: str = "length_unit") -> float:
    """File length units per metre for a unit name.

    Parameters
    ----------
    name : str
        One of :data:`LENGTH_UNITS`.
    where : str
        What to name in the error message (file and field).

    Returns
    -------
    float

    Raises
    ------
    CaseError
        Unknown unit.
    """
    try:
        return LENGTH_UNITS[str(name).strip().lower()]
    except KeyError:
        raise CaseError(f"{where} = {name!r}: unknown length unit; expected one of "
                        f"{', '.join(LENGTH_UNITS)}") from None


def uff_length_factor(code, factor, where: str) -> float:
    """Validated length factor of a UFF dataset 164 (file units per metre).

    A standard code must carry its standard factor (to 1e-6), a user-defined code (9) any finite
    positive one; anything else is an unknown unit system.

    Parameters
    ----------
    code : int
        Units code (record 1 field 1).
    factor : float
        Length factor (record 2 field 1).
    where : str
        File name for the error message.

    Returns
    -------
    float
    """
    if code not in UFF_CODES:
        raise CaseError(f"{where}: dataset 164 units code {code!r} is unknown; expected 1..9 "
                        f"({', '.join(f'{k} {v[1] or v[0]}' for k, v in UFF_CODES.items())})")
    try:
        factor = float(factor)
    except (TypeError, ValueError):
        factor = float("nan")
    if not (math.isfinite(factor) and factor > 0):
        raise CaseError(f"{where}: dataset 164 length factor {factor!r} is not a positive number")
    expected = UFF_CODES[code][2]
    if expected is not None and abs(factor - expected) > 1e-6 * expected:
        raise CaseError(f"{where}: dataset 164 units code {code} ({UFF_CODES[code][1]}) has length factor "
                        f"{factor:g}, expected {expected:.10g}: unknown units")
    return factor


def uff_units_record(name: str) -> dict:
    """The dataset 164 fields that pyuff writes for a length unit name (``m``, ``mm``, ``in``, ...)."""
    length_factor(name)
    code = UFF_CODE_OF[name]
    desc, _, length, force, temp, offset = UFF_CODES[code]
    return {"type": 164, "units_code": code, "units_description": desc.split(":")[0], "temp_mode": 1,
            "length": length, "force": force, "temp": temp, "temp_offset": offset}
