"""DEM adaptor of the validation loop: LIGGGHTS direct-shear decks (seed 000).

``simulate(case, switches, params, seed) -> {"<dataset>.<observable>": array over the rows}``
(contract: validation/README.md). For every dataset of the case:

* ``quick_shear`` rows: one quick shear deck (templates/mudstone_quick_shear) per row at the
  row's ``sigma_n``; record ``{"strain", "stress"}`` from shear.print (phase 1).
* ``creep_stage`` rows: ONE stepwise creep deck (templates/mudstone_shear_creep) for all rows
  of the dataset -- the rows must share ``sigma_n`` and ``duration`` and their ``tau`` must be
  k * tau_1, k = 1..n (Table 3) -- reduced with Chen's superposition
  (tools.direct_shear.creep_records) to one single-level record per row
  ``{"t", "strain", "duration", "t_failure"}``.

Each record is reduced with ``observables.compute`` (the functions the measured data go through).

Parameter names: the loop's switches and parameters are deck parameters of the templates
(both declare them): ``bond_model`` (none | parallel | psc | ageing), ``G`` (particle and bond
modulus), ``c`` (cohesion scale of the bond strengths, c/c_ref x Table 2's 20/32 MPa),
``mu_p`` (particle friction), ``psc_beta1/psc_beta2/psc_sigma_a_ratio``,
``ageing_beta1..3``. The quick shear deck gets only the mechanical ones (bond degradation does
not act without creep time, so ``psc``/``ageing`` run as ``parallel`` there and share the cache).
Replica seeds 1, 2, ... select the insertion/size seeds (primes) below.

Runs are cached by deck hash under runs/<template>/<scale>-<hash>/ (tools.direct_shear.run_case).
Scale and MPI ranks: environment ``GEOMECH_DEM_SCALE`` (ci | paper, default ci) and
``GEOMECH_DEM_NP`` (default 1) -- the loop's simulate() signature carries neither.

At interpreter exit, if a validation report of the case ``mudstone_shear_creep`` was written
(``validation/report/results.json`` or the ``--out`` folder), the creep predictions of the
named cause, else of ``bond_stress_corrosion``, else of the baseline, are written with their
parameters to ``validation/results/seed000_creep_predictions.json``.
"""
from __future__ import annotations

import atexit
import json
import math
import os
import sys
from pathlib import Path

import numpy as np

from .. import ROOT
from .. import direct_shear as DS
from ..deck import ParamSet, params_file
from . import observables as OBS

LABEL = "DEM (LIGGGHTS direct shear box, seed 000 decks)"
QUICK, CREEP = "mudstone_quick_shear", "mudstone_shear_creep"
SEEDS = [(15485863, 32452843), (15485867, 32452867), (15485917, 32452871),
         (15485927, 32452883), (15485933, 32452889)]
MECH = ("G", "c", "mu_p")
CALLS = []


def _scale():
    return os.environ.get("GEOMECH_DEM_SCALE", "ci")


def _np():
    return int(os.environ.get("GEOMECH_DEM_NP", "1"))


def _declared(template):
    return set(ParamSet(params_file(template)).params)


def _overrides(template, switches, params, seed, mechanical_only=False):
    decl = _declared(template)
    ov = {}
    for k, v in {**switches, **params}.items():
        if mechanical_only and k not in MECH and k != "bond_model":
            continue
        if k not in decl:
            raise KeyError(f"DEM adaptor: template {template!r} does not declare {k!r}")
        ov[k] = v
    if mechanical_only and ov.get("bond_model") in ("psc", "ageing"):
        ov["bond_model"] = "parallel"
    s_ins, s_size = SEEDS[(int(seed) - 1) % len(SEEDS)]
    ov["seed"], ov["seed_sizes"] = s_ins, s_size
    return ov


def _quick(ds, switches, params, seed):
    recs = []
    for s in np.asarray(ds.conditions["sigma_n"], float):
        ov = _overrides(QUICK, switches, params, seed, mechanical_only=True)
        ov["sigma_n"] = float(s)
        rd = DS.run_case(QUICK, _scale(), ov, _np())
        r = DS.quick_record(rd)
        recs.append({"strain": r["strain"], "stress": r["stress"]})
    return recs


def _creep(ds, switches, params, seed):
    tau = np.asarray(ds.conditions["tau"], float)
    sig = np.asarray(ds.conditions["sigma_n"], float)
    dur = np.asarray(ds.conditions["duration"], float)
    order = np.argsort(tau)
    if np.ptp(sig) > 0 or np.ptp(dur) > 0:
        raise ValueError("DEM adaptor: creep rows must share sigma_n and duration (one stepwise test)")
    k = tau[order] / tau[order][0]
    if not np.allclose(k, np.arange(1, len(tau) + 1)):
        raise ValueError("DEM adaptor: creep stages must be tau_k = k * tau_1 (Table 3)")
    ov = _overrides(CREEP, switches, params, seed)
    ov.update(sigma_n=float(sig[0]), tau_step=float(tau[order][0]), n_stages=len(tau),
              stage_duration=float(dur[0]))
    rd = DS.run_case(CREEP, _scale(), ov, _np())
    stages, _ = DS.creep_records(rd)
    by_tau = {round(s["tau"]): s for s in stages}
    recs = [None] * len(tau)
    for i in range(len(tau)):
        s = by_tau.get(round(tau[i]))
        if s is None:        # never reached (earlier failure)
            recs[i] = {"t": np.array([0.0, 1.0, 2.0]), "strain": np.zeros(3), "duration": dur[i],
                       "t_failure": 0.0}
        else:
            recs[i] = {"t": s["t"], "strain": s["strain"], "duration": dur[i],
                       "t_failure": s["t_failure"]}
    return recs, rd


def simulate(case, switches, params, seed):
    out = {}
    recs = {}
    run_dirs = {}
    for ds_id, ds in case.datasets.items():
        if ds.test == "quick_shear":
            recs[ds_id] = _quick(ds, switches, params, seed)
        elif ds.test == "creep_stage":
            recs[ds_id], run_dirs[ds_id] = _creep(ds, switches, params, seed)
        else:
            raise ValueError(f"DEM adaptor: test {ds.test!r} not supported")
    for o in case.observables:
        out[f"{o.dataset}.{o.name}"] = np.array([OBS.compute(o.name, r) for r in recs[o.dataset]])
    CALLS.append({"switches": dict(switches), "params": {k: float(v) for k, v in params.items()},
                  "seed": int(seed), "runs": {k: str(v) for k, v in run_dirs.items()},
                  "outputs": {k: v.tolist() for k, v in out.items()}})
    return out


# ------------------------------------------------------------------ predictions file at exit
def _report_dir():
    argv = sys.argv
    for i, a in enumerate(argv):
        if a == "--out" and i + 1 < len(argv):
            return Path(argv[i + 1])
        if a.startswith("--out="):
            return Path(a.split("=", 1)[1])
    return ROOT / "validation" / "report"


def write_predictions(results_json=None, out=None):
    p = Path(results_json or _report_dir() / "results.json")
    if not p.exists():
        return None
    res = [r for r in json.loads(p.read_text()) if r.get("case") == "mudstone_shear_creep"]
    if not res or "dem" not in str(res[0].get("simulator", "")).lower():
        return None
    r = res[0]
    cause = r["verdict"].get("cause")
    src = cause if cause in r["candidates"] else (
        "bond_stress_corrosion" if "prediction" in r["candidates"].get("bond_stress_corrosion", {}) else None)
    entry = r["candidates"][src] if src else r["baseline"]
    pred = entry["prediction"]
    obs = r["observables"]
    taus = obs["creep.creep_strain_after_decel"]["x"]
    rows = []
    for i, tau in enumerate(taus):
        rows.append({"tau_kPa": tau / 1e3, "sigma_n_kPa": 200.0,
                     "held_out": obs["creep.creep_strain_after_decel"]["held_out"][i],
                     "measured_available": obs["creep.creep_strain_after_decel"]["usable"][i],
                     "creep_strain_after_decel": pred["creep.creep_strain_after_decel"][i],
                     "decel_duration_h": pred["creep.decel_duration"][i] / 3600.0,
                     "creep_share": pred["creep.creep_share"][i]})
    doc = {"case": "mudstone_shear_creep", "simulator": r["simulator_label"], "scale": r["scale"],
           "model": src or "baseline",
           "switches": entry.get("switches", {"bond_model": "parallel"}),
           "calibration": {"params": entry["params"] if src else r["baseline"]["params"],
                           "baseline_params": r["baseline"]["params"],
                           "calibrated_on": "Table 1 quick shear (tau_peak) and the 100/200 kPa creep stages",
                           "verdict": r["verdict"]["statement"]},
           "predictions": rows,
           "note": "300 and 400 kPa stages are withheld in the data (blind); 500 kPa has no printed value"}
    o = Path(out or ROOT / "validation" / "results" / "seed000_creep_predictions.json")
    o.parent.mkdir(parents=True, exist_ok=True)
    o.write_text(json.dumps(doc, indent=1))
    print(f"dem: blind predictions written to {o}")
    return o


_PREDICT_MODE = [False]


def _at_exit():
    if CALLS and not _PREDICT_MODE[0]:
        try:
            (ROOT / "runs").mkdir(exist_ok=True)
            with open(ROOT / "runs" / "dem_calls.jsonl", "a") as f:
                for c in CALLS:
                    f.write(json.dumps(c) + "\n")
            write_predictions()
        except Exception as exc:       # never mask the loop's own exit status
            print(f"dem: could not write predictions: {exc}", file=sys.stderr)


atexit.register(_at_exit)


# ------------------------------------------------------------------ direct prediction
def predict_from_calibration(calibration_json=None, case_path=None, seed=1, out=None):
    """One DEM prediction (seed 1) of every row of the case with the parameters of
    validation/results/seed000_calibration.json (tools.direct_shear calibrations: c, mu_p from
    Table 1; PSC from the 100/200 kPa stages); writes seed000_creep_predictions.json."""
    from .schema import load_case
    _PREDICT_MODE[0] = True
    cal = json.loads(Path(calibration_json or ROOT / "validation" / "results" /
                          "seed000_calibration.json").read_text())
    case = load_case(Path(case_path or ROOT / "validation" / "cases" / "mudstone_shear_creep.toml"),
                     simulator="dem")
    switches = dict(cal.get("switches", {"bond_model": "psc"}))
    params = dict(cal["params"])
    # creep rows only: the quick shear rows of the same parameters are in seed000_quick_final.json
    case.datasets = {k: v for k, v in case.datasets.items() if v.test == "creep_stage"}
    case.observables = [o for o in case.observables if o.dataset in case.datasets]
    res = simulate(case, switches, params, seed)
    ds = case.datasets["creep"]
    tau = np.asarray(ds.conditions["tau"], float)
    rows = []
    for i, t in enumerate(tau):
        rows.append({"tau_kPa": t / 1e3, "sigma_n_kPa": float(ds.conditions["sigma_n"][i]) / 1e3,
                     "held_out": bool(ds.held_out[i]),
                     "status_in_data": str(ds.data.status()[i]),
                     "creep_strain_after_decel": float(res["creep.creep_strain_after_decel"][i]),
                     "decel_duration_h": float(res["creep.decel_duration"][i]) / 3600.0,
                     "creep_share": float(res["creep.creep_share"][i])})
    doc = {"case": case.name, "simulator": LABEL, "scale": _scale(), "seed": seed,
           "model": "parallel bond + PSC (bond_model = psc)", "switches": switches,
           "calibration": cal,
           "predictions": rows,
           "how": "python -m tools.validation.dem --predict (one simulate() of the DEM adaptor "
                  "with the calibrated parameters); the full validation loop with the DEM "
                  "simulator was not run (cost, see validation/results/seed000.md)",
           "note": "300 and 400 kPa stages are withheld in the data (blind); 500 kPa has no printed value"}
    o = Path(out or ROOT / "validation" / "results" / "seed000_creep_predictions.json")
    o.write_text(json.dumps(doc, indent=1))
    print(f"dem: predictions written to {o}")
    return doc


if __name__ == "__main__":
    import argparse
    ap = argparse.ArgumentParser(prog="python -m tools.validation.dem")
    ap.add_argument("--predict", action="store_true")
    ap.add_argument("--calibration", default=None)
    a = ap.parse_args()
    if a.predict:
        _PREDICT_MODE[0] = True
        predict_from_calibration(a.calibration)
