"""``diskxval shock``'s work: a half-sine support shock of one or both models, the input's shock response spectrum,
which modes carry each peak; CSV, PNG and JSON.

:func:`run_shock` returns a frozen :class:`ShockResult` (``to_dict`` is the ``--json`` layout and the JSON file,
``save`` writes the files, ``plot`` the figure).  The time histories are :func:`diskxval.compare.shock.shock`'s
(relative displacement to the moving supports, space-fixed frame), the SRS is
:func:`diskxval.shock.shock_response_spectrum`'s (maximax absolute acceleration, Q = 10).

Example
-------
>>> from diskxval import load_case
>>> r = run_shock(load_case("paper"), "base", "reduced", 0.0, ["base:0.037,0.026"], 300.0, 1e-3, t_end_s=5e-3)
>>> d = r.to_dict()
>>> sorted(d["models"]), d["units"], sorted(d["srs"])
(['reduced'], 'm', ['accel_m_s2', 'frequency_hz', 'kind', 'q'])
"""
from __future__ import annotations

import csv
import io
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from diskxval.io import atomic_path, atomic_write_text, jsonable
from diskxval.progress import SILENT, Progress
from diskxval.receptance import Damping
from diskxval.shock import G, SAMPLES_PER_PERIOD

from .notebook import ResultMixin, figure_img, page, pairs_table
from .figure_agg import tight_layout

SRS_Q = 10.0            #: quality factor of the input's SRS (5 % damping, the usual)
SRS_POINTS = 97         #: log-spaced SRS frequencies (1/10 octave over the three decades from 10 Hz)
DT_PER_PERIOD = 2 * SAMPLES_PER_PERIOD   #: the default step samples the highest kept mode this often


def default_dt(fmax_hz: float, duration_s: float) -> float:
    """The default time step [s]: ``1 / (20 fmax)`` or ``T / 20``, whichever is smaller.

    Example
    -------
    >>> default_dt(5000.0, 1e-3)
    1e-05
    """
    return min(1.0 / (DT_PER_PERIOD * fmax_hz), duration_s / DT_PER_PERIOD)


def srs_frequencies(fmax_hz: float) -> np.ndarray:
    """The SRS's natural frequencies [Hz]: log-spaced from 10 Hz to twice ``fmax`` (at least 10 kHz)."""
    return np.geomspace(10.0, max(1e4, 2 * fmax_hz), SRS_POINTS)


@dataclass(frozen=True)
class ShockResult(ResultMixin):
    """Shock time histories of one or both models and the input's SRS (``to_json``: ``shock --json``).

    Attributes
    ----------
    arrays : dict
        model -> ``xarray.DataArray`` (output, time) of relative displacement, :func:`diskxval.compare.shock.shock`'s.
    srs_hz, srs : ndarray
        The input's maximax absolute-acceleration SRS [m/s^2] at ``srs_hz`` (Q = :data:`SRS_Q`).
    """
    arrays: dict
    srs_hz: np.ndarray = field(default_factory=lambda: np.zeros(0))
    srs: np.ndarray = field(default_factory=lambda: np.zeros(0))
    #: the tolerance [%] the notebook view marks the peak differences against (validate's at_rest_error_pct);
    #: not a result: kept out of the JSON and of equality
    tolerance_pct: float | None = field(default=None, repr=False, compare=False)

    @property
    def first(self):
        return next(iter(self.arrays.values()))

    def comparison(self) -> list:
        """With both models: per output the reduced model's peak against the FE's (``(reduced - fem) / |fem|``)."""
        if set(self.arrays) != {"reduced", "fem"}:
            return []
        a, b = self.arrays["reduced"].attrs, self.arrays["fem"].attrs
        return [{"output": o, "peak_reduced_m": pa, "peak_fem_m": pb,
                 "peak_difference_pct": 100.0 * (pa - pb) / abs(pb) if pb else None}
                for o, pa, pb in zip(self.first.output.values.tolist(), a["peak_m"], b["peak_m"])]

    def to_dict(self) -> dict:
        """The ``--json`` layout: the pulse, ``time_s`` and ``input_accel_m_s2``, per model each output's ``w`` with its
        peak and the modes that carry it, the input's ``srs`` and (both models) the ``comparison``."""
        a = self.first
        models = {m: {"modes_used": w.attrs["modes_used"],
                      "outputs": [{"output": o, "w": w.sel(output=o).values.tolist(), "peak_m": w.attrs["peak_m"][k],
                                   "peak_time_s": w.attrs["peak_time_s"][k], "top_modes": w.attrs["top_modes"][k]}
                                  for k, o in enumerate(w.output.values.tolist())]}
                  for m, w in self.arrays.items()}
        out = {k: a.attrs[k] for k in ("system", "speed_rpm", "amplitude_g", "duration_s", "damping", "fmax_hz",
                                       "residual", "frame", "quantity", "units")}
        out.update(time_s=a.time.values.tolist(), input_accel_m_s2=a.input_accel.values.tolist(), models=models,
                   srs={"frequency_hz": self.srs_hz.tolist(), "accel_m_s2": self.srs.tolist(), "q": SRS_Q,
                        "kind": "maximax absolute acceleration"})
        if cmp := self.comparison():
            out["comparison"] = cmp
        return jsonable(out)

    def summary(self) -> str:
        """Each model's peak per output, when, and the modes that carry it; the SRS's largest value."""
        lines = []
        for m, w in self.arrays.items():
            for k, o in enumerate(w.output.values.tolist()):
                top = ", ".join(f"{d['frequency_hz']:.1f} Hz {100 * d['share']:.0f} %" for d in w.attrs["top_modes"][k][:3])
                lines.append(f"{m}: {o}: peak {w.attrs['peak_m'][k]:.4g} at {1e3 * w.attrs['peak_time_s'][k]:.3f} ms "
                             f"({w.attrs['modes_used']} modes; carried by {top})")
        for c in self.comparison():
            d = c["peak_difference_pct"]
            lines.append(f"reduced vs fem: {c['output']}: peak difference " + ("n/a" if d is None else f"{d:.3f} %"))
        if self.srs.size:
            k = int(np.argmax(self.srs))
            lines.append(f"input SRS (Q = {SRS_Q:g}): largest {self.srs[k] / G:.1f} g at {self.srs_hz[k]:.0f} Hz")
        return "\n".join(lines)

    def plot(self):
        """The input pulse, each output's response (the models overlaid, the peaks marked) and the input's SRS
        (log-log, the reduced model's top modes marked)."""
        from .figure_agg import subplots
        a = self.first
        outs = a.output.values.tolist()
        fig, axes = subplots(1, len(outs) + 2, figsize=(4.6 * (len(outs) + 2), 4.0), squeeze=False)
        axes = axes[0]
        t_ms = 1e3 * a.time.values
        axes[0].plot(t_ms, a.input_accel.values / G, color="k", lw=1.2)
        axes[0].set(title=f"input: {a.attrs['amplitude_g']:g} g, {1e3 * a.attrs['duration_s']:g} ms half-sine",
                    xlabel="time [ms]", ylabel="support acceleration [g]")
        for c, o in enumerate(outs, start=1):
            for k, (m, w) in enumerate(self.arrays.items()):
                axes[c].plot(1e3 * w.time.values, w.sel(output=o).values, color=f"C{k}", ls="-" if k == 0 else "--",
                             lw=1.2, label=m)
                axes[c].plot(1e3 * w.attrs["peak_time_s"][c - 1], w.attrs["peak_m"][c - 1], "o", color=f"C{k}", ms=4)
            unit = "rad" if o.startswith("hub:t") else "m"
            axes[c].set(title=o, xlabel="time [ms]", ylabel=f"relative displacement [{unit}]")
            axes[c].legend(fontsize=8)
        ax = axes[-1]
        ax.loglog(self.srs_hz, self.srs / G, color="k", lw=1.2)
        for d in a.attrs["top_modes"][0][:3]:
            ax.axvline(d["frequency_hz"], color="C0", ls=":", lw=0.9)
        ax.set(title=f"input SRS (maximax absolute acceleration, Q = {SRS_Q:g})", xlabel="natural frequency [Hz]",
               ylabel="SRS [g]")
        for x in axes:
            x.grid(alpha=0.3, which="both")
        fig.suptitle(f"half-sine shock, system {a.attrs['system']}, {a.attrs['speed_rpm']:g} rpm; "
                     f"{a.attrs['damping']}; modes to {a.attrs['fmax_hz']:g} Hz", fontsize=8)
        tight_layout(fig)
        return fig

    def to_xarray(self):
        """The responses as one ``xarray.Dataset``: ``w_<model>`` over (output, time), the input's acceleration,
        and the SRS over ``srs_frequency_hz``."""
        import xarray as xr
        a = self.first
        data = {f"w_{m}": xr.DataArray(w.values, dims=w.dims, coords={d: w.coords[d].values for d in w.dims})
                for m, w in self.arrays.items()}
        data["input_accel_m_s2"] = xr.DataArray(a.input_accel.values, dims=("time",), coords={"time": a.time.values})
        data["srs_m_s2"] = xr.DataArray(self.srs, dims=("srs_frequency_hz",), coords={"srs_frequency_hz": self.srs_hz})
        return xr.Dataset(data, attrs={k: a.attrs[k] for k in ("system", "speed_rpm", "amplitude_g", "duration_s",
                                                               "damping", "fmax_hz", "units")})

    def html(self) -> str:
        """The notebook view: each output's peak per model (the reduced model's against the FE's, the difference
        marked against ``tolerance_pct``) and the figure."""
        names = list(self.arrays)
        rows = []
        for k, o in enumerate(self.first.output.values.tolist()):
            peak = {m: w.attrs["peak_m"][k] for m, w in self.arrays.items()}
            a, b = peak[names[0]], peak[names[-1]]
            rows.append({"label": o, "f_a": a, "f_b": b if len(names) == 2 else None, "mac": None,
                         "error_pct": 100 * (a - b) / abs(b) if len(names) == 2 and b else None})
        table_html = pairs_table(rows, (names[0], names[-1]), self.tolerance_pct, None,
                                 caption="peak relative deflection", unit="m", spec=".4g",
                                 first="output")
        a = self.first
        return page(f"half-sine shock {a.attrs['amplitude_g']:g} g, {1e3 * a.attrs['duration_s']:g} ms: system "
                    f"{a.attrs['system']}", table_html, figure_img(self.plot(), "shock response"))

    def csv_text(self) -> str:
        """Time, input acceleration, then ``w`` per model and output (``repr``: every digit, reproducible bytes)."""
        a = self.first
        cols = [(f"{m} {o} w", w.sel(output=o).values) for m, w in self.arrays.items() for o in w.output.values.tolist()]
        buf = io.StringIO()
        wr = csv.writer(buf, lineterminator="\n")
        wr.writerow(["time_s", "input_accel_m_s2"] + [n for n, _ in cols])
        for k, t in enumerate(a.time.values):
            wr.writerow([repr(float(t)), repr(float(a.input_accel.values[k]))] + [repr(float(v[k])) for _, v in cols])
        return buf.getvalue()

    def save(self, folder, stem: str = "shock") -> list:
        """``<stem>.csv`` (:meth:`csv_text`), ``<stem>.png`` (:meth:`plot`) and ``<stem>.json`` (:meth:`to_dict`), each
        written whole or not at all."""
        folder = Path(folder)
        paths = [folder / f"{stem}.csv", folder / f"{stem}.png", folder / f"{stem}.json"]
        atomic_write_text(paths[0], self.csv_text())
        fig = self.plot()
        with atomic_path(paths[1]) as tmp:
            fig.savefig(tmp, dpi=120, format="png")
        atomic_write_text(paths[2], json.dumps(self.to_dict(), indent=2))
        return paths


def run_shock(case, system: str, model: str, speed_rpm: float, outputs, amplitude_g: float, duration_s: float,
              t_end_s: float = 0.02, dt_s: float | None = None, damping: Damping = Damping(zeta=0.01),
              fmax_hz: float = 5000.0, n_modes: int | None = None, residual: bool = True,
              progress: Progress = SILENT) -> ShockResult:
    """The half-sine shock of ``model`` (``"reduced"``, ``"fem"`` or ``"both"``) and the input's SRS.

    Parameters
    ----------
    case : diskxval.Case
    system : str
    model : str
    speed_rpm : float
    outputs : sequence of str
        Stations (:func:`diskxval.receptance.parse_station`).
    amplitude_g, duration_s : float
        The pulse [g], [s].
    t_end_s : float
        Record length [s].
    dt_s : float, optional
        Time step [s] (default :func:`default_dt`).
    damping : diskxval.receptance.Damping
    fmax_hz : float
    n_modes : int, optional
    residual : bool
    progress : Progress

    Returns
    -------
    ShockResult
    """
    from diskxval.compare.shock import shock
    from diskxval.shock import shock_response_spectrum
    dt = default_dt(fmax_hz, duration_s) if dt_s is None else dt_s
    arrays = {m: shock(case, system, m, speed_rpm, outputs, amplitude_g, duration_s, t_end_s, dt, damping, fmax_hz,
                       n_modes, residual, progress)
              for m in (("reduced", "fem") if model == "both" else (model,))}
    a = next(iter(arrays.values()))
    f = srs_frequencies(fmax_hz)
    return ShockResult(arrays, f, shock_response_spectrum(a.time.values, a.input_accel.values, f, q=SRS_Q))
