"""Creep analyses (tools.analysis.creep) against known answers. Fast, no binary needed."""
import math

import numpy as np
import pytest

from tools.analysis import creep
from tools.units import HOUR, MPA


def burgers_J(t, G=1e8, Gk=2e8, T=2 * HOUR, eta=0.0):
    """Creep compliance of a Burgers body: 1/G + (1/Gk)(1 - exp(-t/T)) + t/eta."""
    t = np.asarray(t, dtype=float)
    j = 1.0 / G + (1.0 / Gk) * (1.0 - np.exp(-t / T))
    if eta:
        j = j + t / eta
    return j


def stepped(J, stresses, D, n=400):
    """A stepped test by Boltzmann superposition of increments, each stage D long."""
    starts = np.arange(len(stresses)) * D
    t = np.concatenate([s + np.linspace(0, D, n, endpoint=False) for s in starts])
    dsig = np.diff(np.concatenate([[0.0], stresses]))
    eps = np.zeros_like(t)
    for s, ds in zip(starts, dsig):
        on = t >= s
        eps[on] += ds * J(t[on] - s)
    return t, eps, starts


# ---------------------------------------------------------------- Chen's method
def test_chen_recovers_single_level_curves_linear_viscoelastic():
    D = 168 * HOUR
    taus = np.array([100e3, 200e3, 300e3, 400e3])
    t, eps, starts = stepped(burgers_J, taus, D)
    curves = creep.chen_superposition(t, eps, starts)
    assert len(curves) == 4
    for tau_k, (tt, ek) in zip(taus, curves):
        exact = tau_k * burgers_J(tt)
        assert np.allclose(ek, exact, rtol=1e-9, atol=1e-12)


def test_chen_is_not_the_raw_stepped_curve():
    """The method must differ from just shifting stage k (which misses earlier levels' share)."""
    D = 168 * HOUR
    taus = np.array([100e3, 200e3, 300e3])
    t, eps, starts = stepped(burgers_J, taus, D)
    curves = creep.chen_superposition(t, eps, starts)
    stages = creep.split_stages(t, eps, starts)
    tt, ek = curves[2]
    naive = stages[2][1] - stages[2][2]           # only the stage-3 increment
    assert not np.allclose(ek, naive, rtol=0.1)
    assert np.allclose(ek, 300e3 * burgers_J(tt), rtol=1e-9)


def test_chen_linear_history_handles_steady_creep():
    D = 168 * HOUR
    J = lambda t: burgers_J(t, eta=1e15)
    taus = np.array([100e3, 200e3, 300e3])
    t, eps, starts = stepped(J, taus, D)
    held = creep.chen_superposition(t, eps, starts, history="hold")
    lin = creep.chen_superposition(t, eps, starts, history="linear")
    for tau_k, (tt, ek), (_, eh) in zip(taus, lin, held):
        exact = tau_k * J(tt)
        assert np.allclose(ek, exact, rtol=1e-6)
    # "hold" is wrong when earlier levels keep creeping: it over-counts stage 3
    tt, eh = held[2]
    assert eh[-1] > 1.02 * (300e3 * J(tt))[-1]


def test_chen_arbitrary_increment_curves():
    """Chen's assumption: each increment creeps on its own curve f_i; the answer is sum f_j."""
    D = 100.0
    f = [lambda x, a=a, T=T: a * (1 + 0.5 * (1 - np.exp(-x / T))) for a, T in
         ((1e-3, 3.0), (2e-3, 5.0), (4e-3, 8.0))]
    starts = np.array([0.0, D, 2 * D])
    t = np.linspace(0, 3 * D, 3001)[:-1]
    eps = np.zeros_like(t)
    for s, fi in zip(starts, f):
        on = t >= s
        eps[on] += fi(t[on] - s)
    curves = creep.chen_superposition(t, eps, starts)
    for k, (tt, ek) in enumerate(curves):
        exact = sum(fi(tt) for fi in f[: k + 1])
        assert np.allclose(ek, exact, rtol=1e-6)


def test_split_stages_rejects_bad_input():
    with pytest.raises(ValueError):
        creep.split_stages([0, 1, 2], [0, 1, 2], [0, 0])
    with pytest.raises(ValueError):
        creep.split_stages([0, 1, 2, 3], [0, 1, 2, 3], [0, 3.5])


# ---------------------------------------------------------------- stage metrics
def test_stage_metrics_kelvin_transient_known_answers():
    T = 10 * HOUR
    tau, G, Gk = 200e3, 1e8, 2e8
    t = np.linspace(0, 168 * HOUR, 20001)
    eps = tau * burgers_J(t, G=G, Gk=Gk, T=T)
    m = creep.stage_metrics(t, eps, decel_fraction=0.05)
    assert m.instantaneous_strain == pytest.approx(tau / G, rel=1e-12)
    assert m.steady_rate == pytest.approx(0.0, abs=1e-12)
    assert m.decel_duration == pytest.approx(T * math.log(20.0), rel=2e-3)
    assert m.creep_strain_after_decel == pytest.approx(0.95 * tau / Gk, rel=1e-3)
    share = 0.95 * tau / Gk / (tau / G + 0.95 * tau / Gk)
    assert m.creep_share == pytest.approx(share, rel=1e-3)


def test_stage_metrics_steady_rate_and_transient_with_noise():
    rng = np.random.default_rng(3)
    T = 5 * HOUR
    eta = 2e15
    t = np.linspace(0, 168 * HOUR, 2001)
    eps = 200e3 * burgers_J(t, T=T, eta=eta)
    noisy = eps + rng.normal(0, 1e-6, t.size)
    m = creep.stage_metrics(t, noisy)
    assert m.steady_rate == pytest.approx(200e3 / eta, rel=0.05)
    assert m.decel_duration == pytest.approx(T * math.log(20.0), rel=0.25)


def test_stage_metrics_no_creep():
    t = np.linspace(0, 100, 50)
    m = creep.stage_metrics(t, np.full_like(t, 1e-3))
    assert m.decel_duration == 0.0 and m.creep_strain_after_decel == 0.0 and m.creep_share == 0.0


def test_stage_metrics_rate_criterion():
    T = 1.0
    t = np.linspace(0, 30, 30001)
    eps = 1.0 + (1.0 - np.exp(-t / T))
    m = creep.stage_metrics(t, eps, criterion="rate", rate_tolerance=0.01)
    assert m.decel_duration == pytest.approx(T * math.log(100.0), rel=1e-2)


# ---------------------------------------------------------------- rate, slope m, minimum
def test_loglog_slope_power_law():
    t = np.logspace(0, 4, 200)
    eps = 1e-3 + 2e-4 * t ** 0.3          # rate = 6e-5 t^-0.7 -> m = 0.7
    r = creep.creep_rate(t, eps)
    m, logA, r2 = creep.loglog_slope(t, r, t_min=10, t_max=5000)
    assert m == pytest.approx(0.7, abs=5e-3)
    assert logA == pytest.approx(math.log10(6e-5), abs=5e-3)
    assert r2 > 0.999


def test_minimum_rate_and_tertiary_onset():
    # rate = a/t + b t: minimum at t* = sqrt(a/b)
    a, b = 1e-3, 1e-7
    t = np.linspace(1, 1000, 100000)
    eps = a * np.log(t) + 0.5 * b * t ** 2
    r = creep.creep_rate(t, eps)
    res = creep.minimum_creep_rate(t, r)
    assert res["t_min"] == pytest.approx(math.sqrt(a / b), rel=1e-3)
    assert res["rate_min"] == pytest.approx(2 * math.sqrt(a * b), rel=1e-4)
    assert res["accelerates"]
    assert res["t_secondary_start"] < res["t_min"] < res["t_secondary_end"]


def test_minimum_rate_primary_only_does_not_accelerate():
    t = np.logspace(0, 3, 100)
    r = 1.0 / t
    res = creep.minimum_creep_rate(t, r)
    assert not res["accelerates"] and res["index"] == 99


# ---------------------------------------------------------------- creep stages on log bins
def test_binned_rate_keeps_the_power_law_slope():
    # strain = A t^(1-m): rate A (1-m) t^-m; on geometric bins the binned rate is a power law of
    # the bin centre with the same exponent (ratio of consecutive bins = 10^(-m/per_decade))
    A, m = 2e-3, 0.3
    t = np.linspace(1e-3, 1.0, 4000)
    tc, r = creep.binned_creep_rate(t, A * t ** (1 - m), t_start=0.01, per_decade=8)
    slope, logA, r2 = creep.loglog_slope(tc[:-1], r[:-1])   # last bin ends at t[-1]: shorter
    assert slope == pytest.approx(m, abs=2e-3)
    assert r2 > 0.9999
    assert len(tc) == 16


def test_creep_stages_primary_with_noise():
    rng = np.random.default_rng(3)
    t = np.linspace(2.5e-3, 1.0, 400)
    eps = 5e-3 * t ** 0.7 + rng.normal(0, 2e-6, len(t))      # noise ~ 1 % of the strain at 1e-2 s
    res = creep.creep_stages(t, eps, t_start=0.02)
    assert res["stage"] == "primary"
    assert res["t_rate_min"] == pytest.approx(res["t_bins"][-1])
    assert res["rate_end_over_min"] == 1.0


def test_creep_stages_tertiary_minimum_at_the_closed_form():
    # rate = a t^-1/2 + b t^2: minimum at t* = (a / (4 b))^(2/5); the binned minimum lies within
    # one bin (factor 10^(1/8)) of t*; tertiary once the rate exceeds 1.5 x the minimum
    a, b = 1e-2, 0.5
    t = np.linspace(1e-3, 1.2, 6000)
    eps = 2 * a * np.sqrt(t) + b * t ** 3 / 3
    res = creep.creep_stages(t, eps, t_start=0.01)
    tstar = (a / (4 * b)) ** 0.4
    assert res["stage"] == "tertiary"
    assert tstar / 10 ** (1 / 8) < res["t_rate_min"] < tstar * 10 ** (1 / 8)
    rmin = a / np.sqrt(tstar) + b * tstar ** 2
    assert res["rate_min"] == pytest.approx(rmin, rel=0.05)
    # closed-form time where the rate reaches 1.5 rmin after t*
    from scipy.optimize import brentq
    t15 = brentq(lambda x: a / np.sqrt(x) + b * x ** 2 - creep.ACCEL_FACTOR * rmin, tstar, 10.0)
    assert t15 / 10 ** (1 / 8) < res["t_tertiary"] < t15 * 10 ** (1 / 8)


def test_creep_stages_secondary_and_rupture():
    t = np.linspace(1e-3, 1.0, 2000)
    # primary (rate 1e-3/t) until 0.1 s, then constant rate 1e-2: secondary, never accelerates
    eps = np.where(t < 0.1, 1e-3 * np.log(t / 1e-3), 1e-3 * np.log(100.0) + 1e-2 * (t - 0.1))
    assert creep.creep_stages(t, eps, t_start=0.01)["stage"] == "secondary"
    # tertiary rate growth + q held at 1 MPa until 0.6 s, then falling: rupture at the first
    # sample below (1 - RUPTURE_Q_DROP) q
    eps2 = eps + np.where(t > 0.3, 0.2 * (t - 0.3) ** 2, 0.0)
    q = np.where(t < 0.6, 1e6, 1e6 * (1 - 0.5 * (t - 0.6)))
    res = creep.creep_stages(t, eps2, t_start=0.01, q=q, q_target=1e6)
    k = int(np.nonzero(q < (1 - creep.RUPTURE_Q_DROP) * 1e6)[0][0])
    assert res["stage"] == "rupture"
    assert res["index_rupture"] == k and res["t_rupture"] == t[k]
    assert res["t_bins"][-1] < t[k]                          # rates after rupture left out
    # the same without q: tertiary only
    assert creep.creep_stages(t, eps2, t_start=0.01)["stage"] == "tertiary"


def test_creep_stages_bad_input():
    t = np.linspace(0.0, 1.0, 50)
    with pytest.raises(ValueError, match="t_start"):
        creep.binned_creep_rate(t, t, t_start=2.0)
    with pytest.raises(ValueError, match="increasing"):
        creep.binned_creep_rate(t[::-1], t, t_start=0.1)
    with pytest.raises(ValueError, match="q_target"):
        creep.creep_stages(t, t, t_start=0.1, q=t)


# ---------------------------------------------------------------- creep rupture
def _complete_curve():
    # rises to a peak 1.0 at strain 0.05, then softens linearly to 0.6 at 0.30
    s = np.linspace(0, 0.30, 3001)
    q = np.where(s <= 0.05, s / 0.05 * (2 - s / 0.05), 1.0 - 0.4 * (s - 0.05) / 0.25)
    return s, q


def test_creep_rupture_intersection_known_answer():
    s, q = _complete_curve()
    # q = 0.9 reached post-peak at 0.05 + 0.1/0.4*0.25 = 0.1125
    assert creep.creep_rupture_strain(0.9, s, q) == pytest.approx(0.1125, abs=1e-6)
    assert creep.creep_rupture_strain(0.5, s, q) is None        # below residual: never
    # path formulation: start where the curve reaches q on loading, then horizontal
    start = 0.05 * (1 - math.sqrt(1 - 0.9))
    ps = np.linspace(start, 0.3, 500)
    hit = creep.intersect_path_with_curve(ps, np.full_like(ps, 0.9), s, q)
    assert hit is not None and hit[0] == pytest.approx(0.1125, abs=1e-3)
    assert hit[1] == pytest.approx(0.9)


def test_creep_path_above_peak_ruptures_at_once():
    s, q = _complete_curve()
    ps = np.linspace(0.02, 0.3, 50)
    hit = creep.intersect_path_with_curve(ps, np.full_like(ps, 1.2), s, q)
    assert hit == (pytest.approx(0.02), pytest.approx(1.2))


# ---------------------------------------------------------------- Mohr-Coulomb
def test_mohr_coulomb_exact_line():
    sig = np.array([0.2, 0.4, 0.6, 0.8, 1.0]) * MPA
    tau = 0.805 * sig + 0.333 * MPA
    fit = creep.mohr_coulomb_fit(sig, tau)
    assert fit.tan_phi == pytest.approx(0.805)
    assert fit.c == pytest.approx(0.333 * MPA)
    assert fit.phi_deg == pytest.approx(38.83, abs=0.01)
    assert fit.r2 == pytest.approx(1.0)


def test_mohr_coulomb_on_seed000_table1():
    """Refit of seed 000 Table 1: a least-squares line gives 0.8265 / 0.3269 MPa, R^2 0.9956
    (the paper prints 0.805 / 0.333 / 0.996); numbers computed by hand from the table."""
    sig = np.array([0.2, 0.4, 0.6, 0.8, 1.0])
    tau = np.array([0.481, 0.671, 0.818, 1.002, 1.142])
    fit = creep.mohr_coulomb_fit(sig, tau)
    assert fit.tan_phi == pytest.approx(0.3306 / 0.4, rel=1e-9)
    assert fit.c == pytest.approx(0.8228 - 0.8265 * 0.6, rel=1e-9)
    assert 0.99 < fit.r2 < 1.0
