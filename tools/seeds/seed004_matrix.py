"""Seed 004 (rockfill aggregates, bond-ageing creep): the enlarged specimen matrix and its statistics
(old path tools.seed004, which serves these names).

The drivers of one test (compaction, 1D compression creep, direct-shear creep) are those of
tools.aggregates (prep_aggregates, run_oedometer, run_direct_shear); this module adds

* ``run_matrix``: the issue-8 sample, 8 angular and 6 rounded specimens (seed 004 section III:
  "8 angular and 6 rounded specimens"), each specimen one seed of the aggregate generator and of
  the bond strengths; 1D compression creep at the five vertical stresses and direct-shear creep
  at sigma_n = 1.14 MPa and the shear stresses tau, each to 10,000 s with 100 s ageing steps.
  Runs already present (result.json in the folder of the name tools.seeds.seed004_creep.seed004_sweep uses)
  are reused, so the 3 + 3 specimens of the first matrix (seeds 101, 202, 303) are part of it.
* ``collect``: all finished runs of a run root (equilibrium flags kept);
* statistics of the shape effect with the specimen as the sampling unit: ``welch`` (Welch's
  unequal-variance t test), ``permutation_test`` (exact two-sample permutation test of the
  difference of means) and ``bootstrap_diff`` (percentile bootstrap CI of that difference), in
  tools.analysis.stats;
* ``cascades`` (tools.seeds.seed004_cascades): break cascades in a crack log (seed 004 Fig 9, key-particle chain reaction),
  single-linkage clusters of breaks close in creep time and space, split into primary breaks
  (failed right after an ageing step) and secondary ones (load redistribution,
  ``classify_breaks``), and ``knox`` (Knox's space-time interaction test, permutation of the
  break times) as the measure that the clustering is more than chance;
  ``cascade_specimen_tests`` compares the shapes per specimen, ``link_sensitivity`` repeats the
  statistics for other link choices;
* ``matrix_results`` (JSON + figures) and ``markdown_tables`` (the tables of
  validation/results/seed004.md).

Nothing here changes the physics or the decks; the templates are those of the first matrix.
"""
from __future__ import annotations

import itertools
import json
import math
from pathlib import Path

import numpy as np

from .. import aggregates as B
from ..analysis.stats import bootstrap_diff, compare, permutation_test, welch  # noqa: F401 (served names)
from .seed004_cascades import (AGEING_LAG, DT_LINK, R_LINK, SIZE_BINS, cascade_displacement_share,  # noqa: F401
                               cascades, classify_breaks, creep_breaks, increment_steps, knox,
                               run_cascades, size_histogram)

ANGULAR_SEEDS = (101, 202, 303, 404, 505, 606, 707, 808)     # 8 angular specimens (seed 004 sec. III)
ROUNDED_SEEDS = (101, 202, 303, 404, 505, 606)               # 6 rounded specimens
STRESSES_1D = (4e5, 6e5, 8e5, 1.0e6, 1.14e6)                 # Pa, seed 004 Figs 3-4
TAUS = (2e5, 3e5, 4e5, 5e5, 6e5)                             # Pa, seed 004 Figs 6-8, sigma_n 1.14 MPa
OED_ROOT = "runs/seed004"
SHEAR_ROOT = "runs/seed004_shear"
# The other reading of seed 004 Eq 1 (validation/results/seed004.md, "Sensitivity"): the rate
# prefactor exp(beta2 sigma/sigma_c0 - beta1) instead of exp(beta2 (sigma/sigma_c0 - beta1)) is the
# implemented law with beta3' = beta3 exp(beta1 (beta2 - 1)) = 2.98e-4 1/s.
READING_A = {"beta3": B.SEED004["beta3"] * math.exp(B.SEED004["beta1"] * (B.SEED004["beta2"] - 1.0))}
OED_ROOT_A = "runs/seed004_a"
SHEAR_ROOT_A = "runs/seed004_shear_a"


def oed_dir(root, shape, seed, sigma_v):
    return Path(root) / f"{shape}_seed{seed}_{sigma_v / 1e3:g}kPa"


def shear_dir(root, shape, seed, tau):
    return Path(root) / f"{shape}_seed{seed}_tau{tau / 1e3:g}kPa"


def specimen_order(angular=ANGULAR_SEEDS, rounded=ROUNDED_SEEDS):
    """(shape, seed) pairs, alternating shapes, so that a matrix cut short stays balanced."""
    out = []
    for a, r in itertools.zip_longest(angular, rounded):
        if a is not None:
            out.append(("angular", a))
        if r is not None:
            out.append(("rounded", r))
    return out


def run_matrix(passes=(("1d", STRESSES_1D), ("shear", (2e5, 4e5, 6e5)), ("shear", (3e5, 5e5))),
               angular=ANGULAR_SEEDS, rounded=ROUNDED_SEEDS, oed_root=OED_ROOT, shear_root=SHEAR_ROOT,
               side=0.06, d_sub=1.6e-3, np_=1, log=print, stop_file=None, overrides=None, prep_root=None):
    """Run the missing tests of the matrix, pass by pass (each pass: every specimen, then the
    next pass), reusing finished folders. The compaction of each specimen is cached in
    prep_root (default oed_root)/<shape>_seed<seed>_prep and shared by the 1D and the shear
    tests (and by matrices with other test overrides, e.g. READING_A). A file stop_file, when
    it exists, stops the matrix before the next test."""
    import time
    for kind, levels in passes:
        for shape, sd in specimen_order(angular, rounded):
            asm = B.aggregate_of(shape, sd, side, d_sub)
            prep_dir = Path(prep_root or oed_root) / f"{shape}_seed{sd}_prep"
            for lv in levels:
                if stop_file and Path(stop_file).exists():
                    log("stop file found")
                    return
                wd = oed_dir(oed_root, shape, sd, lv) if kind == "1d" else shear_dir(shear_root, shape, sd, lv)
                if (wd / "result.json").exists():
                    continue
                t0 = time.time()
                prep = B.prep_aggregates(asm, prep_dir, overrides={"seed_bonds": sd}, np_=np_)
                ov = {"seed_bonds": sd, **(overrides or {})}
                if kind == "1d":
                    r = B.run_oedometer(asm, lv, wd, prep_dir, np_=np_, overrides=ov)
                    r.update(shape=shape, seed=sd, sigma_v=lv)
                else:
                    r = B.run_direct_shear(asm, lv, wd, prep_dir, np_=np_, overrides=ov)
                    r.update(shape=shape, seed=sd, tau=lv)
                (wd / "result.json").write_text(json.dumps(r, indent=1))
                log(f"{time.strftime('%H:%M:%S')} {kind} {shape} seed {sd} {lv / 1e3:g} kPa: "
                    f"creep {r['creep_disp_end_m'] * 1e3:.4f} mm"
                    + (f", shear {r['creep_shear_disp_end_m'] * 1e3:.4f} mm" if kind == "shear" else "")
                    + f", breaks creep {r['breaks_creep']} (loading {r['breaks_before_creep']}), "
                    f"eq {r['equilibrium_ok']}, prep porosity {prep['porosity_discs']:.3f}, "
                    f"run {r['wall_s']:.0f} s, with prep {time.time() - t0:.0f} s")


# ----------------------------------------------------------------------------- collecting runs
def _normalise(r, key):
    """A result.json record with its level key and the creep origin (records written before
    tools.aggregates.analyse_creep added the t = 0 row get it here, as in seed004_results)."""
    r.setdefault(key, r.get("params", {}).get("sigma_v" if key == "sigma_v" else "tau_target"))
    if r["creep_time_s"]:
        prepend_origin(r)
    return r


def prepend_origin(r):
    """Give a record written before tools.aggregates.analyse_creep added the t = 0 row that row
    (time and displacements 0, the first measured stress and break count repeated)."""
    if r["creep_time_s"][0] > 0:
        for k in ("creep_time_s", "creep_disp_m", "creep_shear_disp_m"):
            if k in r:
                r[k] = [0.0] + r[k]
        for k in ("sigma_meas_Pa", "breaks", "tau_meas_Pa"):
            if k in r:
                r[k] = r[k][:1] + r[k]
    return r


def collect(kind, root=None, angular=ANGULAR_SEEDS, rounded=ROUNDED_SEEDS, levels=None):
    """Finished runs of the matrix (result.json), each with shape, seed, level and its folder."""
    key = "sigma_v" if kind == "1d" else "tau"
    root = Path(root or (OED_ROOT if kind == "1d" else SHEAR_ROOT))
    levels = levels or (STRESSES_1D if kind == "1d" else TAUS)
    runs = []
    for shape, seeds in (("angular", angular), ("rounded", rounded)):
        for sd in seeds:
            for lv in levels:
                wd = oed_dir(root, shape, sd, lv) if kind == "1d" else shear_dir(root, shape, sd, lv)
                f = wd / "result.json"
                if f.exists():
                    r = _normalise(json.loads(f.read_text()), key)
                    r.update(shape=shape, seed=sd, dir=str(wd))
                    r[key] = lv
                    runs.append(r)
    return runs


# ----------------------------------------------------------------------------- matrix results
NOISE_M = 5e-6       # m: |creep displacement| below this is servo noise (seed004.md: the servo holds
                     # sigma within 2 %, which moves the platen by a few um either way)


def level_table(runs, key, ykey):
    """Per (level, shape): n, mean, SD, standard error, median and the single values of ykey at
    the end of creep, and the mean creep breaks."""
    rows = []
    for lv in sorted({r[key] for r in runs}):
        for shape in ("angular", "rounded"):
            g = [r for r in runs if r[key] == lv and r["shape"] == shape]
            if not g:
                continue
            v = np.array([r[ykey] for r in g])
            rows.append({key: lv, "shape": shape, "n": len(g), "mean": float(v.mean()),
                         "sd": float(v.std(ddof=1)) if len(v) > 1 else 0.0,
                         "se": float(v.std(ddof=1) / math.sqrt(len(v))) if len(v) > 1 else 0.0,
                         "median": float(np.median(v)), "values": {str(r["seed"]): float(r[ykey]) for r in g},
                         "breaks_creep_mean": float(np.mean([r["breaks_creep"] for r in g])),
                         "breaks_loading_mean": float(np.mean([r["breaks_before_creep"] for r in g]))})
    return rows


def specimen_scores(runs, key, ykey, levels):
    """Per specimen (shape, seed) the mean of ykey over the levels (only specimens with every
    level present): the sampling unit of the pooled shape test."""
    out = {"angular": [], "rounded": []}
    by = {}
    for r in runs:
        by.setdefault((r["shape"], r["seed"]), {})[r[key]] = r[ykey]
    for (shape, sd), d in sorted(by.items()):
        if all(lv in d for lv in levels):
            out[shape].append(float(np.mean([d[lv] for lv in levels])))
    return out


def shape_tests(runs, key, ykey, expect_larger):
    """compare() per level and pooled over the levels (specimen scores) for the shape expected
    to creep more (seed 004: angular in 1D, rounded in shear)."""
    other = "rounded" if expect_larger == "angular" else "angular"
    levels = sorted({r[key] for r in runs})
    res = {"expected_larger": expect_larger, "quantity": ykey, "per_level": [], "pooled": None}
    for lv in levels:
        a = [r[ykey] for r in runs if r[key] == lv and r["shape"] == expect_larger]
        b = [r[ykey] for r in runs if r[key] == lv and r["shape"] == other]
        if len(a) > 1 and len(b) > 1:
            res["per_level"].append({key: lv, **compare(a, b, "greater")})
    sc = specimen_scores(runs, key, ykey, levels)
    if len(sc[expect_larger]) > 1 and len(sc[other]) > 1:
        res["pooled"] = {"levels": levels, **compare(sc[expect_larger], sc[other], "greater")}
    return res


def level_trend(runs, key, ykey):
    """Growth with the load level per shape: Spearman rho of ykey vs level for every specimen,
    and the exact sign-flip permutation p (one-sided, rho > 0) of the mean rho over specimens."""
    from scipy.stats import spearmanr
    out = {}
    for shape in ("angular", "rounded"):
        rhos = []
        for sd in sorted({r["seed"] for r in runs if r["shape"] == shape}):
            g = sorted((r[key], r[ykey]) for r in runs if r["shape"] == shape and r["seed"] == sd)
            if len(g) >= 3:
                rho = spearmanr([x for x, _ in g], [y for _, y in g]).statistic
                if np.isfinite(rho):
                    rhos.append(float(rho))
        rh = np.array(rhos)
        if len(rh):
            signs = np.array(list(itertools.product((-1, 1), repeat=len(rh))))
            p = float(((signs * rh).mean(1) >= rh.mean() - 1e-12).mean())
        else:
            p = float("nan")
        out[shape] = {"rho_per_specimen": rhos, "rho_mean": float(rh.mean()) if len(rh) else float("nan"),
                      "n_positive": int((rh > 0).sum()), "signflip_p_one_sided": p}
    return out


def cascade_summary(runs, key, disp_key="creep_disp_m", r_link=R_LINK, dt_link=DT_LINK, n_perm=2000):
    """Break cascades over a set of runs, per shape and all together: creep breaks, primary and
    secondary breaks (amplification = breaks per primary break), the cascade-size histogram,
    the largest cascades, Knox's test, and the share of the creep displacement accrued in
    increments with a cascade of >= 3 breaks (runs whose creep exceeds NOISE_M)."""
    per_shape = {}
    for shape in ("angular", "rounded", "all"):
        g = [r for r in runs if shape == "all" or r["shape"] == shape]
        allc, events, big = [], [], []
        nb = npri = 0
        share_num = share_den = 0.0
        for r in g:
            casc, cr, prim = run_cascades(r, r_link, dt_link)
            nb += len(cr)
            npri += int(prim.sum())
            events.append((cr[:, 1], cr[:, [2, 4]]))
            for c in casc:
                allc.append(c["size"])
                big.append((c["size"], f"{r['shape']}_seed{r['seed']}_{r[key] / 1e3:g}kPa", c))
            num, den = cascade_displacement_share(r, casc, key=disp_key)
            if den > NOISE_M:
                share_num += num
                share_den += den
        x0, xnull, p = knox(events, r_link, dt_link, n_perm=n_perm)
        big.sort(key=lambda z: -z[0])
        per_shape[shape] = {
            "runs": len(g), "creep_breaks": nb, "primary": npri, "secondary": nb - npri,
            "amplification": nb / npri if npri else float("nan"),
            "cascades_total": len(allc), "cascades_ge2": int(sum(s >= 2 for s in allc)),
            "cascades_ge3": int(sum(s >= 3 for s in allc)),
            "breaks_in_cascades_ge2": int(sum(s for s in allc if s >= 2)),
            "size_histogram": size_histogram(allc), "max_size": max(allc) if allc else 0,
            "largest": [{"run": n, **c} for _, n, c in big[:5]],
            "knox_pairs": x0, "knox_pairs_null_mean": xnull, "knox_p": p,
            "disp_share_in_cascades_ge3": share_num / share_den if share_den else float("nan"),
            "disp_sum_runs_above_noise_m": share_den}
    return {"r_link_m": r_link, "dt_link_s": dt_link, "ageing_lag_steps": AGEING_LAG, **per_shape}


def matrix_results(out="validation/results", tag="seed004_matrix", n_perm=2000, oed_root=OED_ROOT,
                   shear_root=SHEAR_ROOT, note="Table I as implemented"):
    """Numbers (JSON) and figures of the 8 + 6 specimen matrix: level tables, shape tests per
    level and pooled, growth with the load, break cascades. Runs not in equilibrium at the
    creep start are excluded (listed)."""
    from ..plots.seed004 import plot_cascade_maps, plot_cascades, plot_mean_bands
    out = Path(out)
    res = {"provenance": "measured here, tools.seed004.run_matrix (CI scale, 60 mm monolayer specimens, "
                         f"1 MPI rank, {note}), LIGGGHTS 3.8.0 + src_ext",
           "roots": {"1d": str(oed_root), "shear": str(shear_root)},
           "units": {"disp": "m", "stress": "Pa", "time": "s", "r_link": "m"},
           "seeds": {"angular": list(ANGULAR_SEEDS), "rounded": list(ROUNDED_SEEDS)}, "figures": []}
    kept = {}
    for kind, key, ykeys, expect in (("1d", "sigma_v", ("creep_disp_end_m",), "angular"),
                                     ("shear", "tau", ("creep_shear_disp_end_m", "creep_disp_end_m"), "rounded")):
        allr = collect(kind, oed_root if kind == "1d" else shear_root)
        runs = [r for r in allr if r["equilibrium_ok"]]
        kept[kind] = runs
        d = {"runs_total": len(allr), "runs_used": len(runs),
             "excluded_not_in_equilibrium": [f"{r['shape']}_seed{r['seed']}_{r[key] / 1e3:g}kPa" for r in allr
                                             if not r["equilibrium_ok"]],
             "failed_creep_rupture": [f"{r['shape']}_seed{r['seed']}_{r[key] / 1e3:g}kPa" for r in runs
                                      if r.get("failed")]}
        for yk in ykeys:
            d[yk] = {"table": level_table(runs, key, yk), "shape_tests": shape_tests(runs, key, yk, expect),
                     "trend_with_level": level_trend(runs, key, yk)}
        d["breaks_creep"] = {"shape_tests": shape_tests(runs, key, "breaks_creep", expect)}
        d["cascades"] = cascade_summary(runs, key, n_perm=n_perm)
        d["cascades_by_specimen"] = cascade_specimen_tests(runs)
        d["cascade_link_sensitivity"] = link_sensitivity(runs, n_perm=max(100, n_perm // 4))
        res[kind] = d
        if kind == "1d":
            res["figures"].append(plot_mean_bands(runs, key, "creep_disp_m", out / f"{tag}_1d_curves.png",
                                                  "creep displacement (mm)"))
        else:
            res["figures"].append(plot_mean_bands(runs, key, "creep_shear_disp_m", out / f"{tag}_shear_curves.png",
                                                  "shear creep displacement (mm)"))
            res["figures"].append(plot_mean_bands(runs, key, "creep_disp_m", out / f"{tag}_shear_normal_curves.png",
                                                  "normal creep displacement (mm, + = compression)"))
    res["figures"].append(plot_cascades(kept, out / f"{tag}_cascades.png"))
    # maps of the largest cascade of each shape and test
    items = []
    for kind in ("1d", "shear"):
        for shape in ("angular", "rounded"):
            best = None
            for r in kept[kind]:
                if r["shape"] != shape:
                    continue
                casc, _, _ = run_cascades(r)
                for i, c in enumerate(casc):
                    if best is None or c["size"] > best[0]:
                        best = (c["size"], r, i)
            if best:
                items.append((best[1], best[2]))
    if items:
        res["figures"].append(plot_cascade_maps(items, out / f"{tag}_cascade_maps.png"))
    (out / f"{tag}.json").write_text(json.dumps(res, indent=1))
    return res


def cascade_specimen_tests(runs, r_link=R_LINK, dt_link=DT_LINK):
    """Seed 004 conclusion (3), 'the key particle plays a more important role in rounded
    specimens', tested with the specimen as the unit: per specimen (all levels of one test
    together) the largest cascade, the fraction of its creep breaks that are secondary and the
    fraction in cascades of >= 3 breaks; compare() with rounded expected larger (specimens
    with at least one creep break)."""
    per = {}
    for r in runs:
        casc, cr, prim = run_cascades(r, r_link, dt_link)
        s = per.setdefault((r["shape"], r["seed"]), {"breaks": 0, "primary": 0, "max": 0, "in3": 0})
        s["breaks"] += len(cr)
        s["primary"] += int(prim.sum())
        s["max"] = max([s["max"]] + [c["size"] for c in casc])
        s["in3"] += sum(c["size"] for c in casc if c["size"] >= 3)
    out = {"per_specimen": {f"{k[0]}_{k[1]}": v for k, v in sorted(per.items())}}
    for name, f in (("max_cascade", lambda v: v["max"]),
                    ("secondary_fraction", lambda v: 1 - v["primary"] / v["breaks"]),
                    ("fraction_in_cascades_ge3", lambda v: v["in3"] / v["breaks"])):
        a = [f(v) for (sh, _), v in per.items() if sh == "rounded" and v["breaks"]]
        b = [f(v) for (sh, _), v in per.items() if sh == "angular" and v["breaks"]]
        out[name] = compare(a, b, "greater") if len(a) > 1 and len(b) > 1 else None
    return out


def link_sensitivity(runs, r_factors=(0.5, 1.0, 2.0), dt_links=(0.0, 600.0), n_perm=500):
    """Cascade statistics and Knox's test for other link choices (r_link = factor x d_mean;
    dt_link 600 s = the 10 minutes over which seed 004 Fig 9 describes its breakage burst)."""
    out = []
    for f in r_factors:
        for dt in dt_links:
            rl = f * B.SEED004["d_mean"]
            sizes, events = [], []
            for r in runs:
                casc, cr, _ = run_cascades(r, rl, dt)
                sizes += [c["size"] for c in casc]
                events.append((cr[:, 1], cr[:, [2, 4]]))
            x0, xn, p = knox(events, rl, dt, n_perm=n_perm)
            out.append({"r_link_m": rl, "dt_link_s": dt, "cascades": len(sizes),
                        "cascades_ge3": int(sum(s >= 3 for s in sizes)), "max_size": max(sizes) if sizes else 0,
                        "knox_pairs": x0, "knox_null_mean": xn, "knox_p": p})
    return out


def _fmt_p(p):
    return "–" if p is None or not np.isfinite(p) else (f"{p:.3f}" if p >= 0.001 else f"{p:.4f}")


def markdown_tables(res, unit=1e6, unit_name="µm"):
    """Markdown tables of matrix_results (level tables with the shape tests, cascades) for
    validation/results/seed004.md."""
    lines = []
    for kind, key, yks in (("1d", "sigma_v", ("creep_disp_end_m",)),
                           ("shear", "tau", ("creep_shear_disp_end_m", "creep_disp_end_m"))):
        d = res.get(kind)
        if not d:
            continue
        for yk in yks:
            st = d[yk]["shape_tests"]
            exp = st["expected_larger"]
            oth = "rounded" if exp == "angular" else "angular"
            lines.append(f"\n{kind} `{yk}` ({unit_name}; mean ± SE [median]; test of {exp} > {oth}, seed 004's direction; "
                         f"diff = {exp} − {oth} with bootstrap 95 % CI; p one-sided: exact permutation of the means, "
                         f"Mann–Whitney; Welch two-sided)\n")
            lines.append(f"| {key} (kPa) | angular (n) | rounded (n) | creep breaks a / r | diff [95 % CI] | perm p | MW p | Welch p |")
            lines.append("|---|---|---|---|---|---|---|---|")
            tab = {(r[key], r["shape"]): r for r in d[yk]["table"]}
            tests = {p[key]: p for p in st["per_level"]}
            for lv in sorted({r[key] for r in d[yk]["table"]}):
                a, b = tab.get((lv, "angular")), tab.get((lv, "rounded"))
                p = tests.get(lv)
                cell = lambda r: (f"{r['mean'] * unit:.1f} ± {r['se'] * unit:.1f} [{r['median'] * unit:.1f}] ({r['n']})"
                                  if r else "–")
                lines.append(f"| {lv / 1e3:g} | {cell(a)} | {cell(b)} | {a['breaks_creep_mean']:.1f} / {b['breaks_creep_mean']:.1f} | "
                             + (f"{p['diff'] * unit:.1f} [{p['boot95_lo'] * unit:.1f}, {p['boot95_hi'] * unit:.1f}] | "
                                f"{_fmt_p(p['perm_p_one_sided'])} | {_fmt_p(p['mannwhitney_p_one_sided'])} | "
                                f"{_fmt_p(p['welch_p_two_sided'])} |" if p else "– | – | – | – |"))
            p = st["pooled"]
            if p:
                lines.append(f"| pooled (specimen mean over levels) | {p['mean_b' if exp == 'rounded' else 'mean_a'] * unit:.1f} "
                             f"[{p['median_b' if exp == 'rounded' else 'median_a'] * unit:.1f}] ({p['n_b' if exp == 'rounded' else 'n_a']}) | "
                             f"{p['mean_a' if exp == 'rounded' else 'mean_b'] * unit:.1f} "
                             f"[{p['median_a' if exp == 'rounded' else 'median_b'] * unit:.1f}] ({p['n_a' if exp == 'rounded' else 'n_b']}) | | "
                             f"{p['diff'] * unit:.1f} [{p['boot95_lo'] * unit:.1f}, {p['boot95_hi'] * unit:.1f}] | "
                             f"{_fmt_p(p['perm_p_one_sided'])} | {_fmt_p(p['mannwhitney_p_one_sided'])} | {_fmt_p(p['welch_p_two_sided'])} |")
            tr = d[yk]["trend_with_level"]
            lines.append("\nGrowth with the load (Spearman ρ per specimen, sign-flip p one-sided): "
                         + "; ".join(f"{sh} mean ρ {t['rho_mean']:.2f}, {t['n_positive']}/{len(t['rho_per_specimen'])} "
                                     f"positive, p = {_fmt_p(t['signflip_p_one_sided'])}" for sh, t in tr.items()))
        c = d["cascades"]
        lines.append(f"\n{kind} break cascades (links: {c['r_link_m'] * 1e3:.2f} mm, same ageing increment; primary = "
                     f"within {c['ageing_lag_steps']} steps of the increment)\n")
        lines.append("| shape | runs | creep breaks | primary / secondary | breaks per primary | cascades (≥ 2 / ≥ 3 breaks) | "
                     "sizes 1 / 2 / 3–5 / 6–10 / ≥ 11 | largest | Knox pairs obs / null mean, p | creep displacement in cascades ≥ 3 |")
        lines.append("|---|---|---|---|---|---|---|---|---|---|")
        for sh in ("angular", "rounded", "all"):
            x = c[sh]
            h = x["size_histogram"]
            lines.append(f"| {sh} | {x['runs']} | {x['creep_breaks']} | {x['primary']} / {x['secondary']} | "
                         f"{x['amplification']:.2f} | {x['cascades_total']} ({x['cascades_ge2']} / {x['cascades_ge3']}) | "
                         f"{' / '.join(str(v) for v in h.values())} | {x['max_size']} | "
                         f"{x['knox_pairs']} / {x['knox_pairs_null_mean']:.0f}, {_fmt_p(x['knox_p'])} | "
                         f"{100 * x['disp_share_in_cascades_ge3']:.0f} % of {x['disp_sum_runs_above_noise_m'] * 1e3:.2f} mm |")
    return "\n".join(lines)
