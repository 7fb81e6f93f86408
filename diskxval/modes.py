"""``Modes``: the one result type both models return, and how it is built (the public face).

A model hands :func:`make_modes` its eigenvalues, its mass-normalised
displacement eigenvectors, an *observer* that maps its DOF vectors to
physical displacements, and the kinetic energy each part carries.  Then,
identically for every model:

* sorting by frequency;
* phase/sign normalisation on the *observed* field (the largest value on a fixed
  subset of the label grid made real positive), so two models are normalised by
  the same physical rule;
* labels read off the observed field: nodal diameters ``n`` (dominant
  circumferential harmonic), nodal circles ``s`` (sign changes of its radial
  profile, elastic part), plate half-waves from nodal lines, whirl (forward/backward travelling-wave content;
  ``forward+backward`` for an exactly repeated pair at speed) and the dominant
  part (largest kinetic-energy share).

The code lives in three modules, one idea each; every name is importable from here:

* :mod:`diskxval.mode_container` -- :class:`Modes` (numbers, shapes through the observer, JSON, table);
* :mod:`diskxval.mode_labels` -- :class:`ModeLabel`, the label grid and the labelling rules;
* :mod:`diskxval.mode_normalise` -- :func:`make_modes` / :func:`make_modes_many` (sorting, energy shares,
  phase normalisation, labels) and :func:`mass_normalise`.

Observed quantities (SI): disk ``w(r, theta)`` = absolute transverse
displacement of the disk mid-plane in the space-fixed frame (rigid hub motion
included); baseplate ``w(x, y)``; spindle ``(z, x, y, theta_x, theta_y)``.

Example
-------
>>> from diskxval.modes import ModeLabel
>>> lab = ModeLabel(2, 0, "forward", "disk", index=2)   # a second, distinct (0,2) forward wave
>>> lab.text, lab.to_dict()["label_repeat"]
('(0,2) disk forward #2', 2)
"""
from __future__ import annotations

from .mode_container import EDGE_TOL, PARTS, SPINDLE_DOFS, Modes, Observer
from .mode_labels import (BOTH_WHIRLS, LABEL_NR, LABEL_NT, MIX_DOMINANT, MIX_SECOND, PLATE_GRID, REFLECTED,
                          REPEAT_TOL, RIGID_HZ, WHIRL_MIN, ModeLabel, UnsupportedPlateWarning, disk_harmonics,
                          label_fields, label_grid, plate_half_waves, reflected_text, unique_labels)
from .mode_normalise import PHASE_POINTS_BASE, PHASE_POINTS_DISK, make_modes, make_modes_many, mass_normalise

__all__ = ["Modes", "Observer", "ModeLabel", "make_modes", "make_modes_many", "mass_normalise", "PARTS",
           "SPINDLE_DOFS", "EDGE_TOL", "REFLECTED", "reflected_text", "label_fields", "label_grid",
           "disk_harmonics", "unique_labels", "UnsupportedPlateWarning", "LABEL_NR", "LABEL_NT", "PLATE_GRID",
           "MIX_DOMINANT", "MIX_SECOND", "WHIRL_MIN", "RIGID_HZ", "REPEAT_TOL", "BOTH_WHIRLS", "plate_half_waves"]
