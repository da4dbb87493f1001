"""The hidden-effect study scorer (tools/validation/study.py, ``make hidden-study``): scoring,
the parameter mapping, which candidates the periodic deck can express. No DEM runs here (the
study itself is ``make hidden-study``, minutes per set: validation/results/hidden_study.md)."""
import math

import pytest

from tools.validation import study as S


def test_eta_equivalent_equal_spheres_is_half_mu():
    # sds: moment cap mu F_n R1R2/(R1+R2) = mu F_n R/2; iwashita_oda: eta F_n min(R1, R2) = eta F_n R
    assert S.eta_equivalent(0.2, 1e-3, 1e-3) == pytest.approx(0.1, rel=1e-12)


def test_eta_equivalent_polydisperse_above_half():
    # unequal radii: R_eff / min(R1, R2) = max/(R1+R2) > 1/2
    r = S.eta_equivalent(1.0, 0.8e-3, 1.2e-3)
    assert 0.5 < r < 0.6


def test_only_rolling_resistance_applies_to_the_periodic_deck():
    yes, no = S.applicable_candidates("periodic_triaxial")
    assert yes == ["rolling_resistance"]
    assert "burgers_contact_creep" in no


def _set(name, named, eta=None):
    return {"set": name, "named": named, "params": {} if eta is None else {"eta_r": eta}}


def test_score_confusion_false_positives_recovery():
    truth = {"S01": {"rolling": {"k_roll": 1e4, "gamma_roll": 0.0, "mu_roll": 0.2}},
             "S02": {"rolling": {"k_roll": 1e4, "gamma_roll": 0.0, "mu_roll": 0.1}},
             "S03": {"rolling": None}, "S04": {"rolling": None}}
    done = [_set("S01", "rolling_resistance", 0.11), _set("S02", S.NONE, 0.3),
            _set("S03", "rolling_resistance", 0.05), _set("S04", S.NONE)]
    sc = S.score(done, truth, 1e-3, 1e-3)
    c = sc["confusion"]
    assert c["rolling_resistance"]["rolling_resistance"] == 1 and c["rolling_resistance"]["none"] == 1
    assert c["none"]["rolling_resistance"] == 1 and c["none"]["none"] == 1
    assert sc["named_right"] == pytest.approx(0.5)
    assert sc["false_positive_rate"] == pytest.approx(0.5)
    assert sc["hit_rate"] == pytest.approx(0.5)
    # recovery only for the effect set named right: eta_eq = 0.1, fitted 0.11
    assert [r["set"] for r in sc["recovery"]] == ["S01"]
    assert sc["recovery"][0]["rel_error"] == pytest.approx(0.1)


def test_score_counts_an_unknown_name_as_other_not_right():
    truth = {"S01": {"rolling": None}}
    sc = S.score([_set("S01", "boundary_type")], truth)
    assert sc["confusion"]["none"]["other"] == 1
    assert sc["false_positive_rate"] == 1.0 and sc["named_right"] == 0.0


def test_study_truth_has_effects_and_controls():
    t = S.load_truth()
    labels = [S.hidden_label(v) for v in t.values()]
    assert labels.count("rolling_resistance") >= 5 and labels.count("none") >= 5


def test_write_md_names_how_many_sets_were_scored(tmp_path):
    truth = {"S01": {"rolling": None}}
    done = [{**_set("S01", S.NONE), "statement": "no significant discrepancy", "delta_bic": None,
             "gain": None, "rms_z_before": 0.8, "rms_z_after": None, "per_condition": [], "flags": [],
             "wall_s": 12.0}]
    sc = S.score(done, truth)
    p = S.write_md(done, sc, 10, ["rolling_resistance"], ["bond_ageing"], tmp_path / "h.md")
    text = p.read_text()
    assert "1 of 10 sets scored" in text
    assert "| S01 | none | none |" in text
    assert not math.isnan(sc["false_positive_rate"])
