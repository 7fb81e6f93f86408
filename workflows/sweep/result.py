"""What a sweep returns: records on the definition's grid, the JSON summary, files and the trust map.

Example
-------
>>> from diskxval import load_case
>>> from diskxval.workflows.sweep.definition import SweepDefinition
>>> from diskxval.workflows.sweep.engine import run_sweep
>>> case = load_case("paper", ["fem.element=morley", "fem.mesh_size=4e-3"])
>>> res = run_sweep(case, SweepDefinition.from_specs(["disk.h=0.5e-3,0.6e-3"]), "disk", workers=0, n_modes=3)
>>> d = res.to_dict()
>>> sorted(d["points"][0]), len(d["points"][0]["pairs"])
(['fem_hz', 'message', 'pairs', 'params', 'reduced_hz', 'status'], 3)
"""
from __future__ import annotations

import json
import math
import warnings
from functools import cached_property
from pathlib import Path

import numpy as np

from diskxval.io import atomic_write_text, jsonable

from . import store
from .definition import SPEED, SPEED_DIM
from .point import RETRY


class SweepResult:
    """Results of :func:`workflows.sweep.engine.run_sweep`.

    Attributes
    ----------
    case : diskxval.Case
        The base case.
    definition : SweepDefinition
    system : str
    points : list of Point
    records : dict
        ``{point.flat: record}`` (see :mod:`workflows.sweep.point`).
    n_modes : int
    tol_pct : float
        Trust tolerance on |error| [%].
    store : Path or None
        The Zarr store.
    computed, reused : int
        Points solved by this run (each counted once) / taken from the store with nothing solved.
    refined : int
        Of the computed points, those the adaptive pass solved a second time, with the FE.
    recomputed : int
        Of the computed points, those a store of another model held (``recompute`` discarded it).
    stale_model : str or None
        That store's short fingerprint.
    seconds : float
        Wall time of the solves (kept out of the JSON: timings are not results).
    tracebacks : dict
        ``{flat: traceback}`` of the points left to retry (:meth:`unfinished`).
    """

    def __init__(self, case, definition, system, points, records, n_modes, tol_pct, store=None, attrs=None,
                 computed=0, reused=0, seconds=0.0, refined=0, recomputed=0, stale_model=None, tracebacks=None):
        self.case, self.definition, self.system, self.points = case, definition, system, points
        self.records, self.n_modes, self.tol_pct, self.store = records, n_modes, tol_pct, store
        self.attrs = dict(attrs or {})
        self.computed, self.reused, self.seconds = computed, reused, seconds
        self.refined, self.recomputed, self.stale_model = refined, recomputed, stale_model
        self.tracebacks = dict(tracebacks or {})

    @cached_property
    def dataset(self):
        """The gridded ``xarray.Dataset``: dims = the definition's dims (+ ``mode``)."""
        ds = store.grid_dataset(self.definition, self.points, self.records, self.attrs)
        ds.attrs["tolerance_pct"] = self.tol_pct
        return ds

    def _params(self, p) -> dict:
        out = {}
        for prm in self.definition.params:
            out[prm.key] = p.values[prm.dim]
        if SPEED_DIM in p.values and SPEED not in out:
            out[SPEED] = p.values[SPEED_DIM]
        return out

    def point_dict(self, p) -> dict:
        """One point as the JSON interface has it."""
        r = self.records[p.flat]
        d = {"params": self._params(p), "status": r["status"], "message": r["message"],
             "reduced_hz": sorted(x for x in r["reduced_hz"] if math.isfinite(x))}
        if r["fe"]:
            d["fem_hz"] = sorted(x for x in r["fem_hz"] if math.isfinite(x))
            d["pairs"] = [{"label": r["reduced_label"][k], "reduced_hz": r["reduced_hz"][k],
                           "fem_hz": r["pair_fem_hz"][k], "error_pct": r["error_pct"][k], "mac": r["mac"][k]}
                          for k in range(len(r["paired"])) if r["paired"][k] and r["in_band"][k]]
        return d

    def to_dict(self) -> dict:
        """``store``, ``points`` (the checks' interface) plus the definition, counts and the answer in words.

        Identical inputs give identical output (no timings here).
        """
        from .trustmap import answer
        return jsonable({"store": str(self.store) if self.store is not None else None, "case": self.case.name,
                         "system": self.system, "definition": self.definition.to_dict(),
                         "n_modes": self.n_modes, "tolerance_pct": self.tol_pct,
                         "n_points": len(self.points), "n_failed": len(self.failed()),
                         "n_unfinished": len(self.unfinished()),
                         "n_fe": sum(bool(self.records[p.flat]["fe"]) for p in self.points),
                         "answer": answer(self), "points": [self.point_dict(p) for p in self.points]})

    def failed(self) -> list:
        """``(point, message)`` of every failed point (a final result: refused input, failed numerics)."""
        return [(p, self.records[p.flat]["message"]) for p in self.points
                if self.records[p.flat]["status"] not in ("ok", RETRY)]

    def unfinished(self) -> list:
        """``(point, message)`` of every point left to retry (not stored: the next run solves it again)."""
        return [(p, self.records[p.flat]["message"]) for p in self.points if self.records[p.flat]["status"] == RETRY]

    def save(self, out) -> list:
        """Write ``sweep.json`` (the summary) in ``out``; the store is written by the run itself."""
        out = Path(out)
        path = atomic_write_text(out / "sweep.json", json.dumps(self.to_dict(), indent=2, allow_nan=False) + "\n")
        return [path]

    def plot(self, out) -> list:
        """Write the trust map (PNGs and ``index.html``) in ``out``; returns the paths."""
        from .trustmap import write_trust_map
        return write_trust_map(self, out)

    def summary(self) -> str:
        """A few lines for the terminal: counts and the answer in words."""
        from .trustmap import answer
        d = self.definition
        solved = f"{self.computed} solved"
        if self.refined:  # the adaptive pass solves some points twice: counted once, said so
            solved += f", {self.refined} of them again with the FE (adaptive)"
        if self.recomputed:
            solved += f", {self.recomputed} recomputed (the store was of model {self.stale_model})"
        left = f", {len(self.unfinished())} left to retry" if self.unfinished() else ""
        lines = [f"sweep {self.case.name} {self.system}: {len(self.points)} points over "
                 f"{' x '.join(f'{n} {k}' for k, n in zip(d.dims, d.shape))} "
                 f"({solved}{'; ' if ', ' in solved else ', '}{self.reused} from the store, "
                 f"{len(self.failed())} failed{left})"]
        lines += [f"  {s}" for s in answer(self)]
        for p, msg in self.failed()[:5]:
            lines.append(f"  failed point {p.flat} ({p.describe()}): {msg}")
        for p, msg in self.unfinished()[:5]:
            lines.append(f"  not finished, point {p.flat} ({p.describe()}): {msg}")
        return "\n".join(lines)

    def family_errors(self):
        """``{family: (err, mac, unpaired)}`` arrays on the grid: worst |error| [%], lowest MAC, and the count of
        in-band reduced modes of the family without an FE partner (NaN / -1 where the FE did not run)."""
        ds = self.dataset
        part = ds["reduced_part"].values.astype(str)
        err = np.abs(ds["error_pct"].values)
        mac = ds["mac"].values
        paired, band, fe = ds["paired"].values, ds["in_band"].values, ds["fe"].values
        fams = sorted({x for x in np.unique(part) if x}, key=_family_order)
        out = {}
        for fam in fams:
            m = (part == fam) & band
            mp = m & paired
            with np.errstate(all="ignore"), warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN rows stay NaN
                e = np.where(mp.any(-1), np.nanmax(np.where(mp, err, -np.inf), axis=-1), np.nan)
                mm = np.where(mp.any(-1), np.nanmin(np.where(mp, mac, np.inf), axis=-1), np.nan)
            un = np.where(fe, (m & ~paired).sum(-1), -1)
            e = np.where(fe, e, np.nan)
            out[fam] = (e, np.where(fe, mm, np.nan), un)
        return out


def _family_order(name: str):
    order = ("disk", "axial", "rocking", "baseplate")
    return (order.index(name) if name in order else len(order), name)
