"""Seed 000 direct shear box adaptor (templates/mudstone_quick_shear, mudstone_shear_creep).

* ``quick_shear`` rows: one quick shear deck per row at the row's ``sigma_n``; record
  ``{"strain", "stress"}`` from shear.print (phase 1).
* ``creep_stage`` rows: ONE stepwise creep deck for all rows of the dataset -- the rows must
  share ``sigma_n`` and ``duration`` and their ``tau`` must be k * tau_1, k = 1..n (Table 3) --
  reduced with Chen's superposition (tools.direct_shear.creep_records) to one single-level
  record per row ``{"t", "strain", "duration", "t_failure", "stage_held"}`` (held: median
  creep-phase shear stress >= 95 % of the target and no creep failure in the stage,
  tools.seeds.seed000_predict.held_stress; the ``stage_held`` observable reads it).

The quick shear deck gets only the mechanical switches and parameters (bond degradation does
not act without creep time, so ``psc``/``ageing`` run as ``parallel`` there and share the cache).
"""
from __future__ import annotations

import math

import numpy as np

from ... import direct_shear as DS
from ...readers import read_summary
from . import common as K
from . import register_templates, register_test

QUICK, CREEP = "mudstone_quick_shear", "mudstone_shear_creep"
# parameters of the bond degradation laws: they act only through creep time, so the quick-shear
# deck (no creep stage) runs without them (and with bond_model parallel); every other switch or
# parameter (contact_law, rolling_model, rolling_eta, ...) reaches the quick deck as well
DEGRADATION_PREFIXES = ("psc_", "ageing_")


def overrides(template, switches, params, seed, mechanical_only=False, deck=None):
    decl = K.declared(template)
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
    ov["seed"], ov["seed_sizes"] = K.seeds(seed)
    return ov


def quick(ctx, case, ds, switches, params, seed):
    deck = dict(K.cfg(case).get("overrides", {}))

    def one(s):
        ov = overrides(QUICK, switches, params, seed, mechanical_only=True, deck=deck)
        ov["sigma_n"] = float(s)
        rd = K.run(ctx, case, QUICK, ov).folder
        r = DS.quick_record(rd)
        return {"strain": r["strain"], "stress": r["stress"]}
    return K.pmap(ctx, case, one, np.asarray(ds.conditions["sigma_n"], float))


def loaded_strains(rd):
    """Shear strain at the end of each stage's loading phase (stage -> (tau target, strain))."""
    pr = DS.read_shear_print(rd)
    out = {}
    for k in sorted(set(pr["stage"][pr["stage"] > 0].astype(int))):
        sel = np.nonzero((pr["stage"] == k) & (pr["phase"] == 1))[0]
        if len(sel):
            out[k] = (float(pr["tau_target_Pa"][sel[-1]]), float(pr["shear_strain"][sel[-1]]))
    return out


def _never_reached(d):
    return {"t": np.array([0.0, 1.0, 2.0]), "strain": np.zeros(3), "duration": d, "t_failure": 0.0}


def creep(ctx, case, ds, switches, params, seed):
    tau = np.asarray(ds.conditions["tau"], float)
    sig = np.asarray(ds.conditions["sigma_n"], float)
    dur = np.asarray(ds.conditions["duration"], float)
    order = np.argsort(tau)
    if np.ptp(sig) > 0 or np.ptp(dur) > 0:
        raise ValueError("DEM adaptor: creep rows must share sigma_n and duration (one stepwise test)")
    k = tau[order] / tau[order][0]
    if not np.allclose(k, np.arange(1, len(tau) + 1)):
        raise ValueError("DEM adaptor: creep stages must be tau_k = k * tau_1 (Table 3)")
    ov = overrides(CREEP, switches, params, seed, deck=K.cfg(case).get("overrides", {}))
    ov.update(sigma_n=float(sig[0]), tau_step=float(tau[order][0]), n_stages=len(tau),
              stage_duration=float(dur[0]))
    rd = K.run(ctx, case, CREEP, ov).folder
    summ = read_summary(rd / "specimen.summary", missing_ok=True)
    failed = bool(summ.get("failed", 0))
    recs = [None] * len(tau)
    if ov.get("bond_model", "psc") not in ("psc", "ageing"):
        # the deck runs no creep clock without a time-dependent bond law: nothing changes at
        # constant load, so each stage is a constant strain over its duration
        loaded = {round(t): e for t, e in loaded_strains(rd).values()}
        for i in range(len(tau)):
            e = loaded.get(round(tau[i]))
            if e is None:                 # never reached (failure on an earlier loading)
                recs[i] = _never_reached(dur[i])
            else:
                recs[i] = {"t": np.array([0.0, 0.5, 1.0]) * dur[i], "strain": np.full(3, e),
                           "duration": dur[i], "t_failure": math.inf}
        return recs, rd
    from ...seeds.seed000_predict import held_stress
    stages, _ = DS.creep_records(rd)
    pr = DS.read_shear_print(rd)
    by_tau = {round(s["tau"]): s for s in stages}
    for i in range(len(tau)):
        s = by_tau.get(round(tau[i]))
        if s is None or (s["metrics"] is None and (failed or s["t_failure"] == 0.0)):
            recs[i] = _never_reached(dur[i])        # never reached (earlier failure)
        else:
            held = held_stress(pr, float(tau[i]))[0] and not math.isfinite(s["t_failure"])
            recs[i] = {"t": s["t"], "strain": s["strain"], "duration": dur[i],
                       "t_failure": s["t_failure"], "stage_held": held}
    return recs, rd


register_templates((QUICK, CREEP), "direct_shear")
register_test("direct_shear", "quick_shear", lambda *a: (quick(*a), "quick"))
register_test("direct_shear", "creep_stage", creep)
