"""Triaxial post-processing (tools.analysis.triaxial) on analytic stress-strain curves."""
import numpy as np
import pandas as pd
import pytest
from scipy.optimize import brentq, minimize_scalar

from tools.analysis.triaxial import (CS_DILATANCY_TOL, CS_Q_BAND, SOFTENING_THRESHOLD,
                                     YIELD_DEVIATION, analyse_triaxial, characteristic_states,
                                     classify_curve, creep_rupture, critical_state, loading_branch,
                                     mobilized_friction_deg, triaxial_curve)

S3 = 100e3                    # confining stress, Pa
EA = np.linspace(0.0, 0.30, 3001)   # axial strain grid, step 1e-4
STEP = EA[1] - EA[0]

# ---- softening (dense) curve: q(e) = QCS (1 - exp(-e/a)) + b e exp(-e/c) ----
QCS, A_, B_, C_ = 150e3, 0.004, 2.0e7, 0.02


def q_soft(e):
    return QCS * (1 - np.exp(-e / A_)) + B_ * e * np.exp(-e / C_)


def dq_soft(e):
    return QCS / A_ * np.exp(-e / A_) + B_ * np.exp(-e / C_) * (1 - e / C_)


# volumetric strain: fast contraction, slower dilation: ev = K1 (1 - exp(-e/L1)) - K2 (1 - exp(-e/L2))
K1, L1, K2, L2 = 0.02, 0.005, 0.05, 0.04


def ev_soft(e):
    return K1 * (1 - np.exp(-e / L1)) - K2 * (1 - np.exp(-e / L2))


def dev_soft(e):
    return K1 / L1 * np.exp(-e / L1) - K2 / L2 * np.exp(-e / L2)


# analytic phase transformation: K1/L1 exp(-e/L1) = K2/L2 exp(-e/L2)
E_PT = np.log((K1 * L2) / (K2 * L1)) / (1 / L1 - 1 / L2)


def soft_table():
    return pd.DataFrame({"eps_a": EA, "eps_v": ev_soft(EA), "sigma1": S3 + q_soft(EA),
                         "sigma3": np.full_like(EA, S3)})


def hard_table():
    # elastic line to EY, then exponential approach: q = QY + E S (1 - exp(-(e-EY)/S)), C1 at EY;
    # eps_v: contraction all the way
    E, EY, S = 50e6, 0.002, 0.15
    QY = E * EY
    q = np.where(EA <= EY, E * EA, QY + E * S * (1 - np.exp(-(EA - EY) / S)))
    ev = 0.04 * (1 - np.exp(-EA / 0.1))
    return pd.DataFrame({"eps_a": EA, "eps_v": ev, "q": q, "sigma3": np.full_like(EA, S3)}), (E, EY, S)


# ------------------------------------------------------------------------ curve table

def test_curve_conversions_and_signs():
    t = soft_table()
    c = triaxial_curve(t, sigma1="sigma1", sigma3="sigma3")
    np.testing.assert_allclose(c["q"], q_soft(EA), rtol=1e-12, atol=1e-6)
    np.testing.assert_allclose(c["p"], S3 + q_soft(EA) / 3, rtol=1e-12)
    # the same record given as q, p in kPa and percent, dilation-positive eps_v
    t2 = pd.DataFrame({"ea_pct": 100 * EA, "ev_pct": -100 * ev_soft(EA), "q_kPa": q_soft(EA) / 1e3,
                       "p_kPa": (S3 + q_soft(EA) / 3) / 1e3})
    c2 = triaxial_curve(t2, eps_a="ea_pct", eps_v="ev_pct", q="q_kPa", p="p_kPa", strain_scale=0.01,
                        stress_scale=1e3, eps_v_sign=-1)
    np.testing.assert_allclose(c2[["eps_a", "eps_v", "sigma1", "sigma3"]], c[["eps_a", "eps_v", "sigma1", "sigma3"]],
                               rtol=1e-10, atol=1e-9)
    # mobilized friction: sin phi = (s1 - s3)/(s1 + s3); s1 = 3 s3 -> 30 deg
    assert mobilized_friction_deg(300e3, 100e3) == pytest.approx(30.0)
    i = 500
    assert c["phi_mob_deg"].iloc[i] == pytest.approx(np.degrees(np.arcsin(q_soft(EA[i]) / (q_soft(EA[i]) + 2 * S3))))
    # dilatancy = -d ev / d ea
    assert c["dilatancy"].iloc[1500] == pytest.approx(-dev_soft(EA[1500]), rel=1e-3)
    with pytest.raises(ValueError, match="sigma1 and sigma3"):
        triaxial_curve(t, sigma1="sigma1")
    with pytest.raises(ValueError, match="not in the table"):
        triaxial_curve(t, eps_a="nope", sigma1="sigma1", sigma3="sigma3")


# ------------------------------------------------------------------------ states

def test_softening_curve_states_and_angles():
    r = analyse_triaxial(soft_table(), sigma1="sigma1", sigma3="sigma3")
    st = r.states
    # C: peak of q (analytic, by numerical maximization of the closed form)
    pk = minimize_scalar(lambda e: -q_soft(e), bounds=(0.005, 0.08), method="bounded",
                         options={"xatol": 1e-10})
    assert st.loc["C", "eps_a"] == pytest.approx(pk.x, abs=0.2 * STEP)
    assert r.q_peak == pytest.approx(q_soft(pk.x), rel=1e-4)
    assert r.phi_p_deg == pytest.approx(np.degrees(np.arcsin(q_soft(pk.x) / (q_soft(pk.x) + 2 * S3))), abs=1e-3)
    # B: maximum contraction, closed form
    assert st.loc["B", "found"]
    assert st.loc["B", "eps_a"] == pytest.approx(E_PT, abs=0.1 * STEP)
    # critical state: the tail is flat (exponentials < 1e-5 of q at 27 % strain)
    assert r.q_cs == pytest.approx(QCS, rel=1e-4)
    assert r.phi_cs_deg == pytest.approx(np.degrees(np.arcsin(QCS / (QCS + 2 * S3))), abs=0.01)
    # D: last time q leaves the 5 % band or |d ev/d ea| exceeds the tolerance
    e_q = brentq(lambda e: q_soft(e) - (1 + CS_Q_BAND) * QCS, pk.x, 0.29)
    e_v = brentq(lambda e: abs(dev_soft(e)) - CS_DILATANCY_TOL, E_PT + 0.01, 0.29)
    assert st.loc["D", "found"]
    assert st.loc["D", "eps_a"] == pytest.approx(max(e_q, e_v), abs=1.5 * STEP)
    # A: q 5 % below the initial tangent (E0 fitted on the first 20 % of the peak: curved, so
    # compare with the same definition evaluated on the closed form with E0 = its secant slope)
    assert st.loc["A", "found"] and 0 < st.loc["A", "eps_a"] < st.loc["B", "eps_a"]
    # order and end
    e = st["eps_a"]
    assert e["A"] < e["B"] < e["C"] < e["D"] < e["E"] == pytest.approx(0.30)
    assert r.behaviour == "softening" and r.peak_is_interior
    assert r.drop == pytest.approx((q_soft(pk.x) - QCS) / q_soft(pk.x), rel=1e-3)
    # fastest dilation (seed 001 puts C there for softening curves): max of -d ev/d e, closed form
    md = minimize_scalar(dev_soft, bounds=(E_PT, 0.2), method="bounded", options={"xatol": 1e-10})
    assert r.eps_a_max_dilation_rate == pytest.approx(md.x, abs=1.5 * STEP)


def test_initial_yield_on_elastic_start():
    # elastic up to 25 % of the final q, so that the initial-tangent fit (first 20 %) is linear
    E, EY, S = 50e6, 0.005, 0.015
    q = np.where(EA <= EY, E * EA, E * EY + E * S * (1 - np.exp(-(EA - EY) / S)))
    t = pd.DataFrame({"eps_a": EA, "eps_v": 0.01 * EA, "q": q, "sigma3": np.full_like(EA, S3)})
    c = triaxial_curve(t, q="q", sigma3="sigma3")
    st = characteristic_states(c)
    # the elastic part is exactly linear, so E0 = E and A solves q(e) = (1 - 0.05) E e
    f = lambda e: E * EY + E * S * (1 - np.exp(-(e - EY) / S)) - (1 - YIELD_DEVIATION) * E * e
    e_a = brentq(f, EY + 1e-9, 0.3)
    assert st.loc["A", "found"]
    assert st.loc["A", "eps_a"] == pytest.approx(e_a, abs=0.05 * STEP)
    assert "E0 = 5e+07" in st.loc["A", "criterion"]


def test_hardening_curve_classified_and_states_missing():
    t, _ = hard_table()
    r = analyse_triaxial(t, q="q", sigma3="sigma3")
    assert r.behaviour == "hardening" and not r.peak_is_interior
    st = r.states
    assert not st.loc["B", "found"]                 # contracts to the end: no phase transformation
    assert not st.loc["D", "found"]                 # q still rising: no critical state before the end
    assert st.loc["C", "eps_a"] == pytest.approx(0.30) and st.loc["E", "eps_a"] == pytest.approx(0.30)
    assert np.isnan(st.loc["B", "eps_a"])
    assert r.summary()["behaviour"] == "hardening"


def test_softening_threshold():
    # a curve with a small post-peak drop (3 %) is hardening at the default 5 % threshold,
    # softening at 2 %
    q = np.where(EA < 0.1, 200e3 * np.sin(np.pi / 2 * EA / 0.1), 200e3 * (1 - 0.03 * np.tanh((EA - 0.1) / 0.01)))
    t = pd.DataFrame({"eps_a": EA, "eps_v": -0.01 * EA, "q": q, "sigma3": np.full_like(EA, S3)})
    c = triaxial_curve(t, q="q", sigma3="sigma3")
    d = classify_curve(c)
    assert d["peak_is_interior"] and d["drop"] == pytest.approx(0.03, abs=2e-4)
    assert d["behaviour"] == "hardening" and SOFTENING_THRESHOLD == 0.05
    assert classify_curve(c, threshold=0.02)["behaviour"] == "softening"
    # the soft curve is softening
    assert classify_curve(triaxial_curve(soft_table(), sigma1="sigma1", sigma3="sigma3"))["behaviour"] == "softening"


def test_peak_inside_averaging_window_is_not_softening():
    # q rises to 28 % strain, then falls by 30 % within the last 2 %: the drop relative to the
    # tail mean exceeds the threshold, but the peak lies inside the critical-state window
    q = np.where(EA <= 0.28, 1e5 + 1e6 * EA, 3.8e5 * (1 - 0.3 * (EA - 0.28) / 0.02))
    t = pd.DataFrame({"eps_a": EA, "eps_v": 0.01 * EA, "q": q, "sigma3": np.full_like(EA, S3)})
    d = classify_curve(triaxial_curve(t, q="q", sigma3="sigma3"))
    assert d["drop"] > 0.08
    assert not d["peak_is_interior"] and d["behaviour"] == "hardening"


def test_sub_sample_peak_and_phase_transformation_on_coarse_grid():
    ea = np.linspace(0.0, 0.30, 301)                  # step 1e-3
    t = pd.DataFrame({"eps_a": ea, "eps_v": ev_soft(ea), "sigma1": S3 + q_soft(ea),
                      "sigma3": np.full_like(ea, S3)})
    st = characteristic_states(triaxial_curve(t, sigma1="sigma1", sigma3="sigma3"))
    pk = minimize_scalar(lambda e: -q_soft(e), bounds=(0.005, 0.08), method="bounded",
                         options={"xatol": 1e-10}).x
    assert abs(pk - np.round(pk, 3)) > 2e-4            # the true peak is not on the grid
    assert st.loc["C", "eps_a"] == pytest.approx(pk, abs=5e-5)
    assert st.loc["B", "eps_a"] == pytest.approx(E_PT, abs=5e-5)


def test_critical_state_fraction():
    # q linear in the tail: the mean over the last 10 % is the value at 95 % of the range
    t = pd.DataFrame({"eps_a": EA, "eps_v": 0 * EA, "q": 1e5 + 1e6 * EA, "sigma3": np.full_like(EA, S3)})
    c = triaxial_curve(t, q="q", sigma3="sigma3")
    assert critical_state(c)["q_cs"] == pytest.approx(1e5 + 1e6 * 0.285, rel=1e-9)
    assert critical_state(c, 0.5)["q_cs"] == pytest.approx(1e5 + 1e6 * 0.225, rel=1e-9)


def test_loading_branch_of_a_print_table():
    # shearing (creep = 0) with a repeated and a backward eps_a sample, then a creep stage (creep = 1)
    t = pd.DataFrame({"creep": [0, 0, 0, 0, 0, 0, 1, 1],
                      "eps_a": [0.0, 0.001, 0.001, 0.0008, 0.002, 0.003, 0.004, 0.005],
                      "eps_v": np.zeros(8), "sig1_Pa": np.arange(8) * 1e4 + 1e5, "sig3_Pa": 1e5})
    b = loading_branch(t, stage_column="creep")
    assert list(b["eps_a"]) == [0.0, 0.001, 0.002, 0.003]
    assert list(b["sig1_Pa"]) == [1e5, 1.1e5, 1.4e5, 1.5e5]
    assert len(loading_branch(t)) == 6


def test_bad_curves_rejected():
    t = soft_table().iloc[::-1]
    c = triaxial_curve(t, sigma1="sigma1", sigma3="sigma3")
    with pytest.raises(ValueError, match="increasing"):
        characteristic_states(c)


# ------------------------------------------------------------------------ creep rupture

def test_creep_rupture_on_softening_curve():
    c = triaxial_curve(soft_table(), sigma1="sigma1", sigma3="sigma3")
    pk = minimize_scalar(lambda e: -q_soft(e), bounds=(0.005, 0.08), method="bounded").x
    qc = 0.5 * (QCS + q_soft(pk))
    e_rupt = brentq(lambda e: q_soft(e) - qc, pk, 0.29)        # post-peak branch
    r = creep_rupture(c, qc)
    assert r["ruptures"] and r["eps_a"] == pytest.approx(e_rupt, abs=1e-6)
    # a recorded creep path: sheared to qc on the curve, then eps_a creeping at constant q
    e_start = brentq(lambda e: q_soft(e) - qc, 0.0, pk)
    path_e = np.linspace(e_start, 0.2, 400)
    rp = creep_rupture(c, qc, path_eps_a=path_e)
    assert rp["ruptures"] and rp["eps_a"] == pytest.approx(e_rupt, abs=1e-6) and rp["q"] == pytest.approx(qc)
    # below the residual strength: no rupture
    assert not creep_rupture(c, 0.9 * QCS)["ruptures"]


# ------------------------------------------------------------------------ plots

def test_triaxial_and_creep_plots(tmp_path):
    from tools.analysis.creep import creep_rate
    from tools.plots import plot_creep_rate, plot_triaxial
    r1 = analyse_triaxial(soft_table(), sigma1="sigma1", sigma3="sigma3")
    t, _ = hard_table()
    r2 = analyse_triaxial(t, q="q", sigma3="sigma3")
    p = plot_triaxial([r1, r2], tmp_path / "tx" / "q_ea.png", title="synthetic")
    assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    tt = np.logspace(0, 4, 200)
    eps = 1e-3 * np.log1p(tt) + 1e-9 * tt ** 2
    p2 = plot_creep_rate(tt, creep_rate(tt, eps), tmp_path / "rate.png", labels=["q = 900 kPa"])
    assert p2.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p2.stat().st_size > 1000
