"""Per-process reuse of what does not change between sweep points (issue 11, item 6).

A sweep builds one model per point, but most sweep parameters leave the expensive *shapes* alone:

* the plate basis (1-D families, product ranking, static foot shapes ``T``) depends on the
  plate's sides, Poisson ratio and edges, the plate DOF count and the foot (position and size),
  not on ``E``, ``h`` or ``rho``: ``K_B`` is ``D`` times and ``M_B`` is ``rho h`` times a unit
  matrix (paper eqs. 2, 9), so a thickness or material sweep scales cached unit matrices;
* a 1-D function family depends on its two supports, its size and its knots in ``s = x / L``;
  its integrals scale exactly with ``L`` (``L``, ``1/L``, ``1/L^3``, ``1/L``), so a foot moving
  along ``x`` reuses the ``y`` family;
* the disk blocks depend on the disk and the disk settings only (not on the plate, the bearings
  or the speed).

Each cache is an LRU keyed on a tuple of exactly the fields its value depends on (a changed field is a
different key: a miss).  Sizes are 64 geometries (about 0.5 MB each): a grid sweep visits its points with
the last parameter fastest, so a map over 20 foot positions cycles through 20 plates at every row, and an
LRU smaller than the cycle would never hit.  Values are shared between models, so their arrays are made
read-only.  :func:`disabled` builds everything afresh (what the tests compare the cached results
with); :func:`clear` empties every cache.

The LRU itself and :func:`clear`, :func:`stats`, :func:`disabled` live in :mod:`diskxval.cache`, which
the FE model's caches use too (so these act on both models' caches); its docstring has the example.

Example
-------
>>> import diskxval.cache
>>> from diskxval.reduced import cache
>>> cache.LRU is diskxval.cache.LRU and cache.disabled is diskxval.cache.disabled
True
"""
from __future__ import annotations

from diskxval.cache import LRU, clear, disabled, frozen, memo, stats

__all__ = ["LRU", "clear", "disabled", "frozen", "memo", "stats"]
