"""The standard refinement ladder of the paper case, stored under ``meshes/ladder/``.

``disk_<h_um>um.vtu`` (annulus graded for Morley, :func:`meshes.annulus.standard_annulus`
with refine 4), ``disk_argyris_<h_um>um.vtu`` (graded for Argyris, refine 8) and
``base_<h_um>um.vtu`` (baseplate with the paper's foot patch) for the sizes in
:data:`SIZES` -- the meshes ``fem.build`` generates for ``fem.mesh_size = h``.  Any of them can be given as ``case.fem.mesh``.  Regenerate with
``python -m diskxval.meshes.ladder``.

Example
-------
>>> path = ladder_path("disk", 1.5e-3)
>>> path.name
'disk_1500um.vtu'
"""
from __future__ import annotations

import sys
from pathlib import Path

from .annulus import standard_annulus
from .check import write_mesh
from .rectangle import rectangle

LADDER_DIR = Path(__file__).with_name("ladder")
SIZES = (6e-3, 3e-3, 1.5e-3, 0.75e-3)  # [m]: each halves the last


REFINE = {"disk": 4.0, "disk_argyris": 8.0}


def ladder_path(kind: str, h: float) -> Path:
    """File of the ladder mesh ``kind`` (``"disk"``, ``"disk_argyris"`` or ``"base"``) of size h [m]."""
    return LADDER_DIR / f"{kind}_{round(h * 1e6)}um.vtu"


def write_ladder(case=None, folder: Path = LADDER_DIR) -> list[Path]:
    """Write the ladder meshes of a case (default: the paper case).

    Parameters
    ----------
    case : diskxval.Case, optional
    folder : Path

    Returns
    -------
    list of Path
    """
    from diskxval import load_case
    case = case or load_case("paper")
    d, b, j = case.disk, case.baseplate, case.joint
    out = []
    for h in SIZES:
        for kind, refine in REFINE.items():
            path = folder / ladder_path(kind, h).name
            write_mesh(path, *standard_annulus(d.a, d.b, h, refine=refine))
            out.append(path)
        path = folder / ladder_path("base", h).name
        write_mesh(path, *rectangle(b.La, b.Lb, h, foot=(j.xi, j.zeta, j.foot)))
        out.append(path)
    return out


if __name__ == "__main__":  # pragma: no cover
    for p in write_ladder():
        print(p, p.stat().st_size, file=sys.stdout)
