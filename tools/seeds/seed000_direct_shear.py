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
    predict [RUN_DIR] [--packings 3]                blind stage predictions of that calibration,
                                                    with the replica spread (tools.seeds.seed000_predict)
    final-quick --c C --mu MU                       the five Table 1 quick shears of a model
                                                    (tools.seeds.seed000_quick_replicas)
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


# the five-stage predictions and the quick-shear protocol live in their own modules; their names
# are served here too (tools.direct_shear and older callers import them from this module)
from .seed000_predict import (PACKINGS, SPREAD_FIELDS, STAGE_HELD_FRACTION,  # noqa: E402
                              predict_stages, truncated_stages, with_replicas)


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
        from .seed000_predict import predict_command
        predict_command(a, ap, argv)
    elif a.cmd == "final-quick":
        from .seed000_quick_replicas import final_quick
        print(json.dumps(final_quick(a.c, a.mu, dump_every=a.dump_every, base=_kv(a.set)), indent=1))
    elif a.cmd == "micro":
        from ..direct_shear_micro import analyse_micro
        print(json.dumps(analyse_micro(Path(a.run_dir)), indent=1))
