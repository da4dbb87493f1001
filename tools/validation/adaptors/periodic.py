"""Ideal-boundary triaxial adaptor (templates/periodic_triaxial: a fully periodic cell, each run
prepares its own packing, consolidated to the row's sigma3 and the case's solid fraction, then
drained triaxial shearing, or (``mode = "creep"``) shearing to q_creep and a creep stage at
held stress; no upstream specimen).

The template names its switches and parameters as the catalogue does (``rolling_model``,
``eta_r``, ``tangential_model``, ``burgers_viscosity``, ``Ck``, ``Cm``, ``Ck_fn``, ``Cm_fn``), so
no aliases. One run per row:

* ``triaxial_shear`` (a sigma3 row): the shearing curve ``{"strain": eps_a, "stress": q,
  "sigma3": sigma3, "eps_v": eps_v}`` (eps_v contraction positive) of ``periodic_triaxial.print``.
  The Burgers switch and dashpots (:data:`CREEP_ONLY`) are dropped here: the template keeps the
  dashpots off until a creep stage (Hertz-Mindlin while shearing), so a shearing run with them
  is the baseline's run, and the cache serves it.
* ``creep_stage`` (a (sigma3, q) row with the measured stage ``duration`` in s): the creep curve
  ``{"t": s from the held load, "strain": eps_a, "duration": s, "t_failure": inf}`` of
  ``periodic_creep.print``; the deck's creep clock maps its ``n_creep`` steps onto the duration. A run whose consolidation did not converge, whose
solid fraction missed the target or whose inertia number exceeded 1e-3 is reported on screen and
in :data:`FLAGS` (the run folder, what, the numbers), which the validate command writes next to
its report.
"""
from __future__ import annotations

import math
import threading

import numpy as np

from ...readers import read_print, read_summary
from . import common as K
from . import register_templates, register_test

PERIODIC = "periodic_triaxial"
I_MAX = 1.0e-3            # quasi-static criterion on the inertia number
FLAGS: list = []
CREEP_ONLY = ("tangential_model", "burgers_viscosity", "Ck", "Cm", "Ck_fn", "Cm_fn")   # no effect on a shearing run
_FLAGS_LOCK = threading.Lock()


def overrides(case, switches, params, sigma3, seed, drop=()) -> dict:
    decl = K.declared(PERIODIC)
    ov = {}
    for k, v in {**dict(K.cfg(case).get("overrides", {})), **switches, **params}.items():
        if k in drop:
            continue
        if k not in decl:
            raise KeyError(f"DEM adaptor: template {PERIODIC!r} does not declare {k!r}")
        ov[k] = v
    ov["sigma3"] = float(sigma3)
    ov["seed"], ov["seed_sizes"] = K.seeds(seed)
    return ov


def _flag(folder, summ, tab):
    what = []
    if int(summ.get("converged", 1)) == 0:
        what.append("consolidation did not converge")
    if int(summ.get("density_ok", 1)) == 0:
        what.append(f"solid fraction {summ.get('solid_fraction')} outside target "
                    f"{summ.get('solid_fraction_target')}")
    imax = float(np.nanmax(tab["inertia_number"])) if "inertia_number" in tab else float("nan")
    if imax > I_MAX * 1.02:           # 2 %: the rate is set from I at sigma3, p grows while shearing
        what.append(f"inertia number {imax:.3g} > {I_MAX:g}")
    if int(summ.get("q_reached", 1)) == 0:       # creep mode: the stage began below its deviator
        what.append(f"q_creep {summ.get('q_creep_Pa')} Pa not reached")
    if what:
        with _FLAGS_LOCK:
            FLAGS.append({"run": str(folder), "flags": what})
        print(f"validate: WARNING {folder.name}: " + "; ".join(what), flush=True)


def _run(ctx, case, ov):
    """One run of the deck (cached); its flags recorded; (shearing table, run folder)."""
    r = K.run(ctx, case, PERIODIC, ov)
    tab = read_print(r.folder / "periodic_triaxial.print")
    _flag(r.folder, read_summary(r.folder / "periodic_triaxial.summary"), tab)
    return tab, r.folder


def triax_shear(ctx, case, ds, switches, params, seed):
    def one(s3):
        tab, _ = _run(ctx, case, overrides(case, switches, params, s3, seed, drop=CREEP_ONLY))
        br = tab[tab["eps_a"] > 0]
        return {"strain": br["eps_a"].to_numpy(float), "stress": br["q_Pa"].to_numpy(float),
                "sigma3": br["sigma3_Pa"].to_numpy(float), "eps_v": br["eps_v"].to_numpy(float)}
    return K.pmap(ctx, case, one, np.asarray(ds.conditions["sigma3"], float))


def creep(ctx, case, ds, switches, params, seed):
    s3 = np.asarray(ds.conditions["sigma3"], float)
    q = np.asarray(ds.conditions["q"], float)
    if "duration" not in ds.conditions:
        raise ValueError(f"DEM adaptor: creep dataset {ds.id!r} of template {PERIODIC!r} needs the "
                         "stage duration of each row (a creep_curve dataset carries it)")
    dur = np.asarray(ds.conditions["duration"], float)

    def one(row):
        si, qi, ti = row
        ov = overrides(case, switches, params, si, seed)
        ov.update(mode="creep", q_creep=float(qi), creep_duration=float(ti))
        _, folder = _run(ctx, case, ov)
        c = read_print(folder / "periodic_creep.print")
        t = c["t_s"].to_numpy(float)
        return {"t": t, "strain": c["eps_a"].to_numpy(float), "duration": float(t[-1]),
                "t_failure": math.inf}
    return K.pmap(ctx, case, one, list(zip(s3, q, dur)))


register_templates((PERIODIC,), "periodic")
register_test("periodic", "creep_stage", lambda *a: (creep(*a), "periodic"))
register_test("periodic", "triaxial_shear", lambda *a: (triax_shear(*a), "periodic"))
