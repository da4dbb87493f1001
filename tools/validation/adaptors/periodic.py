"""Ideal-boundary triaxial adaptor (templates/periodic_triaxial: a fully periodic cell, each run
prepares its own packing, consolidated to the row's sigma3 and the case's solid fraction, then
drained triaxial shearing; no upstream specimen).

The template names its switches and parameters as the catalogue does (``rolling_model``,
``eta_r``), so no aliases. One run per sigma3 row; the record is the shearing curve
``{"strain": eps_a, "stress": q, "sigma3": sigma3, "eps_v": eps_v}`` (eps_v contraction
positive) of ``periodic_triaxial.print``. A run whose consolidation did not converge, whose
solid fraction missed the target or whose inertia number exceeded 1e-3 is reported on screen and
in :data:`FLAGS` (the run folder, what, the numbers), which the validate command writes next to
its report.
"""
from __future__ import annotations

import threading

import numpy as np

from ...readers import read_print, read_summary
from . import common as K
from . import register_templates, register_test

PERIODIC = "periodic_triaxial"
I_MAX = 1.0e-3            # quasi-static criterion on the inertia number
FLAGS: list = []
_FLAGS_LOCK = threading.Lock()


def overrides(case, switches, params, sigma3, seed) -> dict:
    decl = K.declared(PERIODIC)
    ov = {}
    for k, v in {**dict(K.cfg(case).get("overrides", {})), **switches, **params}.items():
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
    if what:
        with _FLAGS_LOCK:
            FLAGS.append({"run": str(folder), "flags": what})
        print(f"validate: WARNING {folder.name}: " + "; ".join(what), flush=True)


def triax_shear(ctx, case, ds, switches, params, seed):
    def one(s3):
        r = K.run(ctx, case, PERIODIC, overrides(case, switches, params, s3, seed))
        tab = read_print(r.folder / "periodic_triaxial.print")
        summ = read_summary(r.folder / "periodic_triaxial.summary")
        _flag(r.folder, summ, tab)
        br = tab[tab["eps_a"] > 0]
        return {"strain": br["eps_a"].to_numpy(float), "stress": br["q_Pa"].to_numpy(float),
                "sigma3": br["sigma3_Pa"].to_numpy(float), "eps_v": br["eps_v"].to_numpy(float)}
    return K.pmap(ctx, case, one, np.asarray(ds.conditions["sigma3"], float))


register_templates((PERIODIC,), "periodic")
register_test("periodic", "triaxial_shear", lambda *a: (triax_shear(*a), "periodic"))
