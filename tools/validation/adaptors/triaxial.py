"""Seed 003 triaxial adaptor (templates/sand_triaxial, sand_triaxial_creep on a
specimen_cylinder restart: the specimen run is each triaxial run's upstream).

The catalogue's switch and parameter names -> deck parameters of the seed 003 triaxial
templates (they call the switches 'rolling' (bool) and 'burgers_creep' (0/1)). The schema check
(schema.deck_declarations, through the adaptor registry) accepts exactly these names and values
for these templates.
"""
from __future__ import annotations

import math

import numpy as np

from ... import triaxial_run as TR
from ...readers import read_summary
from . import common as K
from . import register_aliases, register_templates, register_test

TRIAX_SHEAR, TRIAX_CREEP, CYLINDER = "sand_triaxial", "sand_triaxial_creep", "specimen_cylinder"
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


def specimen(ctx, case, seed):
    ov = dict(K.cfg(case).get("specimen", {}))
    ov["seed"], ov["seed_sizes"] = K.seeds(seed)
    return K.run(ctx, case, CYLINDER, ov)


def triax(ctx, case, name, ov, seed):
    return K.run(ctx, case, name, ov, upstream=specimen(ctx, case, seed),
                 upstream_files=("specimen.restart",)).folder


def triax_overrides(case, template, switches, params, drop=()):
    decl = K.declared(template)
    ov = {}
    for k, v in {**dict(K.cfg(case).get("overrides", {})), **aliased(template, switches, params)}.items():
        if k in drop:
            continue
        if k not in decl:
            raise KeyError(f"DEM adaptor: template {template!r} does not declare {k!r}")
        ov[k] = v
    return ov


def triax_shear(ctx, case, ds, switches, params, seed):
    specimen(ctx, case, seed)                # once, before the rows that restart from it

    def one(s3):
        ov = triax_overrides(case, TRIAX_SHEAR, switches, params, drop=CREEP_ONLY)
        ov.update(mode="shear", sigma3=float(s3))
        rd = triax(ctx, case, TRIAX_SHEAR, ov, seed)
        tab = TR.read_record(rd)
        br = tab[(tab["creep"] == 0) & (tab["eps_a"] > 0)]
        # eps_v = 1 - V/V0 in the template: contraction positive, as the curve observables expect
        return {"strain": br["eps_a"].to_numpy(float), "stress": br["q_Pa"].to_numpy(float),
                "sigma3": br["sig3_Pa"].to_numpy(float), "eps_v": br["eps_v"].to_numpy(float)}
    return K.pmap(ctx, case, one, np.asarray(ds.conditions["sigma3"], float))


def triax_creep(ctx, case, ds, switches, params, seed):
    q = np.asarray(ds.conditions["q"], float)
    s3 = np.asarray(ds.conditions.get("sigma3", np.full(len(q), 4.0e5)), float)
    specimen(ctx, case, seed)

    def one(row):
        qi, si = row
        ov = triax_overrides(case, TRIAX_CREEP, switches, params)
        ov.update(mode="creep", q_creep=float(qi), sigma3=float(si))
        rd = triax(ctx, case, TRIAX_CREEP, ov, seed)
        summ = read_summary(rd / "triaxial.summary")
        c = TR.creep_curve(rd, strain="eps_a", time_factor=float(summ.get("creep_time_factor", 1.0)))
        tab = TR.read_record(rd)
        e0 = float(tab[tab["creep"] == 0]["eps_a"].to_numpy(float)[-1])
        t = np.concatenate([[0.0], c["t"]])
        e = np.concatenate([[e0], e0 + c["strain"]])
        stop = float(ov.get("eps_creep_stop", K.param_value(ctx, TRIAX_CREEP, "eps_creep_stop", case)))
        t_fail = float(t[-1]) if e[-1] > stop else math.inf
        return {"t": t, "strain": e, "duration": float(t[-1]), "t_failure": t_fail}
    return K.pmap(ctx, case, one, list(zip(q, s3)))


register_aliases(TEMPLATE_ALIASES, ALIASES)
register_templates((TRIAX_SHEAR, TRIAX_CREEP), "triaxial")
register_test("triaxial", "triaxial_shear", lambda *a: (triax_shear(*a), "triaxial"))
register_test("triaxial", "creep_stage", lambda *a: (triax_creep(*a), "triaxial"))
