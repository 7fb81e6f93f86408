"""Measured modal data: the third ``Modes`` source beside ``reduced`` and ``fem``.

* :mod:`measured.uff`, :mod:`measured.csvio` -- read and write UFF (15, 2411, 55, 151, 164) and CSV tests;
* :mod:`measured.frf_uff`, :mod:`measured.frf_csv`, :mod:`measured.frf_data` -- hammer tests' FRFs: UFF 58 (ASCII,
  58b) and the FRF CSV, read into a ``MeasuredFRF`` (one fixed DOF, the roving points);
* :mod:`measured.frf_ident` -- their modes by sdypy-EMA: LSCF poles, the stable ones chosen automatically, LSFD
  residues; :mod:`measured.frf_overlay`, :mod:`measured.frf_plots` -- the test's and the models' FRFs at the
  test's DOFs (FRAC, CSAC, CSF), the stability diagram and the Bode overlay;
* :mod:`measured.geometry` -- the geometry TOML, rigid transform or named-point fit, part mapping;
* :mod:`measured.grid` -- the test DOFs as an observation grid, the test observer;
* :mod:`measured.source` -- :func:`load_test`: a file (modes, or FRFs identified first) -> ``Modes`` (model
  ``"test"``) + grid;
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
