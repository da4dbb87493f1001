"""Seed 000 direct shear box: render + run (tools.experiment) + reduce + micro-analysis.

Decks: ``templates/direct_shear.in.j2`` with ``mudstone_quick_shear.params.toml`` (quick shear at
constant velocity) and ``mudstone_shear_creep.params.toml`` (stepwise creep with a shear-stress
servo and fix creep/clock). Every run lives in ``runs/<case>/<scale>-<key>/`` (tools.experiment:
key of the deck text, rank count and binary build id); a folder with ``done`` in it is reused
(same deck text = same result: LIGGGHTS is deterministic for a fixed number of ranks).

Outputs read here: ``shear.print`` (columns in the template header), ``specimen.summary``,
``cracks.txt`` (crack log of fix parallel/bond), ``dump.shear`` (if dump_every > 0).

Command line (``python -m tools.direct_shear ...``)::

    quick  [--sigma 0.2e6 ...] [--set k=v ...]      peak tau per sigma_n, Mohr-Coulomb fit
    creep  [--set k=v ...]                          stepwise creep, Chen's method, stage metrics
    calibrate-quick [--iters 3]                     secant iterations of (c, mu_p) on Table 1
    calibrate-quick-stiff / calibrate-psc / calibrate-psc-joint   (logs in validation/results/)
    calibration [--quick-log F] [--psc-log F ...]   seed000_calibration.json from those logs
    predict [RUN_DIR]                               blind stage predictions of that calibration
    micro RUN_DIR                                   porosity/coordination, cracks, displacement

The calibrations use the engine of tools.validation.calibrate (Broyden, secant). Results only
flow out: seed000_calibration.json is written by ``calibration`` alone (command line and the
logs' sha1 inside) and read by ``predict``, whose output carries its command line and the sha1
of the calibration file and of the deck it ran, and by the deck renderer: the mudstone
.params.toml files declare it as their named parameter set ``seed000_Rprime``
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

from . import ROOT
from .analysis import creep as C
from . import experiment as X
from . import readers as R

PRINT_COLUMNS = ["step", "stage", "phase", "creep_time_s", "tau_Pa", "shear_strain", "shear_disp_m",
                 "normal_disp_m", "sigma_n_Pa", "n_tensile", "n_shear", "n_intact", "tau_target_Pa"]
TABLE1 = ROOT / "validation" / "data" / "mudstone_quick_shear.csv"
STAGES = ROOT / "validation" / "data" / "mudstone_creep_stages.csv"


# ------------------------------------------------------------------ running
def run_case(name: str, scale: str = "ci", overrides: dict | None = None, np_: int = 1,
             run_root: Path | None = None, timeout: float = 3600, quiet: bool = False) -> Path:
    """Render templates/<name> with overrides and run it (tools.experiment: cached by the deck
    text, rank count and binary); returns the run folder."""
    return X.run(name, scale, overrides, np_, runs_root=run_root, timeout=timeout, quiet=quiet).folder


def deck_model(name: str, scale: str = "ci", overrides: dict | None = None, drop=()) -> dict:
    """The model a run of templates/<name> with ``overrides`` gets: the resolved values of the
    template's parameter-set keys (contact_law, rolling_model, G, c, mu_p, rolling_eta, PSC...)
    minus ``drop`` (a calibration's unknowns). The calibration logs record it next to their
    ``base``: a base holds only what was overridden, the rest came from the templates' defaults,
    which are the calibrated model R' since 997209c (before: Hertz, G 0.1 GPa, rolling off)."""
    from . import deck as D
    ps = D.ParamSet(D.params_file(name))
    vals = ps.resolve(scale, overrides)
    keys = list(ps.param_set["values"]) if ps.param_set else []
    return {k: vals[k] for k in keys if k not in drop}


def read_shear_print(run_dir) -> dict:
    """shear.print as {column: array}, columns by the file's title line (PRINT_COLUMNS for files
    of decks written without one)."""
    tab = R.read_print(Path(run_dir) / "shear.print", default_names=PRINT_COLUMNS)
    return {c: tab[c].to_numpy() for c in tab.columns}


# ------------------------------------------------------------------ quick shear
def quick_record(run_dir) -> dict:
    pr = read_shear_print(run_dir)
    sel = pr["phase"] == 1
    return {"strain": pr["shear_strain"][sel], "stress": pr["tau_Pa"][sel],
            "normal_disp": pr["normal_disp_m"][sel], "sigma_n": pr["sigma_n_Pa"][sel],
            "n_tensile": pr["n_tensile"][sel], "n_shear": pr["n_shear"][sel],
            "step": pr["step"][sel]}


def quick_series(sigmas, overrides=None, scale="ci", np_=1, run_root=None, jobs: int = 2):
    """Quick shear at each normal stress; returns list of (sigma_n, tau_peak, run_dir).

    The runs are independent: up to ``jobs`` of them run at the same time (each on ``np_``
    ranks), in separate run folders; the result order is that of ``sigmas``.
    """
    from concurrent.futures import ThreadPoolExecutor

    def one(s):
        ov = dict(overrides or {})
        ov["sigma_n"] = float(s)
        rd = run_case("mudstone_quick_shear", scale, ov, np_, run_root)
        rec = quick_record(rd)
        return (float(s), float(np.max(rec["stress"])), rd)

    with ThreadPoolExecutor(max_workers=max(1, int(jobs))) as ex:
        return list(ex.map(one, sigmas))


def table1():
    import pandas as pd
    t = pd.read_csv(TABLE1)
    return np.round(t["sigma_n_MPa"].to_numpy() * 1e6), np.round(t["tau_peak_MPa"].to_numpy() * 1e6)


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
    from .validation import calibrate as CAL
    return CAL.broyden(evaluate, x, r, J, iters, converged=converged, check_start=check_start,
                       log_dims=log_dims, lin_dim=lin_dim, max_log=MAX_LOG_STEP, max_lin=max_lin,
                       min_lin=min_lin)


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
    model = deck_model("mudstone_quick_shear", scale, base, drop=("c", "mu_p"))
    log = []

    def evaluate(x):
        c, mu = math.exp(x[0]), x[1]
        ov = dict(base or {})
        ov.update({"c": c, "mu_p": mu})
        ser = quick_series(sigmas, ov, scale, np_, run_root)
        s = np.array([a for a, _, _ in ser])
        t = np.array([b for _, b, _ in ser])
        f = C.mohr_coulomb_fit(s, t)
        r = np.array([f.c - target[0], f.tan_phi - target[1]])
        rms = float(np.sqrt(np.mean((np.interp(sig_m, s, t) - tau_m) ** 2))) if len(s) > 1 else float("nan")
        entry = {"c": c, "mu_p": mu, "sigma_n": s.tolist(), "tau_peak": t.tolist(),
                 "fit_c": f.c, "fit_tan_phi": f.tan_phi, "fit_phi_deg": f.phi_deg, "r2": f.r2,
                 "residual": r.tolist(), "rms_tau_vs_table1": rms,
                 "runs": [str(Path(d).relative_to(ROOT)) if Path(d).is_relative_to(ROOT) else str(d)
                          for _, _, d in ser]}
        log.append(entry)
        print(f"calibrate-quick: c={c:.4g} mu={mu:.4g} -> c_fit={f.c:.4g} tanphi={f.tan_phi:.4g} "
              f"rms={rms:.4g}", flush=True)
        if log_path:
            Path(log_path).write_text(json.dumps({"target": {"c": target[0], "tan_phi": target[1]},
                                                  "base": base or {}, "model": model,
                                                  "evaluations": log}, indent=1))
        return r

    from .validation import calibrate as CAL
    x = np.array([math.log(c0), mu0])
    r = evaluate(x)
    J = CAL.fd_jacobian(evaluate, x, r, {0: math.log(1.5), 1: 0.15})
    _broyden(evaluate, x, r, J, iters, check_start=False, log_dims=(0,), lin_dim=1,
             converged=lambda r: abs(r[0]) < 0.02 * target[0] and abs(r[1]) < 0.02 * target[1])
    best = min(log, key=lambda e: (e["residual"][0] / target[0]) ** 2 + (e["residual"][1] / target[1]) ** 2)
    return best, log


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


def strain_at_stress(rec: dict, tau: float) -> float:
    """Shear strain of a quick-shear record where the shear stress first reaches ``tau``
    (linear interpolation between prints; nan when it never does)."""
    t, g = np.asarray(rec["stress"]), np.asarray(rec["strain"])
    idx = np.nonzero(t >= tau)[0]
    if len(idx) == 0:
        return float("nan")
    i = int(idx[0])
    if i == 0:
        return float(g[0])
    return float(np.interp(tau, [t[i - 1], t[i]], [g[i - 1], g[i]]))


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
    model = deck_model("mudstone_quick_shear", scale, base, drop=("G", "c", third))
    log = []

    def evaluate(x):
        g, c, mu = math.exp(x[0]), math.exp(x[1]), x[2]
        ov = dict(base or {})
        ov.update({"G": g, "c": c, third: mu})
        ser = quick_series(sigmas, ov, scale, np_, run_root)
        s = np.array([a for a, _, _ in ser])
        t = np.array([b for _, b, _ in ser])
        rd200 = [d for a, _, d in ser if abs(a - 2.0e5) < 1.0][0]
        rec = quick_record(rd200)
        eps = strain_at_stress(rec, tau_e) - float(rec["strain"][0])
        f = C.mohr_coulomb_fit(s, t)
        r = np.array([math.log(max(eps, 1e-12) / eps_t), f.c - target[1], f.tan_phi - target[2]])
        entry = {"G": g, "c": c, third: mu, "sigma_n": s.tolist(), "tau_peak": t.tolist(),
                 "eps_at_tau_e": eps, "eps_target": eps_t,
                 "fit_c": f.c, "fit_tan_phi": f.tan_phi, "fit_phi_deg": f.phi_deg,
                 "residual": r.tolist(), "residual_scaled": (r / scale_r).tolist(),
                 "runs": [str(Path(d).relative_to(ROOT)) if Path(d).is_relative_to(ROOT) else str(d)
                          for _, _, d in ser]}
        log.append(entry)
        print(f"calibrate-quick-stiff: G={g:.4g} c={c:.4g} {third}={mu:.4g} -> eps100={eps:.4g} "
              f"(target {eps_t:.4g}) c_fit={f.c:.4g} tanphi={f.tan_phi:.4g}", flush=True)
        if log_path:
            Path(log_path).write_text(json.dumps({"target": {"eps_at_100kPa": eps_t, "c": target[1],
                                                             "tan_phi": target[2]},
                                                  "base": base or {}, "model": model,
                                                  "evaluations": log}, indent=1))
        return r

    from .validation import calibrate as CAL
    x = np.array([math.log(g0), math.log(c0), mu0])
    r = evaluate(x)
    J0 = np.zeros((3, 3))
    J0[0, 0] = -1.0
    J = CAL.fd_jacobian(evaluate, x, r, {1: math.log(1.5), 2: fd_h}, J0)
    _broyden(evaluate, x, r, J, iters, converged=lambda r: bool(np.all(np.abs(r / scale_r) < tol)),
             check_start=True, log_dims=(0, 1), lin_dim=2, max_lin=max_lin, min_lin=min_lin)
    best = min(log, key=lambda e: float(np.sum(np.square(e["residual_scaled"]))))
    return best, log


# ------------------------------------------------------------------ creep
def creep_records(run_dir, history: str = "hold"):
    """Stepwise creep -> single-level records (Chen's superposition) and per-stage metrics.

    Time axis: creep time (fix parallel/bond f_pb[4]); the loading phase of each stage (creep
    clock stopped) collapses to its last sample = the instantaneous response. A stage that fails
    (shear strain above strain_fail) gives t_failure = its creep time since the stage start.
    """
    pr = read_shear_print(run_dir)
    stage, phase = pr["stage"].astype(int), pr["phase"].astype(int)
    t, eps = pr["creep_time_s"], pr["shear_strain"]
    keep = np.zeros(len(t), bool)
    starts, levels, failed = [], [], {}
    summ = R.read_summary(Path(run_dir) / "specimen.summary", missing_ok=True)
    for k in sorted(set(stage[stage > 0])):
        load = np.nonzero((stage == k) & (phase == 1))[0]
        cr = np.nonzero((stage == k) & (phase == 2))[0]
        if len(load) == 0:
            continue
        keep[load[-1]] = True
        keep[cr] = True
        starts.append(float(t[load[-1]]))
        levels.append(float(pr["tau_target_Pa"][load[-1]]))
    t = t.copy()
    for j in range(1, len(starts)):       # creep samples of stage j at the next start time
        prev = (stage == (sorted(set(stage[stage > 0]))[j - 1])) & (phase == 2) & (t >= starts[j])
        t[prev] = starts[j] - 1e-3        # belong to stage j (end of its creep), not to j+1
    tt, ee = t[keep], eps[keep]
    # creep time is frozen while loading: make the stage-start sample unique
    order = np.argsort(tt, kind="stable")
    tt, ee = tt[order], ee[order]
    n_ok = [k for k, s in enumerate(starts) if ((tt >= s) & (tt < (starts[k + 1] if k + 1 < len(starts) else np.inf))).sum() >= 3]
    starts_ok = [starts[k] for k in n_ok]
    curves = C.chen_superposition(tt, ee, starts_ok, history=history) if starts_ok else []
    out = []
    fail_flag = bool(summ.get("failed", 0))
    for j, (k, (tau_loc, e_k)) in enumerate(zip(n_ok, curves)):
        last = (j == len(curves) - 1)
        t_fail = float(tau_loc[-1]) if (last and fail_flag) else math.inf
        m = C.stage_metrics(tau_loc, e_k)
        out.append({"tau": levels[k], "t": tau_loc, "strain": e_k, "t_failure": t_fail,
                    "metrics": m.as_dict(), "stage_start_s": starts[k]})
    # stages never reached (failure earlier) or too short
    for k in range(len(levels)):
        if k not in n_ok:
            out.append({"tau": levels[k], "t": np.array([0.0, 1.0, 2.0]), "strain": np.zeros(3),
                        "t_failure": 0.0, "metrics": None, "stage_start_s": starts[k]})
    return out, {"t": tt, "strain": ee, "stage_starts": starts, "levels": levels,
                 "failed": fail_flag, "summary": summ}


def stages_table():
    import pandas as pd
    t = pd.read_csv(STAGES)
    return t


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
    model = deck_model("mudstone_shear_creep", scale, base, drop=("psc_beta1",))
    log = []

    def evaluate(lb):
        ov = dict(base)
        ov["psc_beta1"] = math.exp(lb)
        rd = run_case("mudstone_shear_creep", scale, ov, np_, run_root)
        recs, raw = creep_records(rd)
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

    from .validation import calibrate as CAL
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
    model = deck_model("mudstone_shear_creep", scale, {**base, "bond_model": "psc"},
                       drop=("psc_beta1", "psc_beta2", "psc_sigma_a_ratio"))
    log, lock = [], threading.Lock()

    def evaluate(b1, b2, sa):
        ov = dict(base)
        ov.update({"bond_model": "psc", "psc_beta1": b1, "psc_beta2": b2, "psc_sigma_a_ratio": sa,
                   "n_stages": 2})
        rd = run_case("mudstone_shear_creep", scale, ov, np_, run_root)
        recs, raw = creep_records(rd)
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

    from .validation import calibrate as CAL

    def grid_point(args):
        b2, sa = args
        CAL.secant(lambda lb: evaluate(math.exp(lb), b2, sa), math.log(beta1_0), math.log(10.0),
                   secant_iters, 2 * math.log(10.0), require_finite=False)

    grid = [(b2, sa) for b2 in beta2s for sa in sigma_a_ratios]
    with ThreadPoolExecutor(max_workers=max(1, int(jobs))) as ex:
        list(ex.map(grid_point, grid))
    best = min(log, key=lambda e: e["sum_sq"])
    return best, log


STAGE_HELD_FRACTION = 0.95   # a creep stage "holds" when its median creep-phase stress >= this x target


def predict_stages(run_dir, calibration: dict, out=None, provenance: dict | None = None) -> dict:
    """Per-stage predictions of a five-stage creep run (Chen's superposition), for all stages:
    creep strain after decelerating creep, its duration, creep share, creep strain at the stage
    end, and whether the stage stress was held (median creep-phase shear stress >=
    STAGE_HELD_FRACTION x target; a stage that is not held is reported as creep failure, its
    curve metrics are then those of a specimen that could not carry the load). ``calibration``
    (parameters and where they came from) is stored with the rows."""
    recs, raw = creep_records(run_dir)
    pr = read_shear_print(run_dir)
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
        rows.append({"stage": stg, "tau_kPa": r["tau"] / 1e3, "data_status": status.get(k, "?"),
                     "stress_held": held, "median_creep_stress_kPa": held_tau / 1e3,
                     "prediction": "creep" if held else "creep failure (stage stress not sustained)",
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
        ser = [r for part in ex.map(lambda j: quick_series([j[0]], j[1], scale, jobs=1), jobs) for r in part]
    s = np.array([a for a, _, _ in ser])
    t = np.array([b for _, b, _ in ser])
    f = C.mohr_coulomb_fit(s, t)
    fm = C.mohr_coulomb_fit(sig_m, tau_m)
    peaks_at, eps100 = [], None
    for sn, _, d in ser:
        r = quick_record(d)
        peaks_at.append(float(r["strain"][int(np.argmax(r["stress"]))]))
        if abs(sn - 2.0e5) < 1.0:
            eps100 = strain_at_stress(r, 1.0e5) - float(r["strain"][0])
    # G as the decks ran it (base, else the template default: no longer 0.1 GPa since 997209c)
    model = deck_model("mudstone_quick_shear", scale, {**(base or {}), "c": c, "mu_p": mu_p})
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
    residual|^2, the rule of :func:`calibrate_quick_stiff`): G, c and its strength unknown, the
    log's fixed ``base`` values (switches and parameters). Stress corrosion: the best evaluation
    (smallest |r|^2) over the ``calibrate-psc-joint`` logs, whose base must be the quick
    calibration's result. Values are kept to CALIBRATION_DIGITS significant digits. The file
    carries the command line and the sha1 of every log it was made from.
    """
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
    from . import deck as D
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
        ser = quick_series(sig, _kv(a.set), a.scale)
        for s, t, d in ser:
            print(f"sigma_n {s/1e6:.3f} MPa  tau_peak {t/1e6:.4f} MPa  {d}")
        if len(ser) > 1:
            f = C.mohr_coulomb_fit([s for s, _, _ in ser], [t for _, t, _ in ser])
            print(f"fit: tau = {f.tan_phi:.4f} sigma + {f.c/1e6:.4f} MPa (phi {f.phi_deg:.2f} deg, R2 {f.r2:.4f})")
    elif a.cmd == "creep":
        rd = run_case("mudstone_shear_creep", a.scale, _kv(a.set))
        recs, raw = creep_records(rd)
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
        cal = read_calibration(a.calibration)
        if a.run_dir:
            rd = Path(a.run_dir)
        else:                      # the five-stage test with the calibrated parameters
            ov = {**cal.get("switches", {}), **cal["params"]}
            rd = run_case("mudstone_shear_creep", a.scale or cal.get("scale", "ci"), ov)
        cmd = "python -m tools.direct_shear " + " ".join(map(shlex.quote, argv if argv is not None
                                                              else __import__("sys").argv[1:]))
        provenance = {"command": cmd, "inputs": {_rel(a.calibration): file_sha1(a.calibration),
                                                 _rel(rd / "in.mudstone_shear_creep"):
                                                     file_sha1(rd / "in.mudstone_shear_creep")}}
        doc = predict_stages(rd, cal, out=a.out, provenance=provenance)
        for r in doc["predictions"]:
            print(r)
    elif a.cmd == "final-quick":
        print(json.dumps(final_quick(a.c, a.mu, dump_every=a.dump_every, base=_kv(a.set)), indent=1))
    elif a.cmd == "micro":
        from .direct_shear_micro import analyse_micro
        print(json.dumps(analyse_micro(Path(a.run_dir)), indent=1))


if __name__ == "__main__":
    main()
