"""Seed 004 break cascades (Fig 9, key-particle chain reaction) in a crack log: single-linkage
clusters of breaks close in creep time and space (``cascades``), split into primary breaks
(failed right after an ageing step) and secondary ones (load redistribution,
``classify_breaks``), ``knox`` (Knox's space-time interaction test, permutation of the break
times) as the measure that the clustering is more than chance, and ``run_cascades`` for one run
folder of the matrix (tools.seeds.seed004_matrix). The default spatial link is one mean
aggregate diameter of seed 004 (tools.aggregates.SEED004).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import aggregates as B
from .. import readers as R
from ..analysis.stats import compare


R_LINK = B.SEED004["d_mean"]     # m: spatial link of two breaks = one mean aggregate diameter (9.18 mm)
DT_LINK = 0.0                    # s: temporal link = the same 100 s ageing increment (same creep time)
SIZE_BINS = ((1, 1), (2, 2), (3, 5), (6, 10), (11, 10 ** 9))


def _links(t, xz, r_link, dt_link):
    """Pairs (i < j) of events within dt_link in time and r_link in space."""
    t = np.asarray(t, float)
    xz = np.asarray(xz, float).reshape(-1, 2)
    n = len(t)
    if n < 2:
        return np.zeros((0, 2), int)
    i, j = np.triu_indices(n, 1)
    close = (np.abs(t[i] - t[j]) <= dt_link + 1e-9) & (np.hypot(*(xz[i] - xz[j]).T) <= r_link)
    return np.c_[i[close], j[close]]


def creep_breaks(cr):
    """Creep-stage rows (creep_time > 0) of a crack log, sorted by creep time, then step: the
    row order of cascades(), classify_breaks() and _labels()."""
    cr = np.asarray(cr, float).reshape(-1, 12)
    cr = cr[cr[:, 1] > 0]
    return cr[np.lexsort((cr[:, 0], cr[:, 1]))]


def _labels(cr, r_link, dt_link):
    """Cascade label of every row of creep_breaks(cr) (single linkage by union-find; label =
    smallest row index of the cascade)."""
    n = len(cr)
    parent = list(range(n))

    def find(k):
        while parent[k] != k:
            parent[k] = parent[parent[k]]
            k = parent[k]
        return k
    for i, j in (_links(cr[:, 1], cr[:, [2, 4]], r_link, dt_link) if n else []):
        ri, rj = find(i), find(j)
        if ri != rj:
            parent[max(ri, rj)] = min(ri, rj)
    return np.array([find(k) for k in range(n)], int)


def cascades(cr, r_link=R_LINK, dt_link=DT_LINK, cluster=None, primary=None):
    """Break cascades of a crack log (rows of tools.readers.read_cracks: step creep_time x y z mode
    id1 id2 ...; only breaks of the creep stage, creep_time > 0): single-linkage clusters of
    breaks that are within dt_link in creep time and within r_link of each other in the x-z
    plane (a chain: each break near at least one other of the same cascade). Per cascade:
    size, creep time, first step and step span, the first break (the trigger, by step) and the
    largest distance from it, the aggregates it touches (cluster: aggregate id per atom,
    0-based, as tools.clusters.Assembly.cluster) and, with primary (bool per row of
    creep_breaks(cr), classify_breaks), its primary and secondary breaks. Sorted by the first row."""
    cr = creep_breaks(cr)
    lab = _labels(cr, r_link, dt_link)
    out = []
    for g in sorted(set(lab.tolist())):
        idx = np.flatnonzero(lab == g)
        rows = cr[idx]
        c = {"size": int(len(idx)), "creep_time_s": float(rows[0, 1]), "step_first": int(rows[:, 0].min()),
             "step_span": int(rows[:, 0].max() - rows[:, 0].min()),
             "trigger_xz_m": [float(rows[0, 2]), float(rows[0, 4])],
             "extent_m": float(np.hypot(*(rows[:, [2, 4]] - rows[0, [2, 4]]).T).max())}
        if cluster is not None:
            ids = rows[:, 6:8].astype(int).ravel() - 1
            c["aggregates"] = len({int(cluster[k]) for k in ids})
        if primary is not None:
            c["primary"] = int(np.asarray(primary)[idx].sum())
            c["secondary"] = int(len(idx) - c["primary"])
        out.append(c)
    return out


def knox(events, r_link=R_LINK, dt_link=DT_LINK, n_perm=2000, seed=0):
    """Knox space-time interaction test over one or more runs. events: list of (t, xz) per run.
    Statistic X = number of pairs of breaks of one run close in both time (<= dt_link) and space
    (<= r_link), summed over the runs; null: the break times are permuted among the breaks of
    each run (positions kept), which destroys any space-time coupling but keeps where and when
    breaks happen. Returns (X_obs, mean of X under the null, p = (1 + #{X_null >= X_obs}) /
    (1 + n_perm))."""
    rng = np.random.default_rng(seed)
    ev = [(np.asarray(t, float), np.asarray(xz, float).reshape(-1, 2)) for t, xz in events if len(t) > 1]
    if not ev:
        return 0, 0.0, 1.0
    # spatial closeness does not change under the permutation: precompute it
    pre = []
    for t, xz in ev:
        i, j = np.triu_indices(len(t), 1)
        near = np.hypot(*(xz[i] - xz[j]).T) <= r_link
        pre.append((t, i[near], j[near]))

    def stat(perm):
        s = 0
        for t, i, j in pre:
            tt = rng.permutation(t) if perm else t
            s += int(np.count_nonzero(np.abs(tt[i] - tt[j]) <= dt_link + 1e-9))
        return s
    x0 = stat(False)
    null = np.array([stat(True) for _ in range(n_perm)])
    return int(x0), float(null.mean()), float((1 + np.count_nonzero(null >= x0)) / (1 + n_perm))


def size_histogram(sizes):
    """Counts of cascade sizes in the bins SIZE_BINS (1, 2, 3-5, 6-10, >= 11 breaks)."""
    return {f"{lo}" if lo == hi else (f"{lo}-{hi}" if hi < 10 ** 8 else f">={lo}"):
            int(sum(lo <= s <= hi for s in sizes)) for lo, hi in SIZE_BINS}


def cascade_displacement_share(run, casc, min_size=3, key="creep_disp_m"):
    """(displacement accrued in the ageing increments that hold a cascade of >= min_size breaks,
    total creep displacement at the end) of one run; the increment of creep time t is
    d(t) - d(t - 100 s) (the mechanical cycling after that ageing step)."""
    t = np.asarray(run["creep_time_s"])
    d = np.asarray(run[key])
    times = {c["creep_time_s"] for c in casc if c["size"] >= min_size}
    inc = np.diff(d, prepend=d[0])
    sel = np.isin(t, list(times))
    return float(inc[sel].sum()), float(d[-1] - d[0])


AGEING_LAG = 10      # steps: a break within this many steps of an ageing increment (the clock acts
                     # every 10 steps) is "primary" (its bond failed by the strength loss of that
                     # step); later breaks of the same increment are "secondary" (load redistribution)


def increment_steps(creep_print):
    """Step at which each creep time was first reached: {creep_time: step} from creep.print rows
    (step, creep_time, ...), printed every 10 steps."""
    a = np.asarray(creep_print, float)
    out = {}
    for s, t in a[:, :2]:
        if t > 0 and t not in out:
            out[float(t)] = int(s)
    return out


def classify_breaks(cr, inc_steps, lag=AGEING_LAG):
    """Per row of creep_breaks(cr): True = primary (step - step of its ageing increment <= lag),
    False = secondary (inc_steps: increment_steps of the run)."""
    return np.array([r[0] - inc_steps.get(float(r[1]), -10 ** 9) <= lag for r in creep_breaks(cr)], bool)


def run_cascades(run, r_link=R_LINK, dt_link=DT_LINK):
    """Cascades of one matrix run (its folder's cracks.txt and creep.print) with the primary /
    secondary split; returns (cascades, creep_breaks rows, primary mask)."""
    wd = Path(run["dir"])
    cr = creep_breaks(R.read_cracks(wd))
    prim = classify_breaks(cr, increment_steps(R.read_print_array(wd / "creep.print")))
    asm = B.aggregate_of(run["shape"], run["seed"])
    return cascades(cr, r_link, dt_link, asm.cluster, prim), cr, prim


# ----------------------------------------------------------------------------- statistics over runs
NOISE_M = 5e-6       # m: |creep displacement| below this is servo noise (seed004.md: the servo holds
                     # sigma within 2 %, which moves the platen by a few um either way)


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
