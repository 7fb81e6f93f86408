"""What a sweep is: parameters, their values, the points and which of them get the FE model.

A parameter is any numeric case field ``section.key`` (``baseplate.h``, ``rotor.kr``, ``fem.n_modes``),
``speed`` (rpm, one more dimension), or a derived key (``joint.diagonal``: the foot moved from the plate
centre, 0, toward the corner, 1, along the diagonal).  Its SPEC is one of

* ``start:stop:count`` -- a linear grid; ``log:start:stop:count`` -- a geometric grid;
* ``v1,v2,...`` -- a list (one value is a list of one);
* ``lhs:lo:hi`` or ``sobol:lo:hi`` -- a range sampled by a Latin hypercube or a scrambled Sobol
  design (``scipy.stats.qmc``) shared by every sampled parameter (``samples`` points, fixed ``seed``).

Grid parameters are crossed with each other and with the sampled design.  The FE runs at every point
(``fe="all"``), none (``"none"``) or every k-th value along each dimension (``"every:K"``: a coarser grid,
20 x 20 with ``every:4`` gives FE on 5 x 5), or adaptively (``"adaptive:K:N"``: ``every:K`` first, then ``N``
more points where the reduced-FE error changes fastest or crosses the tolerance, see
:mod:`workflows.sweep.adaptive`).

From Python, :meth:`SweepDefinition.from_values` takes numbers used exactly (a study's computed points)
and *listed* parameters that move together, one point per position (the foot's ``joint.xi`` and
``joint.zeta``), on the ``sample`` dimension like a sampled design.

Example
-------
>>> d = SweepDefinition.from_specs(["baseplate.h=0.4e-3:2e-3:5", "speed=0,3000"], fe="every:2")
>>> d.shape, d.dims
((5, 2), ('baseplate.h', 'speed_rpm'))
>>> [p.fe for p in d.points()][:4]
[True, False, False, False]
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from itertools import product

import numpy as np

from diskxval.case import SECTIONS, CaseError

SPEED = "speed"  #: the CLI key of the speed dimension
SPEED_DIM = "speed_rpm"  #: its dimension name in the results
DESIGNS = ("lhs", "sobol")
LISTED = "list"  #: parameters given point by point (:meth:`SweepDefinition.from_values`), not sampled
DERIVED = {"joint.diagonal": "foot from the plate centre (0) toward the corner (1) along the diagonal"}


def _numeric_fields() -> dict:
    """``{"section.key": kind}`` of every int or float case field (the keys a sweep may vary)."""
    out = {}
    for sec, cls in SECTIONS.items():
        for f in cls.__dataclass_fields__.values():
            kind = f.metadata.get("kind", float)
            if kind in (int, float):
                out[f"{sec}.{f.name}"] = kind
    return out


def _num(text: str, what: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise CaseError(f"--param {what}: {text!r} is not a number") from None
    if not math.isfinite(v):
        raise CaseError(f"--param {what}: {text!r} is not a finite number")
    return v


@dataclass(frozen=True)
class Param:
    """One swept key: grid ``values`` or a sampled range ``(lo, hi)`` with ``design`` lhs/sobol."""
    key: str
    spec: str
    values: tuple = ()
    design: str = "grid"
    lo: float = float("nan")
    hi: float = float("nan")

    @property
    def dim(self) -> str:
        return SPEED_DIM if self.key == SPEED else self.key


def _check_key(key: str) -> None:
    """Refuse a key that is neither a numeric case field, ``speed`` nor a derived key."""
    if key != SPEED and key not in _numeric_fields() and key not in DERIVED:
        raise CaseError(f"--param {key}: not a numeric case field; use section.key (e.g. baseplate.h, rotor.kr), "
                        f"speed, or one of {', '.join(DERIVED)}")


def _exact_values(key: str, values) -> tuple:
    """Finite numbers as given (no rounding: a study's computed values are its points), none repeated."""
    vals = tuple(float(v) for v in np.atleast_1d(np.asarray(values, dtype=float)))
    if not vals or not all(math.isfinite(v) for v in vals):
        raise CaseError(f"--param {key}: expected finite numbers, got {list(vals)}")
    return vals


def parse_param(text: str) -> Param:
    """``KEY=SPEC`` -> :class:`Param` (see the module docstring for SPEC).

    Raises
    ------
    CaseError
        Unknown key, malformed SPEC, a count below 1 or above 10000, a log grid through 0.

    Example
    -------
    >>> parse_param("rotor.kr=log:1e6:1e8:3").values
    (1000000.0, 10000000.0, 100000000.0)
    """
    if "=" not in text:
        raise CaseError(f"--param {text!r}: expected KEY=SPEC, e.g. baseplate.h=0.4e-3:2e-3:9")
    key, spec = (s.strip() for s in text.split("=", 1))
    _check_key(key)
    parts = spec.split(":")
    if parts[0] in DESIGNS:
        if len(parts) != 3:
            raise CaseError(f"--param {key}={spec}: expected {parts[0]}:lo:hi")
        lo, hi = _num(parts[1], key), _num(parts[2], key)
        if not lo < hi:
            raise CaseError(f"--param {key}={spec}: expected lo < hi")
        return Param(key, spec, design=parts[0], lo=lo, hi=hi)
    log = parts[0] == "log"
    if log:
        parts = parts[1:]
    if len(parts) == 3:
        start, stop = _num(parts[0], key), _num(parts[1], key)
        try:
            count = int(parts[2])
        except ValueError:
            raise CaseError(f"--param {key}={spec}: count {parts[2]!r} is not an integer") from None
        if not 1 <= count <= 10000:
            raise CaseError(f"--param {key}={spec}: count = {count}: expected 1 <= count <= 10000")
        if log:
            if start <= 0 or stop <= 0:
                raise CaseError(f"--param {key}={spec}: a log grid needs start > 0 and stop > 0")
            vals = np.geomspace(start, stop, count)
        else:
            vals = np.linspace(start, stop, count)
    elif log or len(parts) != 1:
        raise CaseError(f"--param {key}={spec}: expected start:stop:count, log:start:stop:count, v1,v2,... "
                        "or lhs:lo:hi / sobol:lo:hi")
    else:
        vals = [_num(v, key) for v in spec.split(",") if v.strip()]
        if not vals:
            raise CaseError(f"--param {key}={spec}: no values")
    vals = tuple(float(f"{float(v):.15g}") for v in vals)  # 0.0006, not linspace's 0.0006000000000000001
    if len(set(vals)) != len(vals):
        raise CaseError(f"--param {key}={spec}: repeated values")
    return Param(key, spec, values=vals)


@dataclass(frozen=True)
class Point:
    """One design point: its grid ``index`` (into :attr:`SweepDefinition.shape`), ``values`` and FE flag."""
    flat: int
    index: tuple
    values: dict
    fe: bool

    @property
    def speed_rpm(self) -> float:
        return float(self.values.get(SPEED_DIM, 0.0))

    def overrides(self, case) -> list:
        """``section.key=value`` strings for :meth:`diskxval.Case.with_overrides`."""
        out = []
        for key, v in self.values.items():
            if key == SPEED_DIM:
                continue
            if key == "joint.diagonal":  # centre (t=0) to corner (t=1), both foot coordinates at once
                p, half = case.baseplate, case.joint.foot / 2
                out += [f"joint.xi={p.La / 2 - v * (p.La / 2 - half)!r}",
                        f"joint.zeta={p.Lb / 2 - v * (p.Lb / 2 - half)!r}"]
            else:
                out.append(f"{key}={_literal(key, v)}")
        return out

    def describe(self) -> str:
        return ", ".join(f"{k}={v:g}" for k, v in self.values.items())


def _literal(key: str, v: float) -> str:
    kind = _numeric_fields().get(key, float)
    if kind is int and float(v).is_integer():
        return str(int(v))
    return repr(float(v))


@dataclass(frozen=True)
class SweepDefinition:
    """Parameters, the sampled design and the FE policy of one sweep.

    Attributes
    ----------
    params : tuple of Param
    fe : str
        ``"all"``, ``"none"``, ``"every:K"`` or ``"adaptive:K:N"``.
    samples : int
        Points of the sampled design (used when a parameter is ``lhs:`` or ``sobol:``).
    seed : int
        Seed of the sampled design (the same seed gives the same points).
    speed_rpm : float
        Speed of every point when ``speed`` is not swept.
    """
    params: tuple
    fe: str = "all"
    samples: int = 16
    seed: int = 0
    speed_rpm: float = 0.0
    _sample: np.ndarray = field(default=None, repr=False, compare=False)

    @classmethod
    def from_specs(cls, specs, fe: str = "all", samples: int = 16, seed: int = 0, speed_rpm: float = 0.0):
        """Build from ``KEY=SPEC`` strings; refuse repeated keys, mixed designs and a bad ``fe``."""
        params = tuple(parse_param(s) for s in specs)
        return cls(params, fe, samples, seed, speed_rpm)

    @classmethod
    def from_values(cls, grid: dict, listed: dict | None = None, fe: str = "all", speed_rpm: float = 0.0):
        """Build from numbers used exactly (a study's computed points), not from SPEC text.

        Parameters
        ----------
        grid : dict
            ``{key: values}``: grid parameters, crossed with each other (``speed`` allowed).
        listed : dict, optional
            ``{key: values}`` of equal lengths: parameters that move together, one point per position
            (dimension ``sample``, like a sampled design): e.g. the foot's ``joint.xi`` and ``joint.zeta``.
        fe, speed_rpm
            As in the constructor.

        Example
        -------
        >>> d = SweepDefinition.from_values({"speed": [0.0, 1e4]}, listed={"joint.xi": [0.037, 0.03],
        ...                                                                "joint.zeta": [0.0265, 0.02]})
        >>> d.dims, d.shape, d.points()[2].values
        (('sample', 'speed_rpm'), (2, 2), {'joint.xi': 0.03, 'joint.zeta': 0.02, 'speed_rpm': 0.0})
        """
        params = []
        for key, values in grid.items():
            _check_key(key)
            vals = _exact_values(key, values)
            params.append(Param(key, ",".join(repr(v) for v in vals), values=vals))
        rows = None
        if listed:
            cols = []
            for key, values in listed.items():
                _check_key(key)
                cols.append(_exact_values(key, values))
                params.insert(len(cols) - 1, Param(key, ",".join(repr(v) for v in cols[-1]), design=LISTED,
                                                   lo=min(cols[-1]), hi=max(cols[-1])))
            if len({len(c) for c in cols}) > 1:
                raise CaseError(f"--param {', '.join(listed)}: listed values of different lengths "
                                f"{[len(c) for c in cols]}")
            rows = np.column_stack(cols)
        return cls(tuple(params), fe, len(rows) if rows is not None else 16, 0, speed_rpm, _sample=rows)

    def __post_init__(self):
        if not self.params:
            raise CaseError("sweep: no parameter; give at least one --param KEY=SPEC")
        keys = [p.key for p in self.params]
        for k in keys:
            if keys.count(k) > 1:
                raise CaseError(f"--param {k}: given twice")
        if "joint.diagonal" in keys and ({"joint.xi", "joint.zeta"} & set(keys)):
            raise CaseError("--param joint.diagonal: sets joint.xi and joint.zeta; do not sweep them as well")
        designs = {p.design for p in self.params} - {"grid"}
        if len(designs) > 1:
            raise CaseError(f"--param: one sampled design per sweep, got {', '.join(sorted(designs))}")
        if designs == {LISTED}:  # the rows were given (from_values): check them, sample nothing
            n = len(self.sampled)
            if self._sample is None or np.shape(self._sample) != (self.samples, n) or self.samples < 1:
                raise CaseError(f"sweep: listed parameters need {n} values per point, got {np.shape(self._sample)}")
        elif designs and not 2 <= self.samples <= 100000:
            raise CaseError(f"--samples = {self.samples}: expected 2 <= samples <= 100000")
        fe_step(self.fe)
        if designs and adaptive_spec(self.fe) is not None:  # neighbours are grid neighbours: no meaning in a sample
            raise CaseError(f"--fe = {self.fe!r}: adaptive FE needs grid parameters; a sampled design takes "
                            "all, none or every:K")
        if designs and designs != {LISTED}:
            from scipy.stats import qmc
            sampled = [p for p in self.params if p.design != "grid"]
            eng = (qmc.LatinHypercube if designs == {"lhs"} else qmc.Sobol)(d=len(sampled), seed=self.seed)
            u = eng.random(self.samples)
            lo = np.array([p.lo for p in sampled])
            hi = np.array([p.hi for p in sampled])
            object.__setattr__(self, "_sample", qmc.scale(u, lo, hi))

    @property
    def sampled(self) -> tuple:
        return tuple(p for p in self.params if p.design != "grid")

    @property
    def grid(self) -> tuple:
        return tuple(p for p in self.params if p.design == "grid")

    @property
    def dims(self) -> tuple:
        """Result dimensions: ``sample`` (if any sampled parameter) then the grid parameters in order."""
        return (("sample",) if self.sampled else ()) + tuple(p.dim for p in self.grid)

    @property
    def shape(self) -> tuple:
        return ((self.samples,) if self.sampled else ()) + tuple(len(p.values) for p in self.grid)

    def coords(self) -> dict:
        """``{dim: values}`` of the grid dims, and ``{key: (("sample",), values)}`` of the sampled keys."""
        out = {p.dim: np.asarray(p.values) for p in self.grid}
        for j, p in enumerate(self.sampled):
            out[p.dim] = (("sample",), self._sample[:, j].copy())
        if self.sampled:
            out["sample"] = np.arange(self.samples)
        return out

    @property
    def n_points(self) -> int:
        """How many points the sweep has (the product of :attr:`shape`), without building them."""
        return math.prod(self.shape)

    def iter_points(self):
        """Every point in C order of :attr:`shape` (the last dimension fastest), one at a time.

        A generator, so that asking for the first point or counting does not build a 1e8-point grid
        (the size guard, :mod:`workflows.sweep.sizing`, refuses such a grid before it exists).
        """
        step = fe_step(self.fe)
        for flat, idx in enumerate(product(*(range(n) for n in self.shape))):
            vals, k = {}, 0
            if self.sampled:
                for j, p in enumerate(self.sampled):
                    vals[p.dim] = float(self._sample[idx[0], j])
                k = 1
            for p, i in zip(self.grid, idx[k:]):
                vals[p.dim] = float(p.values[i])
            if SPEED_DIM not in vals and self.speed_rpm:
                vals[SPEED_DIM] = float(self.speed_rpm)
            fe = step is not None and all(i % step == 0 for i in idx)
            yield Point(flat, tuple(idx), vals, fe)

    def points(self) -> list:
        """Every point in C order of :attr:`shape` (:meth:`iter_points` as a list)."""
        return list(self.iter_points())

    def to_dict(self) -> dict:
        """JSON-able definition (what the store records)."""
        return {"params": [{"key": p.key, "spec": p.spec} for p in self.params], "fe": self.fe,
                "samples": self.samples if self.sampled else None, "seed": self.seed if self.sampled else None,
                "speed_rpm": self.speed_rpm, "dims": list(self.dims), "shape": list(self.shape)}

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), sort_keys=True)


def fe_step(fe: str):
    """``None`` for ``none``, 1 for ``all``, K for ``every:K`` and ``adaptive:K:N``; refuse anything else."""
    if fe == "none":
        return None
    if fe == "all":
        return 1
    if isinstance(fe, str) and fe.startswith("every:"):
        try:
            k = int(fe.split(":", 1)[1])
        except ValueError:
            k = 0
        if k >= 1:
            return k
    if isinstance(fe, str) and fe.startswith("adaptive:"):
        k, n = adaptive_spec(fe)
        return k
    raise CaseError(f"--fe = {fe!r}: expected all, none, every:K (K >= 1) or adaptive:K:N (N >= 1 extra points)")


def adaptive_spec(fe: str):
    """``(K, N)`` of ``adaptive:K:N`` (FE first on every K-th value, then N more points), else None."""
    if not (isinstance(fe, str) and fe.startswith("adaptive:")):
        return None
    parts = fe.split(":")
    try:
        k, n = int(parts[1]), int(parts[2])
        if len(parts) != 3 or k < 2 or n < 1:
            raise ValueError
    except (ValueError, IndexError):
        raise CaseError(f"--fe = {fe!r}: expected adaptive:K:N with K >= 2 (first FE on every K-th value) "
                        "and N >= 1 (extra FE points)") from None
    return k, n


def from_section(section, fe: str | None = None) -> SweepDefinition:
    """A ``[sweep]`` table of a case file -> :class:`SweepDefinition`.

    The table holds ``params = {key = "SPEC", ...}`` and optionally ``fe``, ``samples``, ``seed``,
    ``speed``; ``fe`` given on the command line wins.

    Example
    -------
    >>> from_section({"params": {"disk.E": "2e9,3e9"}, "fe": "none"}).shape
    (2,)
    """
    if not isinstance(section, dict):
        raise CaseError(f"[sweep]: expected a table, got {section!r}")
    allowed = {"params", "fe", "samples", "seed", "speed"}
    for k in section:
        if k not in allowed:
            raise CaseError(f"sweep.{k}: unknown field; allowed: {', '.join(sorted(allowed))}")
    params = section.get("params", {})
    if not isinstance(params, dict) or not params:
        raise CaseError("sweep.params: expected a table of KEY = \"SPEC\" entries, e.g. \"baseplate.h\" = "
                        "\"0.4e-3:2e-3:9\"")
    specs = [f"{k}={v}" if isinstance(v, str) else f"{k}={','.join(repr(float(x)) for x in np.atleast_1d(v))}"
             for k, v in params.items()]
    for name, kind in (("samples", int), ("seed", int), ("speed", (int, float))):
        v = section.get(name)
        if v is not None and (isinstance(v, bool) or not isinstance(v, kind)):
            raise CaseError(f"sweep.{name} = {v!r}: expected a number")
    return SweepDefinition.from_specs(specs, fe=fe or section.get("fe", "all"), samples=section.get("samples", 16),
                                      seed=section.get("seed", 0), speed_rpm=float(section.get("speed", 0.0)))
