"""validate's ``animations`` step: the travelling waves of the lowest forward/backward disk pair at the operating
speed, reduced and FE side by side, as GIFs in the report (issue 25, part 3).

The frames are made and checked by :func:`workflows.animate.report_animations`: the pattern of a wave with ``n``
nodal diameters must turn by ``+360/n`` degrees per period with the spin (forward) or ``-360/n`` against it
(backward), measured on the rendered fields; a reversed direction fails the check.
"""
from __future__ import annotations

from .report import Check, Section

#: frames per period in the report's GIFs: the issue's minimum, so the step stays a few seconds per wave
REPORT_FRAMES = 24
#: the GIFs' window relative to the still images' (1200 x 1000 for a pair): 900 x 750, still 1.6 times the
#: report's 560 px display width; the fonts and line widths shrink with the window (animate_render._px), so shown
#: in the report the frames look as the full-size ones. Software GL renders, and the GIF is quantised and encoded,
#: in time ~ pixels: the step's CPU 7.5-8.8 -> 6.6-7.8 s on the paper drive (docs/validate.md, Benchmark)
REPORT_SCALE = 0.75


def step_animations(case, progress, folder, state):
    from .animate import report_animations
    from .png_writer import background_writes
    rpm = float(case.speeds.operating)
    with background_writes():  # the first wave's GIF is encoded while the second's frames render (the same bytes)
        rep = report_animations(case, folder, rpm, progress, frames=REPORT_FRAMES, readback=False,
                                scale=REPORT_SCALE)
    sec = Section(f"Travelling waves at the operating speed ({rpm:g} rpm, space-fixed frame)")
    sec.figures += list(rep["figures"])
    sec.checks += [Check(c["name"], c["description"], float(c["value"]), float(c["tolerance"]), c.get("unit", ""))
                   for c in rep["checks"]]
    sec.text = (rep["note"] or
                "The lowest forward and backward disk waves (n >= 1) of the full system, reduced (left) and FE "
                f"(right), paired by MAC, one period in {REPORT_FRAMES} frames: w = Re(phi e^(i w t)) with each "
                "complex mode's own phase. The check measures, on the fields drawn, how far the pattern's n-th "
                "angular harmonic turns per period: +360/n degrees with the spin for a forward wave, -360/n against "
                "it for a backward one (docs/images.md, Animations).")
    results = {"animations": {"speed_rpm": rpm, "modes": rep["modes"], "note": rep["note"],
                              "measurements": rep["measurements"], "figures": [p for p, _ in rep["figures"]]}}
    return [sec], results
