"""Richardson extrapolation over a mesh ladder (the project's one implementation).

``workflows.convergence.richardson`` applies it to any ladder (meshes or mode
counts, any refinement ratio and observed order).

On the standard annulus meshes the Argyris error is dominated by the
polygonal circles and behaves like C h^2 (tests/test_fem_convergence.py), so
two meshes h and h/2 give ``f = (4 f_{h/2} - f_h) / 3`` with the h^2 term removed.

Example
-------
>>> import numpy as np
>>> richardson(np.array([1.04]), np.array([1.01])).round(12).tolist()
[1.0]
"""
from __future__ import annotations

import numpy as np


def richardson(coarse, fine, ratio: float = 2.0, order: float = 2.0) -> np.ndarray:
    """Extrapolate sorted frequencies from two meshes whose sizes differ by ``ratio``.

    Parameters
    ----------
    coarse, fine : array_like
        The same modes (same order) on the coarse and the fine mesh.
    ratio : float
        h_coarse / h_fine.
    order : float
        Convergence order of the error being removed.

    Returns
    -------
    ndarray
    """
    c, f = np.asarray(coarse, float), np.asarray(fine, float)
    q = ratio**order
    return (q * f - c) / (q - 1)
