"""Seed 000 quick shear on several packings: the replica spread of (c, tan phi) and a noise-aware
calibration of (c, rolling_eta) on Table 1 (issue 16, item 3).

Each evaluation runs Table 1's five normal stresses on every packing (``PACKINGS`` of the seed
000 protocol; the first is the decks' own), fits one Mohr-Coulomb line per packing and takes the
MEAN over packings of the relative errors of c and tan phi against Table 1's own fit. The update
(tools.validation.calibrate.noise_aware) moves c proportionally to the cohesion error (the bond
strengths scale with c, so c_fit does too) and rolling_eta along a secant of tan phi(eta)
(initial slope SLOPE0 from the R' calibration log: tan phi rises ~0.1 per 0.01 of eta near 0.08),
and stops when both mean errors are within TOL (5 %, the issue's goal) plus two standard errors
of the mean: a step beyond that would follow the packings' scatter.

    python -m tools.seeds.seed000_quick_replicas [--packings 3] [--iters 0] [--set KEY=VALUE ...]
        [--jobs 2] [--out validation/results/seed000_quick_replicas.json]

``--iters 0`` measures the spread of the model as the decks render it (R'); ``--iters N`` adds
up to N calibration updates. The JSON holds every evaluation (parameters, per-packing c and
tan phi, mean, SD, SE), the run folders and the command line.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from .. import ROOT
from .. import direct_shear as DS
from ..analysis import creep as C
from ..validation import calibrate as CAL
from .seed000_direct_shear import _kv, instant_strain_target, read_calibration, table1
from .seed000_predict import PACKINGS

TOL = 0.05          # the goal: c and tan phi within 5 % of Table 1
SLOPE0 = 10.0       # d tan(phi) / d eta near R' (calibration log: ~0.1 per 0.01)
MAX_ETA_STEP = 0.02
MAX_C_FACTOR = 1.5


def evaluate_packing(params: dict, packing: int, scale: str, jobs: int, base: dict) -> dict:
    sig, _ = table1()
    seed, seed_sizes = PACKINGS[packing]
    ov = {**base, **params, "seed": seed, "seed_sizes": seed_sizes}
    ser = DS.quick_series(list(sig), ov, scale, jobs=jobs)
    f = C.mohr_coulomb_fit([s for s, _, _ in ser], [t for _, t, _ in ser])
    return {"packing": packing, "c_Pa": f.c, "tan_phi": f.tan_phi,
            "tau_peak_Pa": [t for _, t, _ in ser],
            "runs": [str(Path(d).relative_to(ROOT)) if Path(d).is_relative_to(ROOT) else str(d)
                     for _, _, d in ser]}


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


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m tools.seeds.seed000_quick_replicas",
                                 description=__doc__.split("\n")[0])
    ap.add_argument("--packings", type=int, default=3, help=f"2..{len(PACKINGS)} (default 3)")
    ap.add_argument("--iters", type=int, default=0, help="calibration updates (default 0: spread only)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="start values / fixed deck parameters (default: the calibrated model R')")
    ap.add_argument("--scale", default="ci", choices=["ci", "paper"])
    ap.add_argument("--jobs", type=int, default=2, help="quick shears at once (default 2)")
    ap.add_argument("--out", default=str(ROOT / "validation" / "results" / "seed000_quick_replicas.json"))
    a = ap.parse_args(argv)
    if not 2 <= a.packings <= len(PACKINGS):
        ap.error(f"--packings must be 2..{len(PACKINGS)} (a spread needs two), got {a.packings}")
    if a.iters < 0:
        ap.error(f"--iters must be >= 0, got {a.iters}")
    bad = [kv for kv in a.set if "=" not in kv]
    if bad:
        ap.error(f"--set {bad[0]!r}: expected KEY=VALUE")
    base = _kv(a.set)
    cal = read_calibration()["params"]
    start = {"c": float(base.pop("c", cal["c"])), "rolling_eta": float(base.pop("rolling_eta", cal["rolling_eta"]))}
    sig, tau = table1()
    lab = C.mohr_coulomb_fit(sig, tau)
    evals = []
    t0 = time.time()

    def ev(x, k):
        p = {"c": float(f"{x[0]:.6g}"), "rolling_eta": float(f"{x[1]:.6g}")}
        r = evaluate_packing(p, k, a.scale, a.jobs, base)
        r["params"] = p
        evals.append(r)
        print(f"seed000 quick replicas: c {p['c']:.5g} Pa, eta {p['rolling_eta']:.4g}, packing {k}: "
              f"c_fit {r['c_Pa']/1e6:.4f} MPa, tan phi {r['tan_phi']:.4f} "
              f"(Table 1: {lab.c/1e6:.4f}, {lab.tan_phi:.4f}; {time.time() - t0:.0f} s)", flush=True)
        return np.array([r["c_Pa"] / lab.c - 1.0, r["tan_phi"] / lab.tan_phi - 1.0])

    def update(x, m, hist):
        c = x[0] * float(np.clip(1.0 / (1.0 + m[0]), 1 / MAX_C_FACTOR, MAX_C_FACTOR))
        slope = SLOPE0
        if len(hist) >= 2 and hist[-1][0][1] != hist[-2][0][1]:
            s = (hist[-1][1][1] - hist[-2][1][1]) * lab.tan_phi / (hist[-1][0][1] - hist[-2][0][1])
            slope = s if s > 0 else SLOPE0
        d_eta = float(np.clip(-m[1] * lab.tan_phi / slope, -MAX_ETA_STEP, MAX_ETA_STEP))
        return np.array([c, max(x[1] + d_eta, 0.0)])

    res = CAL.noise_aware(ev, [start["c"], start["rolling_eta"]], update, range(a.packings),
                          a.iters, tol=TOL, tol_se=2.0)
    steps = []
    for x, m, se, rs in res.history:       # per-packing fits from the residuals (relative errors)
        cs, ts = (1.0 + rs[:, 0]) * lab.c, (1.0 + rs[:, 1]) * lab.tan_phi
        steps.append({"c": float(x[0]), "rolling_eta": float(x[1]),
                      "c_fit_Pa": cs.tolist(), "tan_phi_fit": ts.tolist(),
                      "c_mean_Pa": float(cs.mean()), "c_sd_Pa": float(cs.std(ddof=1)),
                      "tan_phi_mean": float(ts.mean()), "tan_phi_sd": float(ts.std(ddof=1)),
                      "rel_error_mean": m.tolist(), "rel_error_se": se.tolist()})
    doc = {"command": "python -m tools.seeds.seed000_quick_replicas " + " ".join(argv if argv is not None else sys.argv[1:]),
           "scale": a.scale, "packings": [list(p) for p in PACKINGS[:a.packings]], "fixed": base,
           "table1_fit": {"c_Pa": lab.c, "tan_phi": lab.tan_phi}, "tolerance": TOL,
           "stop_rule": "|mean relative error| <= 0.05 + 2 SE of the mean, for c and tan phi",
           "converged": bool(res.success), "best": {"c": float(res.x[0]), "rolling_eta": float(res.x[1])},
           "evaluations": steps, "runs": evals, "wall_s": round(time.time() - t0, 1)}
    Path(a.out).write_text(json.dumps(doc, indent=1, default=float))
    for s in steps:
        print(f"c {s['c']:.5g}, eta {s['rolling_eta']:.4g}: c_fit {s['c_mean_Pa']/1e6:.4f} +- {s['c_sd_Pa']/1e6:.4f} MPa, "
              f"tan phi {s['tan_phi_mean']:.4f} +- {s['tan_phi_sd']:.4f} (SD over {a.packings} packings); "
              f"mean errors {100*s['rel_error_mean'][0]:+.1f} % / {100*s['rel_error_mean'][1]:+.1f} %")
    print(f"seed000 quick replicas: {'converged' if res.success else 'not converged'}; wrote {a.out}")


if __name__ == "__main__":
    main()
