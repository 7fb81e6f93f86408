"""Adaptive FE points: after a coarse FE pass, add FE where the reduced-FE error changes fastest or
crosses the tolerance.

For each point without FE, its neighbours are the FE points of the coarse pass within one coarse cell
(index distance <= K along every dimension).  Candidates are ranked by

1. whether the tolerance lies between the neighbours' worst errors (the tolerance contour passes there),
2. the spread of the neighbours' worst errors (where the error changes fastest),
3. the distance to the nearest FE point (the middle of a cell before its edge), then the point order;

and taken greedily, skipping candidates closer than K/2 to one already taken (so N points spread over
N places rather than crowding one cell).

Example
-------
>>> from diskxval.workflows.sweep.definition import SweepDefinition
>>> d = SweepDefinition.from_specs(["disk.h=1:9:9"], fe="adaptive:4:1")
>>> pts = d.points()
>>> worst = {0: 0.2, 4: 0.5, 8: 3.0}   # flat index -> worst |error| % at the FE points
>>> pick_extra(pts, worst, set(), 1, tol_pct=1.0, step=4)
[6]
"""
from __future__ import annotations

import math

import numpy as np


def pick_extra(points, worst: dict, broken: set, n_extra: int, tol_pct: float, step: int) -> list:
    """Flat indices of the ``n_extra`` points to add the FE at.

    Parameters
    ----------
    points : list of Point
    worst : dict
        ``{flat: worst in-band |error| %}`` of the FE points that succeeded.
    broken : set
        Flat indices of points that failed or cannot be a candidate.
    n_extra : int
    tol_pct : float
    step : int
        K of the coarse pass.

    Returns
    -------
    list of int
        Sorted flat indices.
    """
    fe_idx = {p.flat: np.array(p.index) for p in points if p.flat in worst}
    if not fe_idx:
        return []
    fe_flats = list(fe_idx)
    fe_mat = np.array([fe_idx[f] for f in fe_flats])
    fe_val = np.array([worst[f] for f in fe_flats])
    cands = []
    for p in points:
        if p.fe or p.flat in broken:
            continue
        dist = np.abs(fe_mat - np.array(p.index)).max(axis=1)
        near = dist <= step
        v = fe_val[near]
        v = v[np.isfinite(v)]
        if len(v) < 2:
            continue
        crossing = float(v.min()) <= tol_pct < float(v.max())
        spread = float(v.max() - v.min())
        cands.append(((-int(crossing), -round(spread, 12), -int(dist.min()), p.flat), p))
    cands.sort(key=lambda t: t[0])
    chosen, taken = [], []
    gap = max(1, math.ceil(step / 2))
    for _, p in cands:
        if len(chosen) == n_extra:
            break
        if any(np.abs(np.array(p.index) - q).max() < gap for q in taken):
            continue
        chosen.append(p.flat)
        taken.append(np.array(p.index))
    return sorted(chosen)
