"""The validation loop: baseline -> residual signature -> calibrate candidates -> held-out
comparison (AIC/BIC) -> named cause and gain.

``simulate(case, switches: dict, params: dict, seed: int) -> {"<dataset>.<observable>": array}``
is pluggable: :func:`tools.validation.surrogate.simulate` for development, the DEM adaptor for
real runs. The loop reads only the case (data, observables, split) and the catalogue; it never
sees how a dataset was made.

Residuals: for observable o at row i, z = (m - p) / sigma in the observable's space (log10 for
'log' observables), with p the mean over replicas and
sigma^2 = (noise_rel * |m|)^2 + noise_abs^2 + (replica sd of p)^2 (for log observables
noise_rel enters as noise_rel / ln 10 decades).
"""
from __future__ import annotations

import math
import threading
from dataclasses import dataclass, field, replace

import numpy as np
from scipy import stats
from scipy.stats import qmc

from .. import experiment as X
from . import calibrate as CAL
from . import observables as OBS
from .schema import Case

NO_DISCREPANCY = "no significant discrepancy"
THREADS = 4      # replicas / pre-search points evaluated at once (each waits for a simulator slot)
DEFAULT_LOOP = {"alpha": 0.01, "bic_threshold": 10.0, "n_presearch": 24, "n_starts": 2,
                "max_nfev": 80, "calibration_replicas": 1, "ambiguity_margin": 2.0,
                "screen_by_signature": False, "ci_replicas": 2,
                "refit_baseline": True, "presearch_grid": 0, "min_gain": 0.30,
                "verify_fitted": False}
#: [loop] keys besides DEFAULT_LOOP's (checked by the schema: an unknown key is an error)
LOOP_EXTRA_KEYS = ("split", "catalogue_fixed", "catalogue_ranges", "catalogue_values")


@dataclass
class Measured:
    key: str                     # "<dataset>.<observable>"
    name: str
    values: np.ndarray           # SI (NaN: missing, withheld)
    usable: np.ndarray           # finite and status == value
    held_out: np.ndarray
    noise_rel: float
    noise_abs: float
    conditions: dict


def measured(case: Case) -> list:
    out = []
    for o in case.observables:
        ds = case.datasets[o.dataset]
        v = ds.data.si(o.column)
        usable = np.isfinite(v) & (ds.data.status() == "value")
        out.append(Measured(f"{o.dataset}.{o.name}", o.name, v, usable, ds.held_out.copy(),
                            o.noise_rel, o.noise_abs, ds.conditions))
    return out


def pmap(fn, items, workers: int = THREADS):
    """tools.experiment.pmap with the loop's default of THREADS workers (the simulator caps how
    many expensive runs go at once: the run slots of tools.experiment)."""
    return X.pmap(fn, items, workers)


def predict(case, simulate, switches, params, seeds):
    """Replica mean and sd of every observable, in residual space (log10 for 'log' ones)."""
    runs = pmap(lambda s: simulate(case, switches, params, int(s)), seeds)
    mean, sd, per = {}, {}, {}
    for m in measured(case):
        arr = np.array([OBS.transform(m.name, r[m.key]) for r in runs])
        per[m.key] = arr
        mean[m.key] = arr.mean(axis=0)
        sd[m.key] = arr.std(axis=0, ddof=1) if len(seeds) > 1 else np.zeros(arr.shape[1])
    return mean, sd, per


def zscores(meas: list, mean: dict, sd: dict, rows: str = "calibration"):
    """z per observable key (NaN outside the selected rows); rows: calibration|held_out|all."""
    out = {}
    for m in meas:
        sel = m.usable.copy()
        if rows == "calibration":
            sel &= ~m.held_out
        elif rows == "held_out":
            sel &= m.held_out
        mt = OBS.transform(m.name, m.values)
        p = mean[m.key]
        if OBS.REGISTRY[m.name].space == "log":
            sig2 = m.noise_abs ** 2 + (m.noise_rel / math.log(10)) ** 2 + sd[m.key] ** 2
        else:
            sig2 = (m.noise_rel * np.abs(m.values)) ** 2 + m.noise_abs ** 2 + sd[m.key] ** 2
        z = (mt - p) / np.sqrt(sig2)
        z = np.where(np.isfinite(z), z, np.where(sel, 1e3, np.nan))
        out[m.key] = np.where(sel, z, np.nan)
    return out


def chi2(z: dict):
    v = np.concatenate([a[np.isfinite(a)] for a in z.values()]) if z else np.array([])
    return float(np.sum(v ** 2)), int(v.size)


# ------------------------------------------------------------------ residual signatures
#: tag -> (label when the data have more of it than the model, label when less)
SIGNATURE_LABELS = {
    "strength": ("peak too low", "peak too high"),
    "stiffness": ("too stiff", "too soft"),
    "peak_strain": ("peak too early", "peak too late"),
    "critical": ("critical-state angle too low", "critical-state angle too high"),
    "softening": ("softening missing", "too much softening"),
    "dilation": ("dilation too small", "dilation too large"),
}


def signature(meas: list, z: dict, mean: dict, alpha: float = 0.01):
    """Labels describing how the data depart from the prediction (or NO_DISCREPANCY)."""
    labels, details = [], {}
    keys = [m for m in meas if np.isfinite(z[m.key]).any()]
    a = alpha / max(len(keys), 1)
    for m in keys:
        zz = z[m.key]
        sel = np.isfinite(zz)
        c2 = float(np.sum(zz[sel] ** 2))
        n = int(sel.sum())
        p = float(stats.chi2.sf(c2, n))
        det = {"chi2": c2, "n": n, "p": p, "mean_z": float(np.mean(zz[sel])), "significant": p < a}
        details[m.key] = det
        if p >= a:
            continue
        tag = OBS.REGISTRY[m.name].tag
        mz = det["mean_z"] * OBS.REGISTRY[m.name].sense     # > 0: the data have more of it
        if tag == "time_dependent":
            labels.append("missing time-dependent strain" if mz > 0 else "too much time-dependent strain")
        elif tag == "failure":
            if mz < 0:
                dur = m.conditions.get("duration")
                capped = dur is not None and np.all(
                    np.abs(mean[m.key][sel] - np.log10(np.asarray(dur)[sel])) < 1e-6)
                labels.append("failure never comes" if capped else "failure too late")
            else:
                labels.append("failure too early")
        elif tag in SIGNATURE_LABELS:
            labels.append(SIGNATURE_LABELS[tag][0 if mz > 0 else 1])
        # stress dependence: trend of the residual with the first condition
        x = np.asarray(next(iter(m.conditions.values())), dtype=float)[sel]
        if n >= 3 and np.ptp(x) > 0:
            res = stats.linregress(x, zz[sel])
            tstat = res.slope / res.stderr if res.stderr > 0 else (np.inf if res.slope else 0.0)
            det["trend_t"] = float(tstat)
            if abs(tstat) > 3.0:
                # weak/strong = the model's slope against the condition is flatter/steeper than the
                # data's (a residual growing with the stress means a flatter model for a quantity
                # that rises with it, a steeper one for a quantity that falls with it, as phi_p)
                sm = stats.linregress(x, OBS.transform(m.name, m.values)[sel]).slope
                sp = stats.linregress(x, np.asarray(mean[m.key], float)[sel]).slope
                det["slope_measured"], det["slope_model"] = float(sm), float(sp)
                steeper = abs(sp) > abs(sm) if np.sign(sp) == np.sign(sm) else tstat < 0
                labels.append(f"stress-dependence too {'strong' if steeper else 'weak'} ({m.name})")
    labels = list(dict.fromkeys(labels))
    return (labels or [NO_DISCREPANCY]), details


# ------------------------------------------------------------------ calibration
@dataclass
class Fit:
    params: dict
    cost: float
    nfev: int
    success: bool
    free: list = field(default_factory=list)


def calibrate(case, simulate, switches, fixed: dict, free: dict, seeds, opts, rng_seed=0,
              search=None, extra_starts=(), meas=None) -> Fit:
    """Bounded least squares of the calibration z-scores over ``free`` (name -> ParamSpec).

    Starts from each parameter's default (its start value), then from the best points of a
    small quasi-random (Halton) pre-search over the bounds of the ``search`` parameters (default:
    all free ones; the others stay at their start), plus ``extra_starts`` (dicts of start
    values), and keeps the best result. Coordinates are scaled to [0, 1], log-scaled where
    declared. ``meas``: the measured rows to use (default: the case's; a cross-validation fold
    passes its own, with the fold's rows marked held out).
    """
    meas = measured(case) if meas is None else meas
    names = list(free)
    specs = [free[n] for n in names]
    nfev = [0]

    def params_of(u):
        p = dict(fixed)
        p.update({n: s.from_unit(x) for n, s, x in zip(names, specs, u)})
        return p

    lock = threading.Lock()

    def resid(u):
        with lock:
            nfev[0] += 1
        mean, sd, _ = predict(case, simulate, switches, params_of(u), seeds)
        z = zscores(meas, mean, sd, "calibration")
        v = np.concatenate([a[np.isfinite(a)] for a in z.values()])
        return np.clip(v, -1e3, 1e3)

    if not names:
        r = resid(np.array([]))
        return Fit(dict(fixed), float(np.sum(r ** 2)), nfev[0], True, [])
    u0 = np.array([s.to_unit(s.default) for s in specs])
    starts = [u0]
    for st in extra_starts:
        starts.append(np.array([s.to_unit(st.get(n, s.default)) for n, s in zip(names, specs)]))
    dims = [i for i, n in enumerate(names) if search is None or n in search]
    npre = int(opts["n_presearch"])
    if npre > 0 and dims:
        g = int(opts.get("presearch_grid", 0))
        if g > 0 and (g + 1) ** len(dims) <= npre:
            # the whole grid of response-surface nodes fits the budget: evaluate every node
            axes = np.meshgrid(*[np.arange(g + 1) / g] * len(dims), indexing="ij")
            pts = np.stack([a.ravel() for a in axes], axis=1)
        else:
            pts = qmc.Halton(d=len(dims), seed=rng_seed).random(npre)
            if g > 0:   # pre-search on the nodes of a response surface (one evaluation per point)
                pts = np.round(pts * g) / g
        npre = len(pts)
        full = np.tile(u0, (npre, 1))
        full[:, dims] = pts
        costs = pmap(lambda u: float(np.sum(resid(u) ** 2)), full)
        for k in np.argsort(costs)[: int(opts["n_starts"])]:
            starts.append(full[k])
    best = None
    for u in starts:
        try:
            res = CAL.least_squares(resid, u, bounds=(0.0, 1.0), diff_step=1e-3,
                                    max_nfev=int(opts["max_nfev"]), x_scale=1.0)
        except ValueError:
            continue
        cost = float(np.sum(res.fun ** 2))
        if best is None or cost < best[0]:
            best = (cost, res)
    cost, res = best
    return Fit(params_of(res.x), cost, nfev[0], bool(res.success), names)


# ------------------------------------------------------------------ can the data decide?
def compared_points(case: Case) -> tuple:
    """(rows compared by the information criterion, their count): the usable held-out points,
    or the calibration points when nothing usable is held out."""
    meas = measured(case)
    held = sum(int((m.usable & m.held_out).sum()) for m in meas)
    if held:
        return "held_out", held
    return "calibration", sum(int((m.usable & ~m.held_out).sum()) for m in meas)


def required_chi2(n: int, k: int, threshold: float) -> float:
    """Smallest baseline chi2 on the compared rows that lets a candidate with ``k`` added
    parameters reach dBIC < -threshold: dBIC = chi2_cand - chi2_base + k ln n and chi2_cand >= 0,
    so the baseline must miss by chi2_base > threshold + k ln n."""
    return float(threshold) + k * (math.log(n) if n > 0 else 0.0)


def design(case: Case) -> dict:
    """What the split demands before any run: per candidate the baseline chi2 (and RMS z per
    compared point) it must exceed for the threshold to be reachable at all."""
    opts = dict(DEFAULT_LOOP)
    opts.update(case.loop)
    rows, n = compared_points(case)
    T = float(opts["bic_threshold"])
    out = {"compare_on": rows, "n": n, "bic_threshold": T, "min_gain": float(opts["min_gain"]),
           "gain_on": "cross_validation" if str(opts.get("split", "")) == "by_condition"
           and rows == "calibration" else rows, "candidates": {}}
    for c in case.candidates:
        k = sum(1 for s in c.params.values() if s.calibrate)
        need = required_chi2(n, k, T)
        out["candidates"][c.name] = {"k": k, "required_chi2": need,
                                     "required_rms_z": math.sqrt(need / n) if n else math.inf}
    return out


def _undecidable_reason(chi2_base: float, n: int, ks: dict, threshold: float, rows: str) -> str | None:
    """None when some candidate can still reach the threshold, else the plain-words reason."""
    best = {c: -chi2_base + k * (math.log(n) if n > 0 else 0.0) for c, k in ks.items()}
    if not best or min(best.values()) < -threshold:
        return None
    lo = min(best.values())
    return (f"the data cannot decide: the baseline misses the {n} {rows.replace('_', '-')} point(s) by "
            f"chi2 {chi2_base:.3g} only, so even a perfect candidate reaches dBIC {lo:.3g}, not "
            f"-{threshold:g} (fix: hold out more conditions, compare whole curves, or add data)")


# ------------------------------------------------------------------ cross-validation by condition
def folds(meas: list) -> list:
    """Cross-validation by condition: one fold per (dataset, value of its first condition) -- each
    sigma3 of a triaxial dataset, each stage of a creep dataset -- holding those rows out.
    Returns [(label, measured list of the fold)]."""
    out = []
    for ds in dict.fromkeys(m.key.split(".", 1)[0] for m in meas):
        mine = [m for m in meas if m.key.split(".", 1)[0] == ds]
        xname = next(iter(mine[0].conditions))
        x = np.asarray(mine[0].conditions[xname], float)
        for v in sorted({float(a) for a in x}):
            rows = np.isclose(x, v, rtol=1e-9, atol=0.0)
            fm = [replace(m, held_out=(rows & m.usable) if m.key.split(".", 1)[0] == ds
                          else np.zeros_like(m.held_out)) for m in meas]
            if any((f.held_out & f.usable).any() for f in fm):
                out.append((f"{ds} {xname}={v:g}", fm))
    return out


def cross_validate(case, simulate, switches, fixed, free, cal_seeds, sd_full, opts, search=None,
                   extra_starts=()):
    """Held-out z of every usable row, each predicted by the fit that did not see its condition.

    Per fold the free parameters are calibrated on the other conditions (the calibration
    replicas) and the fold's rows predicted; sigma uses the replica sd ``sd_full`` of the fit on
    all rows (the fold is not re-run on every replica). ``extra_starts`` should include the fit
    on all rows: a fold's least squares also starts there (it still minimises the fold's own
    cost; measured on lammps_beads_B: without it the 200 kPa fold stopped at eta 0.19 with cost
    161 on the flat part of the response, the other folds at 0.08-0.10 with cost 8-25).
    Returns (z, prediction, fold fits)."""
    meas = measured(case)
    z_all = {m.key: np.full(len(m.values), np.nan) for m in meas}
    p_all = {m.key: np.full(len(m.values), np.nan) for m in meas}
    fits = []
    for label, fm in folds(meas):
        fit = calibrate(case, simulate, switches, fixed, free, cal_seeds, opts, search=search,
                        extra_starts=extra_starts, meas=fm)
        mean, _, _ = predict(case, simulate, switches, fit.params, cal_seeds)
        z = zscores(fm, mean, sd_full, "held_out")
        for m in fm:
            sel = np.isfinite(z[m.key])
            z_all[m.key][sel] = z[m.key][sel]
            p_all[m.key][m.held_out] = np.asarray(mean[m.key])[m.held_out]
        fits.append({"fold": label, "params": {n: fit.params[n] for n in free}, "cost": fit.cost})
    return z_all, p_all, fits


# ------------------------------------------------------------------ the loop
def _ic(c2, n, k):
    return {"chi2": c2, "n": n, "k_added": k, "aic": c2 + 2 * k,
            "bic": c2 + k * (math.log(n) if n > 0 else 0.0)}


def _rms(z):
    c2, n = chi2(z)
    return math.sqrt(c2 / n) if n else float("nan")


def _ambiguity(best: dict, others: list, names: dict, opts: dict) -> dict:
    """Candidates that cannot be told apart from the best one, with the reason.

    Two rules, either suffices: (1) its dBIC is within ``ambiguity_margin`` of the best one's;
    (2) it also explains the discrepancy (dBIC below -``bic_threshold``) and it fits at least
    one replica packing as well as the best one does (per-replica RMS z on the compared rows):
    a ranking that the packings do not all agree on is packing scatter, not evidence.
    """
    out = {}
    for c in others:
        if c["delta_bic"] - best["delta_bic"] < float(opts["ambiguity_margin"]):
            out[names[id(c)]] = f"dBIC within {float(opts['ambiguity_margin']):g} of the best"
        elif c["delta_bic"] < -float(opts["bic_threshold"]):
            rb, rc = best.get("rms_z_replicas") or [], c.get("rms_z_replicas") or []
            won = [i + 1 for i, (a, b) in enumerate(zip(rb, rc)) if b <= a]
            if len(rb) > 1 and won:
                out[names[id(c)]] = ("fits replica " + ", ".join(map(str, won))
                                     + " as well as the best: ranking not the same on every packing")
    return out


def per_condition(meas: list, base_mean: dict, cand_mean: dict, rows: str) -> list:
    """The gain in the data's own units: per compared row the measured value, the baseline's and
    the candidate's prediction and their absolute errors (SI; log observables back-transformed)."""
    out = []
    for m in meas:
        sel = m.usable & (m.held_out if rows == "held_out" else ~m.held_out)
        log = OBS.REGISTRY[m.name].space == "log"
        back = (lambda a: 10 ** np.asarray(a, float)) if log else (lambda a: np.asarray(a, float))
        pb, pc = back(base_mean[m.key]), back(cand_mean[m.key])
        xname = next(iter(m.conditions))
        x = np.asarray(m.conditions[xname], float)
        for i in np.flatnonzero(sel):
            out.append({"key": m.key, "name": m.name, "x_name": xname, "x": float(x[i]),
                        "measured": float(m.values[i]), "baseline": float(pb[i]),
                        "candidate": float(pc[i]), "error_before": float(abs(pb[i] - m.values[i])),
                        "error_after": float(abs(pc[i] - m.values[i]))})
    return out


def run_case(case: Case, simulate, scale: str = "ci", label: str = "") -> dict:
    """Run the loop on one case; returns the results dict the report writer consumes."""
    opts = dict(DEFAULT_LOOP)
    opts.update(case.loop)
    n_rep = case.replicas if scale == "paper" else min(case.replicas, int(opts["ci_replicas"]))
    n_rep = max(n_rep, 1)
    seeds = list(range(1, n_rep + 1))
    cal_seeds = seeds[: max(1, min(int(opts["calibration_replicas"]), n_rep))]
    meas = measured(case)
    held_rows = sum(int((m.usable & m.held_out).sum()) for m in meas)
    blind_rows = sum(int((~m.usable & m.held_out).sum()) for m in meas)

    fixed = dict(case.fixed)
    fixed.update({n: s.default for n, s in case.baseline_params.items() if not s.calibrate})
    free_b = {n: s for n, s in case.baseline_params.items() if s.calibrate}
    base_fit = calibrate(case, simulate, case.baseline_switches, fixed, free_b, cal_seeds, opts)
    g = int(opts.get("presearch_grid", 0))
    if g > 0 and not opts["refit_baseline"]:
        # the candidates build on the baseline: put its calibrated values on the response-surface
        # nodes so that a candidate's evaluations do not interpolate the baseline's as well
        for n, sp in free_b.items():
            base_fit.params[n] = sp.from_unit(round(sp.to_unit(base_fit.params[n]) * g) / g)
    # [loop].verify_fitted: the simulator's direct runs (``simulate.direct``: DEM without the
    # response surface) give every prediction at a fitted point; a simulator without a surface
    # (no ``direct``) is exact already
    verify = getattr(simulate, "direct", None) if opts.get("verify_fitted") else None
    bmean, bsd, bper = predict(case, verify or simulate, case.baseline_switches, base_fit.params, seeds)
    zc, zh = zscores(meas, bmean, bsd, "calibration"), zscores(meas, bmean, bsd, "held_out")
    sig_c, det_c = signature(meas, zc, bmean, opts["alpha"])
    sig_h, det_h = signature(meas, zh, bmean, opts["alpha"]) if held_rows else ([NO_DISCREPANCY], {})
    discrepancy = sig_c != [NO_DISCREPANCY] or sig_h != [NO_DISCREPANCY]
    compare_on = "held_out" if held_rows else "calibration"
    zb = zh if held_rows else zc
    ic_base = _ic(*chi2(zb), 0)
    # [loop].split = "by_condition" (no held-out rows): the information criterion over all points,
    # the gain on cross-validated predictions (each condition predicted by a fit without it)
    cv = str(opts.get("split", "")) == "by_condition" and not held_rows
    gain_on = "cross_validation" if cv else compare_on

    def per_replica_rms(per, rows):
        out = []
        for r in range(len(seeds)):
            mean_r = {k: v[r] for k, v in per.items()}
            sd0 = {k: np.zeros_like(v[r]) for k, v in per.items()}
            out.append(_rms(zscores(meas, mean_r, sd0, rows)))
        return out

    results = {"case": case.name, "title": case.title, "simulator": case.simulator,
               "simulator_label": label, "scale": scale, "replicas": seeds,
               "compare_on": compare_on, "held_out_points": held_rows, "blind_points": blind_rows,
               "baseline": {"params": base_fit.params, "calibrated": list(free_b),
                            "calibration_cost": base_fit.cost,
                            "signature_calibration": sig_c, "signature_held_out": sig_h,
                            "details_calibration": det_c, "details_held_out": det_h,
                            "ic": ic_base, "rms_z": _rms(zb),
                            "rms_z_replicas": per_replica_rms(bper, compare_on),
                            "prediction": {k: v.tolist() for k, v in bmean.items()}},
               "observables": {m.key: {"name": m.name, "unit": OBS.REGISTRY[m.name].unit,
                                       "space": OBS.REGISTRY[m.name].space,
                                       "measured": [None if not np.isfinite(x) else float(x) for x in m.values],
                                       "usable": m.usable.tolist(), "held_out": m.held_out.tolist(),
                                       "x_name": next(iter(m.conditions)),
                                       "x": np.asarray(next(iter(m.conditions.values())), float).tolist()}
                               for m in meas},
               "candidates": {}, "gain_on": gain_on, "verified_fitted": verify is not None}
    if cv:
        zcv_b, pcv_b, fl_b = cross_validate(case, simulate, case.baseline_switches, fixed, free_b,
                                            cal_seeds, bsd, opts,
                                            extra_starts=[{n: base_fit.params[n] for n in free_b}])
        results["baseline"].update({"rms_z_cv": _rms(zcv_b), "cv_folds": fl_b,
                                    "prediction_cv": {k: v.tolist() for k, v in pcv_b.items()}})
    undecidable = _undecidable_reason(
        ic_base["chi2"], ic_base["n"],
        {c.name: sum(1 for s in c.params.values() if s.calibrate) for c in case.candidates},
        float(opts["bic_threshold"]), compare_on) if discrepancy else None
    for cand in case.candidates:
        prior = [lab for lab in cand.signature if any(lab in s for s in sig_c + sig_h)]
        entry = {"title": cand.title, "switches": cand.switches, "prior_signature": cand.signature,
                 "signature_match": prior}
        if undecidable:
            entry["skipped"] = "threshold unreachable on this split (see verdict)"
            results["candidates"][cand.name] = entry
            continue
        if opts["screen_by_signature"] and discrepancy and not prior:
            entry["skipped"] = "signature does not match"
            results["candidates"][cand.name] = entry
            continue
        sw = dict(case.baseline_switches)
        sw.update(cand.switches)
        if opts["refit_baseline"]:       # the baseline's free parameters are re-fitted with the candidate's
            free = {n: replace(s, default=base_fit.params[n]) for n, s in free_b.items()}
        else:                            # budget: the candidate is calibrated on the calibrated baseline
            free = {}
        free.update({n: s for n, s in cand.params.items() if s.calibrate})
        fx = dict(fixed)
        if not opts["refit_baseline"]:
            fx.update({n: base_fit.params[n] for n in free_b})
        fx.update({n: s.default for n, s in cand.params.items() if not s.calibrate})
        fit = calibrate(case, simulate, sw, fx, free, cal_seeds, opts,
                        search=[n for n, s in cand.params.items() if s.calibrate],
                        extra_starts=[{n: s.default for n, s in free_b.items()}] if opts["refit_baseline"] else [])
        mean, sd, per = predict(case, simulate, sw, fit.params, seeds)
        if verify is not None:
            # [loop].verify_fitted: the candidate is judged on runs AT its fitted point, not on the
            # response surface's interpolation (which can average across a held/failed jump)
            entry["prediction_surface"] = {kk: v.tolist() for kk, v in mean.items()}
            mean, sd, per = predict(case, verify, sw, fit.params, seeds)
            entry["verified"] = True
        z = zscores(meas, mean, sd, compare_on)
        k = sum(1 for s in cand.params.values() if s.calibrate)
        entry.update({"params": {n: fit.params[n] for n in cand.params}, "calibration_cost": fit.cost,
                      "nfev": fit.nfev, "ic": _ic(*chi2(z), k), "rms_z": _rms(z),
                      "rms_z_replicas": per_replica_rms(per, compare_on),
                      "prediction": {kk: v.tolist() for kk, v in mean.items()},
                      "remaining_signature": signature(meas, z, mean, opts["alpha"])[0]})
        if cv:
            zcv, pcv, fl = cross_validate(case, simulate, sw, fx, free, cal_seeds, sd, opts,
                                          search=[n for n, s in cand.params.items() if s.calibrate],
                                          extra_starts=[{n: fit.params[n] for n in free}]
                                          + ([{n: s.default for n, s in free_b.items()}]
                                             if opts["refit_baseline"] else []))
            entry.update({"rms_z_cv": _rms(zcv), "cv_folds": fl,
                          "prediction_cv": {kk: v.tolist() for kk, v in pcv.items()}})
        entry["delta_bic"] = entry["ic"]["bic"] - ic_base["bic"]
        entry["delta_aic"] = entry["ic"]["aic"] - ic_base["aic"]
        results["candidates"][cand.name] = entry
    ranked = sorted((c for c in results["candidates"].values() if "ic" in c), key=lambda c: c["delta_bic"])
    names = {id(v): k for k, v in results["candidates"].items()}
    verdict = {"discrepancy": discrepancy, "cause": None, "ambiguous_with": [], "ambiguity": {},
               "statement": NO_DISCREPANCY}
    min_gain = float(opts["min_gain"])
    rz = "rms_z_cv" if cv else "rms_z"
    brms = results["baseline"][rz]
    gain_of = (lambda c: (brms - c[rz]) / brms if brms > 0 else 0.0)

    def cond_gain(c):          # per condition in the data's units (cross-validated when cv)
        if cv:
            return per_condition(meas, {k: np.asarray(v) for k, v in results["baseline"]["prediction_cv"].items()},
                                 {k: np.asarray(v) for k, v in c["prediction_cv"].items()}, "calibration")
        return per_condition(meas, bmean, {k: np.asarray(v) for k, v in c["prediction"].items()}, compare_on)
    passing = [c for c in ranked if c["delta_bic"] < -float(opts["bic_threshold"])]
    if ranked:
        verdict["best_candidate"] = names[id(ranked[0])]
        verdict["per_condition"] = cond_gain(ranked[0])
    if undecidable:
        verdict["statement"] = undecidable
        verdict["undecidable"] = True
    elif discrepancy and passing and gain_of(passing[0]) < min_gain:
        best = passing[0]
        verdict["statement"] = (f"discrepancy not explained well enough: {names[id(best)]} passes dBIC "
                                f"({best['delta_bic']:.1f}) but the {gain_on.replace('_', '-')} RMS z falls by "
                                f"{100 * gain_of(best):.0f} % only (minimum effect {100 * min_gain:.0f} %)")
        verdict.update({"delta_bic": best["delta_bic"], "gain": gain_of(best), "below_min_gain": True})
    elif discrepancy and passing:
        best = passing[0]
        verdict["cause"] = names[id(best)]
        verdict["ambiguity"] = _ambiguity(best, ranked[1:], names, opts)
        verdict["ambiguous_with"] = list(verdict["ambiguity"])
        before, after = results["baseline"][rz], best[rz]
        verdict.update({"rms_z_before": before, "rms_z_after": after,
                        "gain": (before - after) / before if before > 0 else 0.0,
                        "rms_z_after_replicas": best["rms_z_replicas"],
                        "delta_bic": best["delta_bic"], "delta_aic": best["delta_aic"]})
        verdict["statement"] = (f"{verdict['cause']}: {gain_on.replace('_', '-')} RMS z {before:.3g} -> "
                                f"{after:.3g} (dBIC {best['delta_bic']:.1f} on the {compare_on} points)")
        verdict["remaining_signature"] = best["remaining_signature"]
        verdict["per_condition"] = cond_gain(best)
    elif discrepancy:
        why = (f" (best: {names[id(ranked[0])]}, dBIC {ranked[0]['delta_bic']:.1f} against the "
               f"threshold -{float(opts['bic_threshold']):g})") if ranked else " (no candidate ran)"
        verdict["statement"] = "discrepancy not explained by any candidate" + why
    results["verdict"] = verdict
    return results
