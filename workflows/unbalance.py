"""``diskxval unbalance``'s work: the run-out at the head and the hub's orbit over speed for a hub unbalance, with
the Campbell diagram's 1X critical speeds marked (a forward whirl meeting the spin is where the run-out peaks).

Example
-------
>>> from diskxval import load_case
>>> r = run_unbalance(load_case("paper"), "rotor", "reduced", [1000.0, 5000.0], ["hub:x"], me=1e-6)
>>> sorted(r.to_dict())
['couple_kgm2', 'critical_rpm', 'damping', 'me_kgm', 'models', 'speed_rpm', 'system']
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from diskxval.io import atomic_path
from diskxval.progress import SILENT, Progress
from diskxval.receptance import Damping

from .frf import dress_bode, write_complex_csv
from .notebook import ResultMixin, figure_img, fmt, page, table
from .figure_agg import tight_layout


@dataclass(frozen=True)
class UnbalanceResult(ResultMixin):
    """Complex synchronous amplitudes per model (``xarray.DataArray`` (output, speed_rpm)) and the 1X critical
    speeds [rpm] of the reduced model's Campbell diagram over the same range (``to_json``: ``unbalance --json``)."""
    arrays: dict
    critical_rpm: list = field(default_factory=list)

    @property
    def first(self):
        return next(iter(self.arrays.values()))

    def to_dict(self) -> dict:
        """``speed_rpm``, the unbalance, ``critical_rpm`` and per model a list of outputs with ``re``, ``im``."""
        a = self.first
        return {"speed_rpm": a.speed_rpm.values.tolist(), "system": a.attrs["system"], "me_kgm": a.attrs["me_kgm"],
                "couple_kgm2": a.attrs["couple_kgm2"], "damping": a.attrs["damping"],
                "critical_rpm": [float(c) for c in self.critical_rpm],
                "models": {m: [{"output": o, "re": X.sel(output=o).values.real.tolist(),
                                "im": X.sel(output=o).values.imag.tolist()} for o in X.output.values.tolist()]
                           for m, X in self.arrays.items()}}

    def summary(self) -> str:
        """Each model's largest amplitude per output and where it is."""
        lines = []
        for m, X in self.arrays.items():
            s = X.speed_rpm.values
            for o in X.output.values.tolist():
                amp = np.abs(X.sel(output=o).values)
                k = int(np.argmax(amp))
                lines.append(f"{m}: {o}: largest amplitude {amp[k]:.4g} at {s[k]:.0f} rpm")
        crit = ", ".join(f"{c:.0f}" for c in self.critical_rpm) or "none in the range"
        lines.append(f"1X critical speeds (reduced Campbell): {crit} rpm")
        return "\n".join(lines)

    def plot(self):
        """Amplitude (log) and phase vs speed per output, the models overlaid, the 1X critical speeds marked."""
        from .figure_agg import subplots
        a = self.first
        outs = a.output.values.tolist()
        fig, axes = subplots(2, len(outs), figsize=(6 * len(outs), 5.5), squeeze=False, sharex=True)
        for c, o in enumerate(outs):
            for k, (m, X) in enumerate(self.arrays.items()):
                x = X.sel(output=o).values
                s = X.speed_rpm.values
                axes[0, c].semilogy(s, np.abs(x), color=f"C{k}", ls="-" if k == 0 else "--", lw=1.2, label=m)
                axes[1, c].plot(s, np.degrees(np.angle(x)), color=f"C{k}", ls="-" if k == 0 else "--", lw=1)
            for j, cr in enumerate(self.critical_rpm):
                for r in (0, 1):
                    axes[r, c].axvline(cr, color="0.5", ls=":", lw=0.9, label="1X critical speed" if r == j == 0 else None)
            unit = "rad" if o.startswith("hub:t") else "m"
            dress_bode(axes[:, c], o, f"amplitude [{unit}]", "speed [rpm]")
        fig.suptitle(f"unbalance response, system {a.attrs['system']}: me = {a.attrs['me_kgm']:g} kg m, couple = "
                     f"{a.attrs['couple_kgm2']:g} kg m^2; {a.attrs['damping']}", fontsize=8)
        tight_layout(fig)
        return fig

    def to_xarray(self):
        """The amplitudes as one ``xarray.Dataset``: a complex variable per model over (output, speed_rpm)."""
        import xarray as xr
        a = self.first
        return xr.Dataset(dict(self.arrays), attrs={**{k: v for k, v in a.attrs.items() if k != "model"},
                                                    "critical_rpm": [float(c) for c in self.critical_rpm]})

    def html(self) -> str:
        """The notebook view: each model's largest amplitude per output (the models side by side, with their
        difference), the 1X critical speeds and the plot."""
        names = list(self.arrays)
        rows = []
        for o in self.first.output.values.tolist():
            peak = {m: np.abs(X.sel(output=o).values) for m, X in self.arrays.items()}
            at = {m: float(X.speed_rpm.values[int(np.argmax(peak[m]))]) for m, X in self.arrays.items()}
            row = [o] + [f"{peak[m].max():.4g} at {at[m]:.0f} rpm" for m in names]
            if len(names) == 2:
                a, b = (peak[m].max() for m in names)
                row.append(fmt(100 * (a - b) / b if b else None, "+.3f"))
            rows.append(row)
        head = ["output"] + [f"{m} largest" for m in names] + (["difference [%]"] if len(names) == 2 else [])
        crit = ", ".join(f"{c:.0f}" for c in self.critical_rpm) or "none in the range"
        return page(f"unbalance response, system {self.first.attrs['system']}",
                    table(head, rows, caption=f"1X critical speeds (reduced Campbell): {crit} rpm",
                          text_columns=(0, 1, 2)), figure_img(self.plot(), "unbalance response"))

    def save(self, folder, stem: str = "unbalance") -> list:
        """``<stem>.csv`` (speed, then re, im, |X| per model and output) and ``<stem>.png``."""
        folder = Path(folder)
        paths = [folder / f"{stem}.csv", folder / f"{stem}.png"]
        write_complex_csv(paths[0], "speed_rpm", self.first.speed_rpm.values,
                          {f"{m} {o}": X.sel(output=o).values for m, X in self.arrays.items()
                           for o in X.output.values.tolist()})
        fig = self.plot()
        with atomic_path(paths[1]) as tmp:
            fig.savefig(tmp, dpi=120, format="png")
        return paths


def run_unbalance(case, system: str, model: str, speeds_rpm, outputs, me: float = 0.0, couple: float = 0.0,
                  damping: Damping = Damping(), progress: Progress = SILENT) -> UnbalanceResult:
    """The unbalance response of ``model`` (``"reduced"``, ``"fem"`` or ``"both"``) and the 1X critical speeds.

    Parameters
    ----------
    case : diskxval.Case
    system : str
        ``"rotor"`` or ``"full"``.
    model : str
    speeds_rpm : sequence of float
        Increasing speeds [rpm].
    outputs : sequence of str
    me, couple : float
        Static [kg m] and couple [kg m^2] unbalance.
    damping : diskxval.receptance.Damping
    progress : Progress

    Returns
    -------
    UnbalanceResult
    """
    from diskxval.compare.frf import unbalance
    from .campbell import run_campbell
    s = np.asarray(speeds_rpm, float)
    arrays = {m: unbalance(case, system, m, s, outputs, me, couple, damping, progress)
              for m in (("reduced", "fem") if model == "both" else (model,))}
    crit = []
    if s.size >= 2:   # the reduced model's Campbell over the range: where a branch meets 1X
        camp = run_campbell(case, system, "reduced", np.linspace(s[0], s[-1], 21), orders=(1,), progress=progress)
        crit = sorted(c.speed_rpm for c in camp.critical if c.order == 1)
    return UnbalanceResult(arrays, crit)
