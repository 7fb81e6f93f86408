"""What a fit reports: the JSON interface, before/after tables, sensitivity heatmap, model-form check.

``fit.json`` (what ``--json`` prints): ``params`` ({key: {start, value, stderr, ci95, bounds}}),
``pairs`` (paired targets at the fit), ``cost`` (``0.5 sum r^2``), ``unidentifiable``, then
``targets`` (before/after per target), ``unpaired``, ``sensitivity``, ``identifiability``,
``correlation``, ``starts``, ``model_form``.  ``fit.md`` holds the same as tables;
``sensitivity.png`` the relative sensitivities, ``fit.png`` the errors before and after.

Example
-------
>>> from diskxval import load_case
>>> from diskxval.workflows.fit.cli import run_fit
>>> d = run_fit(load_case("paper-fit"), "disk", "reduced", "disk.E", "paper:analytical", starts=1, fe_check=False)
>>> print(summary_lines(d)[0])
fit reduced disk to paper analytical: 7 pairs, cost 7.814e-06 (start 1.907e-05), RMS 0.149 %, converged
>>> "| disk.E | 2.4e+09 | 2.39141e+09 |" in markdown(d)
True
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from diskxval.io import atomic_path, jsonable
from ..figure_agg import tight_layout


def model_form(prob, values, tol_pct: float) -> dict:
    """Re-compare the reduced model with the FE at the fitted values, on the modes the fit used.

    Returns ``{"tolerance_pct", "max_abs_error_pct", "modes": [...], "unpaired", "agree", "fe_settings"}``.
    """
    from diskxval.compare.models import build_model
    from diskxval.compare.run import compare_modes
    ev = prob.evaluate(values)
    speed = prob.targets.speed_rpm
    used = [ev.match[i][0] for i in prob.fit_set if ev.match[i][0] is not None]
    if prob.model_name == "reduced":
        red, fe = ev.modes, build_model(ev.case, prob.system, "fem").solve(speed)
        cmp = compare_modes(red, fe, ev.case)
        by = {p.a_index: p for p in cmp.pairs}
    else:
        red, fe = build_model(ev.case, prob.system, "reduced").solve(speed), ev.modes
        cmp = compare_modes(red, fe, ev.case)
        by = {p.b_index: p for p in cmp.pairs}
    rows, missing = [], []
    for j in sorted(set(used)):
        p = by.get(j)
        if p is None:
            missing.append(j)
            continue
        rows.append({"label": red.labels[p.a_index].text, "reduced_hz": p.freq_a, "fem_hz": p.freq_b,
                     "error_pct": p.error_pct, "mac": p.mac})
    worst = max((abs(r["error_pct"]) for r in rows), default=None)
    st = ev.case.fem
    return {"tolerance_pct": tol_pct, "max_abs_error_pct": worst, "modes": rows, "unpaired": missing,
            "agree": bool(worst is not None and worst <= tol_pct and not missing),
            "fe_settings": {"element": st.element, "mesh_size": st.mesh_size, "n_modes": st.n_modes}}


def target_rows(prob, res) -> list:
    """Per target: label, target, start and fitted model frequencies, errors [%], MAC, fitted or not."""
    start = prob.start
    best = prob.evaluate(res.values)
    out = []
    for i, (lab, ft) in enumerate(zip(prob.targets.labels, prob.targets.frequency_hz)):
        f0, f1 = start.frequency(i), best.frequency(i)
        j = best.match[i][0]
        out.append({"index": i, "label": lab, "model_label": best.modes.labels[j].text if j is not None else None,
                    "target_hz": float(ft), "weight": float(prob.weights[i]), "fitted": i in prob.fit_set,
                    "start_hz": f0 if math.isfinite(f0) else None,
                    "error_start_pct": 100 * (f0 - ft) / ft if math.isfinite(f0) else None,
                    "fit_hz": f1 if math.isfinite(f1) else None,
                    "error_pct": 100 * (f1 - ft) / ft if math.isfinite(f1) else None,
                    "mac": best.match[i][1]})
    return out


def to_dict(prob, res, form: dict | None) -> dict:
    """The JSON interface (see the module docstring)."""
    rows = target_rows(prob, res)
    keys = [p.key for p in prob.params]
    params = {p.key: {"start": p.start, "value": float(v), "stderr": se, "ci95": ci, "bounds": list(p.bounds),
                      "doc": p.doc} for p, v, se, ci in zip(prob.params, res.values, res.stderr, res.ci95)}
    fitted = [r for r in rows if r["fitted"] and r["error_pct"] is not None]
    rms = math.sqrt(sum(r["error_pct"] ** 2 for r in fitted) / len(fitted)) if fitted else None
    sens_rows = [{"target": prob.targets.labels[i], "df_dp": d, "relative": s}
                 for i, d, s in zip(res.sensitivity["targets"], res.sensitivity["df_dp"], res.sensitivity["relative"])]
    if form is not None:   # a good fit where reduced and FE disagree is a model-form error the fit absorbed
        form = dict(form, fit_good=bool(rms is not None and rms <= form["tolerance_pct"]))
        form["verdict"] = ("reduced and FE agree at the fitted values" if form["agree"] else
                           (f"the fit is good (RMS {rms:.3f} %) but " if form["fit_good"] else "")
                           + f"reduced and FE disagree by {_f(form['max_abs_error_pct'], '.3f')} % "
                           f"(> {form['tolerance_pct']:g} %) at the fitted values: a model-form error")
    out = {"case": prob.case.name, "system": prob.system, "model": prob.model_name,
           "target": {"kind": prob.targets.kind, "source": prob.targets.source, "count": len(prob.targets),
                      "speed_rpm": prob.targets.speed_rpm},
           "params": params, "pairs": len(fitted), "cost": res.cost, "unidentifiable": res.identifiability["unidentifiable"],
           "cost_start": res.cost_start, "rms_error_pct": rms, "converged": res.converged, "dof": res.dof,
           "residual_variance": res.s2, "correlation": {"params": keys, "matrix": res.correlation},
           "targets": rows, "unpaired": [r["label"] for r in rows if r["fit_hz"] is None],
           "not_fitted": [r["label"] for r in rows if not r["fitted"]],
           "sensitivity": {"method": res.sensitivity["method"], "step": _step_text(prob), "params": keys,
                           "rows": sens_rows},
           "identifiability": res.identifiability, "starts": res.starts,
           "residual": {"mac_weight": prob.mac_weight, "unpaired_penalty": prob.case.compare.freq_tol},
           "model_form": form}
    return jsonable(out)


def _step_text(prob) -> str:
    from .residuals import FREQUENCY_STEP
    from .sensitivity import MATRIX_STEP
    if prob.jacobian_method == "analytic":
        return (f"eigenvalue derivatives phi^T(lambda^2 dM + lambda dC + dK)phi / phi^T(2 lambda M + C)phi, "
                f"dM, dC, dK central differences of the assembled matrices, relative step {MATRIX_STEP:g}")
    return f"central differences of the paired frequencies, relative step {FREQUENCY_STEP:g}"


def _f(v, spec):
    return "-" if v is None else format(v, spec)


def markdown(d: dict) -> str:
    """``fit.md``: parameters, targets before/after, sensitivities, identifiability, model form."""
    keys = list(d["params"])
    L = [f"## Fit: case {d['case']}, system {d['system']}, {d['model']} model to {d['target']['source']}", "",
         f"{d['pairs']} paired targets of {d['target']['count']}; cost 0.5 sum r^2 = {d['cost']:.4g} "
         f"(start {d['cost_start']:.4g}); RMS error {_f(d['rms_error_pct'], '.3f')} %; "
         f"{'converged' if d['converged'] else 'NOT converged'}; {d['dof']} degrees of freedom.", "",
         "| parameter | start | fitted | std. error | 95 % interval | bounds |", "|---|---|---|---|---|---|"]
    for k, p in d["params"].items():
        ci = "-" if p["ci95"] is None else f"{p['ci95'][0]:.5g} .. {p['ci95'][1]:.5g}"
        L.append(f"| {k} | {p['start']:.5g} | {p['value']:.6g} | {_f(p['stderr'], '.3g')} | {ci} | "
                 f"{p['bounds'][0]:.4g} .. {p['bounds'][1]:.4g} |")
    L += ["", "| target | f target [Hz] | start [Hz] | start err [%] | fitted [Hz] | fitted err [%] | MAC | model mode |",
          "|---|---|---|---|---|---|---|---|"]
    for r in d["targets"]:
        L.append(f"| {r['label']}{'' if r['fitted'] else ' (not fitted)'} | {r['target_hz']:.2f} | "
                 f"{_f(r['start_hz'], '.2f')} | {_f(r['error_start_pct'], '+.3f')} | {_f(r['fit_hz'], '.2f')} | "
                 f"{_f(r['error_pct'], '+.3f')} | {_f(r['mac'], '.3f')} | {r['model_label'] or 'unpaired'} |")
    s = d["sensitivity"]
    L += ["", f"Sensitivities at the fit ({s['step']}); relative = (p/f) df/dp:", "",
          "| target | " + " | ".join(f"df/d {k} [Hz/unit] | rel. {k}" for k in keys) + " |",
          "|---|" + "---|---|" * len(keys)]
    for r in s["rows"]:
        L.append(f"| {r['target']} | " + " | ".join(f"{a:.4g} | {b:+.4f}" for a, b in zip(r["df_dp"], r["relative"])) + " |")
    idn = d["identifiability"]
    L += ["", "Singular values of the relative sensitivity matrix: "
          + ", ".join(f"{v:.3g}" for v in idn["singular_values"]) + " (relative "
          + ", ".join(f"{v:.3g}" for v in idn["relative_singular_values"]) + f"; threshold {idn['threshold']:g}).",
          "Unidentifiable: " + ("; ".join(f"`{u}` (raising these together by the powers shown leaves every paired "
                                           "frequency unchanged)" if "*" in u else f"`{u}`" for u in idn["unidentifiable"])
                                or "none") + "."
          + (" Determined: " + ", ".join(f"`{c}`" for c in idn["determined"]) + "." if idn["determined"] else "")]
    if len(keys) > 1:
        L += ["", "Correlation of the fitted parameters:", "", "| | " + " | ".join(keys) + " |", "|---|" + "---|" * len(keys)]
        for k, row in zip(keys, d["correlation"]["matrix"]):
            L.append(f"| {k} | " + " | ".join(_f(c, '+.3f') for c in row) + " |")
    mf = d["model_form"]
    L += [""]
    if mf is None:
        L.append("Model-form check skipped (--no-fe-check): the fit says nothing about the reduced model's form.")
    else:
        L.append(f"Model-form check (FE {mf['fe_settings']['element']} {mf['fe_settings']['mesh_size']:g} m at the "
                 f"fitted values): largest |reduced - FE|/FE over the fitted modes "
                 f"{_f(mf['max_abs_error_pct'], '.3f')} % (tolerance {mf['tolerance_pct']:g} %)"
                 + (f", {len(mf['unpaired'])} fitted modes without an FE partner" if mf["unpaired"] else "") + ". "
                 + ("Reduced and FE agree there." if mf["agree"] else f"**{mf['verdict'][0].upper()}{mf['verdict'][1:]}.**"))
    L += ["", "![sensitivities](sensitivity.png)", "", "![errors before and after](fit.png)", ""]
    return "\n".join(L)


def summary_lines(d: dict) -> list:
    """The few lines the command prints without ``--json``."""
    out = [f"fit {d['model']} {d['system']} to {d['target']['source']}: {d['pairs']} pairs, cost {d['cost']:.4g} "
           f"(start {d['cost_start']:.4g}), RMS {_f(d['rms_error_pct'], '.3f')} %, "
           f"{'converged' if d['converged'] else 'NOT converged'}"]
    for k, p in d["params"].items():
        ci = "" if p["ci95"] is None else f", 95 % {p['ci95'][0]:.5g} .. {p['ci95'][1]:.5g}"
        out.append(f"  {k} = {p['value']:.6g} (start {p['start']:.5g}, stderr {_f(p['stderr'], '.3g')}{ci})")
    if d["unidentifiable"]:
        det = d["identifiability"]["determined"]
        out.append("  unidentifiable: " + ", ".join(d["unidentifiable"])
                   + (f" (the data determine {', '.join(det)})" if det else ""))
    if d["unpaired"]:
        out.append("  unpaired targets: " + "; ".join(d["unpaired"]))
    mf = d["model_form"]
    if mf is not None and not mf["agree"]:
        out.append(f"  WARNING model form: {mf['verdict']}")
    return out


def _save(fig, path) -> Path:
    tight_layout(fig)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, metadata={"Software": None})
    return Path(path)


def plots(d: dict, out: Path) -> list:
    """``sensitivity.png`` (heatmap of relative sensitivities) and ``fit.png`` (errors before/after)."""
    from ..figure_agg import subplots  # no pyplot: the caller's backend and figure list are untouched
    keys = list(d["params"])
    rows = d["sensitivity"]["rows"]
    S = np.array([r["relative"] for r in rows]).reshape(len(rows), len(keys))
    fig, ax = subplots(figsize=(2.5 + 1.1 * len(keys), 1.5 + 0.3 * len(rows)), dpi=110)
    vmax = max(float(np.abs(S).max(initial=0.0)), 1e-12)
    im = ax.imshow(S, cmap="coolwarm", vmin=-vmax, vmax=vmax, aspect="auto")
    ax.set_xticks(range(len(keys)), keys, fontsize=7, rotation=30)
    ax.set_yticks(range(len(rows)), [r["target"][:34] for r in rows], fontsize=6)
    for i in range(S.shape[0]):
        for j in range(S.shape[1]):
            ax.text(j, i, f"{S[i, j]:+.3f}", ha="center", va="center", fontsize=6)
    ax.set_title("relative sensitivity (p/f) df/dp", fontsize=8)
    fig.colorbar(im, ax=ax, fraction=0.046, pad=0.04)
    paths = [_save(fig, Path(out) / "sensitivity.png")]
    t = d["targets"]
    fig, ax = subplots(figsize=(6.4, 3.2), dpi=110)
    x = np.arange(len(t))
    nan = float("nan")
    ax.bar(x - 0.2, [nan if r["error_start_pct"] is None else r["error_start_pct"] for r in t], 0.4, label="start")
    ax.bar(x + 0.2, [nan if r["error_pct"] is None else r["error_pct"] for r in t], 0.4, label="fitted")
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xticks(x, [f"{r['target_hz']:.0f}" for r in t], fontsize=7, rotation=90)
    ax.set_xlabel("target [Hz]", fontsize=8)
    ax.set_ylabel("(model - target)/target [%]", fontsize=8)
    ax.legend(fontsize=7)
    ax.set_title(f"{d['model']} {d['system']} vs {d['target']['source']}", fontsize=8)
    paths.append(_save(fig, Path(out) / "fit.png"))
    return paths
