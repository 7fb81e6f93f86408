"""What one solved point is judged by: the band both models claim, and the axial-rocking coupling.

Both the sweep's point task (:mod:`workflows.sweep.point`) and the validation studies
(:mod:`workflows.studies`, which run their points through the sweep engine) need these two numbers.
They live here, below both, so that data flows one way: ``studies -> sweep -> compare``, and no sweep
module imports a study (the old function-level imports of ``studies`` from ``point`` were a circle).

Example
-------
>>> import numpy as np
>>> from types import SimpleNamespace
>>> coupling_measure(SimpleNamespace(energy=np.array([[0.1, 0.3, 0.6, 0.0], [0.9, 0.05, 0.05, 0.0]])))
0.3
"""
from __future__ import annotations

import numpy as np


def band_limit(modes_b, diameters: int, band_hz: float = 0.0) -> float:
    """Upper frequency [Hz] where both models claim to represent every mode.

    Below the FE's highest computed mode (less 5 %, so a pair is not cut),
    below the first FE mode with more nodal diameters than the reduced basis has,
    and below the case's band of interest ``compare.band_hz`` when it is set (> 0).

    Parameters
    ----------
    modes_b : diskxval.modes.Modes
        The reference (FE) modes.
    diameters : int or str
        Most nodal diameters of the reduced basis as built (``Modes.info["settings"]["diameters"]``);
        ``"auto"`` (a system without the disk, never sized): no limit.
    band_hz : float
        The case's band of interest (0: none).

    Returns
    -------
    float
    """
    f = modes_b.frequency_hz
    top = 0.95 * float(f.max())
    if band_hz > 0:
        top = min(top, band_hz)
    if not isinstance(diameters, int):
        diameters = 10**9
    beyond = [float(fi) for fi, lab in zip(f, modes_b.labels) if lab.n > diameters and lab.part == "disk"]
    return min([top] + [0.999 * fi for fi in beyond])  # strictly below the first mode the basis lacks


def coupling_measure(modes) -> float:
    """Largest ``min(axial share, rocking share)`` of kinetic energy over the modes: 0 when no mode mixes
    the two (the centred foot decouples them, the paper's pivot result); NaN for no mode.

    Parameters
    ----------
    modes : diskxval.modes.Modes
        Anything with ``energy``: per mode the kinetic-energy shares in ``diskxval.PARTS`` order
        (disk, rocking, axial, baseplate).

    Returns
    -------
    float
    """
    e = np.asarray(modes.energy)
    return float(np.max(np.minimum(e[:, 1], e[:, 2]))) if len(e) else float("nan")
