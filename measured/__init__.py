"""Measured modal data: the third ``Modes`` source beside ``reduced`` and ``fem``.

* :mod:`measured.uff`, :mod:`measured.csvio` -- read and write UFF (15, 2411, 55, 151, 164) and CSV tests;
* :mod:`measured.geometry` -- the geometry TOML, rigid transform or named-point fit, part mapping;
* :mod:`measured.grid` -- the test DOFs as an observation grid, the test observer;
* :mod:`measured.source` -- :func:`load_test`: a file -> ``Modes`` (model ``"test"``) + grid;
* :mod:`measured.correlation` -- test <-> model pairing, cross-MAC, AutoMAC;
* :mod:`measured.planning` -- model modes at points, default points, effective-independence sensors.

Never imports ``reduced`` or ``fem``: models come in as ``Modes``.

Example
-------
>>> SYNTHETIC.name
'synthetic.uff'
"""
from pathlib import Path

EXAMPLES = Path(__file__).with_name("examples")
#: the committed synthetic test (measured/examples/make_synthetic.py made it)
SYNTHETIC = EXAMPLES / "synthetic.uff"
