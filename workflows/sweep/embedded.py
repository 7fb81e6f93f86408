"""The paper's design questions as ready-made sweeps.

* ``thickness`` -- baseplate thickness (the paper's Fig. 5): where does the flexible base stop mattering,
  and where does the reduced model of it stop agreeing with the FE?
* ``pivot`` -- the foot moved from the plate centre toward the corner along the diagonal: the centred
  foot decouples axial and rocking motion; off centre they mix.
* ``bearing`` -- axial and tilt bearing stiffness, a decade either side of the paper's values (2-D).

Example
-------
>>> d, system = embedded_sweep("pivot")
>>> system, d.dims, d.shape
('full', ('joint.diagonal',), (7,))
"""
from __future__ import annotations

from diskxval.case import CaseError

from .definition import SweepDefinition

EMBEDDED = {
    "thickness": (["baseplate.h=log:0.3e-3:5e-3:9"], "full",
                  "baseplate thickness 0.3-5 mm, log grid (paper Fig. 5)"),
    "pivot": (["joint.diagonal=0:0.9:7"], "full", "foot from the plate centre (0) to 90 % of the way to the corner"),
    "bearing": (["rotor.kz=log:6.27e5:6.27e7:5", "rotor.ktheta=log:2.57:257:5"], "full",
                "axial x tilt bearing stiffness, a decade either side of the paper's"),
}


def embedded_sweep(name: str, fe: str = "all") -> tuple:
    """``(SweepDefinition, system)`` of an embedded sweep.

    Raises
    ------
    CaseError
        Unknown name.
    """
    if name not in EMBEDDED:
        raise CaseError(f"--embedded = {name!r}: expected one of {', '.join(EMBEDDED)}")
    specs, system, _ = EMBEDDED[name]
    return SweepDefinition.from_specs(specs, fe=fe), system
