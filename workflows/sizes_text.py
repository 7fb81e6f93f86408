"""The sizes a run used, in words: which were chosen automatically from the band, and why.

Reads only what the models wrote into ``Modes.info`` (``sizing`` of the reduced model, ``n_modes`` of an
automatic FE solve), so any command can print the same lines under its table.

Example
-------
>>> info = {"settings": {"diameters": 8, "radial": 8, "plate_modes": 78, "plate_basis": "legendre"},
...         "sizing": {"chosen": ["diameters", "radial", "plate_modes"], "estimate": 3.9e-05, "accuracy": 1e-4,
...                    "band_hz": 5000.0, "top_rpm": 10000.0, "reasons": {}}}
>>> size_lines(info, "reduced", "full")[0]
'sizes: reduced n = 0..8 (auto), 8 radial (auto), 78 plate (auto, legendre) for 0-5000 Hz, 0-10000 rpm: estimate 3.9e-05 (accuracy 0.0001)'
"""
from __future__ import annotations


def size_lines(info: dict, model: str, system: str, why: bool = False) -> list:
    """One line of sizes for a model's ``Modes.info`` (and, with ``why``, one line per reason).

    Parameters
    ----------
    info : dict
        ``Modes.info`` of a solve.
    model : str
        ``"reduced"`` or ``"fem"``.
    system : str
        The system solved (which bases it has).
    why : bool
        Add the reasons the automatic sizes were chosen.

    Returns
    -------
    list of str
    """
    if model == "fem":
        auto = info.get("n_modes")
        return [f"sizes: fem {auto['value']} modes (auto)" + (f": {auto['why']}" if why else "")] if auto else []
    st, sz = info.get("settings", {}), info.get("sizing") or {}
    chosen = set(sz.get("chosen", ()))
    tag = lambda k: " (auto)" if k in chosen else ""
    parts = []
    if system != "base":
        parts += [f"n = 0..{st['diameters']}{tag('diameters')}", f"{st['radial']} radial{tag('radial')}"]
    if system in ("base", "full"):
        auto = "auto, " if "plate_modes" in chosen else ""
        parts.append(f"{st['plate_modes']} plate ({auto}{st.get('plate_basis', '')})")
    line = "sizes: reduced " + ", ".join(parts)
    if chosen:
        line += (f" for 0-{sz['band_hz']:g} Hz, 0-{sz['top_rpm']:g} rpm: estimate {sz['estimate']:.2g} "
                 f"(accuracy {sz['accuracy']:g})")
    return [line] + ([f"  {k}: {v}" for k, v in sz.get("reasons", {}).items()] if why else [])
