"""Report writer: validation/report/index.md, <case>.md, <case>_<observable>.png, results.json.

Computing is in loop.py; this module only formats. Numbers are shown in edge units (kPa, h)
converted here via tools.units.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from .. import units as U
from .loop import NO_DISCREPANCY

EDGE = {"Pa": ("kPa", 1 / U.KPA), "s": ("h", 1 / U.HOUR), "1/s": ("1/h", U.HOUR), "1": ("1", 1.0),
        "rad": ("deg", 180.0 / math.pi)}
X_EDGE = {"tau": ("kPa", 1 / U.KPA), "sigma_n": ("kPa", 1 / U.KPA), "q": ("kPa", 1 / U.KPA),
          "sigma3": ("kPa", 1 / U.KPA)}


def _jsonable(o):
    if isinstance(o, dict):
        return {str(k): _jsonable(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_jsonable(v) for v in o]
    if isinstance(o, (np.bool_, bool)):
        return bool(o)
    if isinstance(o, (np.integer,)):
        return int(o)
    if isinstance(o, (float, np.floating)):
        return None if not math.isfinite(float(o)) else float(o)
    if isinstance(o, np.ndarray):
        return _jsonable(o.tolist())
    return o


def _fmt(x, nd=3):
    if x is None:
        return "—"
    if isinstance(x, float):
        if not math.isfinite(x):
            return "—"
        return f"{x:.{nd}g}"
    return str(x)


def _back(values, space):
    v = np.asarray([np.nan if x is None else x for x in values], dtype=float)
    return 10 ** v if space == "log" else v


def plot_observable(res, key, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    ob = res["observables"][key]
    unit, f = EDGE.get(ob["unit"], (ob["unit"], 1.0))
    xu, xf = X_EDGE.get(ob["x_name"], ("SI", 1.0))
    x = np.asarray(ob["x"]) * xf
    m = np.asarray([np.nan if v is None else v for v in ob["measured"]], float) * f
    held = np.asarray(ob["held_out"], bool)
    use = np.asarray(ob["usable"], bool)
    fig, ax = plt.subplots(figsize=(5, 3.6))
    ax.plot(x[use & ~held], m[use & ~held], "ko", label="measured (calibration)")
    ax.plot(x[use & held], m[use & held], "ks", mfc="none", label="measured (held out)")
    order = np.argsort(x)
    ax.plot(x[order], _back(res["baseline"]["prediction"][key], ob["space"])[order] * f, "C0--",
            label="baseline")
    cause = res["verdict"].get("cause")
    if cause:
        ax.plot(x[order], _back(res["candidates"][cause]["prediction"][key], ob["space"])[order] * f,
                "C3-", label=cause)
    if ob["space"] == "log":
        ax.set_yscale("log")
    ax.set_xlabel(f"{ob['x_name']} [{xu}]")
    ax.set_ylabel(f"{ob['name']} [{unit}]")
    title = res["case"] + (" (SURROGATE)" if res["simulator"] == "surrogate" else "")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _edge(name_unit, x):
    unit, f = EDGE.get(name_unit, (name_unit, 1.0))
    return x * f, ("" if unit == "1" else unit)


def answer(res) -> list:
    """The user's question answered in plain words: what is missing, how much better with it
    (per condition, in the data's units), what remains unexplained, whether the data could decide."""
    v = res["verdict"]
    b = res["baseline"]
    sig = [s for s in b["signature_calibration"] + b["signature_held_out"] if s != NO_DISCREPANCY]
    L = ["## Answer", ""]
    if not v["discrepancy"]:
        L.append("- The baseline model already agrees with the data within the noise and the replica "
                 "scatter: nothing is missing that these data can show.")
    else:
        L.append(f"- What the baseline gets wrong: {', '.join(dict.fromkeys(sig))}.")
        if v.get("cause"):
            L.append(f"- What is missing: **{v['cause']}** ({res['candidates'][v['cause']]['title']}); "
                     f"with it the {res.get('gain_on', res['compare_on']).replace('_', '-')} RMS z falls "
                     f"{_fmt(v['rms_z_before'])} → {_fmt(v['rms_z_after'])} ({100 * v['gain']:.0f} %).")
        elif v.get("undecidable"):
            L.append(f"- The data cannot decide: {v['statement']}.")
        else:
            L.append(f"- Not explained by any candidate of the catalogue: {v['statement']}.")
        rows = v.get("per_condition") or []
        if rows:
            who = v.get("cause") or v.get("best_candidate")
            L.append(f"- Error per condition, in the data's units (baseline → {who}):")
            for r in rows:
                unit_o = res["observables"][r["key"]]["unit"]
                xu, xf = X_EDGE.get(r["x_name"], ("SI", 1.0))
                eb, u = _edge(unit_o, r["error_before"])
                ea, _ = _edge(unit_o, r["error_after"])
                mv, _ = _edge(unit_o, r["measured"])
                L.append(f"  - {r['name']} at {r['x_name']} = {_fmt(r['x'] * xf)} {xu}: measured "
                         f"{_fmt(mv)} {u}, error {_fmt(eb)} → {_fmt(ea)} {u}")
        rem = [s for s in (v.get("remaining_signature") or []) if s != NO_DISCREPANCY]
        if v.get("cause"):
            L.append("- What remains unexplained: " + (", ".join(rem) if rem else
                     "nothing significant on the compared rows") + ".")
    L.append("")
    return L


def case_markdown(res, pngs):
    v = res["verdict"]
    sur = res["simulator"] == "surrogate"
    L = [f"# {res['case']}: {res['title']}", ""]
    if sur:
        L += ["> **SURROGATE simulator** (closed-form stand-in for development, not DEM): "
              "these numbers test the loop, not the physics.", ""]
    L += answer(res)
    L += [f"- simulator: `{res['simulator']}` {res.get('simulator_label', '')}",
          f"- loop scale: `{res['scale']}` (replica count), replicas (seeds): {res['replicas']}",
          f"- compared on: **{res['compare_on']}** ({res['held_out_points']} held-out points, "
          f"{res['blind_points']} blind/withheld points)"
          + ("; gain on **cross-validated** predictions (each condition predicted by a fit "
             "without it; [loop].split = \"by_condition\")" if res.get("gain_on") == "cross_validation" else ""),
          *(["- fitted points **verified by direct runs** ([loop].verify_fitted): every score and "
             "prediction below is from runs at the fitted parameters, not the response surface"]
            if res.get("verified_fitted") else []),
          "",
          "## Verdict", "", f"**{v['statement']}**", ""]
    if v.get("cause"):
        spread = v.get("rms_z_after_replicas") or []
        L += [f"- {res.get('gain_on', res['compare_on'])} RMS z before → after: {_fmt(v['rms_z_before'])} → {_fmt(v['rms_z_after'])} "
              f"(gain {100 * v['gain']:.0f} %)",
              f"- spread over replicas (RMS z after): {', '.join(_fmt(x) for x in spread)}",
              f"- ΔBIC {_fmt(v['delta_bic'])}, ΔAIC {_fmt(v['delta_aic'])}"]
        why = v.get("ambiguity") or {n: "ΔBIC within margin" for n in v["ambiguous_with"]}
        for n, reason in why.items():
            L.append(f"- not distinguishable from `{n}`: {reason}")
        L.append("")
    b = res["baseline"]
    cal = b.get("calibrated", list(b["params"]))
    L += ["## Baseline", "",
          "Calibrated parameters (SI): " + (", ".join(f"`{k}` = {_fmt(b['params'][k], 4)}" for k in cal)
                                            or "none (every baseline value is fixed)"),
          "", "Fixed (SI, as the case gives them): " +
          (", ".join(f"`{k}` = {_fmt(x, 4)}" for k, x in b["params"].items() if k not in cal) or "none"), "",
          f"- residual signature (calibration): {', '.join(b['signature_calibration'])}",
          f"- residual signature (held out): {', '.join(b['signature_held_out'])}",
          f"- {res['compare_on']} χ² = {_fmt(b['ic']['chi2'])} over n = {b['ic']['n']}, RMS z = {_fmt(b['rms_z'])}",
          "", "| observable | χ² (cal) | n | p | mean z | significant |", "|---|---|---|---|---|---|"]
    for k, d in b["details_calibration"].items():
        L.append(f"| {k} | {_fmt(d['chi2'])} | {d['n']} | {_fmt(d['p'])} | {_fmt(d['mean_z'])} | {d['significant']} |")
    L += ["", "## Candidates", "",
          "| candidate | k added | calibrated parameters (SI) | χ² | ΔAIC | ΔBIC | RMS z | prior signature matched |",
          "|---|---|---|---|---|---|---|---|"]
    for n, c in res["candidates"].items():
        if "ic" not in c:
            L.append(f"| {n} | — | {c.get('skipped', '')} | | | | | |")
            continue
        ps = ", ".join(f"{k}={_fmt(x)}" for k, x in c["params"].items())
        L.append(f"| {n} | {c['ic']['k_added']} | {ps} | {_fmt(c['ic']['chi2'])} | {_fmt(c['delta_aic'])} "
                 f"| {_fmt(c['delta_bic'])} | {_fmt(c['rms_z'])} | {', '.join(c['signature_match']) or '—'} |")
    blind = [(k, i) for k, ob in res["observables"].items() for i, (u, h) in
             enumerate(zip(ob["usable"], ob["held_out"])) if h and not u]
    if blind:
        best = v.get("cause")
        L += ["", "## Blind predictions (withheld or missing measurements)", "",
              "| observable | condition | baseline | " + (best or "best candidate") + " |", "|---|---|---|---|"]
        for k, i in blind:
            ob = res["observables"][k]
            unit, f = EDGE.get(ob["unit"], (ob["unit"], 1.0))
            xu, xf = X_EDGE.get(ob["x_name"], ("SI", 1.0))
            pb = _back(res["baseline"]["prediction"][k], ob["space"])[i] * f
            pc = _back(res["candidates"][best]["prediction"][k], ob["space"])[i] * f if best else float("nan")
            L.append(f"| {ob['name']} [{unit}] | {ob['x_name']} = {_fmt(ob['x'][i] * xf)} {xu} | {_fmt(pb)} | {_fmt(pc)} |")
    L += ["", "## Plots", ""] + [f"![{p.stem}]({p.name})" for p in pngs] + [""]
    return "\n".join(L)


def write_report(results: list, outdir) -> Path:
    """Write index.md, one <case>.md per result, PNG plots and results.json into ``outdir``."""
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    rows = []
    for res in results:
        pngs = []
        for key in res["observables"]:
            p = outdir / f"{res['case']}_{key.replace('.', '_')}.png"
            plot_observable(res, key, p)
            pngs.append(p)
        (outdir / f"{res['case']}.md").write_text(case_markdown(res, pngs))
        v = res["verdict"]
        gain = f"{100 * v['gain']:.0f} %" if v.get("cause") else "—"
        rows.append(f"| [{res['case']}]({res['case']}.md) | {res['simulator']} | "
                    f"{', '.join(res['baseline']['signature_calibration'])} | {v.get('cause') or '—'} | {gain} | {v['statement']} |")
    idx = ["# Validation report", "",
           "Generated by `python -m tools validate`. Cases run on the `surrogate` simulator test the "
           "loop only (closed-form stand-in, not DEM).", "",
           "| case | simulator | baseline signature (calibration) | named cause | gain (RMS z, compared part) | verdict |",
           "|---|---|---|---|---|---|"] + rows + [""]
    (outdir / "index.md").write_text("\n".join(idx))
    (outdir / "results.json").write_text(json.dumps(_jsonable(results), indent=1))
    return outdir / "index.md"
