"""Seed 000 calibrations (protocol): which quick-shear and creep runs each calibration makes,
its targets (Table 1's Mohr-Coulomb line, the 100 kPa instantaneous strain, the 100/200 kPa
creep stages), its unknowns and its log. The optimisers are tools.validation.calibrate's
(Broyden with clipped steps, secant); the runs and records are tools.direct_shear's (called
through that module, so a test may replace quick_series / quick_record there).

Commands: ``python -m tools.direct_shear calibrate-quick | calibrate-quick-stiff | calibrate-psc |
calibrate-psc-joint`` (:mod:`tools.seeds.seed000_direct_shear` parses them).
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from .. import ROOT
from ..analysis import creep as C
from .. import direct_shear as DS
from .seed000_direct_shear import instant_strain_target, stages_table, table1


MAX_LOG_STEP = 1.0      # largest step of a log-scaled unknown per iteration (a factor e)
MAX_MU_STEP = 0.3       # largest step of the particle friction per iteration
MIN_MU = 0.05           # particle friction is kept above this
MU_FD_STEP = 0.15       # finite-difference step of the particle friction (initial Jacobian)
MAX_ETA_STEP = 0.02     # largest step of the rolling-resistance coefficient eta per iteration
MIN_ETA = 0.0           # eta = 0: no rolling moment cap left (the model switched off in effect)
ETA_FD_STEP = 0.01      # finite-difference step of eta (the slope rises ~0.1 per 0.01 near 0.06)

# the linear (friction-like) third unknown of calibrate_quick_stiff: deck key -> (FD step, max step, min)
STRENGTH_UNKNOWNS = {"mu_p": (MU_FD_STEP, MAX_MU_STEP, MIN_MU),
                     "rolling_eta": (ETA_FD_STEP, MAX_ETA_STEP, MIN_ETA)}


def _broyden(evaluate, x, r, J, iters, converged, check_start, log_dims, lin_dim,
             max_lin=MAX_MU_STEP, min_lin=MIN_MU):
    """Broyden iterations of the quick-shear calibrations (tools.validation.calibrate.broyden:
    log-scaled unknowns ``log_dims`` step at most MAX_LOG_STEP, the linear one ``lin_dim``
    at most max_lin and stays >= min_lin)."""
    from ..validation import calibrate as CAL
    return CAL.broyden(evaluate, x, r, J, iters, converged=converged, check_start=check_start,
                       log_dims=log_dims, lin_dim=lin_dim, max_log=MAX_LOG_STEP, max_lin=max_lin,
                       min_lin=min_lin)




def _runs(ser) -> list:
    """Run folders of a quick series as the logs record them (relative to the project)."""
    return [str(Path(d).relative_to(ROOT)) if Path(d).is_relative_to(ROOT) else str(d) for _, _, d in ser]


def calibrate_quick(c0=3.33e4, mu0=0.5, iters=3, scale="ci", np_=1, run_root=None,
                    sigmas=None, log_path=None, base=None):
    """Two-parameter secant (Broyden) iterations of (c, mu_p) on Table 1's fit.

    Targets: the cohesion c_m and slope tan(phi)_m of the least-squares line through Table 1.
    Residual r = (c_fit - c_m, tanphi_fit - tanphi_m). Step 0 evaluates (c0, mu0); step 1 a
    finite-difference Jacobian from two perturbed points (c x 1.5, mu + 0.15); then Newton steps
    with Broyden updates of the Jacobian. c is iterated in log space. Every evaluation (the five
    quick shears) is recorded in the convergence log, with the fixed deck parameters ``base`` and
    the model they give (:func:`deck_model`). The first model's log (seed000_quick_calibration.json)
    was made at the templates' defaults before 997209c: base contact_law=hertz rolling_model=off
    G=1e8 reproduces it now.
    """
    sig_m, tau_m = table1()
    fit_m = C.mohr_coulomb_fit(sig_m, tau_m)
    target = np.array([fit_m.c, fit_m.tan_phi])
    sigmas = sig_m if sigmas is None else np.asarray(sigmas)
    model = DS.deck_model("mudstone_quick_shear", scale, base, drop=("c", "mu_p"))
    log = []

    def evaluate(x):
        c, mu = math.exp(x[0]), x[1]
        ov = dict(base or {})
        ov.update({"c": c, "mu_p": mu})
        ser = DS.quick_series(sigmas, ov, scale, np_, run_root)
        s = np.array([a for a, _, _ in ser])
        t = np.array([b for _, b, _ in ser])
        f = C.mohr_coulomb_fit(s, t)
        r = np.array([f.c - target[0], f.tan_phi - target[1]])
        rms = float(np.sqrt(np.mean((np.interp(sig_m, s, t) - tau_m) ** 2))) if len(s) > 1 else float("nan")
        entry = {"c": c, "mu_p": mu, "sigma_n": s.tolist(), "tau_peak": t.tolist(),
                 "fit_c": f.c, "fit_tan_phi": f.tan_phi, "fit_phi_deg": f.phi_deg, "r2": f.r2,
                 "residual": r.tolist(), "rms_tau_vs_table1": rms,
                 "runs": _runs(ser)}
        log.append(entry)
        print(f"calibrate-quick: c={c:.4g} mu={mu:.4g} -> c_fit={f.c:.4g} tanphi={f.tan_phi:.4g} "
              f"rms={rms:.4g}", flush=True)
        if log_path:
            Path(log_path).write_text(json.dumps({"target": {"c": target[0], "tan_phi": target[1]},
                                                  "base": base or {}, "model": model,
                                                  "evaluations": log}, indent=1))
        return r

    from ..validation import calibrate as CAL
    x = np.array([math.log(c0), mu0])
    r = evaluate(x)
    J = CAL.fd_jacobian(evaluate, x, r, {0: math.log(1.5), 1: 0.15})
    _broyden(evaluate, x, r, J, iters, check_start=False, log_dims=(0,), lin_dim=1,
             converged=lambda r: abs(r[0]) < 0.02 * target[0] and abs(r[1]) < 0.02 * target[1])
    best = min(log, key=lambda e: (e["residual"][0] / target[0]) ** 2 + (e["residual"][1] / target[1]) ** 2)
    return best, log


def calibrate_quick_stiff(g0=4.3e8, c0=1.631e5, mu0=0.5, iters=4, scale="ci", np_=1, run_root=None,
                          sigmas=(2.0e5, 1.0e6), tau_e=1.0e5, base=None, log_path=None, tol=0.03,
                          third="mu_p"):
    """Three-parameter Broyden iterations of (G, c, mu_p) on Table 1 and the instantaneous strain.

    ``third`` names the strength unknown that steers the slope: "mu_p" (particle friction,
    start mu0) or "rolling_eta" (the rolling moment cap of iwashita_oda at a fixed mu_p in
    ``base``; start mu0 is then eta). Its FD step, step limit and bound: STRENGTH_UNKNOWNS.

    Targets: the cohesion c_m and slope tan(phi)_m of the least-squares line through Table 1, and
    the instantaneous shear strain eps_0 at tau_e = 100 kPa, sigma_n = 200 kPa
    (:func:`instant_strain_target`, a calibration stage). Residual
    r = (ln(eps_sim/eps_0), c_fit - c_m, tanphi_fit - tanphi_m), eps_sim = strain at tau_e in the
    quick shear at sigma_n = 200 kPa (which must be in ``sigmas``). Unknowns x = (ln G, ln c, mu_p).
    Initial Jacobian: d ln(eps)/d ln G = -1 (linear springs: strain ~ 1/G at fixed geometry),
    the (c, mu_p) columns by finite differences (c x 1.5, mu_p + 0.15), the G column of the
    strength residuals 0; Broyden updates afterwards. Steps are clipped (x e in G and c, 0.3 in
    mu_p). Every evaluation is logged.
    """
    sig_m, tau_m = table1()
    fit_m = C.mohr_coulomb_fit(sig_m, tau_m)
    eps_t = instant_strain_target(tau_e)
    target = np.array([0.0, fit_m.c, fit_m.tan_phi])
    scale_r = np.array([1.0, fit_m.c, fit_m.tan_phi])
    sigmas = np.asarray(sigmas, float)
    if not np.any(np.isclose(sigmas, 2.0e5)):
        raise ValueError("calibrate_quick_stiff: sigmas must contain 2e5 Pa (the creep normal stress)")
    if third not in STRENGTH_UNKNOWNS:
        raise ValueError(f"calibrate_quick_stiff: third = {third!r} is not one of {sorted(STRENGTH_UNKNOWNS)}")
    if third == "rolling_eta" and (base or {}).get("rolling_model") != "iwashita_oda":
        raise ValueError("calibrate_quick_stiff: third = 'rolling_eta' needs rolling_model=iwashita_oda in base")
    fd_h, max_lin, min_lin = STRENGTH_UNKNOWNS[third]
    model = DS.deck_model("mudstone_quick_shear", scale, base, drop=("G", "c", third))
    log = []

    def evaluate(x):
        g, c, mu = math.exp(x[0]), math.exp(x[1]), x[2]
        ov = dict(base or {})
        ov.update({"G": g, "c": c, third: mu})
        ser = DS.quick_series(sigmas, ov, scale, np_, run_root)
        s = np.array([a for a, _, _ in ser])
        t = np.array([b for _, b, _ in ser])
        rd200 = [d for a, _, d in ser if abs(a - 2.0e5) < 1.0][0]
        rec = DS.quick_record(rd200)
        eps = DS.strain_at_stress(rec, tau_e) - float(rec["strain"][0])
        f = C.mohr_coulomb_fit(s, t)
        r = np.array([math.log(max(eps, 1e-12) / eps_t), f.c - target[1], f.tan_phi - target[2]])
        entry = {"G": g, "c": c, third: mu, "sigma_n": s.tolist(), "tau_peak": t.tolist(),
                 "eps_at_tau_e": eps, "eps_target": eps_t,
                 "fit_c": f.c, "fit_tan_phi": f.tan_phi, "fit_phi_deg": f.phi_deg,
                 "residual": r.tolist(), "residual_scaled": (r / scale_r).tolist(),
                 "runs": _runs(ser)}
        log.append(entry)
        print(f"calibrate-quick-stiff: G={g:.4g} c={c:.4g} {third}={mu:.4g} -> eps100={eps:.4g} "
              f"(target {eps_t:.4g}) c_fit={f.c:.4g} tanphi={f.tan_phi:.4g}", flush=True)
        if log_path:
            Path(log_path).write_text(json.dumps({"target": {"eps_at_100kPa": eps_t, "c": target[1],
                                                             "tan_phi": target[2]},
                                                  "base": base or {}, "model": model,
                                                  "evaluations": log}, indent=1))
        return r

    from ..validation import calibrate as CAL
    x = np.array([math.log(g0), math.log(c0), mu0])
    r = evaluate(x)
    J0 = np.zeros((3, 3))
    J0[0, 0] = -1.0
    J = CAL.fd_jacobian(evaluate, x, r, {1: math.log(1.5), 2: fd_h}, J0)
    _broyden(evaluate, x, r, J, iters, converged=lambda r: bool(np.all(np.abs(r / scale_r) < tol)),
             check_start=True, log_dims=(0, 1), lin_dim=2, max_lin=max_lin, min_lin=min_lin)
    best = min(log, key=lambda e: float(np.sum(np.square(e["residual_scaled"]))))
    return best, log


def calibrate_psc(base: dict, beta1_0=1e-8, iters=2, scale="ci", np_=1, run_root=None,
                  log_path=None, factor0=10.0):
    """Secant iterations of log(psc_beta1) on the 100 and 200 kPa stages ONLY.

    Residual: mean over the two calibration stages of ln(creep strain sim / meas), sim = the
    creep strain gained over the stage (creep_strain_end), meas = the creep strain after
    decelerating creep (8.95e-4 and 40.91e-4, validation/data/mudstone_creep_stages.csv). beta2 and
    sigma_a/sigma_c stay at their values in ``base`` (too few calibration numbers for three
    parameters at this cost). The 300-500 kPa stages of the same runs are not looked at here.
    """
    t = stages_table()
    cal = t[t["status"] == "value"]
    meas = dict(zip(cal["tau_kPa"].astype(float) * 1e3, cal["creep_strain_after_decel_1"].astype(float)))
    model = DS.deck_model("mudstone_shear_creep", scale, base, drop=("psc_beta1",))
    log = []

    def evaluate(lb):
        ov = dict(base)
        ov["psc_beta1"] = math.exp(lb)
        rd = DS.run_case("mudstone_shear_creep", scale, ov, np_, run_root)
        recs, raw = DS.creep_records(rd)
        got = {}
        for r in recs:
            if round(r["tau"]) in {round(k) for k in meas} and r["metrics"]:
                got[r["tau"]] = r["metrics"]
        # creep strain gained over the stage (creep_strain_end): for a stabilised curve it equals
        # the creep strain after decelerating creep; unlike the latter it stays defined (and
        # large) when the stage does not decelerate or the stress level cannot be reached
        res = [math.log(max(got[k]["creep_strain_end"], 1e-9) / v) for k, v in meas.items() if k in got]
        r = float(np.mean(res)) if res else float("nan")
        entry = {"psc_beta1": math.exp(lb), "residual_mean_ln": r,
                 "calibration_stages": {f"{k/1e3:.0f}": got.get(k) for k in meas},
                 "run": str(rd.relative_to(ROOT)) if rd.is_relative_to(ROOT) else str(rd)}
        log.append(entry)
        print(f"calibrate-psc: beta1={math.exp(lb):.4g} -> mean ln(sim/meas) = {r:.4g}", flush=True)
        if log_path:
            Path(log_path).write_text(json.dumps({"base": base, "model": model,
                                                  "measured": {f"{k/1e3:.0f}": v for k, v in meas.items()},
                                                  "evaluations": log}, indent=1, default=float))
        return r

    from ..validation import calibrate as CAL
    CAL.secant(evaluate, math.log(beta1_0), math.log(factor0), iters, 2 * math.log(factor0), tol=0.1)
    best = min(log, key=lambda e: abs(e["residual_mean_ln"]) if np.isfinite(e["residual_mean_ln"]) else 1e9)
    return best, log


def calibrate_psc_joint(base: dict, beta2s=(10.0, 30.0), sigma_a_ratios=(0.0, 0.3), beta1_0=3e-7,
                        secant_iters=1, scale="ci", np_=1, run_root=None, log_path=None, jobs=2,
                        td_floor_h=1.0):
    """Joint stress-corrosion calibration (beta1, beta2, sigma_a/sigma_c) on the 100 and 200 kPa
    stages ONLY (two-stage runs: n_stages = 2, so the withheld 300/400 kPa stages are never run).

    Targets per calibration stage (validation/data/mudstone_creep_stages.csv): the creep strain
    after decelerating creep eps_c and the duration of decelerating creep t_d (40 h, 90 h).
    Residual vector r = (ln eps_c,sim/eps_c,meas, ln t_d,sim/t_d,meas) over both stages
    (eps_c,sim = creep strain after decelerating creep of tools.analysis.creep.stage_metrics,
    floored at 1e-9; t_d floored at ``td_floor_h``: a stage that does not decelerate scores as
    a 1 h transient). For every (beta2, sigma_a/sigma_c) of the grid, ln beta1 is set by a secant
    on the mean ln creep-strain ratio (as :func:`calibrate_psc`: start beta1_0, then x10 or /10,
    then ``secant_iters`` secant steps); the grid points run ``jobs`` at a time. The best
    evaluation minimises |r|^2. Everything is logged.
    """
    from concurrent.futures import ThreadPoolExecutor
    import threading
    t = stages_table()
    cal = t[t["status"] == "value"]
    meas_e = dict(zip(cal["tau_kPa"].astype(float) * 1e3, cal["creep_strain_after_decel_1"].astype(float)))
    meas_t = dict(zip(cal["tau_kPa"].astype(float) * 1e3, cal["decel_duration_h"].astype(float)))
    model = DS.deck_model("mudstone_shear_creep", scale, {**base, "bond_model": "psc"},
                       drop=("psc_beta1", "psc_beta2", "psc_sigma_a_ratio"))
    log, lock = [], threading.Lock()

    def evaluate(b1, b2, sa):
        ov = dict(base)
        ov.update({"bond_model": "psc", "psc_beta1": b1, "psc_beta2": b2, "psc_sigma_a_ratio": sa,
                   "n_stages": 2})
        rd = DS.run_case("mudstone_shear_creep", scale, ov, np_, run_root)
        recs, raw = DS.creep_records(rd)
        got = {r["tau"]: r["metrics"] for r in recs if r["metrics"]}
        r_e, r_t, stages = [], [], {}
        for k in meas_e:
            m = next((v for kk, v in got.items() if abs(kk - k) < 1.0), None)
            if m is None:
                r_e.append(math.log(1e-9 / meas_e[k]))
                r_t.append(math.log(td_floor_h / meas_t[k]))
                stages[f"{k/1e3:.0f}"] = None
                continue
            ec = max(float(m["creep_strain_after_decel"]), 1e-9)
            td = max(float(m["decel_duration"]) / 3600.0, td_floor_h)
            r_e.append(math.log(ec / meas_e[k]))
            r_t.append(math.log(td / meas_t[k]))
            stages[f"{k/1e3:.0f}"] = m
        r = np.array(r_e + r_t)
        entry = {"psc_beta1": b1, "psc_beta2": b2, "psc_sigma_a_ratio": sa,
                 "residual_ln_creep_strain": r_e, "residual_ln_decel_duration": r_t,
                 "sum_sq": float(r @ r), "calibration_stages": stages,
                 "run": str(rd.relative_to(ROOT)) if rd.is_relative_to(ROOT) else str(rd)}
        with lock:
            log.append(entry)
            print(f"calibrate-psc-joint: beta1={b1:.3g} beta2={b2:g} sa={sa:g} -> ln eps {np.round(r_e, 2)} "
                  f"ln t_d {np.round(r_t, 2)} |r|^2={r @ r:.3g}", flush=True)
            if log_path:
                Path(log_path).write_text(json.dumps({"base": base, "model": model, "measured_creep_strain": meas_e,
                                                      "measured_decel_duration_h": meas_t,
                                                      "evaluations": log}, indent=1, default=float))
        return float(np.mean(r_e))

    from ..validation import calibrate as CAL

    def grid_point(args):
        b2, sa = args
        CAL.secant(lambda lb: evaluate(math.exp(lb), b2, sa), math.log(beta1_0), math.log(10.0),
                   secant_iters, 2 * math.log(10.0), require_finite=False)

    grid = [(b2, sa) for b2 in beta2s for sa in sigma_a_ratios]
    with ThreadPoolExecutor(max_workers=max(1, int(jobs))) as ex:
        list(ex.map(grid_point, grid))
    best = min(log, key=lambda e: e["sum_sq"])
    return best, log
