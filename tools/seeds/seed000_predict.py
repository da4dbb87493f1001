"""Seed 000 five-stage creep predictions (protocol): per-stage numbers of a stepwise creep run
(Chen's superposition), the stage held / failed / truncated verdicts, and their replica spread
over the packings PACKINGS (the first is the decks' own). ``python -m tools.direct_shear
predict`` (:func:`predict_command`) writes validation/results/seed000_creep_predictions.json.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from .. import ROOT
from .. import direct_shear as DS


#: packings of the five-stage test: (seed of the insertion, seed of the size draw); the first is
#: the decks' default (a user running decks/mudstone_* gets it), the others are replicas
PACKINGS = [(15485863, 32452843), (49979687, 67867967), (86028121, 104395301)]
#: per-stage fields whose replica spread the predictions carry
SPREAD_FIELDS = ("instantaneous_strain", "creep_strain_after_decel", "decel_duration_h", "creep_share",
                 "creep_strain_end", "median_creep_stress_kPa", "stage_creep_time_h")

STAGE_HELD_FRACTION = 0.95   # a creep stage "holds" when its median creep-phase stress >= this x target


def held_stress(pr: dict, tau: float) -> tuple:
    """(held, median creep-phase shear stress in Pa) of the stage at target ``tau`` (Pa) of a
    shear.print table ``pr``: held when the median >= STAGE_HELD_FRACTION x tau; (False, nan)
    when the stage has no creep-phase rows (never reached)."""
    sel = (pr["phase"] == 2) & (np.abs(pr["tau_target_Pa"] - tau) < 1.0)
    med = float(np.median(pr["tau_Pa"][sel])) if sel.any() else float("nan")
    return bool(np.isfinite(med) and med >= STAGE_HELD_FRACTION * tau), med


def truncated_stages(run_dir) -> set:
    """Stages the deck ended at its DEM step cap before their creep time was reached (the
    deck's log line ``STAGE k truncated at creep_time ... (max_steps_stage)``)."""
    import re
    log = Path(run_dir) / "log.liggghts"
    if not log.exists():
        return set()
    return {int(m) for m in re.findall(r"^STAGE (\d+) truncated", log.read_text(errors="replace"), re.M)}


def predict_stages(run_dir, calibration: dict, out=None, provenance: dict | None = None) -> dict:
    """Per-stage predictions of a five-stage creep run (Chen's superposition), for all stages:
    creep strain after decelerating creep, its duration, creep share, creep strain at the stage
    end, and whether the stage stress was held (median creep-phase shear stress >=
    STAGE_HELD_FRACTION x target; a stage that is not held is reported as creep failure, its
    curve metrics are then those of a specimen that could not carry the load), the creep time the
    stage reached and whether the deck's step cap truncated it (then its prediction says so and
    its metrics describe a shorter stage). ``calibration``
    (parameters and where they came from) is stored with the rows."""
    recs, raw = DS.creep_records(run_dir)
    pr = DS.read_shear_print(run_dir)
    cut = truncated_stages(run_dir)
    rows = []
    status = {}
    from .seed000_direct_shear import stages_table
    t = stages_table()
    for _, row in t.iterrows():
        status[round(float(row["tau_kPa"]) * 1e3)] = str(row["status"])
    for r in sorted(recs, key=lambda r: r["tau"]):
        k = round(r["tau"])
        stg = int(round(r["tau"] / recs[0]["tau"])) if recs[0]["tau"] else 0
        sel = (pr["phase"] == 2) & (np.abs(pr["tau_target_Pa"] - r["tau"]) < 1.0)
        held, held_tau = held_stress(pr, r["tau"])
        m = r["metrics"] or {}
        ct = pr["creep_time_s"][sel]
        trunc = stg in cut
        rows.append({"stage": stg, "tau_kPa": r["tau"] / 1e3, "data_status": status.get(k, "?"),
                     "stress_held": held, "median_creep_stress_kPa": held_tau / 1e3,
                     "stage_creep_time_h": float(ct.max() - ct.min()) / 3600.0 if sel.any() else 0.0,
                     "truncated": trunc,
                     "prediction": ("truncated (the creep clock's step cap ended the stage early)" if trunc
                                    else "creep" if held else "creep failure (stage stress not sustained)"),
                     "instantaneous_strain": m.get("instantaneous_strain"),
                     "creep_strain_after_decel": m.get("creep_strain_after_decel"),
                     "decel_duration_h": (m["decel_duration"] / 3600.0) if m else None,
                     "creep_share": m.get("creep_share"),
                     "creep_strain_end": m.get("creep_strain_end")})
    doc = {"model": "CI box (2,308 spheres), PFC linear contacts + parallel bond + stress corrosion",
           "run": str(Path(run_dir).resolve().relative_to(ROOT)) if Path(run_dir).resolve().is_relative_to(ROOT) else str(run_dir),
           "calibration": calibration, "predictions": rows,
           "note": "300 and 400 kPa are withheld in the data (blind); 500 kPa has no printed value. "
                   "Nothing was tuned to the 300-500 kPa stages."}
    doc.update(provenance or {})
    if out:
        Path(out).write_text(json.dumps(doc, indent=1, default=float))
    return doc


def with_replicas(docs: list) -> dict:
    """The predictions of ``docs[0]`` (predict_stages of the decks' packing, PACKINGS[0]) with the
    replica spread over all ``docs`` (one per packing) added to each stage: ``replicas`` = the
    number of packings that reached the stage, ``stress_held_replicas`` (how many held it) and,
    per SPREAD_FIELDS entry, ``<field>_spread`` = {values (one per packing, None where the
    packing gave none), min, max, sd (sample SD over the finite values; None below 2)}. The
    stage fields themselves stay those of the decks' packing (today's fields, unchanged)."""
    base = docs[0]
    by = [{round(r["tau_kPa"]): r for r in d["predictions"]} for d in docs]
    for row in base["predictions"]:
        k = round(row["tau_kPa"])
        rs = [b.get(k) for b in by]
        row["replicas"] = sum(r is not None for r in rs)
        row["stress_held_replicas"] = sum(bool(r and r["stress_held"]) for r in rs)
        for f in SPREAD_FIELDS:
            vals = [None if r is None or r.get(f) is None or not math.isfinite(float(r[f])) else float(r[f])
                    for r in rs]
            fin = [v for v in vals if v is not None]
            row[f + "_spread"] = {"values": vals, "min": min(fin) if fin else None,
                                  "max": max(fin) if fin else None,
                                  "sd": float(np.std(fin, ddof=1)) if len(fin) >= 2 else None}
    base["replica_runs"] = [d["run"] for d in docs]
    base["replica_packings"] = [list(p) for p in PACKINGS[:len(docs)]]
    return base


def predict_command(a, ap, argv):
    """The ``predict`` command of tools.direct_shear (arguments parsed there): the calibrated
    five-stage test on ``--packings`` packings (or RUN_DIR), written to ``--out``."""
    import shlex
    from .seed000_direct_shear import _rel, file_sha1, read_calibration
    from .. import experiment as X
    if not 1 <= a.packings <= len(PACKINGS):
        ap.error(f"predict: --packings must be 1..{len(PACKINGS)}, got {a.packings}")
    cal = read_calibration(a.calibration)
    if a.run_dir:
        rds = [Path(a.run_dir)]
    else:                      # the five-stage test with the calibrated parameters, per packing
        ov = {**cal.get("switches", {}), **cal["params"]}
        scale = a.scale or cal.get("scale", "ci")
        prog = X.Progress("seed000 predict", expected=a.packings, jobs=a.jobs)
        sl = X.slots(a.jobs)
        rds = X.pmap(lambda pk: X.run("mudstone_shear_creep", scale,
                                      {**ov, "seed": pk[0], "seed_sizes": pk[1]}, 1, slots=sl,
                                      timeout=4 * 3600, progress=prog).folder,
                     PACKINGS[:a.packings], workers=a.jobs)
    cmd = "python -m tools.direct_shear " + " ".join(map(shlex.quote, argv if argv is not None
                                                          else __import__("sys").argv[1:]))
    inputs = {_rel(a.calibration): file_sha1(a.calibration)}
    inputs.update({_rel(rd / "in.mudstone_shear_creep"): file_sha1(rd / "in.mudstone_shear_creep")
                   for rd in rds})
    docs = [predict_stages(rd, cal) for rd in rds]
    doc = with_replicas(docs)
    doc.update({"command": cmd, "inputs": inputs})
    Path(a.out).write_text(json.dumps(doc, indent=1, default=float))
    for r in doc["predictions"]:
        print(r)
