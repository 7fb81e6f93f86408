"""The case's schema: its sections as frozen dataclasses, each field with its range, and the field checks.

:mod:`diskxval.case` builds and cross-checks a :class:`~diskxval.case.Case` from these; the case-file reader
(:mod:`diskxval.casefile`) and the reference tables (:mod:`diskxval.case_reference`) read the same schema, so it
sits below all three (no import circle).
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field, fields
from typing import Mapping

from .errors import CaseError

SYSTEMS = ("disk", "base", "rotor", "full")

#: a field without a default: a case file (or its ``base``) must give it
REQUIRED = dataclasses.MISSING


#: the value of a size field chosen by the model itself from the band (``reduced.*``, ``fem.n_modes``)
AUTO = "auto"


def case_field(default, lo=None, hi=None, *, lo_open=False, hi_open=False, kind=float, choices=None, doc="",
               auto=False):
    """A field with a range; the range is checked by :func:`check_value`; ``default=REQUIRED``: no default.

    ``auto=True``: the string ``"auto"`` is accepted too (a size the model chooses from the band).
    """
    md = dict(lo=lo, hi=hi, lo_open=lo_open, hi_open=hi_open, kind=kind, choices=choices, doc=doc, auto=auto)
    return field(metadata=md) if default is REQUIRED else field(default=default, metadata=md)


@dataclass(frozen=True)
class Disk:
    a: float = case_field(REQUIRED, 0, None, lo_open=True, doc="inner (clamped) radius [m]")
    b: float = case_field(REQUIRED, 0, None, lo_open=True, doc="outer (free) radius [m]")
    h: float = case_field(REQUIRED, 0, None, lo_open=True, doc="thickness [m]")
    rho: float = case_field(REQUIRED, 0, None, lo_open=True, doc="density [kg/m^3]")
    E: float = case_field(REQUIRED, 0, None, lo_open=True, doc="Young's modulus [Pa]")
    nu: float = case_field(REQUIRED, 0, 0.5, hi_open=True, doc="Poisson's ratio [-]")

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
    mass: float = case_field(REQUIRED, 0, None, lo_open=True, doc="rotor mass [kg]")
    It: float = case_field(REQUIRED, 0, None, lo_open=True, doc="transverse inertia about the centre of mass [kg m^2]")
    Ip: float = case_field(REQUIRED, 0, None, doc="polar inertia [kg m^2]")
    includes_disk: bool = case_field(REQUIRED, kind=bool, doc="mass, It, Ip are totals that include the disk")
    kz: float = case_field(REQUIRED, 0, None, lo_open=True, doc="axial bearing stiffness [N/m]")
    kr: float = case_field(REQUIRED, 0, None, lo_open=True, doc="radial bearing stiffness [N/m]")
    ktheta: float = case_field(float("nan"), 0, None, lo_open=True,
                               doc="tilt bearing stiffness [N m/rad]; if absent, kr (d1^2 + d2^2) by eq. 1")
    d1: float = case_field(float("nan"), 0, None, doc="centre of mass to bearing 1 [m] (eq. 1)")
    d2: float = case_field(float("nan"), 0, None, doc="centre of mass to bearing 2 [m] (eq. 1)")
    cz: float = case_field(0.0, 0, None, doc="axial damper [N s/m]")
    cr: float = case_field(0.0, 0, None, doc="radial damper [N s/m]")
    ctheta: float = case_field(0.0, 0, None, doc="tilt damper [N m s/rad]")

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


#: baseplate shapes: the rectangle of La x Lb with per-edge supports, a general plate (diskxval.plate_geometry), or
#: a user's mesh file with named groups (diskxval.meshes.mesh_file)
SHAPES = ("rectangle", "outline", "mesh")


@dataclass(frozen=True, kw_only=True)
class Baseplate:
    # La, Lb, edges: required for shape = "rectangle" (checked in diskxval.case); an outline does not use them
    La: float = case_field(float("nan"), 0, None, lo_open=True, doc="length along x [m] (rectangle)")
    Lb: float = case_field(float("nan"), 0, None, lo_open=True, doc="length along y [m] (rectangle)")
    h: float = case_field(REQUIRED, 0, None, lo_open=True, doc="thickness [m]")
    rho: float = case_field(REQUIRED, 0, None, lo_open=True, doc="density [kg/m^3]")
    E: float = case_field(REQUIRED, 0, None, lo_open=True, doc="Young's modulus [Pa]")
    nu: float = case_field(REQUIRED, 0, 0.5, hi_open=True, doc="Poisson's ratio [-]")
    edges: str = case_field("", kind=str, doc="supports S/C/F at x=0, y=0, x=La, y=Lb (rectangle)")
    shape: str = case_field("rectangle", kind=str, choices=SHAPES,
                            doc="rectangle (La, Lb, edges), outline (outline, holes, regions, supports) or mesh "
                                "(mesh, regions, supports)")
    outline: object = case_field(None, kind="geometry", doc="counter-clockwise polygon [[x, y], ...] [m] or "
                                 "{ circle = [cx, cy, r] } (outline)")
    holes: tuple = case_field((), kind="geometry", doc="free-edged cut-outs: [{ circle = [...] }, "
                              "{ polygon = [[x, y], ...] }] (outline)")
    regions: tuple = case_field((), kind="geometry", doc="parts of another h, E, rho or nu: [{ circle = [...], "
                                "h = ... }] (outline)")
    supports: tuple = case_field((), kind="geometry", doc="[{ kind = clamped | simply, on = outline | edge:K | "
                                 "hole:K }, { kind = point, at = [x, y], kz = ..., ktheta = ... }] (outline); "
                                 "on/at = group:NAME (mesh)")
    # kind "path": a string, left out of the TOML while empty (a case without a mesh file reads as before)
    mesh: str = case_field("", kind="path", doc="triangle mesh file of the plate, any format meshio reads, with named "
                           "groups (mesh; relative paths: from the case file's folder)")

    @property
    def D(self) -> float:
        """Flexural rigidity [N m]."""
        return self.E * self.h**3 / (12 * (1 - self.nu**2))


@dataclass(frozen=True)
class Joint:
    xi: float = case_field(REQUIRED, 0, None, lo_open=True, doc="foot x position [m]")
    zeta: float = case_field(REQUIRED, 0, None, lo_open=True, doc="foot y position [m]")
    l: float = case_field(REQUIRED, 0, None, doc="lever arm, plate to rotor centre of mass [m]")
    foot: float = case_field(REQUIRED, 0, None, doc="side of the square foot patch [m]; 0 = point")


@dataclass(frozen=True)
class ReducedSettings:
    # "auto": sized from compare.band_hz to reduced.accuracy by the model's own convergence estimate
    # (diskxval.reduced.sizing, docs/reduced.md "Automatic sizes"); a number wins
    diameters: int = case_field(AUTO, 0, 30, kind=int, auto=True, doc="nodal diameters n = 0..N")
    radial: int = case_field(AUTO, 1, 40, kind=int, auto=True, doc="radial functions per n (1 = paper's R_n)")
    plate_modes: int = case_field(AUTO, 1, 900, kind=int, auto=True, doc="baseplate assumed modes (plate DOFs)")
    accuracy: float = case_field(1e-4, 0, 0.1, lo_open=True,
                                 doc="largest relative change of a mode in the band from the next-richer basis, "
                                     "for the \"auto\" sizes")
    plate_basis: str = case_field("legendre", kind=str, choices=("legendre", "beam"),
                                  doc="baseplate basis: Legendre products + static foot shapes, or beam-function products")
    plate: str = case_field("ritz", kind=str, choices=("ritz", "modal"),
                            doc="baseplate model: ritz (plate_basis on the rectangle) or modal (modes from plate_file, "
                                "component mode synthesis; docs/baseplates.md)")
    plate_file: str = case_field("", kind=str, doc="modal baseplate file (NetCDF, diskxval.fem.modal_export) for "
                                 "plate = modal (relative paths: from the case file's folder)")
    residual: bool = case_field(True, kind=bool, doc="plate = modal: add the left-out modes' residual flexibility "
                                "at the foot")
    max_dofs: int = case_field(0, 0, None, kind=int, doc="refuse a model above this many DOFs; 0 = from this machine's memory")


@dataclass(frozen=True)
class FemSettings:
    # defaults = the converged settings of the embedded paper case (Argyris 2 mm, docs/fem.md)
    element: str = case_field("argyris", kind=str, choices=("morley", "argyris"), doc="Kirchhoff element")
    mesh_size: float = case_field(2e-3, 0, None, lo_open=True, doc="target element size [m]")
    mesh: str = case_field("", kind=str, doc="path of a triangle mesh to use instead of generating one "
                           "(relative paths: from the case file's folder)")
    n_modes: int = case_field(AUTO, 1, 500, kind=int, auto=True,
                              doc="modes to compute; \"auto\": every mode to the band edge plus a margin (Sturm count)")
    max_dofs: int = case_field(0, 0, None, kind=int, doc="refuse a model above this many DOFs; 0 = from this machine's memory")


@dataclass(frozen=True)
class CompareSettings:
    mac_floor: float = case_field(0.6, 0, 1, doc="lowest MAC accepted for a pair")
    freq_tol: float = case_field(0.25, 0, None, lo_open=True, doc="largest relative frequency difference for a pair")
    cluster_tol: float = case_field(0.02, 0, None, doc="relative gap below which modes form a repeated cluster")
    band_hz: float = case_field(5000.0, 0, None, doc="the drive's band of interest [Hz]: the \"auto\" sizes of both "
                                "models cover it and the checks stop at it; 0 = everything both models compute "
                                "(explicit sizes only)")


@dataclass(frozen=True)
class Speeds:
    campbell: str = case_field("0:10000:201", kind=str, doc="Campbell sweep start:stop:count [rpm]")
    max_rpm: float = case_field(40000.0, 0, None, lo_open=True,
                                doc="largest speed accepted [rpm]; 40000 covers the paper disk's critical speeds (25200, 26500)")
    operating: float = case_field(5400.0, 0, None, doc="the drive's operating speed [rpm]: validate's forced response "
                                  "at speed (its frf step); <= max_rpm")


@dataclass(frozen=True)
class MeasuredSettings:
    # optional section: written by to_dict only when a test is given (a case without one is unchanged)
    test: str = case_field("", kind=str, doc="modal test (UFF or CSV) that validate correlates with both models; "
                           "\"\" = none (relative paths: from the case file's folder)")
    system: str = case_field("full", kind=str, choices=SYSTEMS, doc="system the test measured")
    geometry: str = case_field("", kind=str, doc="geometry TOML of the test; \"\" = <test stem>.toml beside it, if any "
                               "(relative paths: from the case file's folder)")
    weighting: str = case_field("unit", kind=str, choices=("unit", "mass"), doc="sensor weights in the test MAC")


@dataclass(frozen=True)
class DampingSettings:
    # optional section: written by to_dict only when it differs from the defaults (a case without one is unchanged)
    zeta: float = case_field(0.01, 0, 1, hi_open=True, doc="modal damping ratio of every mode in a forced response "
                             "(frf, validate's frf step): 1 %, typical of a drive's structure; 0 = none")
    disk: float = case_field(math.nan, 0, 1, hi_open=True, doc="modal damping ratio of the disk's modes; "
                             "nan = zeta")
    base: float = case_field(math.nan, 0, 1, hi_open=True, doc="of the baseplate's modes; nan = zeta")
    spindle: float = case_field(math.nan, 0, 1, hi_open=True, doc="of the spindle's (rocking, axial) modes; "
                                "nan = zeta")
    disk_modes: str = case_field("", kind=str, doc="per disk mode, \"S/N=ZETA ...\" (S nodal circles, N nodal "
                                 "diameters), e.g. \"0/0=0.02 0/1=0.015\"; \"\" = none")
    alpha: float = case_field(0.0, 0, None, doc="Rayleigh mass-proportional damping alpha [1/s]")
    beta: float = case_field(0.0, 0, None, doc="Rayleigh stiffness-proportional damping beta [s]")


SECTIONS = {"disk": Disk, "rotor": Rotor, "baseplate": Baseplate, "joint": Joint,
            "reduced": ReducedSettings, "fem": FemSettings, "compare": CompareSettings, "speeds": Speeds}
#: sections a case may leave out entirely (absent from ``to_dict`` while at their defaults)
OPTIONAL_SECTIONS = {"measured": MeasuredSettings, "damping": DampingSettings}


def absent_field(f, value) -> bool:
    """A field left out of ``to_dict``: NaN (absent), and a general baseplate's fields while unused (a rectangle
    case reads as before)."""
    if isinstance(value, float) and math.isnan(value):
        return True
    if f.metadata.get("kind") == "geometry" and not value:
        return True
    return (f.name == "shape" and value == "rectangle") or (f.name == "edges" and value == "") or \
        (f.metadata.get("kind") == "path" and value == "")


def toml_value(value):
    """Plain TOML value of a field (a baseplate shape's ``to_toml``)."""
    if isinstance(value, tuple) and value and hasattr(value[0], "to_toml"):
        return [v.to_toml() for v in value]
    return value.to_toml() if hasattr(value, "to_toml") else value


def plain(obj):
    if hasattr(obj, "to_toml"):   # a general baseplate's shape (diskxval.plate_geometry)
        return obj.to_toml()
    if isinstance(obj, dict) or isinstance(obj, Mapping):  # dict first: typing.Mapping's check is slow
        return {k: plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [plain(v) for v in obj]
    return obj


def range_text(md) -> str:
    """A field's allowed values in words (``"> 0"``, ``"one of morley, argyris"``) from its metadata."""
    if md["choices"]:
        return "one of " + ", ".join(md["choices"])
    if md.get("auto"):
        return range_text({**md, "auto": False}) + ' or "auto"'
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
    if md.get("auto") and value == AUTO:
        return value
    if kind == "geometry":
        return parse_geometry(name, f.name, value)
    if kind is bool:
        if not isinstance(value, bool):
            raise CaseError(f"{name} = {value!r}: expected true or false")
        return value
    if kind is str or kind == "path":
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


def parse_geometry(name: str, key: str, value):
    """A general baseplate's ``outline``, ``holes``, ``regions`` or ``supports`` (:mod:`diskxval.plate_geometry`)."""
    from . import plate_geometry as pg
    if key == "outline":
        return None if value is None else pg.parse_curve(name, value)
    item = {"holes": pg.parse_curve, "regions": pg.parse_region, "supports": pg.parse_support}[key]
    return pg.parse_list(name, value, item)


def build_section(section: str, cls, data: Mapping):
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
