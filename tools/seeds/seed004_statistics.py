"""Seed 004 shape-effect statistics with the specimen as the sampling unit: the level tables of
one test (mean, SE, median, per-specimen values), per-specimen scores over the load levels, the
shape tests (tools.analysis.stats.compare: Welch, permutation, bootstrap, pooled over levels)
and the trend with the load level (per-specimen Spearman rho, sign-flip test). Used by
tools.seeds.seed004_matrix.matrix_results (which serves these names too)."""
from __future__ import annotations

import itertools
import math

import numpy as np

from ..analysis.stats import compare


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
