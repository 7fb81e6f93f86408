"""The residual vector of a fit and its Jacobian, the pairing redone at every parameter vector.

For every fitted target ``i`` (a target paired at the start values) with weight ``w_i``::

    r_i = w_i (f_model,i - f_target,i) / f_target,i          (+ mac_weight (1 - MAC_i) per target)

where ``f_model,i`` is the frequency of the model mode paired with the target at these parameters.
A fitted target that loses its partner during the iterations gets the constant penalty
``w_i * compare.freq_tol`` (the largest error a pair may have), so the residual vector keeps its length.

Jacobian ``dr/dp``: the reduced model at rest without ``1 - MAC`` terms uses analytic eigenvalue
derivatives (:mod:`workflows.fit.sensitivity`); otherwise (FE model, speed, MAC terms) central
differences of the paired frequencies at ``p (1 +- FREQUENCY_STEP)``.

Example
-------
>>> from diskxval import load_case
>>> from diskxval.workflows.fit.params import parse_params
>>> from diskxval.workflows.fit.targets import load_targets
>>> case = load_case("paper-fit")
>>> prob = Problem(case, "disk", "reduced", parse_params("disk.E", case), load_targets("paper:analytical", case, "disk"))
>>> len(prob.fit_set), prob.jacobian_method
(7, 'analytic')
>>> r = prob.residuals([2.4e9])
>>> bool(abs(r).max() < 0.01)
True
"""
from __future__ import annotations

import numpy as np

from diskxval.compare.models import build_model
from diskxval.errors import CaseError

from .params import case_at
from .sensitivity import eigen_derivatives, matrix_derivatives

#: relative step of frequency central differences (eigenvalue round-off ~1e-13: error ~1e-9)
FREQUENCY_STEP = 1e-4


class Evaluation:
    """The model solved at one parameter vector and paired with the targets."""

    def __init__(self, case, model, modes, match):
        self.case, self.model, self.modes, self.match = case, model, modes, match

    def frequency(self, i: int) -> float:
        """Model frequency paired with target ``i`` (NaN when unpaired)."""
        j = self.match[i][0]
        return float(self.modes.frequency_hz[j]) if j is not None else float("nan")


class Problem:
    """One fit: a case, a model of a system, free parameters and a target set.

    Parameters
    ----------
    case : Case
        Start values.
    system : str
    model : str
        ``"reduced"`` or ``"fem"``.
    params : list of Param
    targets : TargetSet
    weights : sequence of float, optional
        One per target (default 1).
    mac_weight : float
        Weight of the ``1 - MAC`` terms (0: none; only for targets with shapes).
    progress : Progress, optional
    """

    def __init__(self, case, system, model, params, targets, weights=None, mac_weight: float = 0.0, progress=None):
        # "auto" sizes fixed once, at the start values: a basis that changed with the parameters would make the
        # objective (and its finite-difference sensitivities) jump between evaluations
        from diskxval.reduced import choose_sizes
        case = choose_sizes(case, system, [targets.speed_rpm]).apply(case)   # sized for the targets' speed too
        self.case, self.system, self.model_name, self.params, self.targets = case, system, model, params, targets
        self.weights = np.ones(len(targets)) if weights is None else np.asarray(weights, float)
        if len(self.weights) != len(targets):
            raise CaseError(f"--weights: {len(self.weights)} values given, expected one per target ({len(targets)})")
        if mac_weight and not targets.has_shapes:
            raise CaseError(f"--mac-weight {mac_weight:g}: target {targets.kind} has no mode shapes (no MAC)")
        self.mac_weight = float(mac_weight)
        self.progress = progress
        self.evaluations = 0
        self._cache = {}
        self.start = self.evaluate([p.start for p in params])
        self.fit_set = [i for i, (j, _) in enumerate(self.start.match) if j is not None and self.weights[i] > 0]
        analytic = model == "reduced" and targets.speed_rpm == 0 and not self.mac_weight
        self.jacobian_method = "analytic" if analytic else "central differences"

    def __getstate__(self):
        # what a Dask worker needs to run a start: not the solved models (cache, start) nor the progress stream
        return dict(self.__dict__, _cache={}, start=None, progress=None)

    def evaluate(self, values) -> Evaluation:
        """Solve and pair at ``values`` (cached for the last few vectors)."""
        key = tuple(float(v) for v in values)
        if key not in self._cache:
            case = case_at(self.case, self.params, key)
            model = build_model(case, self.system, self.model_name)
            modes = model.solve(self.targets.speed_rpm)
            self.evaluations += 1
            if len(self._cache) > 8:
                self._cache.pop(next(iter(self._cache)))
            self._cache[key] = Evaluation(case, model, modes, self.targets.match(modes))
        return self._cache[key]

    def residuals(self, values) -> np.ndarray:
        """The residual vector (frequency terms, then ``1 - MAC`` terms if weighted)."""
        ev = self.evaluate(values)
        gate = self.case.compare.freq_tol
        ft = self.targets.frequency_hz
        r = []
        for i in self.fit_set:
            f = ev.frequency(i)
            r.append(self.weights[i] * ((f - ft[i]) / ft[i] if np.isfinite(f) else gate))
        if self.mac_weight:
            r += [self.mac_weight * (1 - (ev.match[i][1] if ev.match[i][0] is not None else 0.0)) for i in self.fit_set]
        return np.array(r)

    def frequency_derivatives(self, values) -> np.ndarray:
        """``df/dp`` of the model modes paired with the fitted targets, shape (len(fit_set), n)."""
        ev = self.evaluate(values)
        if self.jacobian_method == "analytic":
            D = eigen_derivatives(ev.model, ev.modes, matrix_derivatives(ev.case, self.system, self.params))
            return np.array([D[ev.match[i][0]] if ev.match[i][0] is not None else np.zeros(len(self.params))
                             for i in self.fit_set])
        return self.difference_derivatives(values)[0]

    def difference_derivatives(self, values, step: float = FREQUENCY_STEP):
        """Central differences of the paired frequencies (and MACs), re-paired at ``p (1 +- step)``."""
        values = np.asarray(values, float)
        n = len(values)
        D = np.zeros((len(self.fit_set), n))
        Dm = np.zeros((len(self.fit_set), n))
        for k in range(n):
            h = step * (abs(values[k]) if values[k] != 0 else self.params[k].scale)
            evs = []
            for s in (1, -1):
                v = values.copy()
                v[k] += s * h
                evs.append(self.evaluate(v))
            for row, i in enumerate(self.fit_set):
                fp, fm = evs[0].frequency(i), evs[1].frequency(i)
                D[row, k] = (fp - fm) / (2 * h) if np.isfinite(fp) and np.isfinite(fm) else 0.0
                mp, mm = (e.match[i][1] if e.match[i][0] is not None and e.match[i][1] is not None else 0.0 for e in evs)
                Dm[row, k] = (mp - mm) / (2 * h)
        return D, Dm

    def jacobian(self, values) -> np.ndarray:
        """``dr/dp`` in the parameters' own units, shape (len(residuals), n)."""
        ev = self.evaluate(values)
        ft = self.targets.frequency_hz[self.fit_set]
        w = self.weights[self.fit_set]
        if self.jacobian_method == "analytic":
            D = self.frequency_derivatives(values)
            Dm = None
        else:
            D, Dm = self.difference_derivatives(values)
        paired = np.array([ev.match[i][0] is not None for i in self.fit_set], float)
        J = (w * paired / ft)[:, None] * D
        if self.mac_weight:
            J = np.vstack([J, -self.mac_weight * paired[:, None] * Dm])
        return J
