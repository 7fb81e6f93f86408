"""The application layer: what a user runs.

``reduced/`` and ``fem/`` build models from a ``Case``; ``compare/`` correlates
their ``Modes`` (MAC, pairing, tables, tracking).  This package runs studies on
top of both: Campbell sweeps, convergence studies, ``validate`` and its report,
mode-shape images, and the ``diskxval`` command line.  Nothing below it imports
it: data flows case -> model -> modes -> comparison -> workflows -> report.
"""
