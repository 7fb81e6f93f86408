"""Independent scikit-fem Kirchhoff FE model of the disk / spindle / baseplate.

Never imports ``reduced`` or ``compare``.  See ``docs/fem.md``.

Example
-------
>>> import diskxval
>>> from diskxval import fem
>>> model = fem.build(diskxval.load_case("paper"), "disk")   # doctest: +SKIP
>>> modes = model.solve(speed_rpm=0.0)                        # doctest: +SKIP
>>> fem.export.write_vtu(modes, "disk.vtu")                   # doctest: +SKIP
"""
from . import export
from .model import FEModel, build

__all__ = ["build", "FEModel", "export"]
