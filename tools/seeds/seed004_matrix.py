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
  tools.analysis.stats; the level tables, shape tests and level trends built on them in
  tools.seeds.seed004_statistics;
* ``cascades`` (tools.seeds.seed004_cascades): break cascades in a crack log (seed 004 Fig 9, key-particle chain reaction),
  single-linkage clusters of breaks close in creep time and space, split into primary breaks
  (failed right after an ageing step) and secondary ones (load redistribution,
  ``classify_breaks``), and ``knox`` (Knox's space-time interaction test, permutation of the
  break times) as the measure that the clustering is more than chance;
  ``cascade_summary``, ``cascade_specimen_tests`` (the shapes per specimen) and
  ``link_sensitivity`` (other link choices), all in tools.seeds.seed004_cascades;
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
from .seed004_statistics import level_table, level_trend, shape_tests, specimen_scores  # noqa: F401
from .seed004_cascades import (AGEING_LAG, DT_LINK, NOISE_M, R_LINK, SIZE_BINS,  # noqa: F401
                               cascade_displacement_share, cascade_specimen_tests, cascade_summary,
                               cascades, classify_breaks, creep_breaks, increment_steps, knox,
                               link_sensitivity, run_cascades, size_histogram)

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
