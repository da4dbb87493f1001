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


def test_rolling_and_contact_creep_apply_to_the_periodic_deck():
    yes, no = S.applicable_candidates("periodic_triaxial")
    assert sorted(yes) == ["burgers_contact_creep", "burgers_rate_process_creep", "rolling_resistance"]
    assert "bond_stress_corrosion" in no and "boundary_type" in no


def test_every_study_case_offers_the_same_candidates_and_experiments():
    """The experiment set and the candidate list reveal nothing: identical in every study case."""
    from tools.validation import load_case
    cases = sorted(S.STUDY_CASES.glob("lammps_beads_S*.toml"))
    assert len(cases) >= 15
    sig = set()
    for p in cases:
        c = load_case(p)
        sig.add((tuple(sorted(x.name for x in c.candidates)),
                 tuple(sorted((d.id, d.test, len(d.data.raw)) for d in c.datasets.values())),
                 tuple(sorted(f"{o.dataset}.{o.name}" for o in c.observables))))
    assert len(sig) == 1, sig


def _set(name, named, eta=None):
    return {"set": name, "named": named, "params": {} if eta is None else {"eta_r": eta}}


def test_score_confusion_false_positives_recovery():
    truth = {"S01": {"rolling": {"k_roll": 1e4, "gamma_roll": 0.0, "mu_roll": 0.2}},
             "S02": {"rolling": {"k_roll": 1e4, "gamma_roll": 0.0, "mu_roll": 0.1}},
             "S03": {"rolling": None}, "S04": {"rolling": None}}
    done = [{**d, "per_condition": []} for d in (
        _set("S01", "rolling_resistance", 0.11), _set("S02", S.NONE, 0.3),
        _set("S03", "rolling_resistance", 0.05), _set("S04", S.NONE))]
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


def test_score_creep_sets_and_their_recovery():
    truth = {"S01": {"rolling": None, "creep": {"eps_T": 1e-3, "m": 0.7}},
             "S02": {"rolling": None, "creep": {"eps_T": 2e-3, "m": 0.8}},
             "S04": {"rolling": None, "creep": {"eps_T": 2e-3, "m": 0.8}},
             "S03": {"rolling": None, "creep": None}}
    pc = [{"name": "creep_strain_end", "x": 1e5, "measured": 1.0e-3, "candidate": 1.2e-3}]
    done = [{**_set("S01", "burgers_contact_creep"), "per_condition": pc},
            {**_set("S02", "rolling_resistance", 0.1), "per_condition": []},
            {**_set("S04", "burgers_rate_process_creep"), "per_condition": []},
            {**_set("S03", S.NONE), "per_condition": []}]
    sc = S.score(done, truth)
    c = sc["confusion"]
    assert c["contact_creep"]["burgers_contact_creep"] == 1
    assert c["contact_creep"]["burgers_rate_process_creep"] == 1
    assert c["contact_creep"]["rolling_resistance"] == 1      # a wrong cause is not a hit
    assert sc["hit_rate"] == pytest.approx(2 / 3) and sc["false_positive_rate"] == 0.0
    assert sc["named_right"] == pytest.approx(3 / 4)
    assert [r["set"] for r in sc["recovery_creep"]] == ["S01"]
    assert sc["recovery_creep"][0]["rel_error"] == pytest.approx(0.2)


def test_score_counts_an_unknown_name_as_other_not_right():
    truth = {"S01": {"rolling": None}}
    sc = S.score([{**_set("S01", "boundary_type"), "per_condition": []}], truth)
    assert sc["confusion"]["none"]["other"] == 1
    assert sc["false_positive_rate"] == 1.0 and sc["named_right"] == 0.0


def test_study_truth_has_effects_and_controls():
    t = S.load_truth()
    labels = [S.hidden_label(v) for v in t.values()]
    assert labels.count("rolling_resistance") >= 5 and labels.count("none") >= 5
    assert labels.count("contact_creep") >= 5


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
