"""validate's ``frf`` step: the head's receptance to a force on the baseplate, reduced vs FE, at rest and at the
operating speed (issue 24, part 3).

A drive engineer reads disk run-out at the head: two models that agree on frequencies can disagree on it (shapes
at the head, truncation).  The step computes the full system's receptance from a baseplate point to the disk's
``w`` at the head position (space-fixed), with the case's ``[damping]``, on a log-spaced grid over the band, by
both models' modal routes (``diskxval.compare.frf``), and checks the FRAC over the band and the FE's peaks against
the reduced model's (frequencies refined between grid lines, :func:`diskxval.compare.frf_metrics.peak_frequency`).
"""
from __future__ import annotations

import numpy as np

from diskxval.solve_pool import ordered_map

from .report import Check, Section, Table
from .validate_text import settings_text, signed_text, tolerance

#: frequency lines of the step's grid (log-spaced over the band: 0.23 % apart, ~9 lines per half-power bandwidth
#: at 1 % damping)
LINES = 2000
#: the head sits at this share of the disk's span from the clamp (the outer data zone)
HEAD_SHARE = 0.8


def head_station(case) -> str:
    """The disk's ``w`` at the head: ``r = a + 0.8 (b - a)``, ``theta = 0`` (space-fixed)."""
    d = case.disk
    return f"disk:{d.a + HEAD_SHARE * (d.b - d.a):.6g},0"


def plate_station(case) -> str:
    """A baseplate point for the force: on a 7 x 7 grid over the plate's box (15-85 %), on the plate and off every
    point support, the one farthest from the foot (the plate's own motion, not the joint's)."""
    from diskxval.plate_geometry import on_plate, plate_box
    x0, y0, x1, y1 = plate_box(case.baseplate)
    s = np.linspace(0.15, 0.85, 7)
    X, Y = np.meshgrid(x0 + s * (x1 - x0), y0 + s * (y1 - y0))
    X, Y = X.ravel(), Y.ravel()
    ok = on_plate(case.baseplate, X, Y)
    size = max(x1 - x0, y1 - y0)
    for sup in getattr(case.baseplate, "supports", ()) or ():
        at = getattr(sup, "at", None)
        if at is not None and len(at) == 2:
            ok &= np.hypot(X - at[0], Y - at[1]) > 0.1 * size
    dist = np.where(ok, np.hypot(X - case.joint.xi, Y - case.joint.zeta), -1.0)
    k = int(np.argmax(dist))
    return f"base:{X[k]:.6g},{Y[k]:.6g}"


def frequencies(case) -> np.ndarray:
    """:data:`LINES` log-spaced lines from a hundredth of the band to the band [Hz]."""
    band = case.compare.band_hz
    return np.geomspace(band / 100, band, LINES)


def _rows(comparison, names) -> list:
    rows = []
    for p in comparison[0]["pairs"][0]["peaks"]:
        fe, red = p["ref_frequency_hz"], p["frequency_hz"]
        rows.append([f"{fe:.1f}", names.get(round(fe, 6), ""), "-" if red is None else f"{red:.1f}",
                     signed_text(p["frequency_error_pct"], 3), "-" if red is None else f"{p['amplitude_ratio']:.3f}"])
    return rows


def step_frf(case, progress, folder, state):
    from diskxval.compare.models import build_model
    from diskxval.receptance import damping_of
    from .frf import run_frf
    head, force = head_station(case), plate_station(case)
    f = frequencies(case)
    damping = damping_of(case.damping)
    sec = Section("Forced response: the head's receptance to a baseplate force, reduced vs FE")
    results = {}
    speeds = (0.0, float(case.speeds.operating))
    # built once for both speeds: the FE's rest-mode basis serves both projections
    built = {m: build_model(case, "full", m, progress, list(speeds)) for m in ("reduced", "fem")}

    def response(rpm):
        with progress.step(f"frf: full system at {rpm:g} rpm, {f.size} lines, both models"):
            return run_frf(case, "full", "both", rpm, [force], [head], f, damping, progress=progress, built=built)
    # the two speeds are independent: side by side where validate lends a core (diskxval.solve_pool)
    for rpm, res in zip(speeds, ordered_map(response, speeds)):
        cmp = res.comparison()
        pair = cmp[0]["pairs"][0]
        fe_peaks = res.peaks["fem"][(res.first.output.values[0], res.first.input.values[0])]
        names = {round(q["frequency_hz"], 6): q["mode"] for q in fe_peaks}
        # the named peaks are on the grid; the comparison's are refined: name each by the nearest grid peak
        grid = np.array(sorted(names)) if names else np.array([])
        named = {round(p["ref_frequency_hz"], 6): names[grid[np.argmin(np.abs(grid - p["ref_frequency_hz"]))]]
                 for p in pair["peaks"]} if grid.size else {}
        stem = f"frf_head_{rpm:.0f}rpm"
        fig = res.plot()
        fig.savefig(folder / f"{stem}.png", dpi=110)
        errs = [abs(p["frequency_error_pct"]) if p["frequency_error_pct"] is not None else float("inf")
                for p in pair["peaks"]]
        worst = max(errs, default=0.0)
        results[f"{rpm:g}"] = {"input": force, "output": head, "frac": pair["frac"], "peaks": pair["peaks"],
                               "csf_min": cmp[0]["csf_min"]}
        sec.figures.append((f"{stem}.png", f"receptance {head} / {force} at {rpm:g} rpm ({settings_text(case)}; "
                            f"{damping.text}): reduced (solid) and FE (dashed), peaks named by each model's modes"))
        sec.tables.append(Table(["FE peak [Hz]", "FE mode", "reduced peak [Hz]", "(reduced - FE)/FE [%]",
                                 "amplitude ratio reduced/FE"], _rows(cmp, named),
                                caption=f"{rpm:g} rpm: FRAC {pair['frac']:.4f} over {f[0]:g}-{f[-1]:g} Hz"))
        sec.checks.append(Check(f"FRF at {rpm:g} rpm: FRAC", f"1 - FRAC of the head receptance over the band "
                                f"({f.size} lines)", 1 - pair["frac"], tolerance(case, "frf_frac")))
        sec.checks.append(Check(f"FRF at {rpm:g} rpm: peak frequencies", f"largest |reduced - FE| / FE over "
                                f"{len(errs)} FE peaks (an FE peak without a reduced partner fails)", worst,
                                tolerance(case, "frf_peak_pct"), "%"))
    sec.text = (f"The full system's receptance from a force at {force} (m, on the plate, far from the foot) to the "
                f"disk's w at the head, {head} (r [m], theta [rad], space-fixed), at rest and at the operating "
                f"speed {case.speeds.operating:g} rpm (speeds.operating), with the case's [damping] ({damping.text}), "
                f"on {f.size} log-spaced lines: both models by complex-mode superposition (the reduced model's "
                "every mode; the FE projected on its rest modes to twice the band, their spin corrections and the "
                "force's static response: docs/forced.md). FRAC = |sum a b*|^2 / (sum |a|^2 sum |b|^2); peak "
                "frequencies refined between the grid lines by a parabola through log |H|.")
    return [sec], {"frf": results}
