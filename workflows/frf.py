"""``diskxval frf``'s work: FRFs of one or both models, their peaks named by the modes, CSV, NetCDF, a Bode plot.

:func:`run_frf` returns a frozen :class:`FRFResult` (``to_dict`` is the ``--json`` layout, ``save`` writes the
files, ``plot`` the figure).  The FRFs are :func:`diskxval.compare.frf.frf`'s; each peak is named by the mode of
the same model nearest to it in frequency (the model's own modes at the speed).

Example
-------
>>> from diskxval import load_case
>>> r = run_frf(load_case("paper"), "base", "reduced", 0.0, ["base:0.037,0.026"], ["base:0.03,0.02"],
...             parse_freqs("100:2000:50"))
>>> sorted(r.to_dict()), r.to_dict()["units"]
(['damping', 'frequency_hz', 'kind', 'models', 'speed_rpm', 'system', 'units'], 'm/N')
"""
from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from diskxval.errors import CaseError
from diskxval.io import atomic_path
from diskxval.progress import SILENT, Progress
from diskxval.receptance import Damping

from .notebook import ResultMixin, figure_img, fmt, mark, page, pairs_table, table
from .figure_agg import tight_layout

PEAKS_NAMED = 8       #: at most this many peaks named per curve (the highest)


def parse_freqs(text: str, field_name: str = "--freqs") -> np.ndarray:
    """``start:stop:count`` [Hz] -> the frequencies (linear), ``0 <= start < stop``, ``count >= 2``.

    Example
    -------
    >>> parse_freqs("100:500:5").tolist()
    [100.0, 200.0, 300.0, 400.0, 500.0]
    """
    try:
        lo, hi, n = str(text).split(":")
        lo, hi, n = float(lo), float(hi), int(n)
    except ValueError:
        lo = hi = n = None
    if lo is None or not (0 <= lo < hi < np.inf) or n < 2:
        raise CaseError(f"{field_name} = {text!r}: expected start:stop:count [Hz] with 0 <= start < stop and count >= 2")
    return np.linspace(lo, hi, n)


def peaks(f, H, modes) -> list:
    """The peaks of ``|H|`` (:func:`diskxval.compare.frf_metrics.peak_indices`), at most :data:`PEAKS_NAMED` of the
    highest, each with the mode of ``modes`` nearest in frequency: ``[{"frequency_hz", "magnitude", "mode"}]``."""
    from diskxval.compare.frf_metrics import peak_indices
    a = np.abs(H)
    if a.size < 3 or not np.isfinite(a).all():
        return []
    k = peak_indices(a)
    k = k[np.argsort(-a[k], kind="stable")][:PEAKS_NAMED]
    fm = np.asarray(modes.frequency_hz)
    out = []
    for i in sorted(k):
        j = int(np.argmin(np.abs(fm - f[i]))) if fm.size else -1
        out.append({"frequency_hz": float(f[i]), "magnitude": float(a[i]),
                    "mode": modes.labels[j].text if j >= 0 else ""})
    return out


def dress_bode(column, title: str, ylabel: str, xlabel: str) -> None:
    """Title, labels, grids and legend of one Bode column (magnitude above, phase below): the FRF and the
    unbalance plots alike."""
    column[0].set_title(title, fontsize=9)
    column[0].set_ylabel(ylabel)
    column[1].set_ylabel("phase [deg]")
    column[1].set_xlabel(xlabel)
    column[0].grid(alpha=0.3, which="both")
    column[1].grid(alpha=0.3)
    column[0].legend(fontsize=8)


def write_complex_csv(path, axis_name: str, axis, columns: dict) -> None:
    """A CSV of complex curves, written whole or not at all: the axis, then each column's re, im and |.| (``repr``:
    every digit, the same bytes for the same numbers).

    Parameters
    ----------
    path : str or Path
    axis_name : str
        The first column's header, e.g. ``"frequency_hz"``.
    axis : sequence of float
    columns : dict
        Header prefix -> complex values, one per axis value.
    """
    names, values = list(columns), [np.asarray(v, complex) for v in columns.values()]
    with atomic_path(path) as tmp, open(tmp, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow([axis_name] + [f"{n} {p}" for n in names for p in ("re", "im", "abs")])
        for k, x in enumerate(axis):
            row = [repr(float(x))]
            for v in values:
                row += [repr(float(v[k].real)), repr(float(v[k].imag)), repr(float(abs(v[k])))]
            w.writerow(row)


@dataclass(frozen=True)
class FRFResult(ResultMixin):
    """FRFs of one or both models for every (input, output) pair, with the named peaks (``to_json``: ``frf --json``).

    Attributes
    ----------
    arrays : dict
        model -> ``xarray.DataArray`` (output, input, frequency), complex.
    peaks : dict
        model -> {(output, input): list of peaks (:func:`peaks`)}.
    tolerances : dict
        ``frf_peak_pct`` and ``frf_frac`` of validate's checks, which the notebook view marks (not a result: kept
        out of the JSON and of equality).
    """
    arrays: dict
    peaks: dict = field(default_factory=dict)
    tolerances: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def first(self):
        return next(iter(self.arrays.values()))

    def comparison(self) -> list:
        """With both models: per (output, input) the FRAC and the reference's (FE's) peaks paired with the reduced
        model's; per input the lowest CSAC and CSF over the frequencies (:mod:`diskxval.compare.frf_metrics`)."""
        if set(self.arrays) != {"reduced", "fem"}:
            return []
        from diskxval.compare.frf_metrics import csac, csf, frac, peak_pairs
        a, b = self.arrays["reduced"], self.arrays["fem"]
        f = b.frequency.values
        out = []
        for i in b.input.values.tolist():
            A, B = a.sel(input=i).values, b.sel(input=i).values       # (n_out, n_freq)
            out.append({"input": i, "csac_min": float(np.nanmin(csac(A, B))), "csf_min": float(np.nanmin(csf(A, B))),
                        "pairs": [{"output": o, "frac": float(frac(A[k], B[k])), "peaks": peak_pairs(f, A[k], B[k])}
                                  for k, o in enumerate(b.output.values.tolist())]})
        return out

    def to_dict(self) -> dict:
        """The ``--json`` layout: ``frequency_hz``, ``kind``, ``units``, per model a list of pairs with ``re``, ``im``
        and the named ``peaks``, and (both models) the ``comparison`` (:meth:`comparison`)."""
        a = self.first
        models = {}
        for m, H in self.arrays.items():
            models[m] = [{"input": i, "output": o, "re": H.sel(output=o, input=i).values.real.tolist(),
                          "im": H.sel(output=o, input=i).values.imag.tolist(), "peaks": self.peaks[m][(o, i)]}
                         for o in H.output.values.tolist() for i in H.input.values.tolist()]
        return {"frequency_hz": a.frequency.values.tolist(), "kind": a.attrs["kind"], "units": a.attrs["units"],
                "system": a.attrs["system"], "speed_rpm": a.attrs["speed_rpm"], "damping": a.attrs["damping"],
                "models": models, **({"comparison": cmp} if (cmp := self.comparison()) else {})}

    def summary(self) -> str:
        """A few lines: the pairs, and each model's named peaks."""
        lines = []
        for m, H in self.arrays.items():
            for (o, i), pk in self.peaks[m].items():
                named = ", ".join(f"{p['frequency_hz']:.1f} Hz ({p['mode']})" for p in pk[:4]) or "none"
                lines.append(f"{m}: {o} / {i}: peaks {named}")
        for c in self.comparison():
            for p in c["pairs"]:
                worst = max((abs(q["frequency_error_pct"]) for q in p["peaks"] if q["frequency_hz"] is not None),
                            default=float("nan"))
                lines.append(f"reduced vs fem: {p['output']} / {c['input']}: FRAC {p['frac']:.4f}, "
                             f"{len(p['peaks'])} FE peaks, largest peak-frequency difference {worst:.3f} %")
            lines.append(f"reduced vs fem: input {c['input']}: lowest CSAC {c['csac_min']:.4f}, lowest CSF "
                         f"{c['csf_min']:.4f}")
        return "\n".join(lines)

    def plot(self):
        """A Bode plot per pair (magnitude on a log axis, phase), the models overlaid, peaks named."""
        from .figure_agg import subplots
        a = self.first
        pairs = [(o, i) for o in a.output.values.tolist() for i in a.input.values.tolist()]
        fig, axes = subplots(2, len(pairs), figsize=(6.5 * len(pairs), 6), squeeze=False, sharex=True)
        for c, (o, i) in enumerate(pairs):
            for k, (m, H) in enumerate(self.arrays.items()):
                h = H.sel(output=o, input=i).values
                f = H.frequency.values
                axes[0, c].semilogy(f, np.abs(h), lw=1.2, ls="-" if k == 0 else "--", color=f"C{k}", label=m)
                axes[1, c].plot(f, np.degrees(np.angle(h)), lw=1, ls="-" if k == 0 else "--", color=f"C{k}")
                for p in self.peaks[m][(o, i)]:
                    axes[0, c].annotate(p["mode"], (p["frequency_hz"], p["magnitude"]), fontsize=6, color=f"C{k}",
                                        rotation=60, xytext=(2, 4 + 10 * k), textcoords="offset points")
            lo, hi = axes[0, c].get_ylim()
            axes[0, c].set_ylim(lo, hi * 30)   # headroom for the peaks' names
            f_all = a.frequency.values
            if f_all.min() > 0 and f_all.max() / f_all.min() > 20:   # over a decade and more: a log axis
                axes[1, c].set_xscale("log")
            dress_bode(axes[:, c], f"{o} / {i}", f"|H| [{a.attrs['units']}]", "frequency [Hz]")
        fig.suptitle(f"{a.attrs['kind']}, system {a.attrs['system']}, {a.attrs['speed_rpm']:g} rpm; "
                     f"{a.attrs['damping']}", fontsize=8)
        tight_layout(fig)
        return fig

    def to_xarray(self):
        """The FRFs as one ``xarray.Dataset``: a complex variable per model over (output, input, frequency)."""
        import xarray as xr
        return xr.Dataset(dict(self.arrays), attrs={k: v for k, v in self.first.attrs.items() if k != "model"})

    def html(self) -> str:
        """The notebook view: the reduced model's peaks paired with the FE's (frequency difference against
        ``frf_peak_pct``), the FRAC per pair (against ``1 - frf_frac``), the Bode plot."""
        a = self.first
        tol_pk, tol_frac = self.tolerances.get("frf_peak_pct"), self.tolerances.get("frf_frac")
        parts = []
        for c in self.comparison():
            for p in c["pairs"]:
                rows = [{"label": f"peak {k + 1}", "f_a": q["frequency_hz"], "f_b": q["ref_frequency_hz"],
                         "error_pct": q["frequency_error_pct"], "mac": None,
                         "note": "" if q["amplitude_ratio"] is None else f"amplitude ratio {q['amplitude_ratio']:.3f}"}
                        for k, q in enumerate(p["peaks"])]
                parts.append(pairs_table(rows, ("reduced", "fem"), tol_pk, None,
                                         caption=f"{p['output']} / {c['input']}: FRAC {p['frac']:.4f}"))
            floor = None if tol_frac is None else 1 - tol_frac
            parts.append(table(["input", "lowest FRAC", "lowest CSAC", "lowest CSF"],
                               [[c["input"], fmt(min(p["frac"] for p in c["pairs"]), ".4f"), fmt(c["csac_min"], ".4f"),
                                 fmt(c["csf_min"], ".4f")]],
                               [["", mark(min(p["frac"] for p in c["pairs"]), floor, worse_above=False), "", ""]]))
        if not parts:   # one model: its named peaks
            parts = [table(["model", "output / input", "peak [Hz]", "mode"],
                           [[m, f"{o} / {i}", fmt(q["frequency_hz"], ".1f"), q["mode"]]
                            for m, pk in self.peaks.items() for (o, i), qs in pk.items() for q in qs],
                           text_columns=(0, 1, 3))]
        parts.append(figure_img(self.plot(), "Bode plot"))
        return page(f"FRF ({a.attrs['kind']}): system {a.attrs['system']}, {a.attrs['speed_rpm']:g} rpm", *parts)

    def save_uff(self, folder, case, stem: str = "frf") -> list:
        """Each model's FRFs as UFF datasets 58 (``<stem>_<model>.uff``), for a test lab's software (docs/forced.md)."""
        from diskxval.measured.frf_uff import write_frf_uff
        return [write_frf_uff(Path(folder) / f"{stem}_{m}.uff", H, origin=(case.joint.xi, case.joint.zeta),
                              disk_height=case.joint.l, model_name=f"diskxval {case.name} {m}")
                for m, H in self.arrays.items()]

    def save(self, folder, stem: str = "frf") -> list:
        """``<stem>.csv`` (frequency, then re, im, |H| per model and pair), ``<stem>.nc`` (real and imaginary parts
        per model: NetCDF has no complex type) and ``<stem>.png``; each written whole or not at all."""
        import xarray as xr
        folder = Path(folder)
        paths = [folder / f"{stem}.csv", folder / f"{stem}.nc", folder / f"{stem}.png"]
        a = self.first
        write_complex_csv(paths[0], "frequency_hz", a.frequency.values,
                          {f"{m} {o} / {i}": H.sel(output=o, input=i).values for m, H in self.arrays.items()
                           for o in H.output.values.tolist() for i in H.input.values.tolist()})
        ds = xr.Dataset({f"{m}_{part}": (H.dims, getattr(H.values, part)) for m, H in self.arrays.items()
                         for part in ("real", "imag")},
                        coords={d: a.coords[d].values for d in a.dims}, attrs={k: v for k, v in a.attrs.items()
                                                                               if k != "model"})
        with atomic_path(paths[1]) as tmp:
            ds.to_netcdf(tmp, engine="scipy")
        fig = self.plot()
        with atomic_path(paths[2]) as tmp:
            fig.savefig(tmp, dpi=120, format="png")
        return paths


def run_frf(case, system: str, model: str, speed_rpm: float, inputs, outputs, freqs_hz,
            damping: Damping = Damping(), kind: str = "receptance", progress: Progress = SILENT,
            route: str = "auto", built=None, response: str = "relative") -> FRFResult:
    """FRFs of ``model`` (``"reduced"``, ``"fem"`` or ``"both"``) and their peaks named by each model's modes.

    Parameters
    ----------
    case : diskxval.Case
    system : str
    model : str
    speed_rpm : float
    inputs, outputs : sequence of str
        Stations (:func:`diskxval.receptance.parse_station`).
    freqs_hz : sequence of float
    damping : diskxval.receptance.Damping
    kind : str
    progress : Progress
    route : str
        :func:`diskxval.compare.frf.frf`'s.
    built : dict, optional
        ``model -> built model`` (:func:`diskxval.compare.models.build_model`, sized for ``speed_rpm``) for a caller
        that solves the models at several speeds; the others are built here.
    response : str
        Base excitation's response, relative or absolute (:func:`diskxval.compare.frf.frf`).

    Returns
    -------
    FRFResult
    """
    from diskxval.compare.frf import frf
    from diskxval.compare.models import build_model
    models = ("reduced", "fem") if model == "both" else (model,)
    arrays, named = {}, {}
    for m in models:
        b = (built or {}).get(m) or build_model(case, system, m, progress, [speed_rpm])   # once: FRFs and modes
        H = frf(case, system, m, speed_rpm, inputs, outputs, freqs_hz, damping, kind, progress, route, built=b,
                response=response)
        modes = b.solve(speed_rpm)
        f = H.frequency.values
        arrays[m] = H
        named[m] = {(o, i): peaks(f, H.sel(output=o, input=i).values, modes)
                    for o in H.output.values.tolist() for i in H.input.values.tolist()}
    return FRFResult(arrays, named)
