"""Draw a general baseplate's gmsh mesh with its regions, holes, foot patch and supports (a PNG for the docs).

Usage::

    python tools/draw_baseplate.py hdd35-cast docs/img/hdd35-cast.png
"""
from __future__ import annotations

import sys

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle

from diskxval import load_case
from diskxval.fem.geometry import BOUNDARY_REFINE
from diskxval.meshes.outline import outline_mesh


def draw(case_name: str, path: str) -> None:
    case = load_case(case_name)
    p, j = case.baseplate, case.joint
    m = outline_mesh(p, j, case.fem.mesh_size, curve_refine=BOUNDARY_REFINE[case.fem.element])
    fig = Figure(figsize=(5.2, 7.0), dpi=120)
    ax = fig.add_subplot()
    x, y = m.p * 1e3
    colours = np.where(m.region >= 0, 0.45, 0.08)   # Greys: 0 white, 1 black
    ax.tripcolor(x, y, m.t.T, facecolors=colours, cmap="Greys", vmin=0, vmax=1, edgecolors="0.55", linewidth=0.3)
    a = j.foot / 2 * 1e3
    ax.add_patch(Rectangle((j.xi * 1e3 - a, j.zeta * 1e3 - a), 2 * a, 2 * a, fill=False, ec="tab:blue", lw=1.5,
                           label=f"foot patch ({j.foot * 1e3:g} mm)"))
    pts = [s for s in p.supports if s.kind == "point"]
    if pts:
        ax.plot([s.at[0] * 1e3 for s in pts], [s.at[1] * 1e3 for s in pts], "v", color="tab:red", ms=8,
                label=f"screws ({len(pts)}, kz = {pts[0].kz:g} N/m)" if not np.isnan(pts[0].kz) else "point supports")
    for k, reg in enumerate(p.regions):
        ax.plot([], [], "s", color="0.55", ms=8, label=f"region {k}: h = {reg.h * 1e3:g} mm")
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_title(f"{case.name}: {m.t.shape[1]} cells (gmsh), h = {case.fem.mesh_size * 1e3:g} mm "
                 f"(plate {p.h * 1e3:g} mm)", fontsize=9)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.08), fontsize=8, ncol=1, frameon=False)
    fig.tight_layout()
    fig.savefig(path)


if __name__ == "__main__":
    draw(sys.argv[1], sys.argv[2])
