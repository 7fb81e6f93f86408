"""The words and numbers of the validation report: default tolerances, number formats, the case in a phrase.

Shared by the steps (:mod:`diskxval.workflows.validate_steps`) and the command (:mod:`diskxval.workflows.validate`).
"""
from __future__ import annotations

import math

from diskxval.case import Case

#: default tolerances; a case's ``[checks]`` table overrides any of them
DEFAULT_CHECKS = {
    "at_rest_error_pct": 1.0,      # reduced vs FE, every paired mode in band, %
    "at_rest_mac": 0.1,            # 1 - smallest MAC of an in-band pair
    "unpaired": 0,                 # in-band modes left unpaired (a count: 0 required)
    "exact_reduced_pct": 0.05,     # reduced disk vs exact Bessel annulus, %
    "exact_fem_pct": 0.5,          # FE disk vs exact Bessel annulus, %
    "paper_fit_pct": 1.0,          # paper-fit reading vs the paper's Analytical column, %
    "campbell_error_pct": 2.0,     # reduced vs FE tracked branches over the sweep, %
    "thick_base_pct": 0.5,         # thickest plate vs rigid base, %
    "pivot_coupling": 1e-6,        # min(axial, rocking) energy share with a centre foot
    "fem_order": 0.5,              # |observed Morley order - 2|
    "image_mismatch": 0,           # images whose read-back nodal count differs from the label (a count)
    "frf_peak_pct": 1.0,           # head receptance: reduced vs FE peak frequencies in band, %
    "frf_frac": 0.1,               # head receptance: 1 - FRAC of reduced vs FE over the band
    # only with a modal test (--test, [measured] test): the reduced model judged against the measurement
    "test_reduced_pct": 5.0,       # |reduced - test| / test over the paired test modes in band, %
    "test_mac": 0.1,               # 1 - smallest MAC of a test-reduced pair on the test DOFs
    "test_unpaired": 0,            # test modes in band without a reduced partner (a count: 0 required)
}


def tolerance(case: Case, name: str) -> float:
    return float(case.checks.get(name, DEFAULT_CHECKS[name]))


def fmt_value(x, spec=".2f"):
    return "-" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, spec)


def signed_text(x, digits=2) -> str:
    """Signed number without a negative zero; ``-`` for a missing value."""
    from diskxval.compare.tables import no_negative_zero
    return "-" if x is None or not math.isfinite(x) else no_negative_zero(f"{x:+.{digits}f}")


def mm_text(x) -> str:
    return f"{x * 1e3:g} mm"


def foot_text(case) -> str:
    """The foot in words: a point, or a square patch of given side, and where.

    Example
    -------
    >>> from diskxval.case import load_case
    >>> foot_text(load_case("paper-fit"))
    'a point foot at (xi, zeta) = (26.5, 26.5) mm'
    """
    j = case.joint
    what = "a point foot" if j.foot == 0 else f"a {mm_text(j.foot)} square foot"
    return f"{what} at (xi, zeta) = ({j.xi * 1e3:g}, {j.zeta * 1e3:g}) mm"


def settings_text(case, model: str = "both", system: str = "full") -> str:
    """The model settings a table or figure used, in one phrase (``"auto"`` sizes as chosen for ``system``)."""
    from diskxval.band import BAND_MARGIN, is_auto
    from diskxval.reduced import choose_sizes
    from diskxval.compare.models import fe_modal_baseplate
    sized = fe_modal_baseplate(case, system)
    sizes = choose_sizes(sized, system)
    r, f = sizes.apply(sized).reduced, case.fem
    auto = lambda k: " (auto)" if k in sizes.chosen else ""
    plate = (f"a modal baseplate of the FE's own modes{' + residual flexibility' if r.residual else ''}: the "
             "comparison checks the coupling and the truncation, not the plate model" if r.plate == "modal"
             else f"{r.plate_basis} basis")
    red = (f"reduced: n = 0..{r.diameters}{auto('diameters')}, {r.radial}{auto('radial')} radial "
           f"function{'s' if r.radial != 1 else ''} per n, {r.plate_modes}{auto('plate_modes')} plate modes "
           f"({plate})")
    count = (f"every mode to {case.compare.band_hz * (1 + BAND_MARGIN):g} Hz (auto)" if is_auto(f.n_modes)
             else f"{f.n_modes} modes")
    fe = f"FE: {f.element}, mesh {mm_text(f.mesh_size)}, {count}"
    parts = {"reduced": [red], "fem": [fe], "both": [red, fe]}[model]
    return "; ".join(parts) + f"; {plate_text(case.baseplate)}, {foot_text(case)}"


def plate_text(p) -> str:
    """The baseplate's supports in words: the rectangle's edge letters, or a general plate's parts.

    Example
    -------
    >>> from diskxval import load_case
    >>> plate_text(load_case("paper").baseplate)
    'edges CCCC (x=0, y=0, x=La, y=Lb)'
    """
    if p.shape == "rectangle":
        return f"edges {p.edges} (x=0, y=0, x=La, y=Lb)"
    from diskxval.plate_geometry import plate_area
    count = lambda n, what: f"{n} {what}{'s' if n != 1 else ''}"
    if p.shape == "mesh":
        import os
        return (f"a baseplate from the mesh file {os.path.basename(p.mesh)} ({plate_area(p) * 1e4:.4g} cm^2) with "
                f"{count(len(p.regions), 'region')} and {count(len(p.supports), 'support')}")
    return (f"a general baseplate of {plate_area(p) * 1e4:.4g} cm^2 with {count(len(p.holes), 'hole')}, "
            f"{count(len(p.regions), 'region')} and {count(len(p.supports), 'support')}")


def reference_intro(case) -> str:
    from diskxval.compare.tables import reference_source
    ref = case.reference
    if not ref.get("rows"):
        return "The case carries no reference rows: no published values are compared."
    src = reference_source(ref)
    cols = [c for c in ("analytical", "fem", "experiment") if any(r.get(c) is not None for r in ref["rows"])]
    conds = ref.get("conditions", {})
    cond = (" where the case meets their conditions (" + ", ".join(f"{k} = {v}" for k, v in conds.items()) + ")"
            if conds else "")
    return (f"The {src}'s {', '.join(cols)} values are attached to the matching rows{cond} by one rule: same "
            f"(n, s) or plate (m, n), within freq_tol = {case.compare.freq_tol:g}, one-to-one (docs/compare.md).")
