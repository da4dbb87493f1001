"""Seed 002 clustered rock protocol: which biaxial runs (confinement sweep, strength-ratio sweep,
paper-resolution localisation sweep, resolution check), their summaries, and the proportional
micro-parameter calibration (tools.validation.calibrate). The bonded-DEM mechanics (materials,
clustered_biaxial parameters, run drivers, band analysis) are tools.bonded's.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .. import clusters as C
from ..bonded import (FINE_SPECIMEN, PAPER_SPECIMEN, PLANE_ANGLE_DEG, SEED002, SHEAR_NORMAL_RATIO,
                      Material, analyse_biaxial, envelope_slope, rock_specimen, run_biaxial, strengths)


def seed002_sweep(out_root="runs/seed002", sigma3s=(0.0, 2.5e6, 5e6), cases=None, core="5U-4",
                  np_=1, log=print):
    """Runs the seed-002 CI matrix: clustered (Table 1 cluster size) and unclustered, ratio 8 and
    1, at the confining stresses; writes out_root/summary.json."""
    out_root = Path(out_root)
    p = rock_specimen(out_root / "packing")
    gap = 1e-3 * 2 * float(p.r.mean())
    row = SEED002[core]
    mat = Material(young=row["E_b"], pb_modulus=row["E_b"])
    cases = cases or [("clustered", row["cluster"], 8.0), ("unclustered", 1, 8.0),
                      ("unclustered_r1", 1, 1.0)]
    summary = {"core": core, "packing": p.meta, "box": list(p.box), "n": p.n, "gap": gap, "cases": {}}
    for name, size, ratio in cases:
        asm = C.cluster_packing(p, size, seed=11, gap=gap)
        intra, inter = strengths(row["sigma_inter"], ratio)
        res = []
        for s3 in sigma3s:
            if name.endswith("_r1") and s3 > 0:
                continue
            wd = out_root / f"{name}_s3_{s3 / 1e6:g}MPa"
            r = run_biaxial(asm, mat, s3, intra, inter, size > 1, wd, gap, np_=np_)
            log(f"{name} s3={s3 / 1e6:g} MPa: peak dev {r['peak_dev_Pa'] / 1e6:.3f} MPa, E {r['E_Pa'] / 1e9:.3f} GPa, "
                f"nu {r['nu']:.3f}, band {r.get('shear_band')}, {r['wall_s']:.1f} s")
            res.append(r)
        k, c = envelope_slope(res)
        summary["cases"][name] = {"cluster_size": size, "ratio": ratio, "cluster_meta": asm.meta,
                                  "results": res, "envelope_slope": k, "envelope_intercept_Pa": c}
    (out_root / "summary.json").write_text(json.dumps(summary, indent=1))
    return summary


def seed002_fine_check(out_root="runs/seed002_fine", out_json="validation/results/seed002_localisation_fine.json",
                       log=print):
    """Resolution check of seed002_localisation_sweep: FINE_SPECIMEN, ratios 1 and 8, 5 MPa and
    unconfined (~13 min of one loaded core: compaction 310 s, biaxial runs 50-200 s)."""
    F = FINE_SPECIMEN
    pk = lambda s: rock_specimen(Path(out_root) / f"packing_s{s}", n=F["n"], seed=s,  # noqa: E731
                                 rsa_aspect=F["rsa_aspect"], steps=F["compaction_steps"])
    return seed002_localisation_sweep(out_root=out_root, ratios=(1.0, 8.0), sigma3s=(5e6, 0.0), seeds=F["seeds"],
                                      packing=pk, out_json=out_json, log=log, specimen=F,
                                      what="seed 002 paragraph 11 at twice the paper's resolution "
                                           "(tools.bonded.seed002_fine_check)")


def seed002_ratio_sweep(out_root="runs/seed002_ratio", ratios=(1.0, 2.0, 4.0, 8.0), sigma3s=(0.0, 5e6),
                        core="5U-4", packing_dir="runs/seed002/packing", np_=1, log=print):
    """Seed 002 paragraph 11: failure mode vs the inter-cluster shear/normal bond-strength ratio.
    Clustered specimen (Table 1 cluster size of `core`), the same packing and micro-parameters,
    only tau_c/sigma_c of the inter-cluster bonds changes. Per run the localisation measure of
    the post-peak displacement increment (localization) and the break modes; summary.json."""
    out_root = Path(out_root)
    p = rock_specimen(packing_dir)
    gap = 1e-3 * 2 * float(p.r.mean())
    row = SEED002[core]
    mat = Material(young=row["E_b"], pb_modulus=row["E_b"])
    asm = C.cluster_packing(p, row["cluster"], seed=11, gap=gap)
    summary = {"core": core, "n": p.n, "cluster_size": row["cluster"], "runs": []}
    for ratio in ratios:
        intra, inter = strengths(row["sigma_inter"], ratio)
        for s3 in sigma3s:
            wd = out_root / f"ratio{ratio:g}_s3_{s3 / 1e6:g}MPa"
            if (wd / "result.json").exists():
                r = json.loads((wd / "result.json").read_text())
            else:
                r = run_biaxial(asm, mat, s3, intra, inter, True, wd, gap, np_=np_)
            r["ratio"] = ratio
            L = r.get("loc_postpeak", {})
            r["shear_plane"] = bool(r.get("shear_band") and PLANE_ANGLE_DEG[0] <= L["band_angle_deg"] <= PLANE_ANGLE_DEG[1])
            log(f"ratio {ratio:g} s3 {s3 / 1e6:g} MPa: peak {r['sigma1_peak_Pa'] / 1e6:.2f} MPa, breaks t/s "
                f"{r['n_tensile']}/{r['n_shear']}, share {L.get('share_top15', float('nan')):.2f}, aspect "
                f"{L.get('band_aspect', float('nan')):.2f}, angle {L.get('band_angle_deg', float('nan')):.0f}, "
                f"band {r.get('shear_band')}, {r['wall_s']:.0f} s")
            summary["runs"].append(r)
            out_root.mkdir(parents=True, exist_ok=True)
            (out_root / "summary.json").write_text(json.dumps(summary, indent=1))
    return summary


def paper_packing(seed, root="runs/seed002_paper"):
    """Paper-resolution packing of seed 002 (PAPER_SPECIMEN), cached in root/packing_s<seed>."""
    return rock_specimen(Path(root) / f"packing_s{seed}", n=PAPER_SPECIMEN["n"], seed=seed,
                         rsa_aspect=PAPER_SPECIMEN["rsa_aspect"])


def seed002_localisation_sweep(out_root="runs/seed002_paper", ratios=(1.0, 2.0, 4.0, 8.0),
                               sigma3s=(5e6, 0.0), seeds=PAPER_SPECIMEN["seeds"], core="5U-4", np_=1,
                               log=print, reanalyse=False, packing=None, out_json=None, what=None,
                               specimen=None):
    """Seed 002 paragraph 11 at the paper's resolution: per packing seed (paper_packing) and
    shear/normal ratio of the inter-cluster bonds, one biaxial test per confining stress; the
    localisation measure of the post-peak increment (localization). Finished runs
    (result.json) are reused. Writes out_root/localisation.json with the per-ratio mean and SD
    over the packings."""
    out_root = Path(out_root)
    row = SEED002[core]
    mat = Material(young=row["E_b"], pb_modulus=row["E_b"])
    runs = []
    for s3 in sigma3s:
        for seed in seeds:
            p = packing(seed) if packing else paper_packing(seed, out_root)
            gap = 1e-3 * 2 * float(p.r.mean())
            asm = C.cluster_packing(p, row["cluster"], seed=11, gap=gap)
            for ratio in ratios:
                intra, inter = strengths(row["sigma_inter"], ratio)
                wd = out_root / f"s{seed}_ratio{ratio:g}_s3_{s3 / 1e6:g}MPa"
                if (wd / "result.json").exists():
                    r = json.loads((wd / "result.json").read_text())
                    if reanalyse:       # the measures of the current code on the stored run
                        r.update(analyse_biaxial(wd, asm))
                        (wd / "result.json").write_text(json.dumps(r, indent=1))
                else:
                    r = run_biaxial(asm, mat, s3, intra, inter, True, wd, gap, np_=np_)
                L = r.get("loc_postpeak", {})
                r.update(ratio=ratio, packing_seed=seed, box=list(p.box), n=p.n,
                         shear_plane=bool(r.get("shear_band") and
                                          PLANE_ANGLE_DEG[0] <= L.get("band_angle_deg", 0) <= PLANE_ANGLE_DEG[1]))
                log(f"seed {seed} ratio {ratio:g} s3 {s3 / 1e6:g} MPa: peak {r['sigma1_peak_Pa'] / 1e6:.2f} MPa, "
                    f"breaks t/s {r['n_tensile']}/{r['n_shear']}, share {L.get('share_top15', float('nan')):.3f}, "
                    f"strip excess {L.get('strip_excess', float('nan')):.3f} (null "
                    f"{L.get('strip_excess_null', float('nan')):.3f}) at {L.get('strip_angle_deg', float('nan')):.0f} deg, "
                    f"aspect {L.get('band_aspect', float('nan')):.2f}, angle {L.get('band_angle_deg', float('nan')):.0f}, "
                    f"plane {r['shear_plane']}, {r['wall_s']:.0f} s")
                runs.append(r)
    table = []
    loc_keys = ("share_top15", "band_aspect", "band_angle_deg", "strip_excess", "strip_excess_null",
                "strip_angle_deg", "strip_excess_inclined", "strip_excess_null_inclined",
                "strip_angle_deg_inclined")
    for s3 in sigma3s:
        for ratio in ratios:
            rs = [r for r in runs if r["sigma3"] == s3 and r["ratio"] == ratio]
            soft = [r for r in rs if r.get("softened", True)]     # post-peak branch exists

            def ms(rr, f):
                v = np.array([f(r) for r in rr], float)
                if len(v) == 0:
                    return [float("nan"), float("nan")]
                return [float(v.mean()), float(v.std(ddof=1)) if len(v) > 1 else 0.0]
            row = {"sigma3_Pa": s3, "ratio": ratio, "n_packings": len(rs), "n_softened": len(soft),
                   "sigma1_peak_Pa": ms(rs, lambda r: r["sigma1_peak_Pa"]),
                   "sigma1_peak_softened_Pa": ms(soft, lambda r: r["sigma1_peak_Pa"]),
                   "shear_break_fraction": ms(rs, lambda r: r["n_shear"] / max(r["n_tensile"] + r["n_shear"], 1)),
                   "n_shear_plane": int(sum(r["shear_plane"] for r in soft))}
            for k in loc_keys:
                row[k] = ms(soft, lambda r, k=k: r["loc_postpeak"].get(k, float("nan")))
            table.append(row)
    out = {"what": what or "seed 002 paragraph 11 at the paper's resolution (tools.bonded.seed002_localisation_sweep)",
           "specimen": specimen or PAPER_SPECIMEN, "core": core, "measured": "12 Dec 2026, 1 MPI rank, load average 5-7", "units": {"sigma1_peak_Pa": "Pa", "band_angle_deg": "deg"},
           "summary": table, "runs": [_slim002(r) for r in runs]}
    out_root.mkdir(parents=True, exist_ok=True)
    (Path(out_json) if out_json else out_root / "localisation.json").write_text(json.dumps(out, indent=1))
    return out


def _slim002(r):
    keep = ("packing_seed", "ratio", "sigma3", "n", "box", "sigma1_peak_Pa", "E_Pa", "nu", "eps_a_peak",
            "n_tensile", "n_shear", "n_intra_breaks", "loc_postpeak", "loc_total", "shear_band",
            "shear_plane", "softened", "wall_s", "dt")
    return {k: r[k] for k in keep if k in r}


def seed002_calibration(out_root="runs/seed002_calib", packing_dir="runs/seed002/packing",
                        reference="runs/seed002/summary.json", start=None, max_iter=5, tol=0.05,
                        out_json="validation/results/seed002_calibration.json", log=print,
                        damping=1.0, max_factor=None):
    """Recovery calibration: the targets are the macro-properties measured with the Table 1 5U-4
    micro-parameters on this packing (reference summary: clustered E and UCS unconfined, nu and
    the envelope slope from the 0 / 5 MPa pair); calibrate002 starts from perturbed
    micro-parameters and must find micro-parameters that reproduce them. Seed 002 prints no E or
    nu per core, and its UCS (137-220 MPa) is out of reach of this 3D-bond/slab mapping (see
    seed002.md), so a recovery test is what can be checked here. Writes out_json."""
    ref = json.loads(Path(reference).read_text())["cases"]["clustered"]["results"]
    r0 = next(r for r in ref if r["sigma3"] == 0.0)
    r5 = next(r for r in ref if r["sigma3"] == 5e6)
    targets = {"E_Pa": r0["E_Pa"], "nu": r5["nu"], "ucs_Pa": r0["sigma1_peak_Pa"],
               "slope": envelope_slope([r0, r5])[0]}
    truth = {"E_b": SEED002["5U-4"]["E_b"], "sigma": SEED002["5U-4"]["sigma_inter"], "kratio": 0.4, "mu": 0.5}
    start = start or {"E_b": 35e9, "sigma": 7.0e6, "kratio": 0.6, "mu": 0.3}
    p = rock_specimen(packing_dir)
    rec = calibrate002(p, targets, start, Path(out_root), sigma3=5e6, max_iter=max_iter, tol=tol, log=log,
                       damping=damping, max_factor=max_factor)
    out = {"what": "seed 002 calibration (recovery test), tools.bonded.calibrate002", "targets": targets,
           "target_source": f"{reference} (Table 1 5U-4 micro-parameters, clustered, same packing)",
           "truth_micro": truth, "start_micro": start, "tol": tol, "max_iter": max_iter,
           "damping": damping, "max_factor": max_factor,
           "converged": bool(all(abs(e) <= tol for e in rec[-1]["rel_error"].values())),
           "record": rec, "units": {"E_Pa": "Pa", "ucs_Pa": "Pa", "E_b": "Pa", "sigma": "Pa",
                                     "nu": "-", "slope": "-", "kratio": "-", "mu": "-"}}
    Path(out_json).write_text(json.dumps(out, indent=1))
    return out


def calibrate002(packing, targets: dict, start: dict, workdir, sigma3=5e6, max_iter=5, tol=0.05,
                 cluster_size=3, np_=1, log=print, damping=1.0, max_factor=None):
    """Iterate micro-parameters to macro targets (any of E_Pa, nu, ucs_Pa, slope).

    Algorithm (documented in validation/results/seed002.md): each iteration runs an unconfined
    test (UCS, E) and one confined test at sigma3 (nu from the lateral servo walls, envelope
    slope from the two peaks), then updates, in log space, the micro-parameter that controls each
    macro-property nearly proportionally (seed 002 Figure 1 / paragraph 10):
      E_b   <- E_b * (E_t / E)                  (bond + contact modulus, one value)
      sigma <- sigma * (UCS_t / UCS)            (inter-cluster normal strength; shear = ratio x)
      kratio<- kratio * (nu / nu_t)             (bond ks/kn; nu falls as ks/kn rises)
      mu    <- mu * (slope_t - 1)/(slope - 1)   (particle friction, clipped to [0.05, 1.5])
    Converged when every targeted property is within tol (relative). The record (every
    iteration's micro- and macro-parameters) goes to workdir/calibration.json.
    damping d (0 < d <= 1) and max_factor F damp each update in log space: the factor f of a
    micro-parameter becomes clip(f**d, 1/F, F) (d = 1, F = None: the plain proportional update,
    which overshoots when E and UCS are coupled, e.g. when a weak start fails before its
    elastic range: measured in validation/results/seed002_calibration.md)."""
    from ..validation import calibrate as CAL
    workdir = Path(workdir)
    gap = 1e-3 * 2 * float(packing.r.mean())
    asm = C.cluster_packing(packing, cluster_size, seed=11, gap=gap)
    p = dict(start)
    record = []
    for it in range(max_iter):
        mat = Material(young=p["E_b"], pb_modulus=p["E_b"], pb_kratio=p["kratio"], friction=p["mu"])
        intra, inter = strengths(p["sigma"], p.get("ratio", SHEAR_NORMAL_RATIO))
        r0 = run_biaxial(asm, mat, 0.0, intra, inter, cluster_size > 1, workdir / f"it{it}_ucs", gap, np_=np_)
        r1 = run_biaxial(asm, mat, sigma3, intra, inter, cluster_size > 1, workdir / f"it{it}_s3", gap, np_=np_)
        macro = {"E_Pa": r0["E_Pa"], "nu": r1["nu"], "ucs_Pa": r0["sigma1_peak_Pa"],
                 "slope": envelope_slope([r0, r1])[0]}
        err = {k: macro[k] / targets[k] - 1 for k in targets}
        record.append({"iteration": it, "micro": dict(p), "macro": macro, "rel_error": err})
        log(f"calibrate it {it}: micro {p} macro {macro} err {err}")
        (workdir / "calibration.json").write_text(json.dumps({"targets": targets, "record": record}, indent=1))
        if all(abs(e) <= tol for e in err.values()):
            break
        def fac(f):                # the engine's proportional update (damped in log space, clipped)
            return CAL.proportional_factor(f, damping, max_factor)
        if "E_Pa" in targets:
            p["E_b"] *= fac(targets["E_Pa"] / macro["E_Pa"])
        if "ucs_Pa" in targets:
            p["sigma"] *= fac(targets["ucs_Pa"] / macro["ucs_Pa"])
        if "nu" in targets and macro["nu"] > 0:
            p["kratio"] *= fac(macro["nu"] / targets["nu"])
        if "slope" in targets and macro["slope"] > 1:
            p["mu"] = float(np.clip(p["mu"] * fac((targets["slope"] - 1) / (macro["slope"] - 1)), 0.05, 1.5))
    return record
