"""The case: one drive described once, read by both models.

A case is a TOML file in SI units (m, kg, Pa, N/m, N·m/rad, N·s/m).  Every
field is validated on load; a bad value raises :class:`CaseError` whose
message names the field, the value and the allowed range in one line.

Coordinates shared by every model (see ``docs/physics.md``):

* baseplate: origin at a corner, ``x`` along ``La``, ``y`` along ``Lb``;
* disk: polar ``(r, theta)`` centred on the shaft foot ``(xi, zeta)``,
  ``theta`` measured from ``+x`` counter-clockwise, the spin ``Omega`` about
  ``+z`` (``theta`` increasing);
* spindle: ``(z, x, y, theta_x, theta_y)``; a tilt moves the disk point
  ``(r, theta)`` by ``r sin(theta) theta_x - r cos(theta) theta_y``.

Example
-------
>>> from diskxval.case import load_case
>>> case = load_case("paper", overrides=["baseplate.edges=SSSS"])
>>> case.baseplate.edges
'SSSS'
"""
from __future__ import annotations

import dataclasses
import difflib
import math
import numbers
import re
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, Mapping, Sequence

try:  # Python >= 3.11
    import tomllib
except ModuleNotFoundError:  # pragma: no cover
    import tomli as tomllib

import tomli_w

CASES_DIR = Path(__file__).with_name("cases")


from .errors import CaseError  # noqa: E402  (re-exported: ``from diskxval.case import CaseError``)
from .case_reference import normalise_reference, resolve_reference  # noqa: E402
from .case_schema import (OPTIONAL_SECTIONS, REQUIRED, SECTIONS, Baseplate, CompareSettings, Disk,  # noqa: E402,F401
                          DampingSettings, FemSettings, Joint, MeasuredSettings, ReducedSettings, Rotor, Speeds, build_section,
                          absent_field, case_field, check_value, is_required, plain, range_text, toml_value, SYSTEMS)

#: names a case's ``[checks]`` table may set: the checks of ``workflows.validate.DEFAULT_CHECKS``
#: (kept here so diskxval never imports the application layer; a test keeps the two equal)
CHECK_NAMES = ("at_rest_error_pct", "at_rest_mac", "unpaired", "exact_reduced_pct", "exact_fem_pct",
               "paper_fit_pct", "campbell_error_pct", "thick_base_pct", "pivot_coupling", "fem_order",
               "image_mismatch", "frf_peak_pct", "frf_frac", "test_reduced_pct", "test_mac", "test_unpaired")


@dataclass(frozen=True)
class Case:
    """One drive: disk, rotor, baseplate, joint, model settings and reference data.

    Build it with :func:`load_case`; change it with :meth:`with_overrides`.
    """
    name: str = "custom"
    description: str = ""
    disk: Disk = field(kw_only=True)            # the drive itself has no defaults: a case gives it
    rotor: Rotor = field(kw_only=True)
    baseplate: Baseplate = field(kw_only=True)
    joint: Joint = field(kw_only=True)
    reduced: ReducedSettings = field(default_factory=ReducedSettings)
    fem: FemSettings = field(default_factory=FemSettings)
    compare: CompareSettings = field(default_factory=CompareSettings)
    speeds: Speeds = field(default_factory=Speeds)
    checks: Mapping[str, float] = field(default_factory=dict)
    reference: Mapping[str, Any] = field(default_factory=dict)
    measured: MeasuredSettings = field(default_factory=MeasuredSettings)
    damping: DampingSettings = field(default_factory=DampingSettings)
    #: why the ``[reference]`` given for another drive was dropped ("" when none was): one sentence
    reference_dropped: str = ""
    #: that dropped reference, unused by compare and validate (a fit to published values may start elsewhere)
    reference_other_drive: Mapping[str, Any] = field(default_factory=dict)

    def with_overrides(self, overrides: Sequence[str]) -> "Case":
        """Apply ``section.key=value`` strings (the CLI's ``--set``) and re-validate."""
        from .casefile import SHAPE_FIELDS
        data = self.to_dict()
        given = set()
        for item in overrides:
            key, value = _parse_override(item)
            _assign(data, key, value)
            given.add(key)
        plate = data.get("baseplate", {})
        if plate.get("shape", "rectangle") != self.baseplate.shape:
            # another plate shape: the old shape's fields do not apply (unless set here too)
            for name in SHAPE_FIELDS:
                if f"baseplate.{name}" not in given:
                    plate.pop(name, None)
        return case_from_dict(data, source=self.name)

    def to_dict(self) -> dict:
        """Plain nested dict (TOML-able)."""
        out = {"name": self.name, "description": self.description}
        for sec in SECTIONS:
            obj = getattr(self, sec)
            out[sec] = {f.name: toml_value(getattr(obj, f.name)) for f in fields(obj) if not absent_field(f, getattr(obj, f.name))}
        if self.baseplate.shape == "mesh":   # a free-free mesh plate says so: supports = [] is required, not implied
            out["baseplate"].setdefault("supports", [])
        out["checks"] = dict(self.checks)
        # a dropped reference is written with its reason; read back, the drives are compared again
        ref = plain(self.reference_other_drive if self.reference_dropped else self.reference)
        if "drive" in ref:  # the drive first: in TOML it reads right under [reference], above the rows
            ref = {"drive": ref.pop("drive"), **ref}
        out["reference"] = {"dropped": self.reference_dropped, **ref} if self.reference_dropped else ref
        if self.measured != MeasuredSettings():
            out["measured"] = dataclasses.asdict(self.measured)
        given = _present(self.damping)
        if given != _present(DampingSettings()):   # by the fields given (NaN = absent, and NaN != NaN)
            out["damping"] = given
        return out

    def to_toml(self) -> str:
        """The case as TOML text; ``load_case`` of it gives the same case.

        A comment above ``[reference]`` says that its numbers hold only for ``reference.drive``.
        """
        text = tomli_w.dumps(self.to_dict())
        if not (self.reference or self.reference_dropped):
            return text  # no published values: nothing to say
        note = (f"# {self.reference_dropped}\n" if self.reference_dropped else
                "# published values of ONE drive: used only while [disk], [rotor], [baseplate] and [joint] equal\n"
                "# [reference.drive]; change a drive field and the reference is dropped (docs/cases.md)\n")
        return text.replace("\n[reference]\n", f"\n{note}[reference]\n", 1)

    def check_system(self, system: str) -> str:
        """Validate a system name (``disk``, ``base``, ``rotor``, ``full``)."""
        if system not in SYSTEMS:
            raise CaseError(f"system = {system!r}: expected one of {', '.join(SYSTEMS)}")
        return system

    def omega(self, speed_rpm: float) -> float:
        """Spin speed in rad/s from rpm, validated against ``speeds.max_rpm``."""
        if isinstance(speed_rpm, bool) or not isinstance(speed_rpm, numbers.Real) or not math.isfinite(speed_rpm) or not (
                0 <= speed_rpm <= self.speeds.max_rpm):
            raise CaseError(f"speed = {speed_rpm!r} rpm: expected 0 <= speed <= {self.speeds.max_rpm:g} rpm "
                            "(speeds.max_rpm)")
        return speed_rpm * 2 * math.pi / 60


def _present(section) -> dict:
    """A section's fields that ``to_dict`` writes."""
    return {f.name: getattr(section, f.name) for f in fields(section) if not absent_field(f, getattr(section, f.name))}


def _cross_checks(case: Case) -> None:
    d, r, p, j = case.disk, case.rotor, case.baseplate, case.joint
    if d.b <= d.a:
        raise CaseError(f"disk.a = {d.a!r}, disk.b = {d.b!r}: expected disk.a < disk.b (inner < outer radius)")
    if math.isnan(r.ktheta) and (math.isnan(r.d1) or math.isnan(r.d2)):
        raise CaseError("rotor.ktheta: required field missing (tilt bearing stiffness [N m/rad]); "
                        "or give rotor.d1 and rotor.d2 for eq. 1, k_theta = kr (d1^2 + d2^2)")
    if d.h >= d.b - d.a:
        raise CaseError(f"disk.h = {d.h!r}: expected < disk.b - disk.a = {d.b - d.a:g} (thin plate)")
    if p.shape == "outline":
        _outline_checks(p, j)
    elif p.shape == "mesh":
        _mesh_checks(p, j)
    else:
        _rectangle_checks(p, j)
    try:  # a radius of 1e135 m passes its own range (> 0) but b^4 overflows: refuse it here, by name
        derived = (d.mass, d.diametral_inertia, d.D)
    except OverflowError:
        derived = (math.inf,)
    _finite_disk(d, derived)
    _rest_checks(case)


def _no_rectangle_fields(p, shape: str, source: str, with_what: str, where: str = "") -> None:
    """Refuse the rectangle's ``La``, ``Lb``, ``edges`` on another shape (one line naming the field)."""
    for key in ("La", "Lb"):
        if not math.isnan(getattr(p, key)):
            raise CaseError(f"baseplate.{key} = {getattr(p, key)!r}: a field of shape = \"rectangle\"; "
                            f"shape = \"{shape}\" takes its size from {source}")
    if p.edges:
        raise CaseError(f"baseplate.edges = {p.edges!r}: a field of shape = \"rectangle\"; {with_what} give "
                        f"baseplate.supports{where} instead")


def _outline_checks(p, j) -> None:
    """A general baseplate: its geometry (diskxval.plate_geometry.check_plate) and no rectangle fields."""
    from .plate_geometry import check_plate
    _no_rectangle_fields(p, "outline", "baseplate.outline", "with an outline")
    if p.mesh:
        raise CaseError(f"baseplate.mesh = {p.mesh!r}: a field of shape = \"mesh\"; shape = \"outline\" is meshed "
                        "from baseplate.outline")
    check_plate(p, j)
    if p.h >= p.outline.size() / 5:
        raise CaseError(f"baseplate.h = {p.h!r}: expected < the outline's size / 5 = {p.outline.size() / 5:g} "
                        "(thin plate)")


def _mesh_checks(p, j) -> None:
    """A baseplate from a mesh file: no other shape's fields, then the file and its groups
    (diskxval.plate_geometry.check_mesh_plate)."""
    from .plate_geometry import check_mesh_plate
    _no_rectangle_fields(p, "mesh", "baseplate.mesh", "with a mesh file", " on its groups")
    for key in ("outline", "holes"):
        if getattr(p, key):
            raise CaseError(f"baseplate.{key}: a field of shape = \"outline\"; shape = \"mesh\" takes the plate, "
                            "its holes included, from baseplate.mesh")
    for i, reg in enumerate(p.regions):
        if not isinstance(reg.shape, str):
            raise CaseError(f"baseplate.regions[{i}]: a circle or polygon region belongs to shape = \"outline\"; "
                            "with shape = \"mesh\" name a group of triangles: { group = NAME, h = ... }")
    for i, sup in enumerate(p.supports):
        ref, key = (sup.at, "at") if sup.kind == "point" else (sup.on, "on")
        if key == "on" and not ref.startswith("group:"):
            raise CaseError(f"baseplate.supports[{i}].on = {ref!r}: expected \"group:NAME\" with shape = \"mesh\" "
                            "(a line group or node set of baseplate.mesh; the mesh has no outline edges by number)")
    check_mesh_plate(p, j)


def _rectangle_checks(p, j) -> None:
    for key, what in (("La", "length along x [m]"), ("Lb", "length along y [m]")):
        if math.isnan(getattr(p, key)):
            raise CaseError(f"baseplate.{key}: required field missing ({what})")
    if not p.edges:
        raise CaseError("baseplate.edges: required field missing (supports S/C/F at x=0, y=0, x=La, y=Lb)")
    for key in ("outline", "holes", "regions", "supports"):
        if getattr(p, key):
            raise CaseError(f"baseplate.{key}: a field of shape = \"outline\"; set baseplate.shape = \"outline\" "
                            "(the rectangle takes La, Lb and edges)")
    if p.mesh:
        raise CaseError(f"baseplate.mesh = {p.mesh!r}: a field of shape = \"mesh\"; set baseplate.shape = \"mesh\" "
                        "(the rectangle takes La, Lb and edges)")
    if not re.fullmatch(r"[SCF]{4}", p.edges):
        raise CaseError(f"baseplate.edges = {p.edges!r}: expected 4 letters from S, C, F "
                        "(order x=0, y=0, x=La, y=Lb)")
    if p.h >= min(p.La, p.Lb) / 5:
        raise CaseError(f"baseplate.h = {p.h!r}: expected < min(La, Lb)/5 = {min(p.La, p.Lb) / 5:g} (thin plate)")
    half = j.foot / 2
    if j.foot >= min(p.La, p.Lb):
        raise CaseError(f"joint.foot = {j.foot!r}: expected 0 <= foot < min(baseplate.La, baseplate.Lb) = "
                        f"{min(p.La, p.Lb):g} (the square foot patch must fit on the plate)")
    if not (half < j.xi < p.La - half):
        raise CaseError(f"joint.xi = {j.xi!r}: expected joint.foot/2 = {half:g} < xi < baseplate.La - joint.foot/2 = "
                        f"{p.La - half:g} (the foot on the plate)")
    if not (half < j.zeta < p.Lb - half):
        raise CaseError(f"joint.zeta = {j.zeta!r}: expected joint.foot/2 = {half:g} < zeta < baseplate.Lb - joint.foot/2 = "
                        f"{p.Lb - half:g} (the foot on the plate)")


def _finite_disk(d, derived) -> None:
    if not all(math.isfinite(x) for x in derived):
        raise CaseError(f"disk.a = {d.a!r}, disk.b = {d.b!r}, disk.h = {d.h!r}, disk.rho = {d.rho!r}, disk.E = {d.E!r}: "
                        "the disk's mass, inertia or flexural rigidity is beyond floating-point range; expected "
                        "physical SI values (m, kg/m^3, Pa)")


def _rest_checks(case) -> None:
    d, r = case.disk, case.rotor
    hub = r.hub(d)
    if r.includes_disk:
        for key, val in (("mass", hub["mass"]), ("It", hub["It"])):
            if val <= 0:
                raise CaseError(f"rotor.{key} = {getattr(r, key)!r}: expected > the disk's own "
                                f"{key} ({getattr(r, key) - val:g}) when rotor.includes_disk = true")
    if case.fem.mesh_size >= (d.b - d.a):
        raise CaseError(f"fem.mesh_size = {case.fem.mesh_size!r}: expected < disk.b - disk.a = {d.b - d.a:g}")
    parse_speed_range(case.speeds.campbell, field_name="speeds.campbell", max_rpm=case.speeds.max_rpm)
    if case.speeds.operating > case.speeds.max_rpm:
        raise CaseError(f"speeds.operating = {case.speeds.operating!r}: expected <= speeds.max_rpm = "
                        f"{case.speeds.max_rpm:g} rpm")
    for key, val in case.checks.items():
        if key not in CHECK_NAMES:
            near = difflib.get_close_matches(key, CHECK_NAMES, n=1)
            hint = f"did you mean {near[0]!r}? " if near else ""
            raise CaseError(f"checks.{key}: unknown check; {hint}allowed: {', '.join(CHECK_NAMES)}")
        if isinstance(val, bool) or not isinstance(val, (int, float)) or not (val > 0 and math.isfinite(val)):
            raise CaseError(f"checks.{key} = {val!r}: expected a tolerance > 0")


def case_from_dict(data: Mapping, source: str = "<dict>") -> Case:
    """Validate a nested dict (as read from TOML) into a :class:`Case`."""
    if not isinstance(data, Mapping):
        raise CaseError(f"{source}: expected a TOML table at top level")
    # [sweep]: read by workflows.sweep
    allowed = {"name", "description", "checks", "reference", "sweep", *SECTIONS, *OPTIONAL_SECTIONS}
    for key in data:
        if key == "base":
            raise CaseError(f"{source}: base = {data[key]!r} is resolved by load_case (a case file), not here")
        if key not in allowed:
            raise CaseError(f"{key}: unknown section; allowed: {', '.join(sorted(allowed))}")
    kwargs = {sec: build_section(sec, cls, data.get(sec, {})) for sec, cls in SECTIONS.items()}
    if kwargs["baseplate"].shape == "mesh" and "supports" not in data.get("baseplate", {}):
        # a mesh file's plate has no default supports: a forgotten list would silently be a free-free plate
        raise CaseError('baseplate.supports: required with shape = "mesh" (supports on the file\'s groups, e.g. '
                        '[{ kind = "clamped", on = "group:mount" }]; supports = [] for a free-free plate)')
    for key in ("name", "description"):
        if key in data and not isinstance(data[key], str):
            raise CaseError(f"{key} = {data[key]!r}: expected a string")
    if "name" in data and not re.fullmatch(r"[A-Za-z0-9_][A-Za-z0-9_.+-]{0,63}", data["name"]):
        # the name becomes a folder of the default output path reports/<name>/
        raise CaseError(f"name = {data['name']!r}: expected 1-64 letters, digits, _ . + - (not starting with '.')")
    checks = data.get("checks", {})
    if not isinstance(checks, Mapping):
        raise CaseError(f"[checks]: expected a table, got {checks!r}")
    kwargs.update({sec: build_section(sec, cls, data.get(sec, {})) for sec, cls in OPTIONAL_SECTIONS.items()})
    # published numbers hold for the drive they were measured on: kept only on that drive
    reference, dropped, other = resolve_reference(normalise_reference(data.get("reference", {})), kwargs)
    case = Case(name=data.get("name", "custom"), description=data.get("description", ""), checks=dict(checks),
                reference=reference, reference_dropped=dropped, reference_other_drive=other, **kwargs)
    try:
        _cross_checks(case)
    except (OverflowError, ZeroDivisionError) as exc:  # any other derived quantity out of range: one line, exit 2
        raise CaseError(f"a quantity derived from the case is out of floating-point range ({exc}); expected physical "
                        "SI values") from None
    return case


def embedded_cases() -> list[str]:
    """Names of the cases shipped with diskxval."""
    return sorted(p.stem for p in CASES_DIR.glob("*.toml"))


def load_case(name_or_path: str | Path = "paper", overrides: Sequence[str] = ()) -> Case:
    """Load an embedded case by name or a TOML file by path, then apply overrides.

    Parameters
    ----------
    name_or_path : str or Path
        ``"paper"``, ``"paper-fit"`` or a path to a ``.toml`` file (UTF-8, a BOM is accepted).
        A partial file names the case it extends: ``base = "paper"`` (an embedded
        name or a path relative to the file); see :mod:`diskxval.casefile`.
    overrides : sequence of str
        ``"section.key=value"`` items; values are TOML literals or bare strings.

    Returns
    -------
    Case
        The validated case.

    Raises
    ------
    CaseError
        One line naming the field, the value and the allowed range.
    """
    from .casefile import find_case, read_case_file
    path = find_case(name_or_path)
    case = case_from_dict(read_case_file(path), source=str(path))
    return case.with_overrides(overrides) if overrides else case


def _parse_override(item: str):
    if "=" not in item:
        raise CaseError(f"--set {item!r}: expected section.key=value")
    key, raw = item.split("=", 1)
    key = key.strip()
    try:
        value = tomllib.loads(f"v = {raw.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw.strip()
    return key, value


def _assign(data: dict, key: str, value) -> None:
    parts = key.split(".")
    every = {**SECTIONS, **OPTIONAL_SECTIONS}
    if len(parts) != 2 or parts[0] not in every and parts[0] != "checks":
        raise CaseError(f"--set {key}: expected section.key with section one of {', '.join(every)}, checks")
    sec, name = parts
    if sec in every and name not in {f.name for f in fields(every[sec])}:
        allowed = ", ".join(f.name for f in fields(every[sec]))
        raise CaseError(f"--set {key}: unknown field; allowed in [{sec}]: {allowed}")
    data.setdefault(sec, {})[name] = value


def parse_speed_range(text: str, field_name: str = "--speeds", max_rpm: float = 20000.0):
    """``"start:stop:count"`` in rpm -> numpy array of speeds."""
    import numpy as np
    parts = str(text).split(":")
    try:
        if len(parts) != 3:
            raise ValueError
        start, stop, count = float(parts[0]), float(parts[1]), int(parts[2])
    except ValueError:
        raise CaseError(f"{field_name} = {text!r}: expected start:stop:count in rpm, e.g. 0:10000:201") from None
    if not (0 <= start <= stop <= max_rpm) or not (2 <= count <= 5000):
        raise CaseError(f"{field_name} = {text!r}: expected 0 <= start <= stop <= {max_rpm:g} rpm "
                        "and 2 <= count <= 5000")
    return np.linspace(start, stop, count)
