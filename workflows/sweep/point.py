"""One sweep point: resolved case -> both models -> pairing -> per-mode numbers (the task a worker runs).

The result is a plain dict of fixed-length lists (``n_modes`` entries, NaN / ``""`` padded), so that any
point can be stored beside any other and sent between processes cheaply.  Error is
``100 (reduced - FE) / FE``: the reduced model judged against the FE reference.

Which failures are results: a point the models refuse (:class:`diskxval.CaseError`, e.g. more FE modes
than the mesh has) or whose numerics fail (:class:`diskxval.NumericalError`) is a ``"failed"`` record,
stored and final -- solving it again gives the same answer.  Anything else (a bug, a lost worker, memory
running out) says nothing about the design point: :func:`attempt` turns it into a ``"retry"`` record
with its traceback, which the engine logs and never stores, so the next run solves the point again.

Example
-------
>>> from diskxval import load_case
>>> case = load_case("paper", ["fem.element=morley", "fem.mesh_size=4e-3"])
>>> rec = solve_point(case, "disk", 0.0, fe=True, n_modes=4)
>>> rec["status"], len(rec["reduced_hz"]), bool(abs(rec["error_pct"][0]) < 10)
('ok', 4, True)
"""
from __future__ import annotations

import hashlib
import json
import math
import time
import traceback

import numpy as np

from diskxval.cache import LRU
from diskxval.errors import CaseError, NumericalError
from diskxval.io import jsonable
from diskxval.threads import single_threaded_blas

from .fingerprint import model_fingerprint
from .measures import band_limit, coupling_measure

#: bump when the record layout changes (which fields, their types); what a point computes is in the
#: key through the model's fingerprint (:mod:`workflows.sweep.fingerprint`), not here
RECORD_VERSION = 2
RETRY = "retry"  #: status of a point whose solve failed for a reason that is not the point's (not stored)
_CACHE = LRU("sweep built models", 2)  # per worker process: built models of the last few designs

PER_MODE = ("reduced_hz", "reduced_label", "reduced_part", "fem_hz", "pair_fem_hz", "error_pct", "mac",
            "paired", "in_band")
PER_POINT = ("status", "message", "fe", "n_unpaired_reduced", "n_unpaired_fem", "max_abs_error_pct", "min_mac",
             "coupling_reduced", "coupling_fem")
TIMINGS = ("seconds_reduced", "seconds_fem")


def point_key(case, system: str, speed_rpm: float, fe: bool, n_modes: int, fmax: float | None,
              model: str | None = None) -> str:
    """Hash of everything a point's numbers depend on: the resolved case (every field), system, speed,
    FE flag, band, record layout and the model code (``model``: a fingerprint, default this process's
    :func:`workflows.sweep.fingerprint.model_fingerprint`)."""
    blob = json.dumps({"case": jsonable(case.to_dict()), "system": system, "speed_rpm": float(speed_rpm),
                       "fe": bool(fe), "n_modes": int(n_modes), "fmax": fmax,
                       "model": model if model is not None else model_fingerprint(),
                       "record": RECORD_VERSION}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:24]


def _built(case, system: str, model: str, speed_rpm: float = 0.0):
    """The built model of this case, reused across the speeds of one design point (the reduced model's
    ``"auto"`` sizes cover ``speed_rpm``: one model per sizing range, :func:`diskxval.band.top_rpm`).

    A new design point builds anew, but the FE build is mostly reuse: ``fem`` keeps each mesh's
    unit-coefficient matrices, their projection on the system DOFs and each sparsity pattern's ordering
    (fem/units.py, fem/coupling.py, fem/eigen.py), so a point that changes only material, thickness,
    bearing or lever fields scales and adds matrices instead of meshing and assembling (docs/fem.md).
    Inside a :func:`diskxval.compare.models.shared_models` block (validate's steps) that block keeps the models,
    and lets them go when it ends."""
    from diskxval.band import top_rpm
    from diskxval.compare.models import build_model, sharing
    if sharing():
        return build_model(case, system, model, speeds_rpm=[speed_rpm])
    return _CACHE.get((case.to_toml(), system, model, top_rpm(case, [speed_rpm])),
                      lambda: build_model(case, system, model, speeds_rpm=[speed_rpm]))


def empty_record(n_modes: int, status: str = "failed", message: str = "") -> dict:
    """A record with every per-mode entry missing (NaN, ``""`` or False)."""
    nan = [math.nan] * n_modes
    return {"status": status, "message": message, "fe": False,
            "reduced_hz": list(nan), "reduced_label": [""] * n_modes, "reduced_part": [""] * n_modes,
            "fem_hz": list(nan), "pair_fem_hz": list(nan), "error_pct": list(nan), "mac": list(nan),
            "paired": [False] * n_modes, "in_band": [False] * n_modes,
            "n_unpaired_reduced": -1, "n_unpaired_fem": -1, "max_abs_error_pct": math.nan, "min_mac": math.nan,
            "coupling_reduced": math.nan, "coupling_fem": math.nan,
            "seconds_reduced": math.nan, "seconds_fem": math.nan}


def _pad(values, n, fill):
    values = list(values)[:n]
    return values + [fill] * (n - len(values))


def solve_point(case, system: str, speed_rpm: float, fe: bool, n_modes: int, fmax: float | None = None) -> dict:
    """Solve one point; a refused input or failed numerics become a ``"failed"`` record (one-line message).

    Parameters
    ----------
    case : diskxval.Case
        The resolved case of the point.
    system : str
    speed_rpm : float
    fe : bool
        Also solve the FE model and pair.
    n_modes : int
        How many of the lowest reduced modes to record (the ``mode`` dimension).
    fmax : float, optional
        Record only modes up to this frequency [Hz].

    Returns
    -------
    dict
        See :data:`PER_MODE`, :data:`PER_POINT`, :data:`TIMINGS`.

    Raises
    ------
    Exception
        Anything but :class:`CaseError` / :class:`NumericalError` (those are ``"failed"`` records): not a
        result of the point (:func:`attempt` makes it a ``"retry"`` record).
    """
    # no process-wide setting here (an in-process sweep runs this in the caller's process): worker
    # processes get them from their setup hook (workflows/sweep/worker_setup.py)
    try:
        with single_threaded_blas():
            return _solve(case, system, speed_rpm, fe, n_modes, fmax)
    except (CaseError, NumericalError) as exc:  # the point's own answer: stored, the sweep goes on
        return empty_record(n_modes, "failed", " ".join(str(exc).split()) or type(exc).__name__)


def retry_record(n_modes: int, exc: BaseException, trace: str) -> dict:
    """A ``"retry"`` record: the one-line reason in ``message``, the traceback in ``traceback``."""
    text = " ".join(str(exc).split())
    return dict(empty_record(n_modes, RETRY, f"{type(exc).__name__}: {text}" if text else type(exc).__name__),
                traceback=trace)


def attempt(case, system: str, speed_rpm: float, fe: bool, n_modes: int, fmax: float | None = None) -> dict:
    """:func:`solve_point`, with any other exception a :func:`retry_record` (what a task returns).

    Example
    -------
    >>> rec = attempt(None, "disk", 0.0, False, 2)     # not a case: a bug, not a result of the point
    >>> rec["status"], rec["message"].split(":")[0], "Traceback" in rec["traceback"]
    ('retry', 'AttributeError', True)
    """
    try:
        return solve_point(case, system, speed_rpm, fe, n_modes, fmax)
    except Exception as exc:  # not the point's answer: reported, and solved again on the next run
        return retry_record(n_modes, exc, traceback.format_exc())


def _solve(case, system, speed_rpm, fe, n_modes, fmax):
    from diskxval.compare.run import compare_modes
    rec = empty_record(n_modes, "ok")
    t0 = time.perf_counter()
    red = _built(case, system, "reduced", speed_rpm).solve(speed_rpm)
    rec["seconds_reduced"] = time.perf_counter() - t0
    f = red.frequency_hz
    keep = [i for i in range(min(n_modes, len(f))) if fmax is None or f[i] <= fmax]
    rec["reduced_hz"] = _pad([float(f[i]) for i in keep], n_modes, math.nan)
    rec["reduced_label"] = _pad([red.labels[i].text for i in keep], n_modes, "")
    rec["reduced_part"] = _pad([red.labels[i].part for i in keep], n_modes, "")
    rec["coupling_reduced"] = coupling_measure(red.select(keep)) if keep else math.nan
    if not fe:
        return rec
    t0 = time.perf_counter()
    femm = _built(case, system, "fem", speed_rpm).solve(speed_rpm)
    rec["seconds_fem"] = time.perf_counter() - t0
    cmp = compare_modes(red, femm, case)
    band = band_limit(femm, red.info['settings']['diameters'], case.compare.band_hz)
    if fmax is not None:
        band = min(band, fmax)
    fb = femm.frequency_hz
    kf = [i for i in range(min(n_modes, len(fb))) if fmax is None or fb[i] <= fmax]
    rec["coupling_fem"] = coupling_measure(femm.select(kf)) if kf else math.nan
    rec["fe"] = True
    rec["fem_hz"] = _pad([float(x) for x in fb[:n_modes] if x <= (fmax if fmax is not None else np.inf)],
                         n_modes, math.nan)
    slot = {i: k for k, i in enumerate(keep)}
    for p in cmp.pairs:
        k = slot.get(p.a_index)
        if k is None:
            continue
        rec["pair_fem_hz"][k] = float(p.freq_b)
        rec["error_pct"][k] = 100.0 * (p.freq_a - p.freq_b) / p.freq_b
        rec["mac"][k] = float(p.mac)
        rec["paired"][k] = True
    rec["in_band"] = _pad([bool(f[i] <= band) for i in keep], n_modes, False)
    judged = [k for k in range(len(keep)) if rec["in_band"][k]]
    rec["n_unpaired_reduced"] = sum(not rec["paired"][k] for k in judged)
    rec["n_unpaired_fem"] = sum(u["side"] == "b" and not u["out_of_band"] and u["frequency_hz"] <= band
                                for u in cmp.unpaired)
    errs = [abs(rec["error_pct"][k]) for k in judged if rec["paired"][k]]
    macs = [rec["mac"][k] for k in judged if rec["paired"][k]]
    rec["max_abs_error_pct"] = max(errs) if errs else math.nan
    rec["min_mac"] = min(macs) if macs else math.nan
    return rec
