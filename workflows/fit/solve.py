"""Multi-start bounded least squares and the uncertainty of the fitted parameters.

The solver (``scipy.optimize.least_squares``, trust-region reflective, bounds) works on the scaled
variables ``u = p / scale`` (:attr:`Param.scale`).  Starts: the case's own values, then
``starts - 1`` points of a Latin hypercube (``scipy.stats.qmc.LatinHypercube``, seed
:data:`SEED`: identical inputs, identical fit) over the bounds; the lowest cost wins, a tie going to
the lower start index.  Each start is one :func:`run_start` call: in this process one after the other
(``workers=0``), or one Dask task per start on the sweep engine's cluster
(:func:`workflows.sweep.engine.dask_client`: a LocalCluster with one BLAS thread per worker, or an
existing scheduler).  Both give the same records bit for bit; a start that fails is recorded with
its message and the others go on; a line per finished start on the progress stream.

Uncertainty at the best point, from the Jacobian ``J`` of the residuals of the paired targets and
their scatter: ``s^2 = sum r^2 / (m - n)``, covariance ``s^2 (J^T J)^-1``, standard errors its
diagonal's root, 95 % intervals ``value +- t(0.975, m - n) stderr`` (Student t), the correlation
matrix.  A parameter in an unidentifiable direction gets no standard error (``None``).

Example
-------
>>> from diskxval import load_case
>>> from diskxval.workflows.fit.params import parse_params
>>> from diskxval.workflows.fit.targets import load_targets
>>> from diskxval.workflows.fit.residuals import Problem
>>> case = load_case("paper-fit")
>>> prob = Problem(case, "disk", "reduced", parse_params("disk.E", case.with_overrides(["disk.E=2.5e9"])),
...                load_targets("paper:analytical", case, "disk"))
>>> res = fit(prob, starts=2)
>>> bool(2.38e9 < res.values[0] < 2.40e9), res.converged
(True, True)
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from scipy import stats
from scipy.optimize import least_squares
from scipy.stats import qmc

from diskxval.errors import CaseError, NumericalError
from diskxval.threads import single_threaded_blas

from .sensitivity import SV_THRESHOLD, identifiability, relative

SEED = 20261216
#: solver tolerances (tight: noiseless targets are recovered to 1e-6 and better)
TOL = dict(ftol=1e-14, xtol=1e-12, gtol=1e-14)
MAX_NFEV = 200
#: what a start may raise in a region the model cannot solve (recorded; the other starts go on)
START_FAILURES = (ValueError, ArithmeticError, np.linalg.LinAlgError, NumericalError)


@dataclass
class FitResult:
    """Best values, the multi-start record and the statistics (see the module docstring)."""
    values: np.ndarray
    cost: float
    cost_start: float
    converged: bool
    starts: list
    stderr: list
    ci95: list
    correlation: list
    dof: int
    s2: float | None
    identifiability: dict
    sensitivity: dict = field(default_factory=dict)


def _one(prob, u0, lo, hi, scale):
    def fun(u):
        return prob.residuals(u * scale)

    def jac(u):
        return prob.jacobian(u * scale) * scale[None, :]
    res = least_squares(fun, u0, jac=jac, bounds=(lo, hi), method="trf", x_scale=1.0, max_nfev=MAX_NFEV, **TOL)
    return res


def run_start(prob, u0, lo, hi, scale) -> dict:
    """One start: bounded least squares from ``u0`` (scaled variables) and its record.

    The unit of work of the multi-start (one Dask task): it depends on its arguments only, so it gives
    the same record, bit for bit, in this process and on any worker.  A start in a region the model
    cannot solve is recorded with its message (``value`` None), not raised.

    Parameters
    ----------
    prob : Problem
    u0, lo, hi, scale : ndarray
        Start, bounds (scaled) and the scale of every parameter.

    Returns
    -------
    dict
        ``start``, ``value`` [SI], ``cost``, ``status``, ``message``, ``nfev``, ``paired``, ``converged``.

    Example
    -------
    >>> from diskxval import load_case
    >>> from diskxval.workflows.fit.params import parse_params
    >>> from diskxval.workflows.fit.targets import load_targets
    >>> from diskxval.workflows.fit.residuals import Problem
    >>> case = load_case("paper-fit")
    >>> prob = Problem(case, "disk", "reduced", parse_params("disk.E", case), load_targets("paper:analytical", case, "disk"))
    >>> one = np.ones(1)
    >>> rec = run_start(prob, one, one / 1.5, one * 1.5, np.array([case.disk.E]))
    >>> rec["converged"], rec["paired"], round(rec["value"][0] / 1e9, 3)
    (True, 7, 2.391)
    """
    try:
        with single_threaded_blas():   # as a sweep point: one core per task, and identical wherever it runs
            res = _one(prob, np.clip(u0, lo, hi), lo, hi, scale)
    except START_FAILURES as exc:   # a start in a region the model cannot solve
        return {"start": (u0 * scale).tolist(), "value": None, "cost": None, "status": -1,
                "message": _first_line(exc), "nfev": None, "converged": False}
    with single_threaded_blas():
        ev = prob.evaluate(res.x * scale)
    paired = sum(ev.match[i][0] is not None for i in prob.fit_set)
    ok = bool(res.status > 0 and paired == len(prob.fit_set))   # a start that lost its pairs is stuck, not converged
    return {"start": (u0 * scale).tolist(), "value": (res.x * scale).tolist(), "cost": float(res.cost),
            "status": int(res.status), "message": res.message, "nfev": int(res.nfev), "paired": paired,
            "converged": ok}


def _first_line(exc) -> str:
    return (str(exc).splitlines() or [type(exc).__name__])[0][:200]


def start_points(prob, starts: int):
    """The starts in scaled variables (the case's values, then the Latin hypercube) and ``lo, hi, scale``."""
    n = len(prob.params)
    scale = np.array([p.scale for p in prob.params])
    lo = np.array([p.bounds[0] for p in prob.params]) / scale
    hi = np.array([p.bounds[1] for p in prob.params]) / scale
    points = [np.array([p.start for p in prob.params]) / scale]
    if starts > 1:
        lhs = qmc.LatinHypercube(d=n, seed=SEED).random(starts - 1)
        points += list(qmc.scale(lhs, lo, hi))
    return points, lo, hi, scale


def best_start(record: list):
    """Index of the lowest cost; a tie (within 1e-15 relative) goes to the lower start index. None if all failed."""
    best = None
    for k, rec in enumerate(record):
        if rec["cost"] is not None and (best is None or
                                        rec["cost"] < record[best]["cost"] - 1e-15 * max(1.0, record[best]["cost"])):
            best = k
    return best


def fit(prob, starts: int = 4, threshold: float = SV_THRESHOLD, workers: int | None = 0,
        scheduler: str | None = None) -> FitResult:
    """Fit ``prob``'s parameters to its targets.

    Parameters
    ----------
    prob : Problem
    starts : int
        Number of starts (the first is the case's own values).
    threshold : float
        Identifiability threshold on relative singular values.
    workers : int, optional
        0: the starts one after the other in this process; otherwise one Dask task per start on a
        LocalCluster of this many workers (None: ``min(cores, starts)``;
        :func:`workflows.sweep.engine.dask_client`).  The result is the same either way.
    scheduler : str, optional
        ``tcp://HOST:PORT`` of an existing Dask scheduler (``workers`` is then ignored).

    Returns
    -------
    FitResult

    Raises
    ------
    CaseError
        Fewer paired targets than parameters at the start.
    NumericalError
        Every start failed.
    """
    n = len(prob.params)
    if len(prob.fit_set) < n:
        raise CaseError(f"--to {prob.targets.source}: {len(prob.fit_set)} targets pair with the model at the start "
                        f"values, fewer than the {n} parameters (--params)")
    points, lo, hi, scale = start_points(prob, starts)
    record = [None] * len(points)
    t0 = time.perf_counter()

    def finished(k, rec):
        record[k] = rec
        done = sum(r is not None for r in record)
        if prob.progress is not None:
            what = (f"cost {rec['cost']:.4g}, {rec['nfev']} evaluations, "
                    f"{'converged' if rec['converged'] else 'not converged: ' + str(rec['message'])}"
                    if rec["value"] is not None else f"failed: {rec['message']}")
            prob.progress.say(f"fit start {k + 1}/{len(points)} done ({done} of {len(points)} finished, "
                              f"{time.perf_counter() - t0:.1f} s): {what}")

    if (workers == 0 or (workers is None and len(points) == 1)) and scheduler is None:
        for k, u0 in enumerate(points):
            finished(k, run_start(prob, u0, lo, hi, scale))
    else:
        _on_dask(prob, points, lo, hi, scale, workers, scheduler, finished)
    k = best_start(record)
    if k is None:
        raise NumericalError(f"fit: every start failed ({record[0]['message']})")
    values = np.array(record[k]["value"])
    return _statistics(prob, values, float(record[k]["cost"]), record, record[k]["converged"], threshold)


def _on_dask(prob, points, lo, hi, scale, workers, scheduler, finished):
    """One Dask task per start (the problem sent once to every worker); ``finished(k, record)`` as each ends."""
    from contextlib import ExitStack

    from dask.distributed import as_completed

    from diskxval.workflows.sweep.engine import dask_client, default_workers
    with ExitStack() as stack:
        client = dask_client(stack, min(default_workers(), len(points)) if workers is None else workers, scheduler)
        shared = client.scatter(prob, broadcast=True, hash=False)
        futures = {client.submit(run_start, shared, u0, lo, hi, scale, pure=False): k for k, u0 in enumerate(points)}
        for fut in as_completed(list(futures)):
            k = futures[fut]
            if fut.status == "error":   # the task itself failed (a worker killed, ...): that start failed
                exc = fut.exception()
                rec = {"start": (points[k] * scale).tolist(), "value": None, "cost": None, "status": -1,
                       "message": f"{type(exc).__name__}: {_first_line(exc)}", "nfev": None, "converged": False}
            else:
                rec = fut.result()
            finished(k, rec)


def _statistics(prob, values, cost, record, converged, threshold) -> FitResult:
    n = len(values)
    r = prob.residuals(values)
    ev = prob.evaluate(values)
    keep = [row for row, i in enumerate(prob.fit_set) if ev.match[i][0] is not None]
    J = prob.jacobian(values)
    m_f = len(prob.fit_set)
    rows = keep + ([m_f + k for k in keep] if prob.mac_weight else [])
    Jp, rp = J[rows], r[rows]
    D = prob.frequency_derivatives(values)[keep]
    f = np.array([ev.frequency(prob.fit_set[k]) for k in keep])
    S = relative(D, f, values) * prob.weights[[prob.fit_set[k] for k in keep]][:, None]
    ident = identifiability(S, [p.key for p in prob.params], threshold)
    dof = len(rows) - n
    s2 = float(rp @ rp / dof) if dof > 0 else None
    weak = np.array(ident["unidentifiable_vectors"]).reshape(-1, n)
    blind = set(np.flatnonzero((np.abs(weak) > 0.1).any(axis=0)).tolist()) if len(weak) else set()
    stderr, ci, corr = [None] * n, [None] * n, np.full((n, n), np.nan)
    if s2 is not None:
        scale = np.array([p.scale for p in prob.params])   # in scaled variables: E [Pa] and foot [m] differ by 1e11
        Js = Jp * scale[None, :]
        cov = s2 * np.linalg.pinv(Js.T @ Js) * np.outer(scale, scale)
        se = np.sqrt(np.clip(np.diag(cov), 0, None))
        tq = float(stats.t.ppf(0.975, dof))
        for k in range(n):
            if k not in blind:
                stderr[k] = float(se[k])
                ci[k] = [float(values[k] - tq * se[k]), float(values[k] + tq * se[k])]
        with np.errstate(invalid="ignore", divide="ignore"):
            corr = cov / np.outer(se, se)
    corr_list = [[None if (not np.isfinite(c) or i in blind or j in blind) else float(c)
                  for j, c in enumerate(row)] for i, row in enumerate(corr)]
    cost_start = float(0.5 * np.sum(prob.residuals([p.start for p in prob.params]) ** 2))
    sens = {"method": prob.jacobian_method, "targets": [prob.fit_set[k] for k in keep], "df_dp": D.tolist(),
            "relative": S.tolist()}
    return FitResult(values, cost, cost_start, converged, record, stderr, ci, corr_list, dof, s2, ident, sens)
