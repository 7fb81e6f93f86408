"""The commands as Python functions: ``import diskxval as dx; dx.campbell("paper", "full", "both")``.

Each function has its command's name, options (``--speed`` is ``speed_rpm``, ``--set`` is ``overrides``) and
defaults, runs the same checks (a bad value raises :class:`~diskxval.CaseError` with the command's one-line
message), does the command's work and returns a frozen result: ``to_dict()``, ``to_json()`` (the command's
``--json`` output, byte for byte), ``to_dataframe()`` or ``to_xarray()``, ``save(folder)`` (the files the command
writes), ``plot()`` (a matplotlib figure), ``summary()`` (what the command prints) and a notebook view.  The
command line is a thin layer over these (:mod:`diskxval.workflows.commands`).  Nothing is written unless asked
(``save``, or the ``out`` of ``sweep`` and ``validate``, which write as they run); no progress is shown unless
``progress=True`` (or a :class:`~diskxval.progress.Progress`).  ``case`` is a :class:`~diskxval.Case`, an embedded
case's name or a TOML path.  docs/api.md lists every function (generated from these docstrings).

Example
-------
>>> import diskxval as dx
>>> r = dx.campbell("paper-fit", "disk", speeds="0:3000:3")
>>> r.to_xarray()["frequency_hz_reduced"].shape[1], r.summary().startswith("reduced: ")
(3, True)
"""
from __future__ import annotations

import dataclasses
from pathlib import Path

from diskxval.errors import CaseError

from .args import check_input, check_sizes
from .options import (converge_plan, load, models_of, parse_steps, progress_of, shock_inputs, speed_values,
                      sweep_definition, unbalance_inputs)
from .results import CompareResult, ConvergeResult, ModesResult, SweepOutcome, ValidateResult, default_band_hz
from .validate_text import tolerance

__all__ = ["modes", "compare", "campbell", "converge", "sweep", "correlate", "fit", "validate", "frf", "unbalance",
           "shock", "load"]


def modes(case="paper", system="full", model="reduced", speed_rpm=0.0, *, fmax=None, count=30, vtu=None,
          overrides=(), max_dofs=None, progress=False) -> ModesResult:
    """Natural frequencies and labelled modes of one model at one speed (``diskxval modes``).

    Parameters
    ----------
    case : Case or str or Path
    system : str
        ``disk``, ``base``, ``rotor`` or ``full``.
    model : str
        ``reduced`` or ``fem``.
    speed_rpm : float
    fmax : float, optional
        List modes up to this frequency [Hz] (default: the case's ``compare.band_hz``, else 10 kHz).
    count : int
        List at most this many (the JSON holds every mode).
    vtu : str or Path, optional
        (FE) also write the mode shapes to this ``.vtu`` file (its folder must exist).
    overrides, max_dofs, progress
        ``--set``, ``--max-dofs``, progress on stderr (see the module).

    Returns
    -------
    ModesResult

    Example
    -------
    >>> import diskxval as dx
    >>> r = dx.modes("paper-fit", "rotor")
    >>> round(r.frequency_hz[0]), r.to_json() == dx.modes("paper-fit", "rotor").to_json()
    (418, True)
    """
    from diskxval.compare.models import build_model
    from diskxval.io import check_out_file, remove_stale
    c = load(case, overrides, max_dofs)
    c.check_system(system)
    models_of(model, ("reduced", "fem"))
    c.omega(speed_rpm)
    if vtu is not None:
        if model != "fem":
            raise CaseError(f"--vtu {vtu}: mode shapes are exported from the FE mesh; use --model fem")
        remove_stale(check_out_file(vtu, "--vtu", ".vtu").parent)
    check_sizes(c, (system,), (model,))
    p = progress_of(progress)
    with p.step(f"{model} {system}: build"):
        built = build_model(c, system, model, p, [speed_rpm])
    with p.step(f"{model} {system}: solve"):
        solved = built.solve(speed_rpm)
    written = None
    if vtu is not None:
        from diskxval.fem.export import write_vtu
        written = Path(write_vtu(solved, vtu))
    return ModesResult(solved, default_band_hz(c) if fmax is None else fmax, count, fmax is None, written)


def compare(case="paper", system="full", speed_rpm=0.0, *, overrides=(), max_dofs=None,
            progress=False) -> CompareResult:
    """Reduced and FE modes paired by MAC, with the frequency errors (``diskxval compare``).

    Parameters
    ----------
    case, system, speed_rpm, overrides, max_dofs, progress
        As :func:`modes`.

    Returns
    -------
    CompareResult
        Marked against validate's ``at_rest_error_pct`` and ``at_rest_mac`` tolerances; ``summary(fmt)`` is the
        table (``text``, ``md``, ``tex``, ``csv``).

    Example
    -------
    >>> import diskxval as dx
    >>> r = dx.compare("paper-fit", "disk", overrides=["fem.element=morley", "fem.mesh_size=6e-3"])
    >>> r.to_dict()["summary"]["n_unpaired_a"], r.pairs()[0]["label"]
    (0, '(0,1) disk standing')
    """
    from diskxval.compare.models import compare_both
    c = load(case, overrides, max_dofs)
    c.check_system(system)
    c.omega(speed_rpm)
    check_sizes(c, (system,))
    cmp, _ = compare_both(c, system, speed_rpm, progress_of(progress))
    return CompareResult(cmp, c.reference_dropped or "", tolerance(c, "at_rest_error_pct"), tolerance(c, "at_rest_mac"))


def campbell(case="paper", system="full", model="reduced", speeds=None, *, overrides=(), max_dofs=None,
             progress=False):
    """A Campbell diagram over a speed range: tracked branches, critical speeds, stability (``diskxval campbell``).

    Parameters
    ----------
    case, system, overrides, max_dofs, progress
        As :func:`modes`.
    model : str
        ``reduced``, ``fem`` or ``both``.
    speeds : str or sequence of float, optional
        ``"start:stop:count"`` [rpm] or the speeds (default: the case's ``speeds.campbell``).

    Returns
    -------
    diskxval.workflows.campbell.Campbell

    Example
    -------
    >>> import diskxval as dx
    >>> r = dx.campbell("paper-fit", "disk", speeds=[0.0, 1500.0, 3000.0])
    >>> [t.model for t in r.tracked], r.critical == (), "critical speeds" in r._repr_html_()
    (['reduced'], True, False)
    """
    from .campbell import run_campbell
    c = load(case, overrides, max_dofs)
    c.check_system(system)
    models = models_of(model)
    rpm = speed_values(c, speeds)
    check_sizes(c, (system,), models)
    res = run_campbell(c, system, model, rpm, progress=progress_of(progress))
    return dataclasses.replace(res, tolerance_pct=tolerance(c, "campbell_error_pct"))


def converge(case="paper", system="disk", model="both", modes=8, *, overrides=(), max_dofs=None,
             progress=False) -> ConvergeResult:
    """Convergence studies over mode count (reduced) and mesh size (FE) (``diskxval converge``).

    Parameters
    ----------
    case, overrides, max_dofs, progress
        As :func:`modes`.
    system : str
    model : str
        ``reduced``, ``fem`` or ``both``.
    modes : int
        How many of the lowest modes to follow.

    Returns
    -------
    ConvergeResult

    Example
    -------
    >>> import diskxval as dx
    >>> r = dx.converge("paper-fit", "disk", "reduced", modes=3)
    >>> [s.parameter for _, s in r.studies], len(r.to_dataframe()) == 3 * 7
    (['reduced.radial'], True)
    """
    from diskxval.exact import annulus_frequency
    from .convergence import run_convergence
    c = load(case, overrides, max_dofs)
    c.check_system(system)
    if isinstance(modes, bool) or not isinstance(modes, int) or modes < 1:
        raise CaseError(f"--modes {modes!r}: expected an integer >= 1")
    plan = converge_plan(c, system, models_of(model))

    def exact(lab):  # the clamped-free annulus is exact only for the disk on a fixed hub
        return annulus_frequency(c.disk, lab.n, lab.s) if system == "disk" and lab.part == "disk" else None
    studies = []
    with progress_of(progress).bar(sum(len(ladder) for *_, ladder in plan), f"converge {system}", "rung") as bar:
        for m, k, name, ladder in plan:
            studies.append((f"{system}_{m}_{k}", run_convergence(c, system, m, ladder, n_track=modes, exact=exact,
                                                                  parameter=name, progress=bar.ticker())))
    return ConvergeResult(system, tuple(studies))


def sweep(case="paper", system="full", params=(), *, embedded=None, fe=None, samples=None, seed=None, speed_rpm=None,
          modes=None, fmax=None, tol_pct=1.0, workers=None, scheduler=None, skip_invalid=False, netcdf=False,
          recompute=False, max_points=None, out=None, overrides=(), max_dofs=None, progress=False) -> SweepOutcome:
    """A design sweep with both models and its trust map (``diskxval sweep``; docs/sweeps.md).

    Parameters
    ----------
    case, system, overrides, max_dofs, progress
        As :func:`modes` (a case file's ``[sweep]`` table is used when neither ``params`` nor ``embedded``).
    params : sequence of str
        ``--param KEY=SPEC`` items.
    embedded : str, optional
        One of the paper's design questions instead (``thickness``, ``pivot``, ``bearing``).
    fe, samples, seed, speed_rpm, modes, fmax, tol_pct, workers, scheduler, skip_invalid, netcdf, recompute, max_points
        The command's options (``--speed`` is ``speed_rpm``, ``--tol`` is ``tol_pct``; ``workers=0``: no Dask).
    out : str or Path, optional
        The resumable store's folder (``sweep.zarr``, its log); None: solved in memory, nothing written.

    Returns
    -------
    SweepOutcome

    Example
    -------
    >>> import diskxval as dx
    >>> r = dx.sweep("paper", "disk", ["disk.E=2e9,3e9"], fe="none", workers=0, modes=3)
    >>> [p["status"] for p in r.to_dict()["points"]], r.to_xarray().sizes["disk.E"]
    (['ok', 'ok'], 2)
    """
    from diskxval.casefile import find_case, read_case_file
    from diskxval.io import check_out_dir, remove_stale
    from .sweep.engine import run_sweep
    if out is not None:
        out = check_out_dir(out)   # an existing file, or an unwritable place: refused before anything loads
    from diskxval.case import Case
    c = load(case, overrides, max_dofs)
    section = None if isinstance(case, Case) else read_case_file(find_case(case)).get("sweep")
    definition = sweep_definition(params, embedded, fe, samples, seed, speed_rpm, section)
    if out is not None:
        remove_stale(out)
        zstore = out / "sweep.zarr"
        if zstore.exists() and not (zstore / "zarr.json").exists():
            raise CaseError(f"--out = {str(out)!r}: holds a sweep.zarr that is not a diskxval sweep store; "
                            "choose another --out")
    res = run_sweep(c, definition, system, out=out, n_modes=modes, fmax=fmax, workers=workers, scheduler=scheduler,
                    skip_invalid=skip_invalid, tol_pct=tol_pct, netcdf=netcdf, quiet=progress_of(progress).quiet,
                    recompute=recompute, max_points=max_points)
    return SweepOutcome(res, out)


def correlate(case="paper", system="full", *, test, geometry=None, weighting="unit", band=None, max_order=40,
              overlay="reduced", overlay_damping="identified", overlay_lines=400, overrides=(), max_dofs=None,
              progress=False):
    """A modal test (UFF/CSV; modes or FRFs) beside both models: MAC, errors, AutoMAC (``diskxval correlate``).

    Parameters
    ----------
    case, system, overrides, max_dofs, progress
        As :func:`modes`.
    test : str or Path
        The test file (geometry TOML beside it, or ``geometry``).
    geometry, weighting, band, max_order, overlay, overlay_damping, overlay_lines
        The command's options (docs/measured.md, docs/measured_frf.md).

    Returns
    -------
    diskxval.workflows.correlate.CorrelateResult
        Marked against validate's ``test_reduced_pct`` and ``test_mac`` tolerances.

    Example
    -------
    >>> import diskxval as dx
    >>> from diskxval.measured import SYNTHETIC
    >>> r = dx.correlate("paper", "disk", test=SYNTHETIC, overrides=["fem.element=morley", "fem.mesh_size=6e-3"])
    >>> sorted(r.correlation.comparisons), r.to_dataframe()["model"].unique().tolist()
    (['fem', 'reduced'], ['reduced', 'fem'])
    """
    from .correlate import correlate_test
    return correlate_test(load(case, overrides, max_dofs), system, test, geometry, weighting, band, max_order,
                          overlay, overlay_damping, overlay_lines, progress_of(progress))


def fit(case="paper", system="full", *, params, to, bounds=None, model="reduced", geometry=None, weights=None,
        mac_weight=0.0, starts=4, workers=0, scheduler=None, sv_threshold=None, fe_check=True, overrides=(),
        max_dofs=None, progress=False):
    """Model updating: parameters fitted to a test, the FE model or a paper column (``diskxval fit``; docs/fit.md).

    Parameters
    ----------
    case, system, overrides, max_dofs, progress
        As :func:`modes`.
    params : str
        Comma-separated numeric fields, e.g. ``"disk.E,joint.foot"``.
    to : str
        A test file, ``fem`` or ``paper:analytical`` / ``paper:fem`` / ``paper:experiment``.
    bounds, model, geometry, weights, mac_weight, starts, workers, scheduler
        The command's options (``bounds`` and ``weights`` as their text).
    sv_threshold : float, optional
        Identifiability threshold (default the command's).
    fe_check : bool
        The model-form check (``--no-fe-check`` is False).

    Returns
    -------
    diskxval.workflows.fit.cli.FitOutcome

    Example
    -------
    >>> import diskxval as dx
    >>> r = dx.fit("paper-fit", "disk", params="disk.E", to="paper:analytical", starts=1, fe_check=False)
    >>> r.summary().splitlines()[0][:40], round(float(r.to_dataframe().loc[0, "value"]) / 1e9, 3)
    ('fit reduced disk to paper analytical: 7 ', 2.391)
    """
    from .fit.cli import FitOutcome, run_fit
    from .fit.sensitivity import SV_THRESHOLD
    c = load(case, overrides, max_dofs)
    return FitOutcome(run_fit(c, system, model, params, to, bounds, weights, mac_weight, starts,
                              SV_THRESHOLD if sv_threshold is None else sv_threshold, fe_check, geometry,
                              progress_of(progress), workers, scheduler))


def validate(case="paper", out=None, *, jobs=1, steps=None, test=None, test_system=None, overrides=(),
             max_dofs=None, progress=False) -> ValidateResult:
    """Every study of the case with both models, and the validation report (``diskxval validate``).

    Parameters
    ----------
    case, overrides, max_dofs, progress
        As :func:`modes`.
    out : str or Path, optional
        The report's folder (default ``reports/<case>/validate``); files of an earlier run there are replaced,
        a user's own files left alone.
    jobs : int
        1 (one process; its steps on two threads, sharing its models), or 2 (two groups of steps in two processes).
    steps : str or sequence of str, optional
        A subset of the steps (default: every step that applies to the case).
    test, test_system : optional
        A modal test correlated at rest (``--test``), and the system it measured.

    Returns
    -------
    ValidateResult
        ``passed`` decides the command's exit code (0 or 1).

    Example
    -------
    >>> import diskxval as dx, tempfile
    >>> r = dx.validate("paper-fit", tempfile.mkdtemp(), steps="paper")
    >>> r.passed, r.summary().split(";")[0]
    (True, 'PASS: 1/1 checks pass')
    """
    from .validate import check_steps, run_validate
    from .validate_measured import with_test
    check_input(test, "--test", "a UFF (.uff, .unv, .uf) or CSV modal test")   # "" is not "no test"
    if jobs not in (1, 2):
        raise CaseError(f"--jobs {jobs!r}: expected 1 or 2")
    c = with_test(load(case, overrides, max_dofs), test, test_system)   # --test: the case's [measured] test
    picked = parse_steps(steps)
    check_steps(c, picked)
    check_sizes(c)
    from diskxval.io import check_out_dir, remove_stale
    folder = check_out_dir(Path("reports") / c.name / "validate" if out is None else out)
    remove_stale(folder)
    report = run_validate(c, folder, progress=progress_of(progress), jobs=jobs, **({"steps": picked} if picked else {}))
    return ValidateResult(report, folder, c.name)


def frf(case="paper", system="full", model="both", speed_rpm=0.0, *, inputs, outputs, freqs="10:5000:500",
        damping="case", route="auto", response="relative", kind="receptance", overrides=(), max_dofs=None,
        progress=False):
    """Frequency response functions of one or both models (``diskxval frf``; docs/forced.md).

    Parameters
    ----------
    case, system, speed_rpm, overrides, max_dofs, progress
        As :func:`modes`.
    model : str
        ``reduced``, ``fem`` or ``both``.
    inputs, outputs : sequence of str
        Stations: ``disk:r,theta[,z]``, ``base:x,y[,z]``, ``hub:z|x|y|tx|ty``; an input ``support:z`` is base
        excitation.
    freqs, damping, route, response, kind
        The command's options (``"start:stop:count"`` [Hz]; ``case``, ``rayleigh:a,b``, ``modal:zeta...``, ``none``).

    Returns
    -------
    diskxval.workflows.frf.FRFResult

    Example
    -------
    >>> import diskxval as dx
    >>> r = dx.frf("paper", "base", "reduced", inputs=["base:0.037,0.026"], outputs=["base:0.03,0.02"],
    ...            freqs="100:2000:50")
    >>> r.to_xarray()["reduced"].shape, r.to_dict()["units"]
    ((1, 1, 50), 'm/N')
    """
    from diskxval.compare.frf import check_stations
    from diskxval.receptance import damping_of, parse_damping
    from .frf import parse_freqs, run_frf
    c = load(case, overrides, max_dofs)
    c.check_system(system)
    models = models_of(model)
    c.omega(speed_rpm)
    f = parse_freqs(freqs)
    d = damping_of(c.damping) if damping == "case" else parse_damping(damping)
    ins, outs = check_stations(c, inputs, "--input"), check_stations(c, outputs, "--output")  # as the CLI names them
    check_sizes(c, (system,), models)
    res = run_frf(c, system, model, speed_rpm, ins, outs, f, d, kind, progress_of(progress), route, response=response)
    return dataclasses.replace(res, tolerances={k: tolerance(c, k) for k in ("frf_peak_pct", "frf_frac")})


def unbalance(case="paper", system="full", model="both", speeds="500:10000:96", *, outputs, me=1e-6, couple=0.0,
              damping="rayleigh:0,1e-6", overrides=(), max_dofs=None, progress=False):
    """Synchronous response to a hub unbalance over speed, 1X critical speeds marked (``diskxval unbalance``).

    Parameters
    ----------
    case, overrides, max_dofs, progress
        As :func:`modes`.
    system : str
        ``rotor`` or ``full`` (an unbalance needs the spindle).
    model : str
    speeds : str or sequence of float
        ``"start:stop:count"`` [rpm] or the speeds.
    outputs : sequence of str
        Response stations.
    me, couple : float
        Static [kg m] and couple [kg m^2] unbalance.
    damping : str
        ``rayleigh:alpha,beta`` or ``none``.

    Returns
    -------
    diskxval.workflows.unbalance.UnbalanceResult

    Example
    -------
    >>> import diskxval as dx
    >>> r = dx.unbalance("paper", "rotor", "reduced", [1000.0, 5000.0], outputs=["hub:x"])
    >>> sorted(r.to_dict()["models"]), r.to_xarray()["reduced"].shape
    (['reduced'], (1, 2))
    """
    from .unbalance import run_unbalance
    c = load(case, overrides, max_dofs)
    c.check_system(system)
    models = models_of(model)
    rpm = speed_values(c, speeds)
    outs, d = unbalance_inputs(c, system, outputs, me, couple, damping)
    check_sizes(c, (system,), models)
    return run_unbalance(c, system, model, rpm, outs, me, couple, d, progress_of(progress))


def shock(case="paper", system="full", model="both", speed_rpm=0.0, *, outputs, amplitude_g=300.0, duration_s=1e-3,
          damping="modal:0.01", fmax=5000.0, n_modes=None, residual=True, t_end_s=0.02, dt_s=None, overrides=(),
          max_dofs=None, progress=False):
    """A half-sine support shock: relative deflection, the modes at its peak, the input's SRS (``diskxval shock``).

    Parameters
    ----------
    case, system, speed_rpm, overrides, max_dofs, progress
        As :func:`modes`.
    model : str
    outputs : sequence of str
        Response stations.
    amplitude_g, duration_s : float
        The pulse: peak support acceleration [g] and duration [s].
    damping, fmax, n_modes, residual, t_end_s, dt_s
        The command's options (``residual=False`` is ``--no-residual``; docs/shock.md).

    Returns
    -------
    diskxval.workflows.shock.ShockResult

    Example
    -------
    >>> import diskxval as dx
    >>> r = dx.shock("paper", "base", "reduced", outputs=["base:0.037,0.026"], t_end_s=5e-3)
    >>> r.to_xarray()["w_reduced"].dims, r.to_dict()["units"]
    (('output', 'time'), 'm')
    """
    from .shock import run_shock
    c = load(case, overrides, max_dofs)
    c.check_system(system)
    models = models_of(model)
    c.omega(speed_rpm)
    outs, d, dt = shock_inputs(c, system, models, outputs, amplitude_g, duration_s, damping, fmax, t_end_s, dt_s)
    check_sizes(c, (system,), models)
    res = run_shock(c, system, model, speed_rpm, outs, amplitude_g, duration_s, t_end_s, dt, d, fmax, n_modes,
                    residual, progress_of(progress))
    return dataclasses.replace(res, tolerance_pct=tolerance(c, "at_rest_error_pct"))
