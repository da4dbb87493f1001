"""tools.seed004: shape-effect statistics and break-cascade detection on synthetic data with known
answers (no DEM runs; < 2 s)."""
import math

import numpy as np
import pytest
from scipy import stats

from tools import seed004 as S

R = S.R_LINK


def test_welch_matches_closed_form_and_scipy():
    rng = np.random.default_rng(3)
    a, b = rng.normal(1.0, 1.0, 8), rng.normal(0.0, 3.0, 6)
    t, nu, p = S.welch(a, b)
    va, vb = a.var(ddof=1) / 8, b.var(ddof=1) / 6
    assert t == pytest.approx((a.mean() - b.mean()) / math.sqrt(va + vb), rel=1e-12)
    assert nu == pytest.approx((va + vb) ** 2 / (va ** 2 / 7 + vb ** 2 / 5), rel=1e-12)
    ref = stats.ttest_ind(a, b, equal_var=False)
    assert t == pytest.approx(ref.statistic, rel=1e-10) and p == pytest.approx(ref.pvalue, rel=1e-8)
    # antisymmetry: swapping the samples flips t, keeps nu and p
    t2, nu2, p2 = S.welch(b, a)
    assert (t2, nu2, p2) == pytest.approx((-t, nu, p))


def test_permutation_test_exact_p_values():
    a, b = [5.0, 6.0, 7.0, 8.0], [1.0, 2.0, 3.0, 4.0]
    d, p1, n = S.permutation_test(a, b, "greater")
    assert n == math.comb(8, 4) and d == 4.0
    assert p1 == pytest.approx(1 / 70)                    # only the observed split is as extreme
    assert S.permutation_test(a, b)[1] == pytest.approx(2 / 70)   # and its mirror, two-sided
    assert S.permutation_test(a, b, "less")[1] == pytest.approx(1.0)
    assert S.permutation_test([1.0] * 4, [1.0] * 3)[1] == pytest.approx(1.0)   # all ties
    # unequal sizes 8 + 6 (the matrix): fully separated -> 1 / C(14, 8)
    a8, b6 = np.arange(6, 14.0), np.arange(6.0)
    assert S.permutation_test(a8, b6, "greater")[1] == pytest.approx(1 / math.comb(14, 8))


def test_bootstrap_shift_equivariance_and_coverage():
    rng = np.random.default_rng(5)
    a, b = rng.normal(2.0, 0.5, 8), rng.normal(0.0, 0.5, 6)
    d, lo, hi, p0 = S.bootstrap_diff(a, b)
    assert lo < d < hi and lo > 0 and p0 == 0.0           # a shift of 4 SDs: CI excludes 0
    d2, lo2, hi2, _ = S.bootstrap_diff(a + 1.5, b)        # same resamples: everything shifts by 1.5
    assert (d2, lo2, hi2) == pytest.approx((d + 1.5, lo + 1.5, hi + 1.5))


def crack_rows(rows):
    """Synthetic crack log: (step, creep_time, x, z) -> the 12 columns of tools.bonded.read_cracks."""
    out = []
    for k, (st, t, x, z) in enumerate(rows):
        out.append([st, t, x, 0.0, z, 1, 2 * k + 1, 2 * k + 2, 1e7, 0.0, 1e7, 1e7])
    return np.array(out, float)


def synthetic_log():
    s = 0.45 * R                     # spacing of a chain: neighbours linked, ends 1.8 R apart
    rows = [(1000, 0.0, 0.0, 0.0)]   # a loading break (creep_time 0): ignored
    # increment at step 2000 (t = 100 s): trigger at the origin, a chain of 4 more along x
    rows += [(2001, 100.0, 0.0, 0.0)] + [(2001 + 50 * k, 100.0, k * s, 0.0) for k in range(1, 5)]
    rows += [(2300, 100.0, -3.0 * R, 0.0)]               # same increment, far away: alone
    rows += [(3001, 200.0, 0.0, 0.0), (4001, 300.0, 0.0, 0.0)]   # same place, other increments
    return crack_rows(rows), {100.0: 2000, 200.0: 3000, 300.0: 4000}


def test_cascades_chain_linkage_trigger_and_primary_split():
    cr, inc = synthetic_log()
    prim = S.classify_breaks(cr, inc)
    assert prim.tolist() == [True, False, False, False, False, False, True, True]
    cluster = np.repeat(np.arange(len(cr)), 2)          # every bond in its own aggregate
    casc = S.cascades(cr, cluster=cluster, primary=prim)
    assert [c["size"] for c in casc] == [5, 1, 1, 1]
    chain = casc[0]
    assert chain["trigger_xz_m"] == [0.0, 0.0] and chain["step_first"] == 2001
    assert chain["step_span"] == 200 and chain["extent_m"] == pytest.approx(4 * 0.45 * R)
    assert (chain["primary"], chain["secondary"], chain["aggregates"]) == (1, 4, 5)
    # a link radius below the spacing breaks the chain into single breaks
    assert all(c["size"] == 1 for c in S.cascades(cr, r_link=0.4 * R))
    # a time link of one increment joins the later breaks at the origin to the chain
    assert sorted(c["size"] for c in S.cascades(cr, dt_link=100.0)) == [1, 7]
    assert S.size_histogram([c["size"] for c in casc]) == {"1": 3, "2": 0, "3-5": 1, "6-10": 0, ">=11": 0}


def test_knox_detects_space_time_clustering_only():
    rng = np.random.default_rng(1)
    # clustered: 6 bursts, each 5 breaks within 0.3 R at one creep time, bursts far apart
    t, xz = [], []
    for k in range(6):
        c = np.array([k * 5 * R, 0.0])
        xz += list(c + rng.uniform(-0.15 * R, 0.15 * R, (5, 2)))
        t += [100.0 * (k + 1)] * 5
    x0, xnull, p = S.knox([(np.array(t), np.array(xz))], n_perm=500)
    assert x0 == 6 * 10 and xnull < 0.3 * x0 and p < 0.01
    # the same places with the times rotated within each burst (no two near breaks share a time)
    t2 = [100.0 * (((i % 5) + i // 5) % 6 + 1) for i in range(30)]
    x0b, _, pb = S.knox([(np.array(t2), np.array(xz))], n_perm=500)
    assert x0b == 0 and pb == 1.0


def test_cascade_displacement_share():
    run = {"creep_time_s": [0, 100, 200, 300], "creep_disp_m": [0.0, 1e-4, 1.5e-4, 4.5e-4]}
    casc = [{"size": 4, "creep_time_s": 300.0}, {"size": 1, "creep_time_s": 100.0}]
    num, den = S.cascade_displacement_share(run, casc)
    assert num == pytest.approx(3e-4) and den == pytest.approx(4.5e-4)


def fake_runs(shift, levels=(1.0, 2.0, 3.0)):
    rng = np.random.default_rng(7)
    runs = []
    for shape, seeds, add in (("angular", range(8), shift), ("rounded", range(6), 0.0)):
        for sd in seeds:
            base = rng.uniform(0, 0.1)
            for lv in levels:
                runs.append({"shape": shape, "seed": sd, "sigma_v": lv, "y": base + lv + add})
    return runs


def test_shape_tests_and_trend_on_synthetic_matrix():
    runs = fake_runs(shift=1.0)
    res = S.shape_tests(runs, "sigma_v", "y", "angular")
    pooled = res["pooled"]
    assert (pooled["n_a"], pooled["n_b"]) == (8, 6)
    assert pooled["diff"] == pytest.approx(1.0, abs=0.1)
    assert pooled["perm_p_one_sided"] == pytest.approx(1 / math.comb(14, 8))
    assert all(r["perm_p_one_sided"] < 0.001 for r in res["per_level"])
    # the expectation the other way round: rounded larger is rejected (p = 1)
    assert S.shape_tests(runs, "sigma_v", "y", "rounded")["pooled"]["perm_p_one_sided"] == pytest.approx(1.0)
    tr = S.level_trend(runs, "sigma_v", "y")
    assert tr["angular"]["rho_mean"] == pytest.approx(1.0) and tr["angular"]["n_positive"] == 8
    assert tr["angular"]["signflip_p_one_sided"] == pytest.approx(2.0 ** -8)
    tab = S.level_table([dict(r, breaks_creep=1, breaks_before_creep=0) for r in runs], "sigma_v", "y")
    row = next(r for r in tab if r["shape"] == "rounded" and r["sigma_v"] == 2.0)
    assert row["n"] == 6 and row["se"] == pytest.approx(row["sd"] / math.sqrt(6))


def write_run(folder, cr, inc):
    folder.mkdir(parents=True)
    hdr = "# crack log\n# step creep_time x y z mode id1 id2 sigma_max tau_max sigma_c tau_c\n"
    (folder / "cracks.txt").write_text(hdr + "\n".join(" ".join(f"{v:.9g}" for v in r) for r in cr) + "\n")
    rows = [(st, t) for t, st in sorted(inc.items())]
    (folder / "creep.print").write_text("# step creep_time_s creep_disp_m\n"
                                        + "".join(f"{st} {t} 0.0\n{st + 10} {t} 0.0\n" for st, t in rows))


def test_run_cascades_from_files_and_specimen_tests(tmp_path):
    cr, inc = synthetic_log()
    write_run(tmp_path / "a", cr, inc)
    run = {"shape": "angular", "seed": 101, "dir": str(tmp_path / "a"), "sigma_v": 1e6}
    casc, rows, prim = S.run_cascades(run)
    assert len(rows) == 8 and prim.sum() == 3 and [c["size"] for c in casc] == [5, 1, 1, 1]
    assert casc[0]["primary"] == 1 and casc[0]["secondary"] == 4
    # two specimens per shape; the rounded ones carry the chain, the angular ones single breaks
    single = crack_rows([(2001, 100.0, 0.0, 0.0), (3001, 200.0, 5 * R, 0.0)])
    runs = []
    for shape, log in (("rounded", cr), ("angular", single)):
        for sd in (101, 202):
            wd = tmp_path / f"{shape}{sd}"
            write_run(wd, log, inc)
            runs.append({"shape": shape, "seed": sd, "dir": str(wd), "sigma_v": 1e6})
    res = S.cascade_specimen_tests(runs)
    assert res["max_cascade"]["mean_a"] == 5 and res["max_cascade"]["mean_b"] == 1
    assert res["secondary_fraction"]["mean_a"] == pytest.approx(5 / 8)
    assert res["secondary_fraction"]["mean_b"] == 0.0
    assert res["max_cascade"]["perm_p_one_sided"] == pytest.approx(1 / 6)    # 1 / C(4, 2)
