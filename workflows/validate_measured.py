"""A modal test inside ``diskxval validate``: the test read first, correlated with the at-rest modes, reported.

The case's ``[measured]`` section (``test``, ``system``, ``geometry``, ``weighting``; ``--test FILE`` on
the command line) names a UFF or CSV test.  :func:`load` reads and maps it before any model is built,
so a bad file stops ``validate`` with exit 2 and nothing written.  In the at-rest step the test is
paired (:func:`measured.correlation.correlate`, on the test DOFs) with the *same* reduced and FE
``Modes`` the at-rest table of its system was built from, so :func:`fill_rows` can put each test
frequency into the row of the mode it paired with by MAC (not by label).  :func:`section` is the
report section: the test-analysis table, cross-MAC and AutoMAC figures, unpaired modes, the
``test`` findings (:func:`workflows.findings.test_findings`) and three checks on the reduced model.

Example
-------
>>> from diskxval.case import load_case
>>> from diskxval.measured import SYNTHETIC
>>> case = with_test(load_case("paper"), SYNTHETIC)
>>> test = load(case)
>>> test.modes.system, len(test.modes), load(load_case("paper")) is None
('full', 13, True)
"""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

from diskxval.errors import CaseError

from .report import Check, Section, Table

#: names of the figures the section writes into the report folder
FIGURES = {"reduced": "test_mac_reduced.png", "fem": "test_mac_fem.png", "automac": "test_automac.png"}


def with_test(case, path, system: str | None = None):
    """``case`` with ``measured.test = path`` (and ``measured.system``): what ``validate --test`` does.

    Parameters
    ----------
    case : Case
    path : str or Path or None
        ``None`` leaves the case as it is.
    system : str, optional
        The system the test measured (default: the case's ``measured.system``, ``full``).

    Returns
    -------
    Case
    """
    if path is None and system is None:
        return case
    m = case.measured
    if path is None and not m.test:
        raise CaseError(f"--test-system {system}: given without a test (--test FILE or measured.test)")
    return dataclasses.replace(case, measured=dataclasses.replace(
        m, test=str(path) if path is not None else m.test,
        system=case.check_system(system) if system is not None else m.system))


def load(case):
    """The case's test mapped onto ``measured.system`` (a :class:`measured.source.TestSet`), or None.

    Raises
    ------
    CaseError
        One line: a missing or unreadable file, a bad geometry TOML, no point on the system, a test
        spinning (``validate`` compares at rest), or a geometry given without a test.
    """
    from diskxval.measured.source import load_test
    m = case.measured
    if not m.test:
        if m.geometry:
            raise CaseError(f"measured.geometry = {m.geometry!r}: given without measured.test (the test file)")
        return None
    if not Path(m.test).is_file():
        raise CaseError(f"measured.test = {m.test!r}: no such file (a UFF .uff/.unv/.uf or CSV modal test)")
    if m.geometry and not Path(m.geometry).is_file():
        raise CaseError(f"measured.geometry = {m.geometry!r}: no such file (the test's geometry TOML)")
    test = load_test(m.test, case, m.system, m.geometry or None, m.weighting)
    if test.modes.speed_rpm != 0:
        raise CaseError(f"{test.geometry.source}: speed_rpm = {test.modes.speed_rpm:g}: validate compares a test "
                        "at rest (0 rpm); correlate a test at speed with `diskxval correlate`")
    return test


def correlate_at_rest(test, at_rest, case):
    """The test paired with the at-rest comparison's own reduced (``a``) and FE (``b``) modes."""
    from diskxval.measured.correlation import correlate
    cmp = at_rest.comparison
    return correlate(test, {"reduced": cmp.modes_a, "fem": cmp.modes_b}, case)


def fill_rows(rows: list, cor) -> int:
    """Put the test frequency (``test``) and ``(reduced - test)/test`` (``test_error_pct``) into at-rest rows.

    Returns
    -------
    int
        Rows that received a test frequency.
    """
    from diskxval.measured.correlation import fill_experiment
    n = fill_experiment(rows, cor, "reduced", "fem", column="test")
    for r in rows:
        t = r.get("test")
        r["test_error_pct"] = (100 * (r["f_a"] - t) / t if t is not None and r.get("f_a") is not None else None)
    return n


def _signed(x, digits=2) -> str:
    from diskxval.compare.tables import no_negative_zero
    return "-" if x is None or not math.isfinite(x) else no_negative_zero(f"{x:+.{digits}f}")


def check_values(cor, band_hz: float) -> dict:
    """Numbers of the three checks: test modes up to ``band_hz`` against their reduced partners.

    Returns
    -------
    dict
        ``n_test`` (test modes in band), ``n_pairs``, ``max_abs_error_pct`` (NaN without a pair),
        ``worst_error_pct`` (signed), ``min_mac`` (NaN without a pair), ``unpaired`` (test indices in
        band without a reduced partner).
    """
    from diskxval.measured.correlation import error_pct
    red = cor.comparisons["reduced"]
    ft = cor.test.modes.frequency_hz
    inband = [i for i in range(len(ft)) if ft[i] <= band_hz]
    pairs = [p for p in red.pairs if p.a_index in inband]
    errs = [error_pct(p, red.modes_a) for p in pairs]  # against the measured frequency
    paired = {p.a_index for p in pairs}
    return {"n_test": len(inband), "n_pairs": len(pairs),
            "max_abs_error_pct": max((abs(e) for e in errs), default=float("nan")),
            "worst_error_pct": max(errs, key=abs) if errs else None,
            "min_mac": min((p.mac for p in pairs), default=float("nan")),
            "unpaired": [i for i in inband if i not in paired]}


def _automac_text(cor) -> str:
    a = cor.automac
    t = cor.test.modes
    if len(t) < 2:
        return "The test has one mode: no AutoMAC off-diagonal."
    off = a - np.diag(np.diag(a))
    i, j = np.unravel_index(int(np.argmax(off)), off.shape)
    i, j = sorted((int(i), int(j)))
    ids = t.info["mode_ids"]
    return (f"Test AutoMAC (the test's modes against each other on its DOFs): largest off-diagonal "
            f"{off[i, j]:.3f}, between the test modes at {t.frequency_hz[i]:.1f} Hz and {t.frequency_hz[j]:.1f} Hz "
            f"(file modes {ids[i]} and {ids[j]}); near 1 these sensors could not tell the two apart.")


def section(case, cor, at_rest, folder, tolerance) -> tuple:
    """The report section of the test, its figures written into ``folder``, and its results.

    Parameters
    ----------
    case : Case
    cor : measured.correlation.Correlation
        From :func:`correlate_at_rest`.
    at_rest : workflows.studies.AtRest
        The test system's at-rest result (its ``band_hz`` bounds the checks).
    folder : Path
        Report staging folder.
    tolerance : callable
        ``tolerance(case, name)`` (``workflows.validate.tolerance``).

    Returns
    -------
    (Section, dict)
        The dict is ``results["test_correlation"]``: :meth:`Correlation.to_dict`, ``band_hz``,
        ``checks`` (:func:`check_values`) and ``findings``.
    """
    from . import findings as fnd
    from .correlate import mac_figures
    data = cor.to_dict()
    s, system, band = data["test"], data["system"], at_rest.band_hz
    sec = Section(f"Modal test vs both models: {Path(s['file']).name} (system {system}, at rest)")
    found = fnd.test_findings(cor, band)
    by_part = s["dofs_by_part"]
    left = (f" Points left out: on no part {s['unmapped_points'] or 'none'}; on parts outside system {system} "
            f"{s['off_system_points'] or 'none'}." if s["unmapped_points"] or s["off_system_points"] else "")
    miss_t = [u for n in cor.comparisons for u in data[n]["unpaired"] if u["side"] == "test"]
    miss_m = [u for n in cor.comparisons for u in data[n]["unpaired"] if u["side"] == "model"]
    gates = cor.comparisons["reduced"].settings
    sec.text = (f"Test `{s['file']}` ({s['format']}, {s['units']}): {s['nodes']} nodes, {s['dofs']} DOFs (disk "
                f"{by_part['disk']}, baseplate {by_part['base']}, spindle {by_part['spindle']}), {len(s['modes'])} "
                f"modes.{left} Each test mode is paired with the reduced and the FE modes of the at-rest table of "
                f"system {system} on the test DOFs ({cor.test.grid.weighting} weights), by the rule that pairs the two "
                f"models (repeated modes as subspaces, Hungarian assignment; MAC >= {gates['mac_floor']:g}, "
                f"relative frequency gap <= {gates['freq_tol']:g}). Errors are (model - test)/test: positive = the "
                f"model over-predicts. The at-rest table of system {system} shows each row's paired test frequency "
                "in its 'test exp.' column (paired by MAC, not by label).\n\n" + _automac_text(cor) + "\n\n"
                + (f"Test modes without a partner: {len(miss_t)} (listed below)." if miss_t else
                   "Every test mode has a partner in both models.")
                + (f" Model modes in the test's band that the test did not find: {len(miss_m)} (listed below; a test "
                   "need not excite or see every mode, so they are reported, not checked)." if miss_m else "")
                + ("\n\n" + "\n\n".join(fnd.summarise(found)) if found else ""))
    title, heads, cells = cor.cells(long_heads=True)
    sec.tables.append(Table(heads, cells, caption=title))
    if miss_t or miss_m:
        sec.tables.append(Table(["model", "unpaired", "mode", "frequency [Hz]", "label", "best MAC", "reason"],
                                [[n, u["side"], (f"test #{u['index']} (file mode {u['test_mode_id']})"
                                                 if u["side"] == "test" else f"{n} #{u['index']}"),
                                  f"{u['frequency_hz']:.2f}", u["label"],
                                  "-" if u["best_mac"] is None else f"{u['best_mac']:.3f}", u["reason"]]
                                 for n in cor.comparisons for u in data[n]["unpaired"]],
                                caption="modes without a partner in the test's band (test side: a measured mode no "
                                        "model mode matches; model side: a mode the test did not find)"))
    mac_figures(cor, data, folder, FIGURES)
    ft = cor.test.modes.frequency_hz
    for name in cor.comparisons:
        sec.figures.append((FIGURES[name], f"cross-MAC of the {len(ft)} test modes against the {name} modes up to "
                            f"1.25 x the test's highest frequency, on the test DOFs (raw MAC, before repeated "
                            "pairs are combined)"))
    sec.figures.append((FIGURES["automac"], "test AutoMAC on its DOFs: off-diagonal values near 1 mean the "
                        "sensors cannot tell two modes apart"))
    v = check_values(cor, band)
    tol_un = tolerance(case, "test_unpaired")
    sec.checks += [
        Check(f"{system}: reduced vs test frequency", f"largest |reduced - test| / test over {v['n_pairs']} test "
              f"modes paired in band <= {band:.0f} Hz (signed worst {_signed(v['worst_error_pct'])} %)",
              v["max_abs_error_pct"], tolerance(case, "test_reduced_pct"), "%"),
        Check(f"{system}: reduced vs test shape", "1 - smallest MAC of a test-reduced pair on the test DOFs",
              1 - v["min_mac"], tolerance(case, "test_mac")),
        Check(f"{system}: every test mode paired", f"count: {len(v['unpaired'])} of {v['n_test']} test modes in band "
              f"without a reduced partner, required {tol_un:g}", float(len(v["unpaired"])), tol_un, "modes"),
    ]
    return sec, {**data, "band_hz": band, "checks": v, "findings": found}
