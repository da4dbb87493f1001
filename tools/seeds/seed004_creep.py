"""Seed 004 aggregate creep protocol: which runs (1D compression and direct-shear creep sweeps
over load level, shape and packing seed), their summaries, the trend table, figures and JSON.
The run drivers and analyses are tools.aggregates'; the break-cascade analysis tools.seed004's.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..aggregates import aggregate_of, group_runs, prep_aggregates, run_direct_shear, run_oedometer


def _sweep(kind, out_root, levels, seeds, shapes, side, d_sub, np_, log, overrides, prep_root):
    """One CI matrix: per shape and seed the compacted specimen of prep_root (the seed also seeds
    the bond strengths), then one creep test per load level from its restart (kind "1d":
    run_oedometer at sigma_v, "shear": run_direct_shear at tau). Finished runs (result.json) are
    reused; summary.json collects them."""
    out_root = Path(out_root)
    out_root.mkdir(parents=True, exist_ok=True)
    summary = {"side_m": side, "d_sub_m": d_sub, "runs": []}
    for shape in shapes:
        for sd in seeds:
            asm = aggregate_of(shape, sd, side, d_sub)
            prep_dir = Path(prep_root or out_root) / f"{shape}_seed{sd}_prep"
            prep = prep_aggregates(asm, prep_dir, overrides={"seed_bonds": sd}, np_=np_)
            if kind == "1d":
                log(f"{shape} seed {sd}: prep converged {prep['converged']:.0f} in {prep['chunks']:.0f} chunks, "
                    f"porosity {prep['porosity_discs']:.3f}, R {prep['R']:.2e}")
            ov = {"seed_bonds": sd, **(overrides or {})}
            for lv in levels:
                wd = out_root / f"{shape}_seed{sd}_{'' if kind == '1d' else 'tau'}{lv / 1e3:g}kPa"
                if (wd / "result.json").exists():
                    r = json.loads((wd / "result.json").read_text())
                else:
                    run = run_oedometer if kind == "1d" else run_direct_shear
                    r = run(asm, lv, wd, prep_dir, np_=np_, overrides=ov)
                    r.update(shape=shape, seed=sd, **({} if kind == "1d" else {"tau": lv}))
                    (wd / "result.json").write_text(json.dumps(r, indent=1))
                if kind == "1d":
                    log(f"{shape} seed {sd} {lv / 1e3:g} kPa: creep disp {r['creep_disp_end_m'] * 1e3:.4f} mm, "
                        f"breaks in creep {r['breaks_creep']} (loading {r['breaks_before_creep']}), "
                        f"equilibrium {r['equilibrium_ok']}, {r['wall_s']:.0f} s")
                else:
                    log(f"{shape} seed {sd} tau {lv / 1e3:g} kPa: creep shear {r['creep_shear_disp_end_m'] * 1e3:.4f} mm, "
                        f"normal {r['creep_disp_end_m'] * 1e3:.4f} mm, breaks in creep {r['breaks_creep']} "
                        f"(loading {r['breaks_before_creep']}), equilibrium {r['equilibrium_ok']}, failed {r['failed']}, "
                        f"{r['wall_s']:.0f} s")
                summary["runs"].append(r)
                (out_root / "summary.json").write_text(json.dumps(summary, indent=1))
    return summary


def seed004_sweep(out_root="runs/seed004", stresses=(4e5, 6e5, 8e5, 1.0e6, 1.14e6), seeds=(101, 202, 303),
                  shapes=("angular", "rounded"), side=0.06, d_sub=1.6e-3, np_=1, log=print, overrides=None,
                  prep_root=None):
    """CI matrix of seed 004 1D compression creep: per shape and seed one compaction, then one
    creep test per vertical stress (:func:`_sweep`). overrides apply to the tests (not to the
    compaction, which prep_root's folders may share between sweeps)."""
    return _sweep("1d", out_root, stresses, seeds, shapes, side, d_sub, np_, log, overrides, prep_root)


def seed004_shear_sweep(out_root="runs/seed004_shear", taus=(2e5, 3e5, 4e5, 5e5, 6e5), seeds=(101, 202, 303),
                        shapes=("angular", "rounded"), side=0.06, d_sub=1.6e-3, np_=1, log=print,
                        overrides=None, prep_root="runs/seed004"):
    """CI matrix of seed 004 direct-shear creep (sigma_n 1.14 MPa): per shape and seed the
    compacted specimen of prep_root (shared with the 1D sweep), one test per shear stress."""
    return _sweep("shear", out_root, taus, seeds, shapes, side, d_sub, np_, log, overrides, prep_root)


def trend_table(runs, key):
    """Per (shape, level): n, mean and SD of the end creep displacement and of the creep breaks."""
    rows = []
    for (shape, lv), g in sorted(group_runs(runs, key).items(), key=lambda kv: (kv[0][1], kv[0][0])):
        d = np.array([r["creep_disp_end_m"] for r in g])
        b = np.array([r["breaks_creep"] for r in g])
        row = {"shape": shape, key: lv, "n": len(g), "disp_mean_m": float(d.mean()),
               "disp_sd_m": float(d.std(ddof=1)) if len(d) > 1 else 0.0,
               "breaks_mean": float(b.mean()), "equilibrium_all": all(r["equilibrium_ok"] for r in g)}
        if "creep_shear_disp_end_m" in g[0]:
            s = np.array([r["creep_shear_disp_end_m"] for r in g])
            row.update(shear_disp_mean_m=float(s.mean()), shear_disp_sd_m=float(s.std(ddof=1)) if len(s) > 1 else 0.0,
                       failed=int(sum(r.get("failed", False) for r in g)))
        rows.append(row)
    return rows


def _slim(r):
    """A run record without the long per-increment lists (for the results JSON)."""
    drop = {"creep_time_s", "creep_disp_m", "sigma_meas_Pa", "breaks", "creep_shear_disp_m", "tau_meas_Pa", "params"}
    return {k: v for k, v in r.items() if k not in drop}


def seed004_results(oed="runs/seed004/summary.json", shear="runs/seed004_shear/summary.json",
                    out="validation/results", tag="seed004", crack_level=None, note=""):
    """Figures and the numbers JSON of the seed-004 CI matrices (1D compression, direct shear):
    mean displacement-time curves, end displacement and creep breaks vs load, crack maps, and
    the trend checks of seed 004 (1D: angular > rounded; shear: rounded > angular)."""
    from ..seed004 import prepend_origin
    from ..plots.seed004 import plot_crack_map, plot_creep_curves, plot_end_vs_level
    out = Path(out)
    res = {"provenance": "measured here, tools.bonded.seed004_sweep / seed004_shear_sweep (CI scale, "
                         "monolayer 60 mm specimens, 1 MPI rank), LIGGGHTS 3.8.0 + src_ext",
           "units": {"disp": "m", "stress": "Pa", "time": "s"}, "note": note}
    figs = []
    for key, path, lvl, xl in (("sigma_v", oed, "sigma_v", "sigma_v (kPa)"), ("tau", shear, "tau", "tau (kPa)")):
        if not Path(path).exists():
            continue
        runs = json.loads(Path(path).read_text())["runs"]
        for r in runs:
            r.setdefault("sigma_v", r.get("params", {}).get("sigma_v"))
            prepend_origin(r)        # records written before analyse_creep added the origin
        excluded = [{"shape": r["shape"], "seed": r["seed"], key: r[key], "prep": r["prep"].get("converged"),
                     "load": r["load"].get("converged"), "shear": (r.get("shear") or {}).get("converged")}
                    for r in runs if not r["equilibrium_ok"]]
        all_runs = runs
        runs = [r for r in runs if r["equilibrium_ok"]]      # means and figures: equilibrium runs only
        if key == "tau":
            figs.append(plot_creep_curves(runs, out / f"{tag}_shear_curves.png", "tau", "tau",
                                          ykey="creep_shear_disp_m", ylabel="shear creep displacement (mm)"))
            figs.append(plot_creep_curves(runs, out / f"{tag}_shear_normal_curves.png", "tau", "tau",
                                          ykey="creep_disp_m", ylabel="normal creep displacement (mm, + = compression)"))
            figs.append(plot_end_vs_level(runs, out / f"{tag}_shear_end.png", "tau", xl,
                                          ykeys=(("creep_shear_disp_end_m", "shear creep displacement at 10,000 s (mm)"),
                                                 ("creep_disp_end_m", "normal creep displacement at 10,000 s (mm)"))))
        else:
            figs.append(plot_creep_curves(runs, out / f"{tag}_1d_curves.png", "sigma_v", "sigma_v"))
            figs.append(plot_end_vs_level(runs, out / f"{tag}_1d_end.png", "sigma_v", xl))
        table = trend_table(runs, key)
        ykey = "shear_disp_mean_m" if key == "tau" else "disp_mean_m"
        levels = sorted({row[key] for row in table})
        cmp = []
        for lv in levels:
            a = next((row for row in table if row[key] == lv and row["shape"] == "angular"), None)
            b = next((row for row in table if row[key] == lv and row["shape"] == "rounded"), None)
            if a and b:
                cmp.append({key: lv, "angular": a[ykey], "rounded": b[ykey],
                            "angular_breaks": a["breaks_mean"], "rounded_breaks": b["breaks_mean"]})
        res[key] = {"table": table, "angular_vs_rounded": cmp, "runs": [_slim(r) for r in all_runs],
                    "excluded_not_in_equilibrium": excluded}
        # crack maps: the first seed of each shape at the chosen level (default: the highest)
        lv = crack_level.get(key) if crack_level else levels[-1]
        dirs, titles = [], []
        for shape in ("angular", "rounded"):
            g = [r for r in runs if r["shape"] == shape and r[key] == lv]
            if g:
                root = Path(path).parent
                name = (f"{shape}_seed{g[0]['seed']}_{lv / 1e3:g}kPa" if key == "sigma_v"
                        else f"{shape}_seed{g[0]['seed']}_tau{lv / 1e3:g}kPa")
                dirs.append(root / name)
                titles.append(f"{shape}, seed {g[0]['seed']}, {key} = {lv / 1e3:g} kPa: breaks loading/creep "
                              f"{g[0]['breaks_before_creep']}/{g[0]['breaks_creep']}")
        if dirs:
            figs.append(plot_crack_map(dirs, titles, out / f"{tag}_{'1d' if key == 'sigma_v' else 'shear'}_cracks.png"))
    res["figures"] = [str(f) for f in figs]
    (out / f"{tag}_creep.json").write_text(json.dumps(res, indent=1))
    return res
