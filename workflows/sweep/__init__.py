"""Design sweeps with both models and the trust map: where the reduced model can be trusted.

The application layer's one way to run many points: :func:`run_sweep` resolves every point of a
:class:`SweepDefinition` against a case, solves the reduced model everywhere and the FE where asked (one
Dask task per point), stores the records in a resumable Zarr store and returns a :class:`SweepResult`
(``.dataset``, ``.to_dict()``, ``.save()``, ``.plot()``).  It reaches the models through
``compare.models``; only the CLI and the reports import it.  See ``docs/sweeps.md``.

Example
-------
>>> from diskxval import load_case
>>> case = load_case("paper", ["fem.element=morley", "fem.mesh_size=4e-3"])
>>> d = SweepDefinition.from_specs(["disk.E=2e9,3e9"], fe="none")
>>> res = run_sweep(case, d, "disk", workers=0, n_modes=2)
>>> res.dataset["reduced_hz"].shape
(2, 2)
"""
from .definition import SweepDefinition, parse_param
from .embedded import EMBEDDED, embedded_sweep
from .engine import run_sweep
from .result import SweepResult

__all__ = ["SweepDefinition", "SweepResult", "run_sweep", "parse_param", "embedded_sweep", "EMBEDDED"]
