"""Two-sample statistics of a small-sample effect (the specimen as the sampling unit): Welch's
unequal-variance t test, the exact two-sample permutation test of the difference of means, the
percentile bootstrap CI of that difference, and ``compare`` (all of them, with medians and the
Mann-Whitney U test). Used by the seed 004 shape-effect tests (tools.seeds.seed004_matrix).
"""
from __future__ import annotations

import itertools
import math

import numpy as np


def welch(a, b):
    """Welch's unequal-variance t test of mean(a) - mean(b) (two-sided).
    t = (ma - mb) / sqrt(sa^2/na + sb^2/nb); Welch-Satterthwaite degrees of freedom
    nu = (sa^2/na + sb^2/nb)^2 / [(sa^2/na)^2/(na-1) + (sb^2/nb)^2/(nb-1)].
    Returns (t, nu, p); t = nan when both samples have zero variance."""
    from scipy.stats import t as tdist
    a, b = np.asarray(a, float), np.asarray(b, float)
    va, vb = a.var(ddof=1) / len(a), b.var(ddof=1) / len(b)
    if va + vb == 0:
        return float("nan"), float("nan"), float("nan")
    t = (a.mean() - b.mean()) / math.sqrt(va + vb)
    nu = (va + vb) ** 2 / (va ** 2 / (len(a) - 1) + vb ** 2 / (len(b) - 1))
    return float(t), float(nu), float(2 * tdist.sf(abs(t), nu))


def permutation_test(a, b, alternative="two-sided", max_exact=200000, n_random=100000, seed=0):
    """Two-sample permutation test of d = mean(a) - mean(b): every split of the pooled values into
    groups of len(a) and len(b) (exact when there are at most max_exact splits, else n_random
    random splits). p = fraction of splits with a statistic at least as extreme as the observed
    one ('greater': d_perm >= d_obs; 'less': d_perm <= d_obs; 'two-sided': |d_perm| >= |d_obs|).
    Returns (d_obs, p, n_splits)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    x = np.r_[a, b]
    na, n = len(a), len(a) + len(b)
    d_obs = a.mean() - b.mean()
    tot = x.sum()
    if math.comb(n, na) <= max_exact:
        idx = np.array(list(itertools.combinations(range(n), na)))
    else:
        rng = np.random.default_rng(seed)
        idx = np.array([rng.permutation(n)[:na] for _ in range(n_random)])
    sa = x[idx].sum(1)
    d = sa / na - (tot - sa) / (n - na)
    eps = 1e-12 * max(1.0, float(np.abs(x).max()))      # ties of the observed split itself
    if alternative == "greater":
        hit = d >= d_obs - eps
    elif alternative == "less":
        hit = d <= d_obs + eps
    else:
        hit = np.abs(d) >= abs(d_obs) - eps
    return float(d_obs), float(hit.mean()), int(len(d))


def bootstrap_diff(a, b, n_boot=20000, level=0.95, seed=0):
    """Percentile bootstrap of mean(a) - mean(b) (resampling each group with replacement).
    Returns (d_obs, lo, hi, P(d* <= 0))."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    rng = np.random.default_rng(seed)
    da = a[rng.integers(0, len(a), (n_boot, len(a)))].mean(1)
    db = b[rng.integers(0, len(b), (n_boot, len(b)))].mean(1)
    d = da - db
    q = (1 - level) / 2
    return float(a.mean() - b.mean()), float(np.quantile(d, q)), float(np.quantile(d, 1 - q)), float((d <= 0).mean())


def compare(a, b, expect="greater"):
    """All shape-effect statistics of two specimen samples a (expected larger when expect =
    'greater') and b: means, medians, Welch t, exact permutation p (one-sided in the expected
    direction and two-sided), Mann-Whitney U p (one-sided), bootstrap 95 % CI of the difference."""
    from scipy.stats import mannwhitneyu
    a, b = np.asarray(a, float), np.asarray(b, float)
    t, nu, p_w = welch(a, b)
    d, p1, nsp = permutation_test(a, b, expect)
    _, p2, _ = permutation_test(a, b, "two-sided")
    _, lo, hi, _ = bootstrap_diff(a, b)
    p_mw = float(mannwhitneyu(a, b, alternative=expect).pvalue) if len(a) and len(b) else float("nan")
    return {"n_a": len(a), "n_b": len(b), "mean_a": float(a.mean()), "mean_b": float(b.mean()),
            "median_a": float(np.median(a)), "median_b": float(np.median(b)),
            "sd_a": float(a.std(ddof=1)), "sd_b": float(b.std(ddof=1)), "diff": d,
            "welch_t": t, "welch_df": nu, "welch_p_two_sided": p_w,
            "perm_p_one_sided": p1, "perm_p_two_sided": p2, "perm_splits": nsp,
            "mannwhitney_p_one_sided": p_mw, "boot95_lo": lo, "boot95_hi": hi,
            "expected_direction": expect}

