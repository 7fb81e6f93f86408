"""Model updating (``diskxval fit``): calibrate parameters to a test, the FE model or a paper column.

Modules, one idea each: :mod:`~workflows.fit.params` (free parameters and bounds),
:mod:`~workflows.fit.targets` (what is matched, pairing), :mod:`~workflows.fit.residuals` (the
residual vector and its Jacobian), :mod:`~workflows.fit.sensitivity` (eigenvalue derivatives,
identifiability), :mod:`~workflows.fit.solve` (multi-start least squares, uncertainty),
:mod:`~workflows.fit.report` (tables, plots, files), :mod:`~workflows.fit.cli` (the command).
See ``docs/fit.md``.
"""
