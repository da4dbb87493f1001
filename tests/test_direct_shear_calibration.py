"""Calibration algorithms of tools.direct_shear on synthetic responses (no DEM, milliseconds).

* calibrate_quick_stiff: a synthetic bonded specimen whose instantaneous strain is k/G and
  whose peak is tau_p = c_eff(c, G) + sigma_n * tan(phi(mu_p)) must be driven to Table 1's line
  and to the 100 kPa instantaneous strain of seed 000 Section 4 within the stated tolerance;
* the instantaneous-strain target follows from the calibration stage's creep strain and share;
* strain_at_stress interpolates the first crossing.
"""
import math

import numpy as np
import pytest

import tools.direct_shear as D
from tools.analysis.creep import mohr_coulomb_fit

# synthetic "specimen": strain at 100 kPa = K_EPS / G, tau_peak = A_C c^0.8 G^0.05 + sigma tan(phi)
K_EPS = 6.5e5            # Pa: eps(100 kPa) = 1e-3 at G = 6.5e8
A_C = 30.0               # Pa^0.2 : c_eff = 0.33 MPa near c = 5e4 Pa


def _tan_phi(mu):
    return 0.45 + 0.75 * mu - 0.2 * mu * mu


def _tan_phi_rolling(eta):
    """slope of a bonded specimen at mu_p 0.5 vs the rolling cap eta: 0.69 without, rising
    steeply near eta 0.06 and saturating near 1.06 (the shape of the seed 000 eta scan)."""
    return 0.69 + 0.37 * (1.0 + math.tanh((eta - 0.065) / 0.015)) / 2.0


def _install(monkeypatch, tmp_path, third="mu_p"):
    calls, runs = [], {}
    slope = _tan_phi if third == "mu_p" else _tan_phi_rolling

    def fake_series(sigmas, overrides=None, scale="ci", np_=1, run_root=None, jobs=2):
        g, c, mu = overrides["G"], overrides["c"], overrides[third]
        calls.append((g, c, mu))
        out = []
        for s in sigmas:
            tp = A_C * c ** 0.8 * (g / 6.5e8) ** 0.05 + s * slope(mu)
            rd = tmp_path / f"run{len(runs)}"
            runs[rd] = (float(s), g, c, mu)
            out.append((float(s), tp, rd))
        return out

    def fake_record(rd):
        s, g, c, mu = runs[rd]
        eps100 = K_EPS / g
        strain = np.linspace(0.0, 0.02, 201)
        stress = np.minimum(1e5 * strain / eps100, 5e6)   # linear up to a cap
        return {"strain": strain, "stress": stress}

    monkeypatch.setattr(D, "quick_series", fake_series)
    monkeypatch.setattr(D, "quick_record", fake_record)
    return calls


def test_calibrate_quick_stiff_converges_on_a_synthetic_specimen(monkeypatch, tmp_path):
    calls = _install(monkeypatch, tmp_path)
    best, log = D.calibrate_quick_stiff(g0=2e8, c0=2e5, mu0=0.3, iters=8, tol=0.01,
                                        log_path=tmp_path / "log.json")
    sig_m, tau_m = D.table1()
    fm = mohr_coulomb_fit(sig_m, tau_m)
    assert abs(best["residual_scaled"][0]) < 0.01                  # ln(eps/eps_target)
    assert abs(best["fit_c"] - fm.c) < 0.01 * fm.c
    assert abs(best["fit_tan_phi"] - fm.tan_phi) < 0.01 * fm.tan_phi
    # eps = K/G exactly: the calibrated G must be K / eps_target
    assert best["G"] == pytest.approx(K_EPS / D.instant_strain_target(), rel=0.02)
    assert len(log) == len(calls) <= 3 + 8
    assert (tmp_path / "log.json").exists()


def test_calibrate_quick_stiff_with_rolling_eta_as_slope_unknown(monkeypatch, tmp_path):
    """third = rolling_eta: mu_p fixed in base, eta steers the slope (steep, saturating law)."""
    calls = _install(monkeypatch, tmp_path, third="rolling_eta")
    base = {"rolling_model": "iwashita_oda", "mu_p": 0.5}
    best, log = D.calibrate_quick_stiff(g0=8e8, c0=6e4, mu0=0.05, iters=10, tol=0.01, base=base,
                                        third="rolling_eta")
    fm = mohr_coulomb_fit(*D.table1())
    assert abs(best["fit_tan_phi"] - fm.tan_phi) < 0.01 * fm.tan_phi
    assert abs(best["fit_c"] - fm.c) < 0.01 * fm.c
    assert best["G"] == pytest.approx(K_EPS / D.instant_strain_target(), rel=0.02)
    # the eta that gives Table 1's slope on the synthetic law (inverse of the tanh), and no step
    # larger than the named limit
    eta_true = 0.065 + 0.015 * math.atanh(2.0 * (fm.tan_phi - 0.69) / 0.37 - 1.0)
    assert best["rolling_eta"] == pytest.approx(eta_true, abs=0.003)
    etas = [e for _, _, e in calls]
    assert max(abs(b - a) for a, b in zip(etas[2:], etas[3:])) <= D.MAX_ETA_STEP + 1e-12
    assert all(e >= D.MIN_ETA for e in etas)


def test_calibrate_quick_stiff_rejects_rolling_eta_without_the_rolling_model():
    with pytest.raises(ValueError, match="rolling_model=iwashita_oda"):
        D.calibrate_quick_stiff(third="rolling_eta", base={"mu_p": 0.5})
    with pytest.raises(ValueError, match="third"):
        D.calibrate_quick_stiff(third="mu_rolling")


def test_calibrate_quick_stiff_needs_the_creep_normal_stress():
    with pytest.raises(ValueError, match="sigmas must contain 2e5"):
        D.calibrate_quick_stiff(sigmas=(4e5, 1e6))


def test_instant_strain_target_from_stage_share():
    # Section 4: 100 kPa -> creep 8.95e-4 is 47 % of the total; 200 kPa -> 40.91e-4 is 69 %
    assert D.instant_strain_target(1.0e5) == pytest.approx(8.95e-4 * (1 / 0.47 - 1), rel=1e-9)
    assert D.instant_strain_target(2.0e5) == pytest.approx(40.91e-4 * (1 / 0.69 - 1), rel=1e-9)
    with pytest.raises(ValueError, match="no calibration stage"):
        D.instant_strain_target(3.0e5)       # withheld stage: never a target


def test_strain_at_stress_interpolates_first_crossing():
    rec = {"stress": np.array([0.0, 50e3, 150e3, 90e3, 200e3]), "strain": np.array([0.0, 1e-3, 2e-3, 3e-3, 4e-3])}
    assert D.strain_at_stress(rec, 1.0e5) == pytest.approx(1.5e-3)
    assert math.isnan(D.strain_at_stress(rec, 3.0e5))


def test_calibration_log_records_the_model_not_only_the_base(monkeypatch, tmp_path):
    """A log's base holds the overridden keys only; the rest of the model came from the
    templates' defaults (changed in 997209c from the first model to R'), so the log also records
    the resolved parameter-set keys the runs had, minus the calibration's unknowns."""
    import json
    _install(monkeypatch, tmp_path)
    D.calibrate_quick_stiff(g0=2e8, c0=2e5, mu0=0.3, iters=1, base={"contact_law": "hertz", "rolling_model": "off"},
                            log_path=tmp_path / "log.json")
    model = json.loads((tmp_path / "log.json").read_text())["model"]
    assert model["contact_law"] == "hertz" and model["rolling_model"] == "off"
    assert not {"G", "c", "mu_p"} & set(model)               # the unknowns are in the evaluations
    defaults = D.deck_model("mudstone_quick_shear")
    assert model["rolling_eta"] == defaults["rolling_eta"]     # not in the base: the default, recorded
