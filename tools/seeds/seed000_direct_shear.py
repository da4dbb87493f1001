"""Seed 000 direct shear box (protocol): which decks, which observables, which report.

Decks: ``templates/direct_shear.in.j2`` with ``mudstone_quick_shear.params.toml`` (quick shear at
constant velocity) and ``mudstone_shear_creep.params.toml`` (stepwise creep with a shear-stress
servo and fix creep/clock); running and reading them is tools.direct_shear's (run_case,
quick_record, quick_series, creep_records: through tools.experiment, cached by the deck text,
rank count and binary build id). Observables: Table 1's peak shear stresses and their
Mohr-Coulomb line (validation/data/mudstone_quick_shear.csv), the creep stages of
validation/data/mudstone_creep_stages.csv (Chen's superposition, stage metrics). Reports:
``seed000_quick_final.json``, ``seed000_calibration.json``, ``seed000_creep_predictions.json``.

Command line (``python -m tools.direct_shear ...``, served by :func:`main`)::

    quick  [--sigma 0.2e6 ...] [--set k=v ...]      peak tau per sigma_n, Mohr-Coulomb fit
    creep  [--set k=v ...]                          stepwise creep, Chen's method, stage metrics
    calibrate-quick [--iters 3]                     secant iterations of (c, mu_p) on Table 1
    calibrate-quick-stiff / calibrate-psc / calibrate-psc-joint   (logs in validation/results/;
                                                    tools.seeds.seed000_calibration)
    calibration [--quick-log F] [--psc-log F ...]   seed000_calibration.json from those logs
    predict [RUN_DIR]                               blind stage predictions of that calibration
    final-quick --c C --mu MU                       the five Table 1 quick shears of a model
    micro RUN_DIR                                   porosity/coordination, cracks, displacement

Results only flow out: seed000_calibration.json is written by ``calibration`` alone (command
line and the logs' sha1 inside) and read by ``predict``, whose output carries its command line
and the sha1 of the calibration file and of the deck it ran, and by the deck renderer: the
mudstone .params.toml files declare it as their named parameter set ``seed000_Rprime``
([meta.param_set], tools.deck), so its switches and parameters ARE the templates' defaults (the
.params.toml carry no value for them). One way, nothing kept twice::

    calibration logs -> calibration -> seed000_calibration.json -> every render
                                                                    (decks/mudstone_*[_paper],
                                                                     tools.experiment runs)

``calibration`` re-renders the committed decks that use the file it wrote (both scales;
tests/test_seed000_decks.py fails while a committed deck and the file disagree). The file is
made at CI scale; the paper-scale decks carry the same micro-parameters, untested at that scale.
"""
from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

from .. import ROOT
from ..analysis import creep as C
from .. import direct_shear as DS

TABLE1 = ROOT / "validation" / "data" / "mudstone_quick_shear.csv"
STAGES = ROOT / "validation" / "data" / "mudstone_creep_stages.csv"


def table1():
    import pandas as pd
    t = pd.read_csv(TABLE1)
    return np.round(t["sigma_n_MPa"].to_numpy() * 1e6), np.round(t["tau_peak_MPa"].to_numpy() * 1e6)


def instant_strain_target(tau: float = 1.0e5) -> float:
    """Instantaneous shear strain of the creep stage at ``tau`` (calibration stages only).

    Seed 000 Section 4: creep strain after decelerating creep eps_c and its share s of the total
    strain at the end of decelerating creep -> eps_0 = eps_c (1/s - 1) (validation/data/
    mudstone_creep_stages.csv; 100 kPa: 8.95e-4 at 47 % -> 1.009e-3).
    """
    t = stages_table()
    row = t[(t["tau_kPa"].astype(float) == tau / 1e3) & (t["status"] == "value")]
    if row.empty:
        raise ValueError(f"instant_strain_target: no calibration stage at tau = {tau:g} Pa")
    ec, sh = float(row["creep_strain_after_decel_1"].iloc[0]), float(row["creep_share_1"].iloc[0])
    return ec * (1.0 / sh - 1.0)




def stages_table():
    import pandas as pd
    t = pd.read_csv(STAGES)
    return t


#: packings of the five-stage test: (seed of the insertion, seed of the size draw); the first is
#: the decks' default (a user running decks/mudstone_* gets it), the others are replicas
PACKINGS = [(15485863, 32452843), (49979687, 67867967), (86028121, 104395301)]
#: per-stage fields whose replica spread the predictions carry
SPREAD_FIELDS = ("instantaneous_strain", "creep_strain_after_decel", "decel_duration_h", "creep_share",
                 "creep_strain_end", "median_creep_stress_kPa", "stage_creep_time_h")

STAGE_HELD_FRACTION = 0.95   # a creep stage "holds" when its median creep-phase stress >= this x target


def truncated_stages(run_dir) -> set:
    """Stages the deck ended at its DEM step cap before their creep time was reached (the
    deck's log line ``STAGE k truncated at creep_time ... (max_steps_stage)``)."""
    import re
    log = Path(run_dir) / "log.liggghts"
    if not log.exists():
        return set()
    return {int(m) for m in re.findall(r"^STAGE (\d+) truncated", log.read_text(errors="replace"), re.M)}


def predict_stages(run_dir, calibration: dict, out=None, provenance: dict | None = None) -> dict:
    """Per-stage predictions of a five-stage creep run (Chen's superposition), for all stages:
    creep strain after decelerating creep, its duration, creep share, creep strain at the stage
    end, and whether the stage stress was held (median creep-phase shear stress >=
    STAGE_HELD_FRACTION x target; a stage that is not held is reported as creep failure, its
    curve metrics are then those of a specimen that could not carry the load), the creep time the
    stage reached and whether the deck's step cap truncated it (then its prediction says so and
    its metrics describe a shorter stage). ``calibration``
    (parameters and where they came from) is stored with the rows."""
    recs, raw = DS.creep_records(run_dir)
    pr = DS.read_shear_print(run_dir)
    cut = truncated_stages(run_dir)
    rows = []
    status = {}
    t = stages_table()
    for _, row in t.iterrows():
        status[round(float(row["tau_kPa"]) * 1e3)] = str(row["status"])
    for r in sorted(recs, key=lambda r: r["tau"]):
        k = round(r["tau"])
        stg = int(round(r["tau"] / recs[0]["tau"])) if recs[0]["tau"] else 0
        sel = (pr["phase"] == 2) & (np.abs(pr["tau_target_Pa"] - r["tau"]) < 1.0)
        held_tau = float(np.median(pr["tau_Pa"][sel])) if sel.any() else float("nan")
        held = bool(np.isfinite(held_tau) and held_tau >= STAGE_HELD_FRACTION * r["tau"])
        m = r["metrics"] or {}
        ct = pr["creep_time_s"][sel]
        trunc = stg in cut
        rows.append({"stage": stg, "tau_kPa": r["tau"] / 1e3, "data_status": status.get(k, "?"),
                     "stress_held": held, "median_creep_stress_kPa": held_tau / 1e3,
                     "stage_creep_time_h": float(ct.max() - ct.min()) / 3600.0 if sel.any() else 0.0,
                     "truncated": trunc,
                     "prediction": ("truncated (the creep clock's step cap ended the stage early)" if trunc
                                    else "creep" if held else "creep failure (stage stress not sustained)"),
                     "instantaneous_strain": m.get("instantaneous_strain"),
                     "creep_strain_after_decel": m.get("creep_strain_after_decel"),
                     "decel_duration_h": (m["decel_duration"] / 3600.0) if m else None,
                     "creep_share": m.get("creep_share"),
                     "creep_strain_end": m.get("creep_strain_end")})
    doc = {"model": "CI box (2,308 spheres), PFC linear contacts + parallel bond + stress corrosion",
           "run": str(Path(run_dir).resolve().relative_to(ROOT)) if Path(run_dir).resolve().is_relative_to(ROOT) else str(run_dir),
           "calibration": calibration, "predictions": rows,
           "note": "300 and 400 kPa are withheld in the data (blind); 500 kPa has no printed value. "
                   "Nothing was tuned to the 300-500 kPa stages."}
    doc.update(provenance or {})
    if out:
        Path(out).write_text(json.dumps(doc, indent=1, default=float))
    return doc


def with_replicas(docs: list) -> dict:
    """The predictions of ``docs[0]`` (predict_stages of the decks' packing, PACKINGS[0]) with the
    replica spread over all ``docs`` (one per packing) added to each stage: ``replicas`` = the
    number of packings that reached the stage, ``stress_held_replicas`` (how many held it) and,
    per SPREAD_FIELDS entry, ``<field>_spread`` = {values (one per packing, None where the
    packing gave none), min, max, sd (sample SD over the finite values; None below 2)}. The
    stage fields themselves stay those of the decks' packing (today's fields, unchanged)."""
    base = docs[0]
    by = [{round(r["tau_kPa"]): r for r in d["predictions"]} for d in docs]
    for row in base["predictions"]:
        k = round(row["tau_kPa"])
        rs = [b.get(k) for b in by]
        row["replicas"] = sum(r is not None for r in rs)
        row["stress_held_replicas"] = sum(bool(r and r["stress_held"]) for r in rs)
        for f in SPREAD_FIELDS:
            vals = [None if r is None or r.get(f) is None or not math.isfinite(float(r[f])) else float(r[f])
                    for r in rs]
            fin = [v for v in vals if v is not None]
            row[f + "_spread"] = {"values": vals, "min": min(fin) if fin else None,
                                  "max": max(fin) if fin else None,
                                  "sd": float(np.std(fin, ddof=1)) if len(fin) >= 2 else None}
    base["replica_runs"] = [d["run"] for d in docs]
    base["replica_packings"] = [list(p) for p in PACKINGS[:len(docs)]]
    return base


def final_quick(c, mu_p, scale="ci", out=None, dump_sigma=4.0e5, dump_every=None, base=None):
    """Quick shear at the five Table 1 normal stresses with (c, mu_p) and the fixed deck
    parameters ``base`` (e.g. contact_law, G); fit and residual vs Table 1; writes
    validation/results/seed000_quick_final.json. Runs two at a time."""
    sig_m, tau_m = table1()
    jobs = []
    for sn in sig_m:                 # the dump_sigma run also writes dumps (micro-analysis)
        ov = dict(base or {})
        ov.update({"c": c, "mu_p": mu_p})
        if dump_every and abs(sn - dump_sigma) < 1.0:
            ov["dump_every"] = int(dump_every)
        jobs.append((sn, ov))
    from concurrent.futures import ThreadPoolExecutor
    with ThreadPoolExecutor(max_workers=2) as ex:
        ser = [r for part in ex.map(lambda j: DS.quick_series([j[0]], j[1], scale, jobs=1), jobs) for r in part]
    s = np.array([a for a, _, _ in ser])
    t = np.array([b for _, b, _ in ser])
    f = C.mohr_coulomb_fit(s, t)
    fm = C.mohr_coulomb_fit(sig_m, tau_m)
    peaks_at, eps100 = [], None
    for sn, _, d in ser:
        r = DS.quick_record(d)
        peaks_at.append(float(r["strain"][int(np.argmax(r["stress"]))]))
        if abs(sn - 2.0e5) < 1.0:
            eps100 = DS.strain_at_stress(r, 1.0e5) - float(r["strain"][0])
    # G as the decks ran it (base, else the template default: no longer 0.1 GPa since 997209c)
    model = DS.deck_model("mudstone_quick_shear", scale, {**(base or {}), "c": c, "mu_p": mu_p})
    doc = {"c": c, "mu_p": mu_p, "base": dict(base or {}), "G": float(model["G"]), "model": model,
           "scale": scale,
           "sigma_n_Pa": s.tolist(), "tau_peak_Pa": t.tolist(), "strain_at_peak": peaks_at,
           "strain_at_100kPa_sigma200kPa": eps100, "instant_strain_target_100kPa": instant_strain_target(1.0e5),
           "table1_tau_peak_Pa": tau_m.tolist(), "residual_Pa": (t - tau_m).tolist(),
           "rms_residual_Pa": float(np.sqrt(np.mean((t - tau_m) ** 2))),
           "fit": f.as_dict(), "table1_refit": fm.as_dict(),
           "runs": [str(Path(d).relative_to(ROOT)) for _, _, d in ser]}
    o = Path(out or ROOT / "validation" / "results" / "seed000_quick_final.json")
    o.write_text(json.dumps(doc, indent=1))
    return doc


# ------------------------------------------------------------------ calibration file
CALIBRATION = ROOT / "validation" / "results" / "seed000_calibration.json"
CALIBRATION_COMMAND = "python -m tools.direct_shear calibration"
QUICK_LOG = ROOT / "validation" / "results" / "seed000_quick_calibration_rolling.json"
PSC_LOGS = (ROOT / "validation" / "results" / "seed000_psc_joint_rolling.json",
            ROOT / "validation" / "results" / "seed000_psc_joint_rolling_sa005.json")
CALIBRATION_DIGITS = 4      # significant digits kept of a calibrated value


def _rel(p) -> str:
    p = Path(p).resolve()
    return str(p.relative_to(ROOT)) if p.is_relative_to(ROOT) else str(p)


def file_sha1(path) -> str:
    import hashlib
    return hashlib.sha1(Path(path).read_bytes()).hexdigest()


def _value(v):
    """A logged deck value as the deck gets it: a number where it parses, else the string."""
    try:
        return float(v)
    except (TypeError, ValueError):
        return v


def _round(v: float) -> float:
    return float(f"{float(v):.{CALIBRATION_DIGITS}g}")


def calibration_file(quick_log=QUICK_LOG, psc_logs=PSC_LOGS, out=CALIBRATION, command=None) -> dict:
    """seed000_calibration.json from the calibration logs (its only writer).

    Quick shear: the best evaluation of a ``calibrate-quick-stiff`` log (smallest |scaled
    residual|^2, the rule of :func:`tools.seeds.seed000_calibration.calibrate_quick_stiff`): G, c and its strength unknown, the
    log's fixed ``base`` values (switches and parameters). Stress corrosion: the best evaluation
    (smallest |r|^2) over the ``calibrate-psc-joint`` logs, whose base must be the quick
    calibration's result. Values are kept to CALIBRATION_DIGITS significant digits. The file
    carries the command line and the sha1 of every log it was made from.
    """
    from .seed000_calibration import STRENGTH_UNKNOWNS
    q = json.loads(Path(quick_log).read_text())
    best_q = min(range(len(q["evaluations"])),
                 key=lambda i: float(np.sum(np.square(q["evaluations"][i]["residual_scaled"]))))
    eq = q["evaluations"][best_q]
    third = next(k for k in STRENGTH_UNKNOWNS if k in eq)
    base = {k: _value(v) for k, v in q.get("base", {}).items()}
    switches = {"bond_model": "psc"}
    switches.update({k: v for k, v in base.items() if isinstance(v, str)})
    params = {"G": _round(eq["G"]), "c": _round(eq["c"])}
    params.update({k: v for k, v in base.items() if not isinstance(v, str) and k != third})
    params[third] = _round(eq[third])
    evals = []
    for lp in psc_logs:
        d = json.loads(Path(lp).read_text())
        pb = {k: _value(v) for k, v in d.get("base", {}).items()}
        for k in ("G", "c", third):
            if k in pb and not math.isclose(pb[k], params[k], rel_tol=1e-9):
                raise ValueError(f"calibration: {_rel(lp)} ran with {k} = {pb[k]:g}, the quick "
                                 f"calibration gives {params[k]:g} (its upstream)")
        evals += [(e, lp) for e in d["evaluations"]]
    best_p, best_log = min(evals, key=lambda el: el[0]["sum_sq"])
    for k in ("psc_beta1", "psc_beta2", "psc_sigma_a_ratio"):
        params[k] = _round(best_p[k])
    inputs = [Path(quick_log), *map(Path, psc_logs)]
    doc = {"switches": switches, "params": params, "scale": "ci",
           "procedure": {
               "quick_shear": f"calibrate-quick-stiff --third {third}: best of {len(q['evaluations'])} "
                              f"evaluations (evaluation {best_q + 1}, smallest |scaled residual|^2) in "
                              f"{_rel(quick_log)}; targets {q.get('target')}",
               "psc": f"calibrate-psc-joint: best of {len(evals)} evaluations (smallest |r|^2 = "
                      f"{best_p['sum_sq']:.3g}) in {', '.join(_rel(p) for p in psc_logs)}; "
                      f"calibration stages 100/200 kPa only"},
           "written_by": CALIBRATION_COMMAND,
           "command": command or CALIBRATION_COMMAND,
           "inputs": {_rel(p): file_sha1(p) for p in inputs}}
    Path(out).write_text(json.dumps(doc, indent=1) + "\n")
    return doc


def rerender_decks(calibration=CALIBRATION) -> list:
    """Re-render (both scales, into decks/) every template whose [meta.param_set] file is
    ``calibration``; returns the deck paths (none for a calibration file no template uses)."""
    from .. import deck as D
    return [D.render(name, scale) for name in D.templates_using(calibration) for scale in D.SCALES]


def read_calibration(path=CALIBRATION) -> dict:
    """A calibration file written by :func:`calibration_file` (a hand-kept file is refused)."""
    cal = json.loads(Path(path).read_text())
    if cal.get("written_by") != CALIBRATION_COMMAND:
        raise ValueError(f"{_rel(path)}: not written by `{CALIBRATION_COMMAND}` (no 'written_by'); "
                         f"run that command to make it")
    return cal


# ------------------------------------------------------------------ CLI
def _kv(items):
    out = {}
    for it in items or []:
        k, _, v = it.partition("=")
        out[k] = v
    return out


def main(argv=None):
    from .seed000_calibration import (STRENGTH_UNKNOWNS, calibrate_psc, calibrate_psc_joint,
                                      calibrate_quick, calibrate_quick_stiff)
    ap = argparse.ArgumentParser(prog="python -m tools.direct_shear")
    sub = ap.add_subparsers(dest="cmd", required=True)
    q = sub.add_parser("quick")
    q.add_argument("--sigma", type=float, action="append")
    q.add_argument("--set", action="append", default=[])
    q.add_argument("--scale", default="ci")
    cr = sub.add_parser("creep")
    cr.add_argument("--set", action="append", default=[])
    cr.add_argument("--scale", default="ci")
    cq = sub.add_parser("calibrate-quick")
    cq.add_argument("--iters", type=int, default=3)
    cq.add_argument("--c0", type=float, default=3.33e4)
    cq.add_argument("--mu0", type=float, default=0.5)
    cq.add_argument("--sigma", type=float, action="append", help="normal stresses (default Table 1)")
    cq.add_argument("--set", action="append", default=[], help="fixed deck parameters, e.g. contact_law=hertz rolling_model=off G=1e8 (the first model)")
    cq.add_argument("--log", default=str(ROOT / "validation" / "results" / "seed000_quick_calibration.json"))
    cs = sub.add_parser("calibrate-quick-stiff", help="(G, c, mu_p) on Table 1 + the 100 kPa instantaneous strain")
    cs.add_argument("--iters", type=int, default=4)
    cs.add_argument("--g0", type=float, default=4.3e8)
    cs.add_argument("--c0", type=float, default=1.631e5)
    cs.add_argument("--mu0", type=float, default=0.5)
    cs.add_argument("--sigma", type=float, action="append", help="normal stresses (default 0.2 and 1.0 MPa)")
    cs.add_argument("--set", action="append", default=[], help="fixed deck parameters, e.g. contact_law=linear")
    cs.add_argument("--third", default="mu_p", choices=sorted(STRENGTH_UNKNOWNS),
                    help="strength unknown for the slope: mu_p, or rolling_eta (with --set rolling_model=iwashita_oda mu_p=...)")
    cs.add_argument("--log", default=str(ROOT / "validation" / "results" / "seed000_quick_calibration_stiff.json"))
    cp = sub.add_parser("calibrate-psc")
    cp.add_argument("--beta1", type=float, default=1e-8)
    cp.add_argument("--iters", type=int, default=1)
    cp.add_argument("--set", action="append", default=[])
    cp.add_argument("--log", default=str(ROOT / "validation" / "results" / "seed000_psc_calibration.json"))
    cj = sub.add_parser("calibrate-psc-joint", help="(beta1, beta2, sigma_a) on the 100/200 kPa stages")
    cj.add_argument("--beta2", type=float, action="append")
    cj.add_argument("--sa", type=float, action="append", help="sigma_a / sigma_c values")
    cj.add_argument("--beta1", type=float, default=3e-7)
    cj.add_argument("--secant", type=int, default=1)
    cj.add_argument("--set", action="append", default=[])
    cj.add_argument("--log", default=str(ROOT / "validation" / "results" / "seed000_psc_joint.json"))
    pp = sub.add_parser("predict", help="per-stage predictions of a five-stage creep run -> JSON "
                        "(RUN_DIR, or the run of the calibration file's parameters: run cached by deck hash)")
    pp.add_argument("run_dir", nargs="?", default=None)
    pp.add_argument("--scale", default=None, help="default: the calibration's scale")
    pp.add_argument("--calibration", default=str(CALIBRATION),
                    help=f"written by `{CALIBRATION_COMMAND}` (its declared output)")
    pp.add_argument("--out", default=str(ROOT / "validation" / "results" / "seed000_creep_predictions.json"))
    pp.add_argument("--packings", type=int, default=3,
                    help=f"packings run (1..{len(PACKINGS)}, default 3; the first is the decks' own): "
                         "each stage gets the replica spread of its fields (ignored with RUN_DIR)")
    pp.add_argument("--jobs", type=int, default=2, help="runs at once (default 2)")
    cf = sub.add_parser("calibration", help="seed000_calibration.json from the calibration logs")
    cf.add_argument("--quick-log", default=str(QUICK_LOG))
    cf.add_argument("--psc-log", action="append", default=None)
    cf.add_argument("--out", default=str(CALIBRATION))
    fq = sub.add_parser("final-quick")
    fq.add_argument("--c", type=float, required=True)
    fq.add_argument("--mu", type=float, required=True)
    fq.add_argument("--dump-every", type=int, default=2000)
    fq.add_argument("--set", action="append", default=[], help="fixed deck parameters, e.g. contact_law=linear G=...")
    mi = sub.add_parser("micro")
    mi.add_argument("run_dir")
    a = ap.parse_args(argv)
    if a.cmd == "quick":
        sig = a.sigma or list(table1()[0])
        ser = DS.quick_series(sig, _kv(a.set), a.scale)
        for s, t, d in ser:
            print(f"sigma_n {s/1e6:.3f} MPa  tau_peak {t/1e6:.4f} MPa  {d}")
        if len(ser) > 1:
            f = C.mohr_coulomb_fit([s for s, _, _ in ser], [t for _, t, _ in ser])
            print(f"fit: tau = {f.tan_phi:.4f} sigma + {f.c/1e6:.4f} MPa (phi {f.phi_deg:.2f} deg, R2 {f.r2:.4f})")
    elif a.cmd == "creep":
        rd = DS.run_case("mudstone_shear_creep", a.scale, _kv(a.set))
        recs, raw = DS.creep_records(rd)
        for r in recs:
            print(r["tau"], r["metrics"], r["t_failure"])
    elif a.cmd == "calibrate-quick":
        best, log = calibrate_quick(a.c0, a.mu0, a.iters, log_path=a.log, sigmas=a.sigma, base=_kv(a.set))
        print(json.dumps(best, indent=1))
    elif a.cmd == "calibrate-quick-stiff":
        best, log = calibrate_quick_stiff(a.g0, a.c0, a.mu0, a.iters, sigmas=tuple(a.sigma or (2.0e5, 1.0e6)),
                                          base=_kv(a.set), log_path=a.log, third=a.third)
        print(json.dumps(best, indent=1))
    elif a.cmd == "calibrate-psc":
        best, log = calibrate_psc(_kv(a.set), a.beta1, a.iters, log_path=a.log)
        print(json.dumps(best, indent=1, default=float))
    elif a.cmd == "calibrate-psc-joint":
        best, log = calibrate_psc_joint(_kv(a.set), tuple(a.beta2 or (10.0, 30.0)), tuple(a.sa or (0.0, 0.3)),
                                        a.beta1, a.secant, log_path=a.log)
        print(json.dumps(best, indent=1, default=float))
    elif a.cmd == "calibration":
        import shlex
        cmd = "python -m tools.direct_shear " + " ".join(map(shlex.quote, argv if argv is not None
                                                              else __import__("sys").argv[1:]))
        doc = calibration_file(a.quick_log, a.psc_log or PSC_LOGS, a.out, command=cmd)
        print(json.dumps({k: doc[k] for k in ("switches", "params")}, indent=1))
        for deck in rerender_decks(a.out):     # the decks whose parameter set this file is
            print(f"re-rendered {_rel(deck)}")
    elif a.cmd == "predict":
        import shlex
        from .. import experiment as X
        if not 1 <= a.packings <= len(PACKINGS):
            ap.error(f"predict: --packings must be 1..{len(PACKINGS)}, got {a.packings}")
        cal = read_calibration(a.calibration)
        if a.run_dir:
            rds = [Path(a.run_dir)]
        else:                      # the five-stage test with the calibrated parameters, per packing
            ov = {**cal.get("switches", {}), **cal["params"]}
            scale = a.scale or cal.get("scale", "ci")
            prog = X.Progress("seed000 predict", expected=a.packings, jobs=a.jobs)
            sl = X.slots(a.jobs)
            rds = X.pmap(lambda pk: X.run("mudstone_shear_creep", scale,
                                          {**ov, "seed": pk[0], "seed_sizes": pk[1]}, 1, slots=sl,
                                          timeout=4 * 3600, progress=prog).folder,
                         PACKINGS[:a.packings], workers=a.jobs)
        cmd = "python -m tools.direct_shear " + " ".join(map(shlex.quote, argv if argv is not None
                                                              else __import__("sys").argv[1:]))
        inputs = {_rel(a.calibration): file_sha1(a.calibration)}
        inputs.update({_rel(rd / "in.mudstone_shear_creep"): file_sha1(rd / "in.mudstone_shear_creep")
                       for rd in rds})
        docs = [predict_stages(rd, cal) for rd in rds]
        doc = with_replicas(docs)
        doc.update({"command": cmd, "inputs": inputs})
        Path(a.out).write_text(json.dumps(doc, indent=1, default=float))
        for r in doc["predictions"]:
            print(r)
    elif a.cmd == "final-quick":
        print(json.dumps(final_quick(a.c, a.mu, dump_every=a.dump_every, base=_kv(a.set)), indent=1))
    elif a.cmd == "micro":
        from ..direct_shear_micro import analyse_micro
        print(json.dumps(analyse_micro(Path(a.run_dir)), indent=1))


