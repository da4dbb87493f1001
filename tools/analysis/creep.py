"""Creep analyses: pure functions on arrays (SI units: s, Pa, strain dimensionless).

Contents
--------
- :func:`chen_superposition` -- Chen's method: a stepwise-loaded creep curve (stress levels
  tau_1..tau_n applied one after another on one specimen) turned into single-level creep curves by
  shifting each stage's time origin to zero and superposing the strain increments of all levels up
  to the one wanted (seed 000, Section 4).
- :func:`stage_metrics` -- per-stage numbers as seed 000 reports them: instantaneous strain,
  creep strain after decelerating creep, duration of decelerating creep, creep share of the total
  strain, steady-stage strain rate.
- :func:`creep_rate`, :func:`loglog_slope` -- strain rate vs time and the Singh-Mitchell slope
  m = -d log(rate) / d log(t) (seed 003, Eq 13).
- :func:`minimum_creep_rate` -- minimum creep rate, the onset of tertiary creep (seed 003 defines
  it as the time of the minimum rate) and the secondary range (rate within +-band of the minimum).
- :func:`binned_creep_rate`, :func:`creep_stages` -- the creep rate on logarithmic time bins
  (robust against the sample noise of a DEM record) and the stage a creep record reached:
  primary only, secondary (a rate minimum with no later acceleration), tertiary (the rate
  rises past ``ACCEL_FACTOR`` x its minimum after the minimum), rupture (the held stress falls
  more than ``RUPTURE_Q_DROP`` below its target, seed 003 Section 3.3).
- :func:`intersect_path_with_curve`, :func:`creep_rupture_strain` -- creep rupture as the
  intersection of a creep path (constant-stress line) with the complete stress-strain curve.
- :func:`mohr_coulomb_fit` -- tau = tan(phi) sigma + c by least squares, with R^2.

Every function takes plain numpy arrays (or anything ``np.asarray`` accepts, e.g. DataFrame
columns) and returns floats, arrays or small dataclasses. No plotting, no I/O.
"""
from __future__ import annotations

from dataclasses import dataclass, asdict
import math

import numpy as np

__all__ = [
    "chen_superposition", "split_stages", "StageMetrics", "stage_metrics", "creep_rate",
    "loglog_slope", "minimum_creep_rate", "binned_creep_rate", "creep_stages",
    "ACCEL_FACTOR", "RUPTURE_Q_DROP", "intersect_path_with_curve", "creep_rupture_strain",
    "MohrCoulombFit", "mohr_coulomb_fit",
]


def _arr(x, name):
    a = np.asarray(x, dtype=float)
    if a.ndim != 1:
        raise ValueError(f"{name} must be one-dimensional, got shape {a.shape}")
    return a


# --------------------------------------------------------------------------------------------
# Chen's superposition method
# --------------------------------------------------------------------------------------------
def split_stages(t, strain, stage_starts):
    """Cut a stepwise curve at the stage start times.

    Returns a list of ``(tau, eps, eps_before, gap)`` per stage: local time from the stage's start,
    the strain samples of the stage (first sample at or after the start; the sample exactly at a
    start belongs to the new stage) and the strain just before the load step (the last sample
    before the start, or the first sample of the stage if there is none, i.e. 0 for stage 1
    when the curve starts at zero strain); ``gap`` = start time minus the time of that last
    sample (0 if there is none).
    """
    t = _arr(t, "t")
    eps = _arr(strain, "strain")
    if t.shape != eps.shape:
        raise ValueError("t and strain must have the same length")
    if np.any(np.diff(t) < 0):
        raise ValueError("t must be non-decreasing")
    starts = _arr(stage_starts, "stage_starts")
    if np.any(np.diff(starts) <= 0):
        raise ValueError("stage_starts must be increasing")
    ends = np.append(starts[1:], np.inf)
    out = []
    for s, e in zip(starts, ends):
        m = (t >= s) & (t < e)
        if m.sum() < 2:
            raise ValueError(f"stage starting at t={s} has fewer than 2 samples")
        before = t < s
        eps_before = eps[before][-1] if before.any() else 0.0
        gap = s - t[before][-1] if before.any() else 0.0
        out.append((t[m] - s, eps[m], float(eps_before), float(gap)))
    return out


def chen_superposition(t, strain, stage_starts, history: str = "hold", steady_fraction=0.3):
    """Chen's superposition method for a stepwise-loaded creep test.

    Parameters
    ----------
    t, strain : arrays of the whole stepped test (s, strain).
    stage_starts : times (s) at which each stress level is applied; ``stage_starts[0]`` is the
        first loading (usually 0).
    history : how the creep of earlier increments is continued past the start of a later stage.

        ``"hold"``: it has stabilized (decelerating creep finished), so the whole strain growth
        in stage i is the increment of level i. This is the method as seed 000 applies it: the
        level-1 curve is kept, and for level 2 the strain gained during stage 2 is added to
        the level-1 curve, and so on.

        ``"linear"``: earlier increments keep creeping at their steady rate (the slope of the
        last ``steady_fraction`` of their own stage), which is subtracted from later stages.

    Returns
    -------
    list of ``(tau, eps_k)``: for every level k, local time tau (s, from 0, on the grid of
    stage k) and the single-level creep curve

        eps_k(tau) = sum_{i<=k} d_i(tau),   d_i(tau) = strain increment caused by level i, tau after
        its application:  d_i(tau) = eps(t_i + tau) - eps(t_i^-) - sum_{j<i} [continued creep of d_j].

    Where stage k is longer than an earlier stage i, d_i is continued past the end of its own
    window by the same ``history`` rule (held constant, or extended at its steady rate).

    The method assumes each load increment produces its own creep curve, unaffected by the
    increments before it (Boltzmann-type superposition); for a linear viscoelastic material
    with stabilized transients it is exact (see tests/test_creep_analysis.py).
    """
    if history not in ("hold", "linear"):
        raise ValueError("history must be 'hold' or 'linear'")
    stages = split_stages(t, strain, stage_starts)
    incs = []            # (tau, d_i, steady rate of d_i)
    out = []
    for i, (tau, eps, eps_before, gap) in enumerate(stages):
        if history == "linear":          # strain just before the step, carried to the step time
            eps_before = eps_before + sum(inc[2] for inc in incs) * gap
        d = eps - eps_before
        if history == "linear":
            for j in range(i):
                # continued (steady) creep of increment j during stage i, beyond its value at t_i
                d = d - incs[j][2] * tau
        rate = _end_slope(tau, d, steady_fraction) if history == "linear" else 0.0
        incs.append((tau, d, rate))
        total = np.zeros_like(tau)
        for j in range(i + 1):
            total = total + _continue(incs[j], tau)
        out.append((tau, total))
    return out


def _end_slope(tau, d, fraction):
    n = len(tau)
    k = max(2, int(math.ceil(fraction * n)))
    tt, dd = tau[-k:], d[-k:]
    if np.ptp(tt) == 0:
        return 0.0
    return float(np.polyfit(tt, dd, 1)[0])


def _continue(inc, tau_new):
    """Value of increment curve ``inc`` at local times tau_new, extrapolated past its window."""
    tau, d, rate = inc
    v = np.interp(tau_new, tau, d)
    beyond = tau_new > tau[-1]
    if beyond.any():
        v = v.copy()
        v[beyond] = d[-1] + rate * (tau_new[beyond] - tau[-1])
    return v


# --------------------------------------------------------------------------------------------
# Per-stage metrics
# --------------------------------------------------------------------------------------------
@dataclass
class StageMetrics:
    """Metrics of one single-level creep curve (SI: strain dimensionless, time s, rate 1/s).

    instantaneous_strain   eps_0: strain at the first sample at or after ``t_instant``
    steady_rate            slope of a straight-line fit to the last ``steady_fraction`` of the curve
    decel_duration         t_d: first time the transient creep reaches (1 - f) of its final value
    creep_strain_after_decel   eps(t_d) - eps_0
    creep_share            creep_strain_after_decel / (eps_0 + creep_strain_after_decel)
    total_strain           eps(t_end) (strain at the end of the stage)
    creep_strain_end       eps(t_end) - eps_0
    """
    instantaneous_strain: float
    steady_rate: float
    decel_duration: float
    creep_strain_after_decel: float
    creep_share: float
    total_strain: float
    creep_strain_end: float

    def as_dict(self):
        return asdict(self)


def stage_metrics(t, strain, t_instant: float = 0.0, steady_fraction: float = 0.3,
                  decel_fraction: float = 0.05, eps_before: float = 0.0,
                  criterion: str = "transient", rate_tolerance: float = 0.1) -> StageMetrics:
    """Metrics of a single-level creep curve ``strain(t)``, t in s from the load application.

    Definitions (precise, so that a simulation and a test are reduced the same way):

    * ``eps_0`` (instantaneous strain) = strain at the first sample with t >= ``t_instant``,
      minus ``eps_before`` (the strain before the load was applied).
    * ``steady_rate`` = slope of a least-squares line through the last ``steady_fraction`` of
      the samples (by time). A curve whose decelerating creep has stabilized has rate ~ 0.
    * transient creep ``c(t) = eps(t) - eps_0 - steady_rate * t`` (creep not explained by steady
      creep); its final value ``c_end = c(t_end)``.
    * ``criterion="transient"`` (default): the duration of decelerating creep ``t_d`` is the
      first time at which ``c(t) >= (1 - decel_fraction) * c_end`` and stays there. For a Kelvin
      transient c = A (1 - exp(-t/T)) this is ``t_d = T ln(1/decel_fraction)`` (3 T at 5 %).
      Integral-based: robust to noise in the rate.
    * ``criterion="rate"``: t_d is the first time after which the strain rate (finite
      differences) stays below ``steady_rate + rate_tolerance * (initial rate - steady_rate)``.
    * creep strain after decelerating creep = ``eps(t_d) - eps_0``; creep share = that / total
      at t_d (eps_0 + creep), i.e. the "creep accounts for N % of the total strain" of seed 000.

    If the curve has no creep (c_end <= 1e-9 |eps_0|: round-off), t_d = 0 and the creep strain
    and share are 0.
    """
    t = _arr(t, "t")
    eps = _arr(strain, "strain") - float(eps_before)
    if len(t) < 3:
        raise ValueError("a stage needs at least 3 samples")
    i0 = int(np.searchsorted(t, t_instant, side="left"))
    i0 = min(i0, len(t) - 1)
    eps0 = float(eps[i0])
    tt, ee = t[i0:] - t[i0], eps[i0:]
    span = tt[-1]
    tail = tt >= (1.0 - steady_fraction) * span
    if tail.sum() < 2:
        tail = np.zeros_like(tt, dtype=bool)
        tail[-2:] = True
    rate = float(np.polyfit(tt[tail], ee[tail], 1)[0]) if np.ptp(tt[tail]) > 0 else 0.0
    c = ee - eps0 - rate * tt
    c_end = float(c[-1])
    if not np.isfinite(c_end) or c_end <= 1e-9 * max(abs(eps0), 1e-300):
        td_idx = 0
    elif criterion == "transient":
        below = c < (1.0 - decel_fraction) * c_end
        # first index after which c never again drops below the level
        idx = np.nonzero(below)[0]
        td_idx = 0 if len(idx) == 0 else min(int(idx[-1]) + 1, len(tt) - 1)
    elif criterion == "rate":
        r = np.gradient(ee, tt) if len(tt) > 2 else np.diff(ee) / np.diff(tt)
        level = rate + rate_tolerance * (r[0] - rate)
        above = r > level
        idx = np.nonzero(above)[0]
        td_idx = 0 if len(idx) == 0 else min(int(idx[-1]) + 1, len(tt) - 1)
    else:
        raise ValueError("criterion must be 'transient' or 'rate'")
    if td_idx > 0 and criterion == "transient":
        # interpolate the crossing between samples for a resolution finer than the grid
        lvl = (1.0 - decel_fraction) * c_end
        a, b = c[td_idx - 1], c[td_idx]
        frac = 0.0 if b == a else float(np.clip((lvl - a) / (b - a), 0.0, 1.0))
        td = float(tt[td_idx - 1] + frac * (tt[td_idx] - tt[td_idx - 1]))
        eps_td = float(ee[td_idx - 1] + frac * (ee[td_idx] - ee[td_idx - 1]))
    else:
        td = float(tt[td_idx])
        eps_td = float(ee[td_idx])
    creep = eps_td - eps0 if td_idx > 0 else 0.0
    total_td = eps0 + creep
    share = creep / total_td if total_td != 0 else 0.0
    return StageMetrics(instantaneous_strain=eps0, steady_rate=rate, decel_duration=td,
                        creep_strain_after_decel=creep, creep_share=share,
                        total_strain=float(ee[-1]), creep_strain_end=float(ee[-1] - eps0))


# --------------------------------------------------------------------------------------------
# Creep rate, log-log slope, minimum rate and tertiary onset
# --------------------------------------------------------------------------------------------
def creep_rate(t, strain, method: str = "gradient", window: int = 5):
    """Strain rate d(strain)/dt (1/s) at the sample times.

    ``method="gradient"``: second-order central differences (numpy.gradient), which handles
    uneven (e.g. log-spaced) sampling. ``method="smooth"``: the same after a centred moving
    average of ``window`` samples of the rate (reduces noise, keeps the length).
    """
    t = _arr(t, "t")
    eps = _arr(strain, "strain")
    if len(t) < 3:
        raise ValueError("need at least 3 samples")
    r = np.gradient(eps, t)
    if method == "gradient":
        return r
    if method == "smooth":
        w = max(1, int(window))
        if w == 1:
            return r
        k = np.ones(w) / w
        pad = w // 2
        rp = np.pad(r, (pad, w - 1 - pad), mode="edge")
        return np.convolve(rp, k, mode="valid")
    raise ValueError("method must be 'gradient' or 'smooth'")


def loglog_slope(t, rate, t_min=None, t_max=None):
    """Singh-Mitchell slope m = -d log10(rate) / d log10(t) by least squares over t_min..t_max.

    Only samples with t > 0 and rate > 0 are used. Returns ``(m, log10_A, r2)`` with
    ``rate ~ A t**(-m)``.
    """
    t = _arr(t, "t")
    r = _arr(rate, "rate")
    m = (t > 0) & (r > 0) & np.isfinite(r)
    if t_min is not None:
        m &= t >= t_min
    if t_max is not None:
        m &= t <= t_max
    if m.sum() < 2:
        raise ValueError("fewer than 2 usable samples for the log-log slope")
    x, y = np.log10(t[m]), np.log10(r[m])
    b, a = np.polyfit(x, y, 1)
    yhat = a + b * x
    ss = np.sum((y - y.mean()) ** 2)
    r2 = 1.0 - np.sum((y - yhat) ** 2) / ss if ss > 0 else 1.0
    return float(-b), float(a), float(r2)


def minimum_creep_rate(t, rate, band: float = 0.005):
    """Minimum creep rate, the onset of tertiary creep and the secondary-creep range.

    Seed 003 defines the onset of tertiary creep as the point of minimum creep rate, and the
    secondary range as the samples whose rate is within ``min * (1 +- band)`` (band = 0.5 %)
    around it (the contiguous run containing the minimum).

    Returns a dict: ``rate_min``, ``t_min`` (= onset of tertiary creep), ``index``,
    ``t_secondary_start``, ``t_secondary_end``, ``accelerates`` (True when the rate after the
    minimum rises above ``min * (1 + band)``, i.e. tertiary creep is present in the record).
    """
    t = _arr(t, "t")
    r = _arr(rate, "rate")
    ok = np.isfinite(r)
    if ok.sum() == 0:
        raise ValueError("no finite rate")
    rr = np.where(ok, r, np.inf)
    i = int(np.argmin(rr))
    rmin = float(rr[i])
    tol = abs(rmin) * band
    inside = np.abs(rr - rmin) <= tol
    lo = i
    while lo > 0 and inside[lo - 1]:
        lo -= 1
    hi = i
    while hi < len(r) - 1 and inside[hi + 1]:
        hi += 1
    accel = bool(np.any(rr[i:] > rmin + tol) and i < len(r) - 1)
    return {"rate_min": rmin, "t_min": float(t[i]), "index": i,
            "t_secondary_start": float(t[lo]), "t_secondary_end": float(t[hi]),
            "accelerates": accel}


# tertiary creep is declared when the binned rate after its minimum rises above this multiple of
# the minimum (a rise of 50 %: well above the bin-to-bin scatter of the DEM records, ~10 %)
ACCEL_FACTOR = 1.5
# creep rupture: the servo can no longer hold the creep stress (platens at their velocity cap);
# declared where q falls more than this fraction below its target (seed 003 Section 3.3: "the
# creep stress cannot be maintained constant and instead decreases")
RUPTURE_Q_DROP = 0.02


def binned_creep_rate(t, strain, t_start: float, per_decade: int = 8):
    """Creep rate on logarithmic time bins: edges t_k = t_start * 10**(k/per_decade) up to t[-1]
    (the last bin ends at t[-1]), strain at the edges by linear interpolation, rate
    (strain(t_k+1) - strain(t_k)) / (t_k+1 - t_k) at the geometric bin centre sqrt(t_k t_k+1).

    A bin's strain increment grows with t, so the sample noise of a DEM record matters less and
    less; a power law rate A t**-m gives the same slope m on the bin centres. Returns
    ``(t_centre, rate)``; bins narrower than two samples are merged into the next.
    """
    t = _arr(t, "t")
    e = _arr(strain, "strain")
    if len(t) != len(e) or len(t) < 3:
        raise ValueError("t and strain need the same length, at least 3 samples")
    if np.any(np.diff(t) <= 0):
        raise ValueError("t must be increasing")
    if not (t_start > 0 and t_start < t[-1]):
        raise ValueError(f"t_start must lie in (0, {t[-1]}), got {t_start}")
    if per_decade < 1:
        raise ValueError("per_decade must be >= 1")
    n = int(math.floor(per_decade * math.log10(t[-1] / t_start)))
    edges = list(t_start * 10.0 ** (np.arange(n + 1) / per_decade))
    if edges[-1] < t[-1]:
        edges.append(float(t[-1]))
    dt_sample = float(np.median(np.diff(t)))
    merged = [edges[0]]
    for x in edges[1:]:
        if x - merged[-1] >= 2.0 * dt_sample or x == edges[-1]:
            merged.append(x)
    if len(merged) >= 3 and merged[-1] - merged[-2] < 2.0 * dt_sample:
        del merged[-2]
    te = np.array(merged)
    ee = np.interp(te, t, e)
    return np.sqrt(te[:-1] * te[1:]), np.diff(ee) / np.diff(te)


def creep_stages(t, strain, t_start: float, q=None, q_target=None, per_decade: int = 8,
                 accel_factor: float = ACCEL_FACTOR, q_drop: float = RUPTURE_Q_DROP) -> dict:
    """Which creep stages a constant-stress record reached (seed 003 Section 3.2-3.3).

    Rates from :func:`binned_creep_rate` (from ``t_start`` on, after the switch-on transient).
    ``rate_min``/``t_rate_min``: the smallest binned rate and its bin centre -- the onset of
    tertiary creep in seed 003's definition. ``stage``:

    * ``"primary"``: the rate still decreases at the end (minimum in the last bin);
    * ``"secondary"``: a minimum before the end, but the rate never rises above
      ``accel_factor`` x the minimum afterwards;
    * ``"tertiary"``: it does (``t_tertiary``: the first bin centre where it does);
    * ``"rupture"``: tertiary, and the held stress ``q`` (samples at ``t``) falls more than
      ``q_drop`` below ``q_target`` after ``t_start`` (``t_rupture``, ``index_rupture``: the
      first such sample). Rates after rupture are those of a strain-controlled test again
      and are left out of the minimum.

    ``rate_end_over_min``: last binned rate / minimum (1 for primary creep).
    """
    t = _arr(t, "t")
    e = _arr(strain, "strain")
    out = {"t_rupture": float("nan"), "index_rupture": -1, "t_tertiary": float("nan")}
    t_end = t[-1]
    if q is not None:
        if q_target is None:
            raise ValueError("q_target is needed with q")
        qq = _arr(q, "q")
        low = np.nonzero((qq < (1.0 - q_drop) * q_target) & (t > t_start))[0]
        if len(low):
            out["index_rupture"] = int(low[0])
            out["t_rupture"] = float(t[low[0]])
            t_end = float(t[low[0]])
    sel = t <= t_end
    tc, r = binned_creep_rate(t[sel], e[sel], t_start, per_decade)
    i = int(np.argmin(r))
    rmin = float(r[i])
    out.update({"t_bins": tc, "rate_bins": r, "rate_min": rmin, "t_rate_min": float(tc[i]),
                "rate_end_over_min": float(r[-1] / rmin) if rmin > 0 else float("nan")})
    later = np.nonzero(r[i:] > accel_factor * rmin)[0] if rmin > 0 else np.array([], int)
    if i == len(r) - 1:
        stage = "primary"
    elif len(later) == 0:
        stage = "secondary"
    else:
        stage = "tertiary"
        out["t_tertiary"] = float(tc[i + later[0]])
    if out["index_rupture"] >= 0:
        stage = "rupture" if stage == "tertiary" else stage + "+stress drop"
    out["stage"] = stage
    return out


# --------------------------------------------------------------------------------------------
# Creep rupture: intersection of a creep path with the complete stress-strain curve
# --------------------------------------------------------------------------------------------
def intersect_path_with_curve(path_strain, path_stress, curve_strain, curve_stress, rtol=1e-4):
    """First point where a creep path crosses a complete stress-strain curve.

    The path (strain, stress) is followed from its start; the curve is a function
    stress(strain) (piecewise linear, strain increasing). The path crosses the curve where
    ``stress_path - stress_curve(strain_path)`` changes sign from < 0 (below the curve, the
    material holds the load) to >= 0. Returns ``(strain, stress)`` of the first crossing
    (linear interpolation between samples), or ``None`` if the path never reaches the curve.
    A path that starts above the curve (stress above the peak) ruptures at its start; samples
    within ``rtol * max|curve_stress|`` of the curve count as on it (a path that starts on the
    curve, sheared to q and then held, does not rupture there).
    """
    ps, pq = _arr(path_strain, "path_strain"), _arr(path_stress, "path_stress")
    cs, cq = _arr(curve_strain, "curve_strain"), _arr(curve_stress, "curve_stress")
    if np.any(np.diff(cs) <= 0):
        raise ValueError("curve_strain must be increasing")
    inside = (ps >= cs[0]) & (ps <= cs[-1])
    g = np.where(inside, pq - np.interp(ps, cs, cq), np.nan)
    tol = rtol * max(float(np.max(np.abs(cq))), 1e-300)
    k0 = 0
    while k0 < len(g) and (np.isnan(g[k0]) or abs(g[k0]) <= tol):
        k0 += 1                          # samples on the curve at the start (sheared to q, then held)
    if k0 == len(g):
        return None
    if g[k0] > tol:
        return float(ps[k0]), float(pq[k0])   # starts above the curve: immediate rupture
    for k in range(k0 + 1, len(g)):
        if np.isnan(g[k]) or np.isnan(g[k - 1]):
            continue
        if g[k] >= -tol and g[k - 1] < -tol:
            a, b = g[k - 1], g[k]
            f = a / (a - b)
            s = ps[k - 1] + f * (ps[k] - ps[k - 1])
            q = pq[k - 1] + f * (pq[k] - pq[k - 1])
            return float(s), float(q)
    return None


def creep_rupture_strain(q_creep, curve_strain, curve_stress, start_strain=None):
    """Strain at creep rupture under a constant creep stress ``q_creep``.

    The creep path is the horizontal line stress = q_creep starting at ``start_strain`` (default:
    the first strain where the complete curve reaches q_creep on loading, i.e. where creep starts
    in a test that is sheared to q and then held). Rupture is its intersection with the
    post-peak branch of the complete curve (seed 003, Section 3.3). Returns the strain, or
    ``None`` if the curve never falls back to q_creep (no rupture: q below the residual stress),
    or ``start_strain`` itself if q_creep is above the peak.
    """
    cs, cq = _arr(curve_strain, "curve_strain"), _arr(curve_stress, "curve_stress")
    if q_creep > cq.max():
        return float(cs[np.argmax(cq)]) if start_strain is None else float(start_strain)
    if start_strain is None:
        k = int(np.nonzero(cq >= q_creep)[0][0])
        if k == 0:
            start_strain = float(cs[0])
        else:
            a, b = cq[k - 1], cq[k]
            start_strain = float(cs[k - 1] + (q_creep - a) / (b - a) * (cs[k] - cs[k - 1]))
    # walk the curve from the start: first downward crossing of q after start
    m = cs > start_strain
    s_seg = np.concatenate([[start_strain], cs[m]])
    q_seg = np.concatenate([[np.interp(start_strain, cs, cq)], cq[m]])
    d = q_seg - q_creep
    d[0] = 0.0                      # the path starts on the curve
    for k in range(1, len(d)):
        if d[k] < 0 <= d[k - 1]:
            a, b = d[k - 1], d[k]
            f = a / (a - b) if a != b else 0.0
            return float(s_seg[k - 1] + f * (s_seg[k] - s_seg[k - 1]))
    return None


# --------------------------------------------------------------------------------------------
# Mohr-Coulomb fit
# --------------------------------------------------------------------------------------------
@dataclass
class MohrCoulombFit:
    """tau = tan_phi * sigma + c (units of c are those of the input stresses)."""
    tan_phi: float
    c: float
    phi_deg: float
    r2: float
    n: int
    se_tan_phi: float
    se_c: float

    def predict(self, sigma):
        return self.tan_phi * np.asarray(sigma, dtype=float) + self.c

    def as_dict(self):
        return asdict(self)


def mohr_coulomb_fit(sigma_n, tau) -> MohrCoulombFit:
    """Least-squares straight line through (sigma_n, tau): friction angle, cohesion, R^2.

    R^2 = 1 - SS_res / SS_tot (coefficient of determination of the linear fit). Standard
    errors are the usual OLS ones (NaN for n = 2).
    """
    x = _arr(sigma_n, "sigma_n")
    y = _arr(tau, "tau")
    if len(x) != len(y) or len(x) < 2:
        raise ValueError("need at least 2 (sigma_n, tau) pairs of equal length")
    xm, ym = x.mean(), y.mean()
    sxx = np.sum((x - xm) ** 2)
    if sxx == 0:
        raise ValueError("all normal stresses equal: slope undefined")
    b = float(np.sum((x - xm) * (y - ym)) / sxx)
    a = float(ym - b * xm)
    res = y - (a + b * x)
    sst = float(np.sum((y - ym) ** 2))
    r2 = 1.0 - float(np.sum(res ** 2)) / sst if sst > 0 else 1.0
    n = len(x)
    if n > 2:
        s2 = float(np.sum(res ** 2)) / (n - 2)
        se_b = math.sqrt(s2 / sxx)
        se_a = math.sqrt(s2 * (1.0 / n + xm ** 2 / sxx))
    else:
        se_b = se_a = float("nan")
    return MohrCoulombFit(tan_phi=b, c=a, phi_deg=math.degrees(math.atan(b)), r2=r2, n=n,
                          se_tan_phi=se_b, se_c=se_a)
