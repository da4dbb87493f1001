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

Runs go through tools.experiment.run (cached by the run key under runs/<template>/<scale>-<key>/;
a triaxial run's upstream is its specimen_cylinder run).
Scale and MPI ranks: environment ``GEOMECH_DEM_SCALE`` (ci | paper, default ci) and
``GEOMECH_DEM_NP`` (default 1) -- the loop's simulate() signature carries neither.
Cache root: ``GEOMECH_DEM_RUNS`` (environment) overrides the case's ``[dem].runs`` (a private,
e.g. cold, cache for a timing run), else ``[dem].runs``, else runs/.
Concurrent runs: ``GEOMECH_DEM_JOBS`` (environment) or ``[dem].jobs`` (default 1) LIGGGHTS runs
at once -- the rows of a dataset (sigma_n, sigma3 or q values) and the nodes of a response-surface
cell are independent runs; a semaphore caps the number running at once over all of them.

At interpreter exit, if a validation report of the case ``mudstone_shear_creep`` was written
(``validation/report/results.json`` or the ``--out`` folder), the creep predictions of the
named cause, else of ``bond_stress_corrosion``, else of the baseline, are written with their
parameters to ``seed000_creep_predictions.json`` in that folder.
"""
from __future__ import annotations

import atexit
import json
import math
import os
import sys
import threading
from pathlib import Path

import numpy as np

from .. import ROOT
from .. import direct_shear as DS
from .. import experiment as X
from ..readers import read_summary
from ..deck import ParamSet, params_file
from . import observables as OBS

LABEL = "DEM (LIGGGHTS direct shear box, seed 000 decks)"
QUICK, CREEP = "mudstone_quick_shear", "mudstone_shear_creep"
# (insertion, size-class) seeds per replica; LIGGGHTS needs primes > 10000 (random.cpp)
SEEDS = [(15485863, 32452843), (15485867, 32452867), (15485917, 32452909),
         (15485927, 32452883), (15485933, 32452919), (15485941, 32452921)]
# parameters of the bond degradation laws: they act only through creep time, so the quick-shear
# deck (no creep stage) runs without them (and with bond_model parallel); every other switch or
# parameter (contact_law, rolling_model, rolling_eta, ...) reaches the quick deck as well
DEGRADATION_PREFIXES = ("psc_", "ageing_")
CALLS = []


def _scale(case=None):
    if case is not None and _cfg(case).get("scale"):
        return str(_cfg(case)["scale"])
    return os.environ.get("GEOMECH_DEM_SCALE", "ci")


def _np():
    return int(os.environ.get("GEOMECH_DEM_NP", "1"))


def _cfg(case) -> dict:
    """The case file's optional ``[dem]`` table (validation/README.md, 'DEM options')."""
    raw = getattr(case, "raw", None) or {}
    return dict(raw.get("dem", {}))


def _run_root(case):
    r = os.environ.get("GEOMECH_DEM_RUNS") or _cfg(case).get("runs")
    if not r:
        return None                       # tools.direct_shear default: runs/
    p = Path(r)
    return p if p.is_absolute() else ROOT / p


def _jobs(case=None) -> int:
    """LIGGGHTS runs at once (environment GEOMECH_DEM_JOBS, else [dem].jobs, else 1)."""
    j = os.environ.get("GEOMECH_DEM_JOBS") or (_cfg(case).get("jobs") if case is not None else None)
    return max(int(j or 1), 1)


_LOCKS: dict = {}                          # evaluation key -> lock (one thread evaluates it)
_LOCKS_LOCK = threading.Lock()


def _slot(case):
    """The shared run slots of ``jobs`` concurrent LIGGGHTS runs (tools.experiment.slots)."""
    return X.slots(_jobs(case))


def _run_lock(key):
    with _LOCKS_LOCK:
        return _LOCKS.setdefault(str(key), threading.Lock())


def _run(case, template, ov, upstream=None, upstream_files=()):
    """tools.experiment.run of ``template`` at the case's scale, ranks, cache root and run slots."""
    return X.run(template, _scale(case), ov, _np(), upstream, runs_root=_run_root(case),
                 upstream_files=upstream_files, slots=_slot(case), timeout=3600)


def _pmap(case, fn, items):
    """[fn(x) for x in items], on up to jobs threads (each thread waits for a run slot)."""
    return X.pmap(fn, items, _jobs(case))


def _declared(template):
    return set(ParamSet(params_file(template)).params)


def _overrides(template, switches, params, seed, mechanical_only=False, deck=None):
    decl = _declared(template)
    ov = {}
    for k, v in {**(deck or {}), **switches, **params}.items():
        if mechanical_only and k.startswith(DEGRADATION_PREFIXES):
            continue
        if k not in decl:
            if k in (deck or {}):         # a [dem].overrides key only the other deck has
                continue
            raise KeyError(f"DEM adaptor: template {template!r} does not declare {k!r}")
        ov[k] = v
    if mechanical_only and ov.get("bond_model") in ("psc", "ageing"):
        ov["bond_model"] = "parallel"
    s_ins, s_size = SEEDS[(int(seed) - 1) % len(SEEDS)]
    ov["seed"], ov["seed_sizes"] = s_ins, s_size
    return ov


def _quick(case, ds, switches, params, seed):
    deck = dict(_cfg(case).get("overrides", {}))

    def one(s):
        ov = _overrides(QUICK, switches, params, seed, mechanical_only=True, deck=deck)
        ov["sigma_n"] = float(s)
        rd = _run(case, QUICK, ov).folder
        r = DS.quick_record(rd)
        return {"strain": r["strain"], "stress": r["stress"]}
    return _pmap(case, one, np.asarray(ds.conditions["sigma_n"], float))


def _loaded_strains(rd):
    """Shear strain at the end of each stage's loading phase (stage -> strain)."""
    pr = DS.read_shear_print(rd)
    out = {}
    for k in sorted(set(pr["stage"][pr["stage"] > 0].astype(int))):
        sel = np.nonzero((pr["stage"] == k) & (pr["phase"] == 1))[0]
        if len(sel):
            out[k] = (float(pr["tau_target_Pa"][sel[-1]]), float(pr["shear_strain"][sel[-1]]))
    return out


def _creep(case, ds, switches, params, seed):
    tau = np.asarray(ds.conditions["tau"], float)
    sig = np.asarray(ds.conditions["sigma_n"], float)
    dur = np.asarray(ds.conditions["duration"], float)
    order = np.argsort(tau)
    if np.ptp(sig) > 0 or np.ptp(dur) > 0:
        raise ValueError("DEM adaptor: creep rows must share sigma_n and duration (one stepwise test)")
    k = tau[order] / tau[order][0]
    if not np.allclose(k, np.arange(1, len(tau) + 1)):
        raise ValueError("DEM adaptor: creep stages must be tau_k = k * tau_1 (Table 3)")
    ov = _overrides(CREEP, switches, params, seed, deck=_cfg(case).get("overrides", {}))
    ov.update(sigma_n=float(sig[0]), tau_step=float(tau[order][0]), n_stages=len(tau),
              stage_duration=float(dur[0]))
    rd = _run(case, CREEP, ov).folder
    summ = read_summary(rd / "specimen.summary", missing_ok=True)
    failed = bool(summ.get("failed", 0))
    recs = [None] * len(tau)
    if ov.get("bond_model", "psc") not in ("psc", "ageing"):
        # the deck runs no creep clock without a time-dependent bond law: nothing changes at
        # constant load, so each stage is a constant strain over its duration
        loaded = {round(t): e for t, e in _loaded_strains(rd).values()}
        for i in range(len(tau)):
            e = loaded.get(round(tau[i]))
            if e is None:                 # never reached (failure on an earlier loading)
                recs[i] = {"t": np.array([0.0, 1.0, 2.0]), "strain": np.zeros(3), "duration": dur[i],
                           "t_failure": 0.0}
            else:
                recs[i] = {"t": np.array([0.0, 0.5, 1.0]) * dur[i], "strain": np.full(3, e),
                           "duration": dur[i], "t_failure": math.inf}
        return recs, rd
    stages, _ = DS.creep_records(rd)
    by_tau = {round(s["tau"]): s for s in stages}
    for i in range(len(tau)):
        s = by_tau.get(round(tau[i]))
        if s is None or (s["metrics"] is None and (failed or s["t_failure"] == 0.0)):
            # never reached (earlier failure) -> failure at load application
            recs[i] = {"t": np.array([0.0, 1.0, 2.0]), "strain": np.zeros(3), "duration": dur[i],
                       "t_failure": 0.0}
        else:
            recs[i] = {"t": s["t"], "strain": s["strain"], "duration": dur[i],
                       "t_failure": s["t_failure"]}
    return recs, rd


# ------------------------------------------------------------------ seed 003 triaxial decks
TRIAX_SHEAR, TRIAX_CREEP, CYLINDER = "sand_triaxial", "sand_triaxial_creep", "specimen_cylinder"
# The catalogue's switch and parameter names -> deck parameters of the seed 003 triaxial
# templates (they call the switches 'rolling' (bool) and 'burgers_creep' (0/1)). The schema check
# (schema.deck_declarations) accepts exactly these names and values for these templates.
ALIASES = {
    "switches": {"tangential_model": {"mindlin": {"burgers_creep": 0}, "burgers": {"burgers_creep": 1}},
                 "rolling_model": {"off": {"rolling": False}, "iwashita_oda": {"rolling": True}}},
    "params": {"Ck": "burgers_ck", "Cm": "burgers_cm", "eta_r": "rolling_eta"},
}
TEMPLATE_ALIASES = {TRIAX_SHEAR: ALIASES, TRIAX_CREEP: ALIASES}
CREEP_ONLY = ("burgers_creep", "burgers_ck", "burgers_cm")   # no effect on a shearing run


def aliased(template, switches, params):
    """Deck overrides of ``template`` for the loop's switches and parameters (aliases applied)."""
    al = TEMPLATE_ALIASES.get(template)
    ov = {}
    for k, v in switches.items():
        if al and k in al["switches"]:
            ov.update(al["switches"][k][v])
        else:
            ov[k] = v
    for k, v in params.items():
        ov[al["params"].get(k, k) if al else k] = v
    return ov


def _specimen(case, seed):
    ov = dict(_cfg(case).get("specimen", {}))
    s_ins, s_size = SEEDS[(int(seed) - 1) % len(SEEDS)]
    ov["seed"], ov["seed_sizes"] = s_ins, s_size
    return _run(case, CYLINDER, ov)


def _triax(case, name, ov, seed):
    return _run(case, name, ov, upstream=_specimen(case, seed),
                upstream_files=("specimen.restart",)).folder


def _triax_overrides(case, template, switches, params, drop=()):
    decl = _declared(template)
    ov = {}
    for k, v in {**dict(_cfg(case).get("overrides", {})), **aliased(template, switches, params)}.items():
        if k in drop:
            continue
        if k not in decl:
            raise KeyError(f"DEM adaptor: template {template!r} does not declare {k!r}")
        ov[k] = v
    return ov


def _triax_shear(case, ds, switches, params, seed):
    from .. import triaxial_run as TR
    _specimen(case, seed)                # once, before the rows that restart from it

    def one(s3):
        ov = _triax_overrides(case, TRIAX_SHEAR, switches, params, drop=CREEP_ONLY)
        ov.update(mode="shear", sigma3=float(s3))
        rd = _triax(case, TRIAX_SHEAR, ov, seed)
        tab = TR.read_record(rd)
        br = tab[(tab["creep"] == 0) & (tab["eps_a"] > 0)]
        return {"strain": br["eps_a"].to_numpy(float), "stress": br["q_Pa"].to_numpy(float),
                "sigma3": br["sig3_Pa"].to_numpy(float)}
    return _pmap(case, one, np.asarray(ds.conditions["sigma3"], float))


def _triax_creep(case, ds, switches, params, seed):
    from .. import triaxial_run as TR
    q = np.asarray(ds.conditions["q"], float)
    s3 = np.asarray(ds.conditions.get("sigma3", np.full(len(q), 4.0e5)), float)
    _specimen(case, seed)

    def one(row):
        qi, si = row
        ov = _triax_overrides(case, TRIAX_CREEP, switches, params)
        ov.update(mode="creep", q_creep=float(qi), sigma3=float(si))
        rd = _triax(case, TRIAX_CREEP, ov, seed)
        summ = read_summary(rd / "triaxial.summary")
        c = TR.creep_curve(rd, strain="eps_a", time_factor=float(summ.get("creep_time_factor", 1.0)))
        tab = TR.read_record(rd)
        e0 = float(tab[tab["creep"] == 0]["eps_a"].to_numpy(float)[-1])
        t = np.concatenate([[0.0], c["t"]])
        e = np.concatenate([[e0], e0 + c["strain"]])
        stop = float(ov.get("eps_creep_stop", _param_value(TRIAX_CREEP, "eps_creep_stop", case)))
        t_fail = float(t[-1]) if e[-1] > stop else math.inf
        return {"t": t, "strain": e, "duration": float(t[-1]), "t_failure": t_fail}
    return _pmap(case, one, list(zip(q, s3)))


def _param_value(template, name, case):
    ps = ParamSet(params_file(template))
    return ps.resolve(_scale(case), {})[name]


_MEMO: dict = {}


def simulate_direct(case, switches, params, seed):
    """DEM runs at exactly ``params`` (no response surface): the truth of synthetic data."""
    return _direct(case, switches, params, seed)


def _direct(case, switches, params, seed):
    """One DEM evaluation of every dataset of the case (memoised per switches/params/seed)."""
    key = (str(case.path), json.dumps(switches, sort_keys=True),
           json.dumps({k: float(v) if isinstance(v, (int, float)) else v for k, v in params.items()},
                      sort_keys=True), int(seed))
    with _run_lock(("direct",) + key):      # one thread per evaluation; the others wait for it
        if key not in _MEMO:
            _MEMO[key] = _evaluate(case, switches, params, seed)
        return _MEMO[key]


def _evaluate(case, switches, params, seed):
    out, recs, run_dirs = {}, {}, {}
    triax = case.deck_template in TEMPLATE_ALIASES
    for ds_id, ds in case.datasets.items():
        if triax and ds.test == "triaxial_shear":
            recs[ds_id] = _triax_shear(case, ds, switches, params, seed)
            run_dirs[ds_id] = "triaxial"
        elif triax and ds.test == "creep_stage":
            recs[ds_id] = _triax_creep(case, ds, switches, params, seed)
            run_dirs[ds_id] = "triaxial"
        elif ds.test == "quick_shear":
            recs[ds_id] = _quick(case, ds, switches, params, seed)
            run_dirs[ds_id] = "quick"
        elif ds.test == "creep_stage":
            recs[ds_id], run_dirs[ds_id] = _creep(case, ds, switches, params, seed)
        else:
            raise ValueError(f"DEM adaptor: test {ds.test!r} not supported")
    for o in case.observables:
        out[f"{o.dataset}.{o.name}"] = np.array([OBS.compute(o.name, r) for r in recs[o.dataset]])
    CALLS.append({"switches": dict(switches), "params": {k: float(v) for k, v in params.items()},
                  "seed": int(seed), "runs": {k: str(v) for k, v in run_dirs.items()},
                  "outputs": {k: v.tolist() for k, v in out.items()}})
    return out


# ------------------------------------------------------------------ response surface
def _specs(case) -> dict:
    """Calibrated parameter specs of the case: baseline free ones and every candidate's."""
    out = {n: s for n, s in case.baseline_params.items() if s.calibrate}
    for cand in case.candidates:
        out.update({n: s for n, s in cand.params.items() if s.calibrate})
    return out


def surface_nodes(case, params):
    """Grid nodes and weights of the multilinear response surface at ``params``.

    ``[dem].response_surface.cells = n`` divides the calibration coordinate u in [0, 1] of every
    calibrated parameter (log10-scaled where its spec says so, schema.ParamSpec.to_unit) into n
    cells; a value is evaluated as the multilinear interpolation of DEM runs at the 2^d corners
    of its cell (d = number of calibrated parameters in ``params``).  Nodes are DEM runs, memoised
    and cached on disk, so the loop's pre-search and least-squares steps re-use them.
    Returns [(weight, params_at_node)].
    """
    n = int(_cfg(case).get("response_surface", {}).get("cells", 0))
    specs = _specs(case)
    # a value outside its calibration range is not being calibrated (e.g. the baseline's
    # psc_beta1 = 0): it is passed to the runs as it is
    free = [k for k in params if k in specs and specs[k].vmin <= float(params[k]) <= specs[k].vmax] \
        if n > 0 else []
    nodes = [(1.0, dict(params))]
    for k in free:
        s = specs[k]
        u = min(max(s.to_unit(float(params[k])), 0.0), 1.0)
        i = min(int(math.floor(u * n)), n - 1)
        w = u * n - i
        new = []
        for wt, p in nodes:
            for j, wj in ((i, 1.0 - w), (i + 1, w)):
                if wj <= 1e-12:
                    continue
                q = dict(p)
                q[k] = s.from_unit(j / n)
                new.append((wt * wj, q))
        nodes = new
    return nodes


def simulate(case, switches, params, seed):
    """The loop's simulator contract. Direct DEM runs, or (``[dem].response_surface``) the
    multilinear interpolation of DEM runs at grid nodes, taken in each observable's residual
    space (log10 for log observables)."""
    nodes = surface_nodes(case, params)
    if len(nodes) == 1 and nodes[0][0] == 1.0:
        return _direct(case, switches, nodes[0][1], seed)
    acc = {}
    runs = _pmap(case, lambda wp: _direct(case, switches, wp[1], seed), nodes)
    for (w, p), r in zip(nodes, runs):
        for o in case.observables:
            key = f"{o.dataset}.{o.name}"
            acc[key] = acc.get(key, 0.0) + w * OBS.transform(o.name, r[key])
    out = {}
    for o in case.observables:
        key = f"{o.dataset}.{o.name}"
        out[key] = 10 ** acc[key] if OBS.REGISTRY[o.name].space == "log" else acc[key]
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
    # next to the report it was made from (validation/results/ holds the hand-run calibration's)
    o = Path(out or p.parent / "seed000_creep_predictions.json")
    o.parent.mkdir(parents=True, exist_ok=True)
    o.write_text(json.dumps(doc, indent=1))
    print(f"dem: blind predictions written to {o}")
    return o


_PREDICT_MODE = [False]


def _at_exit():
    if CALLS and not _PREDICT_MODE[0] and "pytest" not in sys.modules:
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
