"""DEM simulator of the validation loop: LIGGGHTS decks through the adaptors of
tools/validation/adaptors/ (seed 000 direct shear box, seed 003 triaxial decks).

``simulator(ctx)`` returns the loop's ``simulate(case, switches, params, seed) ->
{"<dataset>.<observable>": array over the rows}`` (contract: validation/README.md) with the run
settings ``ctx`` (:class:`tools.validation.adaptors.common.Context`: scale, ranks, cache root,
jobs, report folder) bound; ``simulate`` / ``simulate_direct`` use the default context (the
case's ``[dem]`` table, else ci, 1 rank, runs/, 1 job). For every dataset the adaptor of its
test runs the decks (tools.experiment.run: cached by the run key) and each record is reduced
with ``observables.compute`` (the functions the measured data go through).

Parameter names: the loop's switches and parameters are deck parameters of the templates
(both declare them), or reach them through an adaptor's registered aliases (triaxial decks).
Replica seeds 1, 2, ... select the insertion/size seeds (adaptors.common.SEEDS).

Response surface (``[dem].response_surface.cells``): the multilinear interpolation of DEM runs
at grid nodes (:func:`surface_nodes`). Results only flow out: :func:`write_predictions` writes
the creep predictions of a finished report when the command line asks for it (no exit hook).
"""
from __future__ import annotations

import json
import math
import threading
from pathlib import Path

import numpy as np

from . import observables as OBS
from .adaptors import common as K
from .adaptors import dataset_function, family_of
from .adaptors.common import SEEDS, Context  # noqa: F401  (re-exported)
from .adaptors.direct_shear import CREEP, DEGRADATION_PREFIXES, QUICK  # noqa: F401
from .adaptors.direct_shear import overrides as _overrides  # noqa: F401  (tests)
from .adaptors.triaxial import (ALIASES, CREEP_ONLY, CYLINDER, TEMPLATE_ALIASES,  # noqa: F401
                                TRIAX_CREEP, TRIAX_SHEAR, aliased)

LABEL = "DEM (LIGGGHTS)"


def label(case) -> str:
    """The simulator label of a case's report: the deck family it runs and its specimen size."""
    ov = dict(K.cfg(case).get("overrides", {}))
    n = ov.get("n_particles") or K.cfg(case).get("specimen", {}).get("n_particles")
    return (f"DEM (LIGGGHTS, deck {case.deck_template}, {K.cfg(case).get('scale', 'ci')} scale"
            + (f", {n} particles" if n else "") + ")")
CALLS = []                  # every evaluation (switches, params, seed, run folders, outputs)
_MEMO: dict = {}
_LOCKS: dict = {}           # evaluation key -> lock (one thread evaluates it, the others wait)
_LOCKS_LOCK = threading.Lock()


def _lock(key):
    with _LOCKS_LOCK:
        return _LOCKS.setdefault(str(key), threading.Lock())


def simulator(ctx: Context = K.DEFAULT):
    """The loop's simulate(case, switches, params, seed) with the run settings ``ctx``."""
    def simulate_ctx(case, switches, params, seed):
        return _simulate(ctx, case, switches, params, seed)
    simulate_ctx.context = ctx
    # direct runs at exactly the given point (no response surface): [loop].verify_fitted
    simulate_ctx.direct = lambda case, switches, params, seed: _direct(ctx, case, switches, params, seed)
    return simulate_ctx


def simulate(case, switches, params, seed):
    """The loop's simulator contract with the default context (see :func:`simulator`)."""
    return _simulate(K.DEFAULT, case, switches, params, seed)


def simulate_direct(case, switches, params, seed, ctx: Context = K.DEFAULT):
    """DEM runs at exactly ``params`` (no response surface): the truth of synthetic data."""
    return _direct(ctx, case, switches, params, seed)


def _direct(ctx, case, switches, params, seed):
    """One DEM evaluation of every dataset of the case (memoised per context/switches/params/seed)."""
    key = (repr(ctx), str(case.path), json.dumps(switches, sort_keys=True),
           json.dumps({k: float(v) if isinstance(v, (int, float)) else v for k, v in params.items()},
                      sort_keys=True), int(seed))
    with _lock(("direct",) + key):
        if key not in _MEMO:
            _MEMO[key] = _evaluate(ctx, case, switches, params, seed)
        return _MEMO[key]


def _evaluate(ctx, case, switches, params, seed):
    out, recs, run_dirs = {}, {}, {}
    family = family_of(case.deck_template)
    for ds_id, ds in case.datasets.items():
        try:
            fn = dataset_function(family, ds.test)
        except ValueError:                  # a quick shear dataset of a triaxial case
            fn = dataset_function("direct_shear", ds.test)
        recs[ds_id], run_dirs[ds_id] = fn(ctx, case, ds, switches, params, seed)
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
    n = int(K.cfg(case).get("response_surface", {}).get("cells", 0))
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


def planned_runs(case, scale: str = "ci") -> int:
    """Upper bound of the DEM runs the loop asks for on ``case`` (cache hits included): per
    dataset row, the baseline on every replica, and per candidate (on top of the baseline's free
    parameters) every node of its response surface, (cells + 1)^d, on the calibration replicas
    plus the 2^d corners of the final cell on each other replica; without a surface, the
    pre-search points and least-squares evaluations ((d + 1) per step) on the calibration
    replicas. Cross-validation folds re-use the surface. What the progress lines count against."""
    from .loop import DEFAULT_LOOP
    opts = {**DEFAULT_LOOP, **case.loop}
    n_rep = case.replicas if scale == "paper" else min(case.replicas, int(opts["ci_replicas"]))
    n_rep = max(n_rep, 1)
    n_cal = max(1, min(int(opts["calibration_replicas"]), n_rep))
    rows = sum(len(next(iter(ds.conditions.values()))) for ds in case.datasets.values())
    cells = int(K.cfg(case).get("response_surface", {}).get("cells", 0))
    base_free = sum(1 for s in case.baseline_params.values() if s.calibrate)

    folds = 0
    if str(opts.get("split", "")) == "by_condition":
        folds = sum(len({float(v) for v in next(iter(ds.conditions.values()))}) for ds in case.datasets.values())

    def model(d):
        if d == 0:
            return n_rep
        # evaluations: pre-search points, least squares from up to 2 + n_starts starts (the
        # default, the extra starts, the best pre-search points), again per cross-validation fold
        lsq = (2 + int(opts["n_starts"])) * int(opts["max_nfev"]) * (d + 1)
        evals = int(opts["n_presearch"]) + lsq * (1 + folds)
        if cells > 0:       # each evaluation reads the 2^d corners of its cell, every node at most once
            return n_cal * min((cells + 1) ** d, evals * 2 ** d) + (n_rep - n_cal) * 2 ** d
        return n_cal * evals + (n_rep - n_cal)
    total = model(base_free)
    for cand in case.candidates:
        total += model(base_free + sum(1 for s in cand.params.values() if s.calibrate))
    return rows * total


def _simulate(ctx, case, switches, params, seed):
    """Direct DEM runs, or (``[dem].response_surface``) the multilinear interpolation of DEM
    runs at grid nodes, taken in each observable's residual space (log10 for log observables)."""
    nodes = surface_nodes(case, params)
    if len(nodes) == 1 and nodes[0][0] == 1.0:
        return _direct(ctx, case, switches, nodes[0][1], seed)
    acc = {}
    runs = K.pmap(ctx, case, lambda wp: _direct(ctx, case, switches, wp[1], seed), nodes)
    for (w, p), r in zip(nodes, runs):
        for o in case.observables:
            key = f"{o.dataset}.{o.name}"
            acc[key] = acc.get(key, 0.0) + w * OBS.transform(o.name, r[key])
    out = {}
    for o in case.observables:
        key = f"{o.dataset}.{o.name}"
        out[key] = 10 ** acc[key] if OBS.REGISTRY[o.name].space == "log" else acc[key]
    return out


# ------------------------------------------------------------------ predictions of a report
def write_predictions(results_json, out=None):
    """Creep predictions of the ``mudstone_shear_creep`` entry of a validation report
    (``results_json``) -- of the named cause, else of ``bond_stress_corrosion``, else of the
    baseline -- with their parameters, to ``out`` (default: seed000_creep_predictions.json next
    to the report). Called by the validate command after it wrote the report; None when the
    report holds no DEM result of that case."""
    p = Path(results_json)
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
    # next to the report it was made from (validation/results/ holds `tools.direct_shear predict`'s)
    o = Path(out or p.parent / "seed000_creep_predictions.json")
    o.parent.mkdir(parents=True, exist_ok=True)
    o.write_text(json.dumps(doc, indent=1))
    print(f"dem: blind predictions written to {o}")
    return o


def write_calls(path):
    """Append the evaluations of this process (CALLS) to ``path`` (JSON lines)."""
    if not CALLS:
        return None
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    with open(p, "a") as f:
        for c in CALLS:
            f.write(json.dumps(c) + "\n")
    return p
