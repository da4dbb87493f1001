"""Seed 004 aggregate decks (creep of rockfill aggregates): templates/aggregate_oedometer.in.j2
(compaction ``stage=prep``, 1D loading, creep clock) and templates/aggregate_direct_shear.in.j2,
rendered by tools.experiment into the run folder with the specimen's geometry
(:func:`aggregate_overrides`); the data file comes from tools.clusters (``aggregate_specimen``,
:func:`write_aggregate_data`), the shear-box plates from :func:`write_shear_box_meshes`. Both decks
hold an equilibrium criterion (stress error, unbalanced-force ratio, wall speed) before fix
creep/clock starts. Drivers: :func:`prep_aggregates`, :func:`run_oedometer`,
:func:`run_direct_shear`; reductions: :func:`analyse_creep`, :func:`mean_curve`, :func:`group_runs`.
The seed 004 protocol (sweeps, trend table, report) is tools.seeds.seed004_creep and
tools.seed004; the bonded-DEM pieces shared with seed 002 (Material, time_step) tools.bonded's.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from . import clusters as C
from . import experiment as X
from .bonded import Material, _wall, time_step
from .meshgen import axis_plate
from .readers import read_cracks, read_kv_lines
from .readers import read_print_array as read_print


SEED004 = {   # Table I, section II (validation/data/rockfill_creep_parameters.csv)
    "density": 2230.0, "contact_modulus": 4.0e9, "kratio": 0.4, "friction": 0.3,
    "pb_lambda": 1.0, "pb_modulus": 4.0e9, "pb_kratio": 0.4,
    "sigma": 10e6, "sigma_sd": 3e6, "tau": 10e6, "tau_sd": 3e6,
    "beta1": 0.4, "beta2": 40.0, "beta3": 5e-11, "creep_step_s": 100.0,
    "d_min": 6.82e-3, "d_max": 11.18e-3, "d_mean": 9.18e-3, "porosity": 0.3,
}


def seed004_material(mass_scale=1e4):
    P = SEED004
    return Material(young=P["contact_modulus"], poisson=0.25, friction=P["friction"], restitution=0.3,
                    density=P["density"], pb_modulus=P["pb_modulus"], pb_kratio=P["pb_kratio"],
                    pb_lambda=P["pb_lambda"])


def aggregate_overrides(asm, mass_scale=1e4, dt_frac=0.1) -> dict:
    """Geometry-dependent parameters of the seed-004 templates (aggregate_*.params.toml) for one
    tools.clusters aggregate specimen: wall box, slab thickness, time step, gap, skin."""
    mat = seed004_material()
    d_mean = 2.0 * float(asm.r.mean())
    xlo, xhi, zlo, zhi = asm.box
    return {"box_half": 0.5 * max(xhi - xlo, zhi - zlo), "thickness": asm.thickness, "d_mean": d_mean,
            "dt": time_step(asm, mat, SEED004["density"] * mass_scale, dt_frac), "gap": 1e-3 * d_mean,
            "skin": 0.4 * float(asm.r.min()), "mass_scale": mass_scale}


def write_aggregate_data(asm, workdir, box_half):
    """specimen.data with a domain that holds the wall plates (3.2 box_half wide, centred)."""
    L = 2.0 * box_half
    return C.write_data(asm, Path(workdir) / "specimen.data", SEED004["density"], ntypes=2,
                        ybox=1.7 * box_half, margin=0.7 * 2 * box_half / L)


def creep_curve(a):
    """creep.print rows -> (creep_time, creep_disp, ...) keeping the last row of each creep time
    (the state after the mechanical cycling of that increment)."""
    t = a[:, 1]
    keep = np.r_[t[1:] != t[:-1], True]
    return a[keep]


def prep_aggregates(asm, workdir, template="aggregate_oedometer", np_=1, scale="ci", overrides=None,
                    timeout=3000) -> dict:
    """Compaction of an aggregate specimen (stage=prep of the template): four servo walls to
    sigma_prep until the equilibrium criterion holds; writes workdir/prep.restart. Run by
    tools.experiment in workdir (cached by the run key: deck, data file, ranks, binary).
    Returns prep.txt's 'prep' record (also written to workdir/prep.json)."""
    workdir = Path(workdir)
    ov = aggregate_overrides(asm)
    ov.update(overrides or {})
    ov["stage"] = "prep"
    r = X.run(template, scale, ov, np_, folder=workdir, timeout=timeout,
              inputs=lambda d: write_aggregate_data(asm, d, ov["box_half"]))
    prep = read_kv_lines(workdir / "prep.txt")["prep"]
    prep["wall_s"] = _wall(r)
    prep["porosity_discs"] = 1.0 - float(np.sum(np.pi * asm.r ** 2)) / (prep["Lx"] * prep["Lz"])
    (workdir / "prep.json").write_text(json.dumps(prep, indent=1))
    return prep


def run_oedometer(asm, sigma_v, workdir, prep_dir, np_=1, scale="ci", overrides=None, timeout=3000):
    """Seed 004 1D compression creep (templates/aggregate_oedometer, stage=test) on the compacted
    specimen of prep_dir (prep_aggregates: the upstream run); returns the curves and the
    equilibrium record."""
    workdir, prep_dir = Path(workdir), Path(prep_dir)
    prep = json.loads((prep_dir / "prep.json").read_text())
    ov = aggregate_overrides(asm)
    ov.update(overrides or {})
    ov.update(sigma_v=sigma_v, stage="test", prep_Lx=prep["Lx"], prep_ztop=prep["ztop"])
    r = X.run("aggregate_oedometer", scale, ov, np_, prep_dir, upstream_files=("prep.restart",),
              folder=workdir, timeout=timeout)
    out = analyse_creep(workdir, asm, _wall(r), ov, kind="oedometer")
    out["prep"] = prep
    out["equilibrium_ok"] = bool(prep.get("converged") == 1 and out["load"].get("converged") == 1)
    out["porosity_discs_prep"] = prep["porosity_discs"]
    (workdir / "result.json").write_text(json.dumps(out, indent=1))
    (workdir / "prep.restart").unlink(missing_ok=True)
    return out


def write_shear_box_meshes(folder, prep, box_half, side_margin=0.5, lip_length=0.5):
    """Plates of templates/aggregate_direct_shear, centred at the origin (the deck moves them):
    shear_plate (top/bottom, normal z, 2 L wide), shear_side_lo / shear_side_up (normal x, from
    mid-height down / up with an overhang side_margin L), shear_lip (normal z, lip_length L)."""
    folder = Path(folder)
    L, zlo, ztop = prep["Lx"], prep["zlo"], prep["ztop"]
    zm = 0.5 * (zlo + ztop)
    yh = box_half
    axis_plate(folder / "shear_plate.stl", 2, 0.0, L, yh)
    axis_plate(folder / "shear_side_lo.stl", 0, 0.0, yh, 0.5 * (zm - zlo) + 0.5 * side_margin * L)
    axis_plate(folder / "shear_side_up.stl", 0, 0.0, yh, 0.5 * (ztop - zm) + 0.5 * side_margin * L)
    axis_plate(folder / "shear_lip.stl", 2, 0.0, 0.5 * lip_length * L, yh)


def run_direct_shear(asm, tau, workdir, prep_dir, np_=1, scale="ci", overrides=None, timeout=3000):
    """Seed 004 direct-shear creep (templates/aggregate_direct_shear) at sigma_n (default 1.14 MPa)
    and shear stress tau on the compacted specimen of prep_dir (prep_aggregates: the upstream run)."""
    workdir, prep_dir = Path(workdir), Path(prep_dir)
    prep = json.loads((prep_dir / "prep.json").read_text())
    ov = aggregate_overrides(asm)
    ov.update(overrides or {})
    ov.update(tau_target=tau, prep_xlo=prep["xlo"], prep_Lx=prep["Lx"], prep_zlo=prep["zlo"],
              prep_ztop=prep["ztop"])
    r = X.run("aggregate_direct_shear", scale, ov, np_, prep_dir, upstream_files=("prep.restart",),
              folder=workdir, timeout=timeout, inputs=lambda d: write_shear_box_meshes(
                  d, prep, ov["box_half"], ov.get("side_margin", 0.5), ov.get("lip_length", 0.5)))
    out = analyse_creep(workdir, asm, _wall(r), ov, kind="shear")
    out["prep"] = prep
    out["load"] = out.pop("normal", None) or read_kv_lines(workdir / "prep.txt").get("normal")
    out["shear"] = read_kv_lines(workdir / "prep.txt").get("shear")
    out["equilibrium_ok"] = bool(prep.get("converged") == 1 and out["load"].get("converged") == 1
                                 and out["shear"].get("converged") == 1)
    out["failed"] = bool(out["creep"] and out["creep"].get("failed") == 1)
    (workdir / "result.json").write_text(json.dumps(out, indent=1))
    (workdir / "prep.restart").unlink(missing_ok=True)
    return out


def analyse_creep(workdir, asm, wall_s, ov, kind):
    workdir = Path(workdir)
    kv = read_kv_lines(workdir / "prep.txt")
    a = creep_curve(read_print(workdir / "creep.print"))
    if a[0, 1] > 0:         # the clock took its first increment before the first print: origin
        z = a[0].copy()
        z[1] = 0.0
        z[2] = 0.0
        if kind == "shear":
            z[11] = 0.0
        a = np.vstack([z, a])
    cr = read_cracks(workdir)
    ct0 = None
    out = {"kind": kind, "prep": kv.get("prep"), "load": kv.get("load"), "creep": kv.get("creep"),
           "equilibrium_ok": bool(kv.get("prep", {}).get("converged") == 1 and kv.get("load", {}).get("converged") == 1),
           "creep_time_s": a[:, 1].tolist(), "creep_disp_m": a[:, 2].tolist(),
           "sigma_meas_Pa": a[:, 4].tolist(), "breaks": (a[:, 5] + a[:, 6]).tolist(),
           "creep_disp_end_m": float(a[-1, 2]), "creep_time_end_s": float(a[-1, 1]),
           "n_aggregates": asm.meta["n_aggregates"], "n_particles": asm.n, "wall_s": wall_s,
           "dt": ov["dt"], "params": ov}
    if kind == "shear":
        out["creep_shear_disp_m"] = a[:, 11].tolist()
        out["creep_shear_disp_end_m"] = float(a[-1, 11])
        out["tau_meas_Pa"] = a[:, 13].tolist()
    load = kv.get("load", {})
    ncreep = cr[cr[:, 1] > 0] if len(cr) else cr
    out["breaks_before_creep"] = int(len(cr) - len(ncreep))
    out["breaks_creep"] = int(len(ncreep))
    out["aggregates_cracked_creep"] = len({int(asm.cluster[int(r[6]) - 1]) for r in ncreep})
    return out


def aggregate_of(shape, seed, side=0.06, d_sub=1.6e-3):
    P = SEED004
    return C.aggregate_specimen(shape, seed, P["d_min"], P["d_max"], P["d_mean"], d_sub, side=side,
                                porosity=P["porosity"])


# ----------------------------------------------------------------------------- seed 004 report
def mean_curve(runs, key_t="creep_time_s", key_d="creep_disp_m", t_end=1e4, dt=100.0):
    """Mean (and SD) of creep curves on a common creep-time grid (linear interpolation; a
    curve that ended early, e.g. by creep rupture, holds its last value)."""
    grid = np.arange(0.0, t_end + 0.5 * dt, dt)
    Y = []
    for r in runs:
        t, d = np.asarray(r[key_t]), np.asarray(r[key_d])
        Y.append(np.interp(grid, t, d, left=d[0] if len(d) else 0.0, right=d[-1] if len(d) else 0.0))
    Y = np.array(Y)
    return grid, Y.mean(0), Y.std(0, ddof=1) if len(Y) > 1 else np.zeros_like(grid)


def group_runs(runs, key):
    out = {}
    for r in runs:
        out.setdefault((r["shape"], r[key]), []).append(r)
    return out
