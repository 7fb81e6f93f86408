"""A general baseplate's geometry in the case: outline, holes, thickness regions, supports (issue 23, part 1).

``[baseplate]`` with ``shape = "outline"`` describes the plate by its outline (a counter-clockwise polygon or a
circle), free-edged holes, regions of another thickness or material, and supports: whole curves clamped or
simply supported (the outline, one outline edge, a hole's edge) and points (rigid, or a screw on a spring).
The shapes here are frozen and hashable (a case is a cache key); each parser names the field, the value and
what was expected in one line (:class:`diskxval.errors.CaseError`).  With ``shape = "mesh"`` the plate is a
mesh file's triangles (:mod:`diskxval.plate_mesh_file`): supports and regions then name the file's groups
(``on = "group:NAME"``, ``at = "group:NAME"``, ``{ group = NAME, h = ... }``), and the functions below that
need the plate's extent (box, area, on the plate) read the file.

Example
-------
>>> outline = parse_curve("baseplate.outline", [[0, 0], [0.1, 0], [0.1, 0.05], [0, 0.05]])
>>> round(outline.area, 6), outline.contains((0.05, 0.02))
(0.005, True)
>>> hole = parse_curve("baseplate.holes[0]", {"circle": [0.03, 0.025, 0.01]})
>>> outline.contains_curve(hole), round(hole.area, 7)
(True, 0.0003142)
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

from .errors import CaseError

SUPPORT_KINDS = ("clamped", "simply", "point")
#: the modal baseplate file (written by diskxval.fem.modal_export, read by diskxval.reduced.modal_plate)
MODAL_FORMAT, MODAL_VERSION = "diskxval-baseplate-modal", 1


@dataclass(frozen=True)
class Polygon:
    """A simple polygon, counter-clockwise, vertices ``((x, y), ...)`` [m]; edge ``k`` runs from vertex ``k``
    to ``k + 1``."""
    points: tuple

    @property
    def area(self) -> float:
        """Signed area (shoelace) [m^2]; > 0 for counter-clockwise."""
        p = self.points
        return 0.5 * sum(p[i - 1][0] * p[i][1] - p[i][0] * p[i - 1][1] for i in range(len(p)))

    def contains(self, xy, tol: float = 0.0) -> bool:
        """Whether ``xy`` lies inside (ray casting), at least ``tol`` from the boundary."""
        x, y = xy
        inside = False
        p = self.points
        for i in range(len(p)):
            (x1, y1), (x2, y2) = p[i - 1], p[i]
            if (y1 > y) != (y2 > y) and x < x1 + (y - y1) * (x2 - x1) / (y2 - y1):
                inside = not inside
        return inside and (tol <= 0 or self.distance(xy) >= tol)

    def distance(self, xy) -> float:
        """Distance from ``xy`` to the boundary [m]."""
        return min(_segment_distance(xy, self.points[i - 1], self.points[i]) for i in range(len(self.points)))

    def contains_points(self, x, y, tol: float = 0.0):
        """:meth:`contains` of many points at once (arrays ``x``, ``y`` of one shape): ray casting an edge at a time."""
        import numpy as np
        x, y = np.asarray(x, float), np.asarray(y, float)
        inside = np.zeros(x.shape, bool)
        p = self.points
        for i in range(len(p)):
            (x1, y1), (x2, y2) = p[i - 1], p[i]
            if y1 != y2:   # a horizontal edge crosses no ray (and would divide by zero)
                inside ^= ((y1 > y) != (y2 > y)) & (x < x1 + (y - y1) * (x2 - x1) / (y2 - y1))
        return inside & (self.distance_points(x, y) >= tol) if tol > 0 else inside

    def distance_points(self, x, y):
        """:meth:`distance` of many points at once."""
        import numpy as np
        x, y = np.asarray(x, float), np.asarray(y, float)
        q = np.vstack([x.ravel(), y.ravel()])
        d = np.min([segment_distances(q, self.points[i - 1], self.points[i]) for i in range(len(self.points))], axis=0)
        return d.reshape(x.shape)

    def contains_curve(self, other) -> bool:
        """Whether ``other`` (a polygon or circle) lies strictly inside, not touching the boundary."""
        return all(self.contains(q) for q in other.samples()) and not self.crosses(other)

    def crosses(self, other) -> bool:
        """Whether the two boundaries intersect."""
        if isinstance(other, Circle):
            return any(_segment_distance((other.cx, other.cy), self.points[i - 1], self.points[i]) <= other.r
                       and max(math.dist((other.cx, other.cy), self.points[i]),
                               math.dist((other.cx, other.cy), self.points[i - 1])) >= other.r
                       for i in range(len(self.points)))
        return any(_segments_cross(self.points[i - 1], self.points[i], other.points[j - 1], other.points[j])
                   for i in range(len(self.points)) for j in range(len(other.points)))

    def samples(self) -> list:
        """Points on the boundary (the vertices and edge midpoints)."""
        p = self.points
        return list(p) + [((p[i - 1][0] + p[i][0]) / 2, (p[i - 1][1] + p[i][1]) / 2) for i in range(len(p))]

    def size(self) -> float:
        """The bounding box's larger side [m]."""
        xs, ys = [q[0] for q in self.points], [q[1] for q in self.points]
        return max(max(xs) - min(xs), max(ys) - min(ys))

    def to_toml(self):
        return [list(q) for q in self.points]


@dataclass(frozen=True)
class Circle:
    """A circle of centre ``(cx, cy)`` and radius ``r`` [m]."""
    cx: float
    cy: float
    r: float

    @property
    def area(self) -> float:
        return math.pi * self.r**2

    def contains(self, xy, tol: float = 0.0) -> bool:
        return math.dist(xy, (self.cx, self.cy)) < self.r - tol

    def distance(self, xy) -> float:
        return abs(math.dist(xy, (self.cx, self.cy)) - self.r)

    def contains_points(self, x, y, tol: float = 0.0):
        """:meth:`contains` of many points at once."""
        import numpy as np
        return np.hypot(np.asarray(x, float) - self.cx, np.asarray(y, float) - self.cy) < self.r - tol

    def distance_points(self, x, y):
        """:meth:`distance` of many points at once."""
        import numpy as np
        return np.abs(np.hypot(np.asarray(x, float) - self.cx, np.asarray(y, float) - self.cy) - self.r)

    def contains_curve(self, other) -> bool:
        if isinstance(other, Circle):
            return math.dist((self.cx, self.cy), (other.cx, other.cy)) + other.r < self.r
        return all(self.contains(q) for q in other.points)

    def crosses(self, other) -> bool:
        if isinstance(other, Circle):
            d = math.dist((self.cx, self.cy), (other.cx, other.cy))
            return abs(self.r - other.r) <= d <= self.r + other.r
        return other.crosses(self)

    def samples(self, n: int = 32) -> list:
        return [(self.cx + self.r * math.cos(2 * math.pi * k / n), self.cy + self.r * math.sin(2 * math.pi * k / n))
                for k in range(n)]

    def size(self) -> float:
        return 2 * self.r

    def to_toml(self):
        return {"circle": [self.cx, self.cy, self.r]}


@dataclass(frozen=True)
class Region:
    """Part of the plate with its own thickness or material (unset: the plate's own)."""
    shape: object
    h: float = float("nan")
    E: float = float("nan")
    rho: float = float("nan")
    nu: float = float("nan")

    def to_toml(self):
        if isinstance(self.shape, str):   # shape = "mesh": a group of the mesh file
            return {"group": self.shape, **{k: getattr(self, k) for k in ("h", "E", "rho", "nu")
                                            if not math.isnan(getattr(self, k))}}
        key = "circle" if isinstance(self.shape, Circle) else "polygon"
        out = {key: self.shape.to_toml()["circle"] if key == "circle" else self.shape.to_toml()}
        out.update({k: getattr(self, k) for k in ("h", "E", "rho", "nu") if not math.isnan(getattr(self, k))})
        return out


@dataclass(frozen=True)
class Support:
    """A support: ``clamped`` / ``simply`` on a curve (``on``: ``outline``, ``edge:K``, ``hole:K``; a mesh file's
    ``group:NAME``) or a ``point`` at ``at`` (``[x, y]``, or a mesh file's ``"group:NAME"``: each of its nodes),
    rigid when ``kz`` is NaN, else a spring [N/m], with an optional tilt spring ``ktheta`` [N m/rad]."""
    kind: str
    on: str = ""
    at: tuple = ()
    kz: float = float("nan")
    ktheta: float = float("nan")

    def to_toml(self):
        out = {"kind": self.kind}
        if self.kind == "point":
            out["at"] = self.at if isinstance(self.at, str) else list(self.at)
            out.update({k: getattr(self, k) for k in ("kz", "ktheta") if not math.isnan(getattr(self, k))})
        else:
            out["on"] = self.on
        return out


def segment_distances(q, a, b):
    """Distances of the points ``q`` (2, n) to the segment ab (the mesh's curve classification uses it too)."""
    import numpy as np
    q = np.asarray(q, float)
    a, b = np.asarray(a, float), np.asarray(b, float)
    d = b - a
    s = np.clip(((q[0] - a[0]) * d[0] + (q[1] - a[1]) * d[1]) / max(d @ d, 1e-300), 0.0, 1.0)
    return np.hypot(q[0] - (a[0] + s * d[0]), q[1] - (a[1] + s * d[1]))


def _segment_distance(q, a, b) -> float:
    """:func:`segment_distances` of one point."""
    return float(segment_distances([[q[0]], [q[1]]], a, b)[0])


def _orient(a, b, c) -> float:
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])


def _segments_cross(a, b, c, d) -> bool:
    """Whether segments ab and cd share a point (touching counts)."""
    o1, o2, o3, o4 = _orient(a, b, c), _orient(a, b, d), _orient(c, d, a), _orient(c, d, b)
    if o1 * o2 < 0 and o3 * o4 < 0:
        return True
    on = lambda p, q, r: min(p[0], r[0]) <= q[0] <= max(p[0], r[0]) and min(p[1], r[1]) <= q[1] <= max(p[1], r[1])
    return any(abs(o) == 0 and on(*seg) for o, seg in ((o1, (a, c, b)), (o2, (a, d, b)), (o3, (c, a, d)),
                                                           (o4, (c, b, d))))


def _number(name: str, v) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise CaseError(f"{name} = {v!r}: expected a finite number (SI units)")
    return float(v)


def _point(name: str, v) -> tuple:
    if not isinstance(v, (list, tuple)) or len(v) != 2:
        raise CaseError(f"{name} = {v!r}: expected a point [x, y] in m")
    return (_number(f"{name}[0]", v[0]), _number(f"{name}[1]", v[1]))


def parse_polygon(name: str, v) -> Polygon:
    """A counter-clockwise simple polygon of at least 3 vertices."""
    if not isinstance(v, (list, tuple)) or len(v) < 3:
        raise CaseError(f"{name} = {v!r}: expected a polygon [[x, y], ...] of at least 3 vertices in m")
    pts = tuple(_point(f"{name}[{i}]", q) for i, q in enumerate(v))
    if len(set(pts)) != len(pts):
        raise CaseError(f"{name}: a repeated vertex; expected distinct vertices (the polygon closes itself)")
    poly = Polygon(pts)
    n = len(pts)
    for i in range(n):
        for j in range(i + 1, n):
            if abs(i - j) in (1, n - 1):
                continue  # neighbouring edges share a vertex
            if _segments_cross(pts[i - 1], pts[i], pts[j - 1], pts[j]):
                raise CaseError(f"{name}: edges {(i - 1) % n} and {(j - 1) % n} cross; expected a simple polygon "
                                "(no self-intersection)")
    if poly.area <= 0:
        raise CaseError(f"{name}: vertices are clockwise (area {poly.area:.4g} m^2); expected counter-clockwise")
    return poly


def parse_curve(name: str, v):
    """A polygon ``[[x, y], ...]``, or ``{circle = [cx, cy, r]}``, or ``{polygon = [[x, y], ...]}``."""
    if isinstance(v, Mapping):
        keys = set(v) - {"h", "E", "rho", "nu"}
        if keys == {"circle"}:
            c = v["circle"]
            if not isinstance(c, (list, tuple)) or len(c) != 3:
                raise CaseError(f"{name}.circle = {c!r}: expected [cx, cy, r] in m")
            cx, cy, r = (_number(f"{name}.circle[{i}]", x) for i, x in enumerate(c))
            if r <= 0:
                raise CaseError(f"{name}.circle = {list(c)!r}: expected a radius r > 0")
            return Circle(cx, cy, r)
        if keys == {"polygon"}:
            return parse_polygon(f"{name}.polygon", v["polygon"])
        raise CaseError(f"{name} = {dict(v)!r}: expected {{ circle = [cx, cy, r] }} or {{ polygon = [[x, y], ...] }}")
    return parse_polygon(name, v)


def parse_region(name: str, v) -> Region:
    """A thickness/material region: a curve and at least one of ``h, E, rho, nu`` (each in its range)."""
    if not isinstance(v, Mapping):
        raise CaseError(f"{name} = {v!r}: expected {{ circle = [...] | polygon = [...], h = ..., E = ..., rho = ... }}"
                        " (with shape = \"mesh\": {{ group = NAME, ... }})")
    if "group" in v:   # shape = "mesh": a named group of triangles of the file (checked with the file)
        if set(v) - {"group", "h", "E", "rho", "nu"}:
            raise CaseError(f"{name}: a group region takes group and h, E, rho, nu only; got "
                            f"{', '.join(sorted(set(v) - {'h', 'E', 'rho', 'nu'}))}")
        if not isinstance(v["group"], str) or not v["group"]:
            raise CaseError(f"{name}.group = {v['group']!r}: expected the name of a group of baseplate.mesh")
        shape = v["group"]
    else:
        shape = parse_curve(name, v)
    vals = {}
    for k in ("h", "E", "rho", "nu"):
        if k in v:
            x = _number(f"{name}.{k}", v[k])
            if (k == "nu" and not 0 <= x < 0.5) or (k != "nu" and x <= 0):
                raise CaseError(f"{name}.{k} = {v[k]!r}: expected {'0 <= nu < 0.5' if k == 'nu' else '> 0'}")
            vals[k] = x
    if not vals:
        raise CaseError(f"{name}: sets none of h, E, rho, nu; expected at least one (the plate's own elsewhere)")
    return Region(shape, **vals)


def parse_support(name: str, v) -> Support:
    """``{kind = "clamped" | "simply", on = "outline" | "edge:K" | "hole:K"}`` or ``{kind = "point", at = [x, y],
    kz = ..., ktheta = ...}`` (whether edge K and hole K exist is checked with the whole plate:
    :func:`check_plate`)."""
    if not isinstance(v, Mapping) or v.get("kind") not in SUPPORT_KINDS:
        raise CaseError(f"{name} = {v!r}: expected {{ kind = \"clamped\" | \"simply\" | \"point\", ... }}")
    kind = v["kind"]
    allowed = {"kind", "at", "kz", "ktheta"} if kind == "point" else {"kind", "on"}
    extra = set(v) - allowed
    if extra:
        raise CaseError(f"{name}.{sorted(extra)[0]}: not a field of a {kind} support; allowed: {', '.join(sorted(allowed))}")
    if kind == "point":
        if "at" not in v:
            raise CaseError(f"{name}.at: required for a point support ([x, y] in m)")
        at = v["at"]
        if isinstance(at, str):   # shape = "mesh": every node of a group (checked with the file)
            if not (at.startswith("group:") and len(at) > 6):
                raise CaseError(f"{name}.at = {at!r}: expected [x, y] in m, or \"group:NAME\" (a vertex group of "
                                "baseplate.mesh)")
        springs = {}
        for k in ("kz", "ktheta"):
            if k in v:
                x = _number(f"{name}.{k}", v[k])
                if x <= 0:
                    raise CaseError(f"{name}.{k} = {v[k]!r}: expected > 0 (leave it out for a rigid support)")
                springs[k] = x
        return Support("point", at=at if isinstance(at, str) else _point(f"{name}.at", at), **springs)
    on = v.get("on", "")
    what, _, k = on.partition(":") if isinstance(on, str) else ("", "", "")
    if not (on == "outline" or (what in ("edge", "hole") and k.isdigit()) or (what == "group" and k)):
        raise CaseError(f"{name}.on = {on!r}: expected \"outline\", \"edge:K\" or \"hole:K\" (K from 0), or "
                        "\"group:NAME\" (a group of baseplate.mesh)")
    return Support(kind, on=on)


def parse_list(name: str, v, item) -> tuple:
    """A TOML array of tables parsed item by item (``item(name[i], value)``)."""
    if not isinstance(v, (list, tuple)):
        raise CaseError(f"{name} = {v!r}: expected an array of tables")
    return tuple(item(f"{name}[{i}]", x) for i, x in enumerate(v))


def check_plate(plate, joint) -> None:
    """Cross-checks of a general baseplate: holes and regions inside the outline, holes apart, supports that
    exist and lie on the plate, the foot patch on the plate and off every hole."""
    out = plate.outline
    if out is None:
        raise CaseError('baseplate.outline: required with shape = "outline" ([[x, y], ...] or { circle = [cx, cy, r] })')
    for i, hole in enumerate(plate.holes):
        if not out.contains_curve(hole):
            raise CaseError(f"baseplate.holes[{i}]: not inside baseplate.outline (a hole must lie within the plate, "
                            "clear of its boundary)")
        for j in range(i):
            other = plate.holes[j]
            if hole.crosses(other) or hole.contains_curve(other) or other.contains_curve(hole):
                raise CaseError(f"baseplate.holes[{i}]: overlaps baseplate.holes[{j}]; expected separate holes")
    for i, reg in enumerate(plate.regions):
        if not isinstance(reg.shape, str) and not (out.contains_curve(reg.shape) or _within(out, reg.shape)):
            raise CaseError(f"baseplate.regions[{i}]: not inside baseplate.outline")
    n_edges = len(out.points) if isinstance(out, Polygon) else 0
    for i, reg in enumerate(plate.regions):
        if isinstance(reg.shape, str):
            raise CaseError(f"baseplate.regions[{i}].group = {reg.shape!r}: a group of a mesh file; with shape = "
                            "\"outline\" give { circle = [...] } or { polygon = [...] }")
    for i, sup in enumerate(plate.supports):
        name = f"baseplate.supports[{i}]"
        ref = sup.at if sup.kind == "point" else sup.on
        if isinstance(ref, str) and ref.startswith("group:"):
            raise CaseError(f"{name}.{'at' if sup.kind == 'point' else 'on'} = {ref!r}: a group of a mesh file "
                            "(shape = \"mesh\"); with shape = \"outline\" use the outline, edge:K, hole:K or [x, y]")
        if sup.kind == "point":
            if not point_on_plate(plate, sup.at):
                raise CaseError(f"{name}.at = {list(sup.at)!r}: not on the plate (outside the outline or in a hole)")
            continue
        what, _, k = sup.on.partition(":")
        if what == "edge" and int(k) >= n_edges:
            hint = "; a circle has none: use on = 'outline'" if not n_edges else ""
            raise CaseError(f"{name}.on = {sup.on!r}: expected edge:K with 0 <= K < {n_edges} (the outline's "
                            f"edges{hint})")
        if what == "hole" and int(k) >= len(plate.holes):
            raise CaseError(f"{name}.on = {sup.on!r}: expected hole:K with 0 <= K < {len(plate.holes)} (baseplate.holes)")
    half = joint.foot / 2
    corners = [(joint.xi + sx * half, joint.zeta + sy * half) for sx in (-1, 1) for sy in (-1, 1)]
    for q in corners + [(joint.xi, joint.zeta)]:
        if not point_on_plate(plate, q):
            raise CaseError(f"joint.xi, joint.zeta = {joint.xi:g}, {joint.zeta:g} (foot {joint.foot:g} m): the foot "
                            "patch is not on the plate (outside the outline or over a hole)")
    foot = Polygon(tuple(corners[k] for k in (0, 2, 3, 1))) if joint.foot > 0 else None
    for i, hole in enumerate(plate.holes):
        if foot is not None and (foot.crosses(hole) or foot.contains_curve(hole)):
            raise CaseError(f"joint.foot = {joint.foot:g}: the foot patch at ({joint.xi:g}, {joint.zeta:g}) overlaps "
                            f"baseplate.holes[{i}]")


def check_mesh_plate(plate, joint) -> None:
    """Cross-checks of a ``shape = "mesh"`` baseplate: the file reads as a flat triangle mesh, every group the
    supports and regions name is in it (of the right kind), the plate is thin, the foot patch lies on the mesh
    (:func:`diskxval.plate_mesh_file.check_plate_mesh`)."""
    if not plate.mesh:
        raise CaseError('baseplate.mesh: required with shape = "mesh" (the path of a triangle mesh file)')
    from diskxval.plate_mesh_file import check_plate_mesh
    check_plate_mesh(plate, joint)


def _mesh_file(plate):
    from diskxval.plate_mesh_file import read_mesh_file
    return read_mesh_file(plate.mesh)


def plate_box(plate) -> tuple:
    """``(x0, y0, x1, y1)``: the plate's bounding box [m] (``0, 0, La, Lb`` for a rectangle)."""
    if plate.shape == "rectangle":
        return 0.0, 0.0, plate.La, plate.Lb
    if plate.shape == "mesh":
        return _mesh_file(plate).box()
    out = plate.outline
    if isinstance(out, Circle):
        return out.cx - out.r, out.cy - out.r, out.cx + out.r, out.cy + out.r
    xs, ys = [q[0] for q in out.points], [q[1] for q in out.points]
    return min(xs), min(ys), max(xs), max(ys)


def on_plate(plate, x, y, tol: float = 0.0):
    """Boolean array: the points ``(x, y)`` lie on the plate (within ``tol`` of it; a rectangle: its box)."""
    import numpy as np
    x, y = np.asarray(x, float), np.asarray(y, float)
    if plate.shape == "rectangle":
        return (x >= -tol) & (x <= plate.La + tol) & (y >= -tol) & (y <= plate.Lb + tol) & np.isfinite(x + y)
    if plate.shape == "mesh":   # in a triangle of the file (within tol of its boundary)
        return _mesh_file(plate).contains(x, y, tol)
    out = plate.outline   # point_on_plate, vectorised
    ok = np.isfinite(x + y) & (out.contains_points(x, y) | (out.distance_points(x, y) <= tol))
    for hole in plate.holes:
        ok &= ~hole.contains_points(x, y, tol)
    return ok


def point_on_plate(plate, xy, tol: float = 0.0) -> bool:
    """Whether one point lies on a general plate: inside the outline (or within ``tol`` of it) and in no hole."""
    a, b = xy
    if plate.shape == "mesh":
        return bool(_mesh_file(plate).contains([a], [b], tol)[0])
    return (math.isfinite(a + b) and (plate.outline.contains(xy) or plate.outline.distance(xy) <= tol)
            and not any(h.contains(xy, tol) for h in plate.holes))


def plate_fingerprint(plate) -> str:
    """A short hash of every field of a baseplate: a modal file written for one plate is refused for another."""
    import hashlib
    text = repr(plate)
    if plate.shape == "mesh":   # the file's content, not only its path
        from diskxval.plate_mesh_file import mesh_digest
        text += mesh_digest(plate)
    elif text.endswith(", mesh='')"):   # the field came with shape = "mesh": files written before keep their hash
        text = text[:-len(", mesh='')")] + ")"
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def plate_area(plate) -> float:
    """The plate's area [m^2]: ``La Lb`` for a rectangle, else the outline's less its holes'."""
    if plate.shape == "rectangle":
        return plate.La * plate.Lb
    if plate.shape == "mesh":
        return _mesh_file(plate).area()
    return plate.outline.area - sum(h.area for h in plate.holes)


def require_rectangle(plate, model: str, what: str) -> None:
    """Refuse (``CaseError``, exit 2) a general baseplate in a model that ``what`` does not yet cover."""
    if plate.shape != "rectangle":
        raise CaseError(f"baseplate.shape = {plate.shape!r}: {model} {what}; systems disk and rotor do not use the "
                        "baseplate (issue 23: general baseplates in progress, docs/baseplates.md)")


def _within(outer, inner) -> bool:
    """``inner`` inside ``outer`` allowing a shared boundary (a region may reach the plate's edge)."""
    return all(outer.contains(q) or outer.distance(q) <= 1e-9 * outer.size() for q in inner.samples())

