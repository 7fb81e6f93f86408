"""Observation on the test DOFs: what each model predicts a sensor reads, and the test observer.

A measured DOF is a point on a part and a unit direction ``d`` (model frame).  The models' kinematics
(``diskxval.modes``): a disk point moves by ``(x_s, y_s, w(r, theta))`` (transverse field absolute, the
in-plane motion the spindle's rigid translation ``x_s, y_s``; zero without a spindle), a plate point by
``(0, 0, w_B(x, y))`` (Kirchhoff mid-plane), a hub point by ``(x_s, y_s, z_s + r sin(theta) theta_x -
r cos(theta) theta_y)`` (the case's tilt convention).  The sensor reads ``d . u``.

:class:`MeasuredGrid` has the interface of :class:`compare.observe.ObservationGrid` that pairing uses
(``observe``, ``to_dict``, ``size``, ``slices``), so ``compare_modes(test, model, grid=...)`` pairs test
and model on the test DOFs with the project's clusters, subspaces and Hungarian assignment.

Weights: ``"unit"`` (default; every sensor counts once, the usual test-analysis MAC) or ``"mass"``
(each point stands for its part's area share times the areal density, hub points for the hub mass).

Example
-------
>>> import numpy as np
>>> from diskxval import load_case
>>> from diskxval.compare.models import build_model
>>> case = load_case("paper")
>>> m = build_model(case, "disk", "reduced").solve(0.0)
>>> g = MeasuredGrid("disk", np.array(["disk"] * 3), np.array([0.01, 0.015, 0.02]), np.zeros(3),
...                  np.zeros(3), np.zeros(3), np.tile([0.0, 0, 1], (3, 1)))
>>> g.observe(m).shape == (3, len(m))
True
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from diskxval.case import Case


@dataclass(frozen=True)
class MeasuredGrid:
    """The test's DOFs as an observation grid.

    Attributes
    ----------
    system : str
    part : ndarray of str, shape (ndof,)
        ``"disk"``, ``"spindle"`` or ``"base"``.
    r, theta : ndarray
        Polar position of disk and hub DOFs about the foot.
    x, y : ndarray
        Plate position of base DOFs.
    direction : ndarray, shape (ndof, 3)
        Unit measurement direction, model frame.
    weights : ndarray, shape (ndof,)
        Square-root weights.
    weighting : str
    """
    system: str
    part: np.ndarray = field(repr=False)
    r: np.ndarray = field(repr=False)
    theta: np.ndarray = field(repr=False)
    x: np.ndarray = field(repr=False)
    y: np.ndarray = field(repr=False)
    direction: np.ndarray = field(repr=False)
    weights: np.ndarray = field(default=None, repr=False)
    weighting: str = "unit"
    observer: object = field(default=None, repr=False, compare=False)

    def __post_init__(self):
        if self.weights is None:
            object.__setattr__(self, "weights", np.ones(len(self.part)))

    @property
    def size(self) -> int:
        return len(self.part)

    @property
    def slices(self) -> dict:
        """Rows of each part (index arrays: the DOFs are in file order, not grouped)."""
        return {p: np.flatnonzero(self.part == p) for p in ("disk", "base", "spindle")}

    def predict(self, modes) -> np.ndarray:
        """Unweighted sensor readings ``d . u`` of every mode of a model, shape (ndof, nmodes)."""
        out = np.zeros((self.size, len(modes)), complex)
        d = self.direction
        spin = modes.has_part("spindle")
        q = modes.spindle_q() if spin else np.zeros((5, len(modes)), complex)   # z, x, y, theta_x, theta_y
        k = np.flatnonzero(self.part == "disk")
        if len(k):
            out[k] = d[k, 2, None] * modes.disk_w(self.r[k], self.theta[k]) \
                + d[k, 0, None] * q[1] + d[k, 1, None] * q[2]
        k = np.flatnonzero(self.part == "base")
        if len(k):
            out[k] = d[k, 2, None] * modes.base_w(self.x[k], self.y[k])
        k = np.flatnonzero(self.part == "spindle")
        if len(k):
            r, t = self.r[k, None], self.theta[k, None]
            w = q[0] + r * np.sin(t) * q[3] - r * np.cos(t) * q[4]
            out[k] = d[k, 2, None] * w + d[k, 0, None] * q[1] + d[k, 1, None] * q[2]
        return out

    def observe(self, modes) -> np.ndarray:
        """Weighted observation matrix (ndof, nmodes): the test's own values, or a model's prediction."""
        if modes.system != self.system:
            raise ValueError(f"grid made for system {self.system!r}, modes are of {modes.system!r}")
        if isinstance(modes.observer, TestObserver):
            if modes.observer.grid is not self:
                raise ValueError("test modes observed on another test's grid")
            vals = np.asarray(modes.vectors, complex)
        else:
            vals = self.predict(modes)
        return vals * self.weights[:, None]

    def part_norms(self, obs: np.ndarray) -> np.ndarray:
        """Share of disk, base and spindle DOFs in each column's squared norm, shape (nmodes, 3)."""
        tot = np.sum(np.abs(obs) ** 2, axis=0)
        tot = np.where(tot > 0, tot, 1.0)
        return np.stack([np.sum(np.abs(obs[s]) ** 2, axis=0) / tot for s in self.slices.values()], axis=1)

    def to_dict(self) -> dict:
        """Sizes and weighting for reports."""
        return {"system": self.system, "kind": "test DOFs", "disk_dofs": int(np.sum(self.part == "disk")),
                "base_dofs": int(np.sum(self.part == "base")), "spindle_dofs": int(np.sum(self.part == "spindle")),
                "weighting": self.weighting}


def mass_weights(case: Case, part: np.ndarray) -> np.ndarray:
    """Square-root weights: part area / points on it times areal density (hub DOFs: hub mass / count)."""
    d, p = case.disk, case.baseplate
    w = np.ones(len(part))
    total = {"disk": d.rho * d.h * np.pi * (d.b**2 - d.a**2), "base": p.rho * p.h * p.La * p.Lb,
             "spindle": case.rotor.hub(d)["mass"]}
    for name, mass in total.items():
        k = part == name
        if k.any():
            w[k] = np.sqrt(max(mass, 0.0) / k.sum())
    return w


class TestObserver:
    """The :class:`diskxval.modes.Observer` of measured modes: the DOFs *are* the test's readings.

    ``disk(r, theta)`` and ``base(x, y)`` return selection rows for transverse (``d = +-z``) DOFs at
    exactly those points (sign applied so they give ``w``); any other point raises ``ValueError``:
    a test knows its shapes only where it measured.  ``spindle()`` is unknown (``None``).
    """
    __test__ = False  # not a pytest class

    def __init__(self, grid: MeasuredGrid):
        self.grid = grid
        self.ndof = grid.size

    def _select(self, part, a, b, keys):
        g = self.grid
        transverse = (g.part == part) & (np.abs(np.abs(g.direction[:, 2]) - 1) < 1e-9)
        rows = np.flatnonzero(transverse)
        out = np.zeros((len(a), self.ndof))
        for i, (u, v) in enumerate(zip(a, b)):
            hit = rows[(np.abs(keys[0][rows] - u) < 1e-12) & (np.abs(keys[1][rows] - v) < 1e-12)]
            if not len(hit):
                raise ValueError(f"no transverse test DOF on the {part} at ({u:g}, {v:g})")
            out[i, hit[0]] = np.sign(g.direction[hit[0], 2])
        return out

    def disk(self, r, theta):
        if not np.any(self.grid.part == "disk"):
            return None
        return self._select("disk", np.ravel(r), np.ravel(theta), (self.grid.r, self.grid.theta))

    def base(self, x, y):
        if not np.any(self.grid.part == "base"):
            return None
        return self._select("base", np.ravel(x), np.ravel(y), (self.grid.x, self.grid.y))

    def spindle(self):
        return None
