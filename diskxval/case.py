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
SYSTEMS = ("disk", "base", "rotor", "full")


from .errors import CaseError  # noqa: E402  (re-exported: ``from diskxval.case import CaseError``)
from .case_reference import normalise_reference  # noqa: E402

#: names a case's ``[checks]`` table may set: the checks of ``workflows.validate.DEFAULT_CHECKS``
#: (kept here so diskxval never imports the application layer; a test keeps the two equal)
CHECK_NAMES = ("at_rest_error_pct", "at_rest_mac", "unpaired", "exact_reduced_pct", "exact_fem_pct",
               "paper_fit_pct", "campbell_error_pct", "thick_base_pct", "pivot_coupling", "fem_order",
               "image_mismatch", "test_reduced_pct", "test_mac", "test_unpaired")


#: a field without a default: a case file (or its ``base``) must give it
REQUIRED = dataclasses.MISSING


def _f(default, lo=None, hi=None, *, lo_open=False, hi_open=False, kind=float, choices=None, doc=""):
    """A field with a range; the range is checked by :func:`check_value`; ``default=REQUIRED``: no default."""
    md = dict(lo=lo, hi=hi, lo_open=lo_open, hi_open=hi_open, kind=kind, choices=choices, doc=doc)
    return field(metadata=md) if default is REQUIRED else field(default=default, metadata=md)


@dataclass(frozen=True)
class Disk:
    a: float = _f(REQUIRED, 0, None, lo_open=True, doc="inner (clamped) radius [m]")
    b: float = _f(REQUIRED, 0, None, lo_open=True, doc="outer (free) radius [m]")
    h: float = _f(REQUIRED, 0, None, lo_open=True, doc="thickness [m]")
    rho: float = _f(REQUIRED, 0, None, lo_open=True, doc="density [kg/m^3]")
    E: float = _f(REQUIRED, 0, None, lo_open=True, doc="Young's modulus [Pa]")
    nu: float = _f(REQUIRED, 0, 0.5, hi_open=True, doc="Poisson's ratio [-]")

    @property
    def D(self) -> float:
        """Flexural rigidity E h^3 / 12(1 - nu^2) [N m]."""
        return self.E * self.h**3 / (12 * (1 - self.nu**2))

    @property
    def mass(self) -> float:
        """Mass of the annulus [kg]."""
        return self.rho * self.h * math.pi * (self.b**2 - self.a**2)

    @property
    def diametral_inertia(self) -> float:
        """Moment of inertia of the annulus about a diameter [kg m^2] (thin plate)."""
        return self.rho * self.h * math.pi * (self.b**4 - self.a**4) / 4

    @property
    def polar_inertia(self) -> float:
        """Polar moment of inertia of the annulus [kg m^2]."""
        return 2 * self.diametral_inertia


@dataclass(frozen=True)
class Rotor:
    mass: float = _f(REQUIRED, 0, None, lo_open=True, doc="rotor mass [kg]")
    It: float = _f(REQUIRED, 0, None, lo_open=True, doc="transverse inertia about the centre of mass [kg m^2]")
    Ip: float = _f(REQUIRED, 0, None, doc="polar inertia [kg m^2]")
    includes_disk: bool = _f(REQUIRED, kind=bool, doc="mass, It, Ip are totals that include the disk")
    kz: float = _f(REQUIRED, 0, None, lo_open=True, doc="axial bearing stiffness [N/m]")
    kr: float = _f(REQUIRED, 0, None, lo_open=True, doc="radial bearing stiffness [N/m]")
    ktheta: float = _f(float("nan"), 0, None, lo_open=True,
                       doc="tilt bearing stiffness [N m/rad]; if absent, kr (d1^2 + d2^2) by eq. 1")
    d1: float = _f(float("nan"), 0, None, doc="centre of mass to bearing 1 [m] (eq. 1)")
    d2: float = _f(float("nan"), 0, None, doc="centre of mass to bearing 2 [m] (eq. 1)")
    cz: float = _f(0.0, 0, None, doc="axial damper [N s/m]")
    cr: float = _f(0.0, 0, None, doc="radial damper [N s/m]")
    ctheta: float = _f(0.0, 0, None, doc="tilt damper [N m s/rad]")

    @property
    def k_theta(self) -> float:
        """Tilt stiffness: given, or k_r (d1^2 + d2^2) (paper eq. 1)."""
        return self.ktheta if not math.isnan(self.ktheta) else self.kr * (self.d1**2 + self.d2**2)

    def hub(self, disk: Disk) -> dict:
        """Rigid hub alone (the disk's own rigid-body share removed when ``includes_disk``).

        Both models add the disk's mass and inertia through the disk itself, so
        the rigid spindle carries only what is left.
        """
        if not self.includes_disk:
            return dict(mass=self.mass, It=self.It, Ip=self.Ip)
        return dict(mass=self.mass - disk.mass, It=self.It - disk.diametral_inertia,
                    Ip=max(self.Ip - disk.polar_inertia, 0.0))


@dataclass(frozen=True)
class Baseplate:
    La: float = _f(REQUIRED, 0, None, lo_open=True, doc="length along x [m]")
    Lb: float = _f(REQUIRED, 0, None, lo_open=True, doc="length along y [m]")
    h: float = _f(REQUIRED, 0, None, lo_open=True, doc="thickness [m]")
    rho: float = _f(REQUIRED, 0, None, lo_open=True, doc="density [kg/m^3]")
    E: float = _f(REQUIRED, 0, None, lo_open=True, doc="Young's modulus [Pa]")
    nu: float = _f(REQUIRED, 0, 0.5, hi_open=True, doc="Poisson's ratio [-]")
    edges: str = _f(REQUIRED, kind=str, doc="supports S/C/F at x=0, y=0, x=La, y=Lb")

    @property
    def D(self) -> float:
        """Flexural rigidity [N m]."""
        return self.E * self.h**3 / (12 * (1 - self.nu**2))


@dataclass(frozen=True)
class Joint:
    xi: float = _f(REQUIRED, 0, None, lo_open=True, doc="foot x position [m]")
    zeta: float = _f(REQUIRED, 0, None, lo_open=True, doc="foot y position [m]")
    l: float = _f(REQUIRED, 0, None, doc="lever arm, plate to rotor centre of mass [m]")
    foot: float = _f(REQUIRED, 0, None, doc="side of the square foot patch [m]; 0 = point")


@dataclass(frozen=True)
class ReducedSettings:
    # defaults = the converged settings of the embedded paper case (docs/cases.md), not the paper-fit reading
    diameters: int = _f(4, 0, 30, kind=int, doc="nodal diameters n = 0..N")
    radial: int = _f(8, 1, 40, kind=int, doc="radial functions per n (1 = paper's R_n)")
    plate_modes: int = _f(40, 1, 900, kind=int, doc="baseplate assumed modes (plate DOFs)")
    plate_basis: str = _f("legendre", kind=str, choices=("legendre", "beam"),
                          doc="baseplate basis: Legendre products + static foot shapes, or beam-function products")
    max_dofs: int = _f(0, 0, None, kind=int, doc="refuse a model above this many DOFs; 0 = from this machine's memory")


@dataclass(frozen=True)
class FemSettings:
    # defaults = the converged settings of the embedded paper case (Argyris 2 mm, docs/fem.md)
    element: str = _f("argyris", kind=str, choices=("morley", "argyris"), doc="Kirchhoff element")
    mesh_size: float = _f(2e-3, 0, None, lo_open=True, doc="target element size [m]")
    mesh: str = _f("", kind=str, doc="path of a triangle mesh to use instead of generating one "
                   "(relative paths: from the case file's folder)")
    n_modes: int = _f(20, 1, 500, kind=int, doc="modes to compute")
    max_dofs: int = _f(0, 0, None, kind=int, doc="refuse a model above this many DOFs; 0 = from this machine's memory")


@dataclass(frozen=True)
class CompareSettings:
    mac_floor: float = _f(0.6, 0, 1, doc="lowest MAC accepted for a pair")
    freq_tol: float = _f(0.25, 0, None, lo_open=True, doc="largest relative frequency difference for a pair")
    cluster_tol: float = _f(0.02, 0, None, doc="relative gap below which modes form a repeated cluster")
    band_hz: float = _f(0.0, 0, None, doc="upper frequency of the checks [Hz] (the drive's band of interest); "
                        "0 = automatic: everything both models compute")


@dataclass(frozen=True)
class Speeds:
    campbell: str = _f("0:10000:201", kind=str, doc="Campbell sweep start:stop:count [rpm]")
    max_rpm: float = _f(40000.0, 0, None, lo_open=True,
                        doc="largest speed accepted [rpm]; 40000 covers the paper disk's critical speeds (25200, 26500)")


@dataclass(frozen=True)
class MeasuredSettings:
    # optional section: written by to_dict only when a test is given (a case without one is unchanged)
    test: str = _f("", kind=str, doc="modal test (UFF or CSV) that validate correlates with both models; "
                   "\"\" = none (relative paths: from the case file's folder)")
    system: str = _f("full", kind=str, choices=SYSTEMS, doc="system the test measured")
    geometry: str = _f("", kind=str, doc="geometry TOML of the test; \"\" = <test stem>.toml beside it, if any "
                       "(relative paths: from the case file's folder)")
    weighting: str = _f("unit", kind=str, choices=("unit", "mass"), doc="sensor weights in the test MAC")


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

    def with_overrides(self, overrides: Sequence[str]) -> "Case":
        """Apply ``section.key=value`` strings (the CLI's ``--set``) and re-validate."""
        data = self.to_dict()
        for item in overrides:
            key, value = _parse_override(item)
            _assign(data, key, value)
        return case_from_dict(data, source=self.name)

    def to_dict(self) -> dict:
        """Plain nested dict (TOML-able)."""
        out = {"name": self.name, "description": self.description}
        for sec in SECTIONS:
            obj = getattr(self, sec)
            out[sec] = {f.name: getattr(obj, f.name) for f in fields(obj)
                        if not (isinstance(getattr(obj, f.name), float) and math.isnan(getattr(obj, f.name)))}
        out["checks"] = dict(self.checks)
        out["reference"] = _plain(self.reference)
        if self.measured != MeasuredSettings():
            out["measured"] = dataclasses.asdict(self.measured)
        return out

    def to_toml(self) -> str:
        """The case as TOML text; ``load_case`` of it gives the same case."""
        return tomli_w.dumps(self.to_dict())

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


SECTIONS = {"disk": Disk, "rotor": Rotor, "baseplate": Baseplate, "joint": Joint,
            "reduced": ReducedSettings, "fem": FemSettings, "compare": CompareSettings, "speeds": Speeds}
#: sections a case may leave out entirely (absent from ``to_dict`` while at their defaults)
OPTIONAL_SECTIONS = {"measured": MeasuredSettings}


def _plain(obj):
    if isinstance(obj, dict) or isinstance(obj, Mapping):  # dict first: typing.Mapping's check is slow
        return {k: _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    return obj


def range_text(md) -> str:
    """A field's allowed values in words (``"> 0"``, ``"one of morley, argyris"``) from its metadata."""
    if md["choices"]:
        return "one of " + ", ".join(md["choices"])
    lo, hi = md["lo"], md["hi"]
    parts = []
    if lo is not None:
        parts.append(f"{'>' if md['lo_open'] else '>='} {lo:g}")
    if hi is not None:
        parts.append(f"{'<' if md['hi_open'] else '<='} {hi:g}")
    return " and ".join(parts) if parts else "any value"


def check_value(section: str, f: dataclasses.Field, value):
    """``value`` of field ``f`` of ``section``, type- and range-checked (``CaseError`` names field and range)."""
    md = f.metadata
    name = f"{section}.{f.name}"
    kind = md["kind"]
    if kind is bool:
        if not isinstance(value, bool):
            raise CaseError(f"{name} = {value!r}: expected true or false")
        return value
    if kind is str:
        if not isinstance(value, str):
            raise CaseError(f"{name} = {value!r}: expected a string")
        if md["choices"] and value not in md["choices"]:
            raise CaseError(f"{name} = {value!r}: expected {range_text(md)}")
        return value
    if kind is int:
        if isinstance(value, bool) or not isinstance(value, int):
            if isinstance(value, float) and value.is_integer():
                value = int(value)
            else:
                raise CaseError(f"{name} = {value!r}: expected an integer {range_text(md)}")
    else:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise CaseError(f"{name} = {value!r}: expected a number {range_text(md)} (SI units)")
        value = float(value)
        if math.isnan(value) and isinstance(f.default, float) and math.isnan(f.default):
            return value  # NaN = absent (rotor.ktheta, d1, d2)
        if not math.isfinite(value):
            raise CaseError(f"{name} = {value!r}: expected a finite number {range_text(md)}")
    lo, hi = md["lo"], md["hi"]
    bad = (lo is not None and (value <= lo if md["lo_open"] else value < lo)) or \
          (hi is not None and (value >= hi if md["hi_open"] else value > hi))
    if bad:
        raise CaseError(f"{name} = {value!r}: expected {range_text(md)}")
    return value


def _build_section(section: str, cls, data: Mapping):
    if not isinstance(data, Mapping):
        raise CaseError(f"[{section}]: expected a table, got {data!r}")
    known = {f.name: f for f in fields(cls)}
    for key in data:
        if key not in known:
            raise CaseError(f"{section}.{key}: unknown field; allowed: {', '.join(known)}")
    missing = [f"{section}.{k}" for k, f in known.items() if k not in data and is_required(f)]
    if missing:
        raise CaseError(f"{', '.join(missing)}: required field{'s' if len(missing) > 1 else ''} missing "
                        f"({known[missing[0].split('.')[1]].metadata['doc']}{', ...' if len(missing) > 1 else ''})")
    kwargs = {k: check_value(section, f, data[k]) for k, f in known.items() if k in data}
    return cls(**kwargs)


def is_required(f: dataclasses.Field) -> bool:
    """Whether a case field has no default (a case file or its ``base`` must give it)."""
    return f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING


def _cross_checks(case: Case) -> None:
    d, r, p, j = case.disk, case.rotor, case.baseplate, case.joint
    if d.b <= d.a:
        raise CaseError(f"disk.a = {d.a!r}, disk.b = {d.b!r}: expected disk.a < disk.b (inner < outer radius)")
    if math.isnan(r.ktheta) and (math.isnan(r.d1) or math.isnan(r.d2)):
        raise CaseError("rotor.ktheta: required field missing (tilt bearing stiffness [N m/rad]); "
                        "or give rotor.d1 and rotor.d2 for eq. 1, k_theta = kr (d1^2 + d2^2)")
    if d.h >= d.b - d.a:
        raise CaseError(f"disk.h = {d.h!r}: expected < disk.b - disk.a = {d.b - d.a:g} (thin plate)")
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
    try:  # a radius of 1e135 m passes its own range (> 0) but b^4 overflows: refuse it here, by name
        derived = (d.mass, d.diametral_inertia, d.D)
    except OverflowError:
        derived = (math.inf,)
    if not all(math.isfinite(x) for x in derived):
        raise CaseError(f"disk.a = {d.a!r}, disk.b = {d.b!r}, disk.h = {d.h!r}, disk.rho = {d.rho!r}, disk.E = {d.E!r}: "
                        "the disk's mass, inertia or flexural rigidity is beyond floating-point range; expected "
                        "physical SI values (m, kg/m^3, Pa)")
    hub = r.hub(d)
    if r.includes_disk:
        for key, val in (("mass", hub["mass"]), ("It", hub["It"])):
            if val <= 0:
                raise CaseError(f"rotor.{key} = {getattr(r, key)!r}: expected > the disk's own "
                                f"{key} ({getattr(r, key) - val:g}) when rotor.includes_disk = true")
    if case.fem.mesh_size >= (d.b - d.a):
        raise CaseError(f"fem.mesh_size = {case.fem.mesh_size!r}: expected < disk.b - disk.a = {d.b - d.a:g}")
    parse_speed_range(case.speeds.campbell, field_name="speeds.campbell", max_rpm=case.speeds.max_rpm)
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
    kwargs = {sec: _build_section(sec, cls, data.get(sec, {})) for sec, cls in SECTIONS.items()}
    for key in ("name", "description"):
        if key in data and not isinstance(data[key], str):
            raise CaseError(f"{key} = {data[key]!r}: expected a string")
    if "name" in data and not re.fullmatch(r"[A-Za-z0-9_][A-Za-z0-9_.+-]{0,63}", data["name"]):
        # the name becomes a folder of the default output path reports/<name>/
        raise CaseError(f"name = {data['name']!r}: expected 1-64 letters, digits, _ . + - (not starting with '.')")
    checks = data.get("checks", {})
    if not isinstance(checks, Mapping):
        raise CaseError(f"[checks]: expected a table, got {checks!r}")
    kwargs.update({sec: _build_section(sec, cls, data.get(sec, {})) for sec, cls in OPTIONAL_SECTIONS.items()})
    case = Case(name=data.get("name", "custom"), description=data.get("description", ""),
                checks=dict(checks), reference=normalise_reference(data.get("reference", {})), **kwargs)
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
