"""Seed 000: the committed mudstone decks carry the calibrated model, and bad case input is
refused at load time.

* decks/mudstone_*[_paper] hold every calibrated value of validation/results/seed000_calibration.json
  (the templates' named parameter set seed000_Rprime, tools.deck [meta.param_set]): each
  calibrated parameter's ``variable ... index`` value equals the file's, each switch shows in the
  deck's commands (pair style, rolling friction, PSC properties); rendering the templates again
  reproduces the committed decks byte for byte. A calibration file edited without re-rendering
  fails both (shown on a copy with one value changed).
* The parameter set is strict: a hand-kept file (no ``written_by``), a .params.toml that keeps
  its own value for a set key, or a set key the template does not declare is an error.
* Bad input (issue 16): a case whose categorical observable the deck cannot produce, or whose
  creep stage schedule is longer than the creep clock can run, is an error naming the case file
  and the field, raised by tools.validation.schema.load_case before any run.
"""
import json
import re
import shutil
from pathlib import Path

import pytest

from tools import DECKS, ROOT, TEMPLATES
from tools import deck as D
from tools.direct_shear import CALIBRATION, CALIBRATION_COMMAND

NAMES = ("mudstone_quick_shear", "mudstone_shear_creep")
SUBDIRS = {"ci": "", "paper": "_paper"}


def _calibration(path=CALIBRATION):
    return json.loads(Path(path).read_text())


def _variables(text):
    """{name: value string} of the deck's ``variable NAME index VALUE`` lines."""
    return dict(re.findall(r"^variable (\S+) index (\S+)", text, re.M))


def _switches(text):
    """The deck's switches, read from the commands they produce (not from the header)."""
    pair = re.search(r"^pair_style gran model (\S+)(.*)$", text, re.M)
    assert pair, "no pair_style gran line"
    return {"contact_law": {"hooke/stiffness": "linear", "hertz": "hertz"}[pair.group(1)],
            "rolling_model": "iwashita_oda" if "rolling_friction iwashita_oda" in pair.group(2) else "off",
            "bond_model": ("psc" if re.search(r"^fix .*property/global pbPscRate", text, re.M) else
                           "parallel" if "cohesion parallel/bond" in pair.group(2) else "other")}


def mismatches(text, cal, excluded=()):
    """Calibrated values the deck text does not carry: [(key, deck value, file value)]."""
    var, sw = _variables(text), _switches(text)
    out = []
    for k, v in cal["params"].items():
        got = var.get(k)
        if got is None or float(got) != float(v):
            out.append((k, got, v))
    for k, v in cal["switches"].items():
        if k in excluded:
            continue
        if k not in sw:
            out.append((k, "<switch not read by this test>", v))
        elif sw[k] != v:
            out.append((k, sw[k], v))
    return out


def test_both_mudstone_templates_use_the_calibration_file():
    assert sorted(D.templates_using(CALIBRATION)) == sorted(NAMES)
    cal = _calibration()
    assert cal["written_by"] == CALIBRATION_COMMAND
    # the calibrated model R': the test below compares all of these
    assert set(cal["params"]) >= {"G", "c", "mu_p", "rolling_eta", "psc_beta1", "psc_beta2",
                                  "psc_sigma_a_ratio"}
    assert set(cal["switches"]) == {"bond_model", "contact_law", "rolling_model"}


@pytest.mark.parametrize("scale", ["ci", "paper"])
@pytest.mark.parametrize("name", NAMES)
def test_committed_deck_carries_every_calibrated_value(name, scale):
    cal = _calibration()
    text = (DECKS / f"{name}{SUBDIRS[scale]}" / f"in.{name}").read_text()
    excluded = D.ParamSet(D.params_file(name)).param_set["exclude"]
    assert mismatches(text, cal, excluded) == []
    # the quick deck keeps the parallel bond (degradation needs creep time); the creep deck runs PSC
    assert _switches(text)["bond_model"] == ("parallel" if name == "mudstone_quick_shear" else "psc")
    head = "\n".join(text.splitlines()[:8])
    assert "parameter set 'seed000_Rprime' = validation/results/seed000_calibration.json" in head
    assert ("untested there" in head) == (scale == "paper")


@pytest.mark.parametrize("name", NAMES)
def test_render_reproduces_committed_decks(name, tmp_path):
    for scale, sub in SUBDIRS.items():
        fresh = D.render(name, scale, outdir=tmp_path / scale)
        committed = DECKS / f"{name}{sub}" / fresh.name
        assert committed.read_bytes() == fresh.read_bytes(), \
            f"{committed} differs from a fresh render: run `python -m tools.direct_shear calibration`"


def _private_templates(tmp_path, edit):
    """templates/ (mudstone files) + a copy of the calibration file changed by ``edit`` under
    tmp_path, laid out as in the repository (the set file path is relative to the params file)."""
    tdir = tmp_path / "templates"
    tdir.mkdir(parents=True)
    for f in ["direct_shear.in.j2", *(f"{n}.params.toml" for n in NAMES)]:
        shutil.copy(TEMPLATES / f, tdir / f)
    cal = _calibration()
    edit(cal)
    rdir = tmp_path / "validation" / "results"
    rdir.mkdir(parents=True)
    (rdir / CALIBRATION.name).write_text(json.dumps(cal, indent=1) + "\n")
    return tdir, cal


def test_calibration_edited_without_rerender_is_detected(tmp_path, monkeypatch):
    """What the two tests above see when the calibration file changes and decks/ is not
    re-rendered: the committed deck no longer carries the file's G, and the render differs."""
    def edit(cal):
        cal["params"]["G"] = 9.5e8
    tdir, cal = _private_templates(tmp_path, edit)
    monkeypatch.setattr(D, "TEMPLATES", tdir)
    name = "mudstone_shear_creep"
    committed = (DECKS / name / f"in.{name}").read_text()
    assert mismatches(committed, cal) == [("G", "864300000.0", 9.5e8)]
    fresh = D.render(name, "ci", outdir=tmp_path / "out").read_text()
    assert fresh != committed
    assert mismatches(fresh, cal) == []
    # the same for a switch
    tdir2, cal2 = _private_templates(tmp_path / "b", lambda c: c["switches"].update(rolling_model="off"))
    monkeypatch.setattr(D, "TEMPLATES", tdir2)
    fresh = D.render(name, "ci", outdir=tmp_path / "out2").read_text()
    assert mismatches(committed, cal2) == [("rolling_model", "iwashita_oda", "off")]
    assert mismatches(fresh, cal2) == []


def test_hand_kept_calibration_file_is_refused(tmp_path, monkeypatch):
    tdir, _ = _private_templates(tmp_path, lambda c: c.pop("written_by"))
    monkeypatch.setattr(D, "TEMPLATES", tdir)
    with pytest.raises(D.DeckError, match=r"mudstone_quick_shear.params.toml \[meta.param_set\]: "
                                          r"validation/results/seed000_calibration.json was not written "
                                          r"by `python -m tools.direct_shear calibration`"):
        D.render("mudstone_quick_shear", "ci", outdir=tmp_path / "out")


def test_set_key_with_its_own_value_is_refused(tmp_path, monkeypatch):
    tdir, _ = _private_templates(tmp_path, lambda c: None)
    p = tdir / "mudstone_shear_creep.params.toml"
    p.write_text(p.read_text().replace('[params.G]\ntype = "float"\n', '[params.G]\ntype = "float"\nvalue = 1.0e8\n'))
    monkeypatch.setattr(D, "TEMPLATES", tdir)
    with pytest.raises(D.DeckError, match=r"\[params.G\]: 'value' given, but parameter set "
                                          r"'seed000_Rprime' .* sets 'G': remove it"):
        D.ParamSet(p)


def test_set_key_the_template_does_not_declare_is_refused(tmp_path, monkeypatch):
    tdir, _ = _private_templates(tmp_path, lambda c: c["params"].update(G_typo=1.0))
    monkeypatch.setattr(D, "TEMPLATES", tdir)
    with pytest.raises(D.DeckError, match=r"parameter set 'seed000_Rprime' .* sets 'G_typo', which "
                                          r"this file does not declare"):
        D.ParamSet(tdir / "mudstone_quick_shear.params.toml")


def test_out_of_range_set_value_names_the_set(tmp_path, monkeypatch):
    tdir, _ = _private_templates(tmp_path, lambda c: c["params"].update(psc_sigma_a_ratio=1.5))
    monkeypatch.setattr(D, "TEMPLATES", tdir)
    with pytest.raises(D.DeckError, match=r"'psc_sigma_a_ratio' = 1.5 above its maximum 0.95"):
        D.render("mudstone_shear_creep", "ci", outdir=tmp_path / "out")


# ------------------------------------------------------------------ bad input (issue 16)
from tools.validation.schema import SchemaError, categories, load_case  # noqa: E402

CASES = ROOT / "validation" / "cases"
DATA = ROOT / "validation" / "data"


def _case_copy(tmp_path, case, edit_case=lambda s: s, edit_csv=None, csv="mudstone_creep_stages"):
    """validation/cases/<case> and validation/data/<csv> copied to tmp_path (same layout), each
    edited by a text function."""
    (tmp_path / "cases").mkdir(parents=True)
    (tmp_path / "data").mkdir()
    for suffix in (".csv", ".meta.json"):
        shutil.copy(DATA / f"{csv}{suffix}", tmp_path / "data" / f"{csv}{suffix}")
    if edit_csv is not None:
        f = tmp_path / "data" / f"{csv}.csv"
        f.write_text(edit_csv(f.read_text()))
    p = tmp_path / "cases" / case
    p.write_text(edit_case((CASES / case).read_text()))
    return p


def test_shipped_cases_pass_the_new_checks():
    for name in ("mudstone_shear_creep.toml", "mudstone_shear_creep_box100.toml",
                 "sand_triaxial_creep.toml", "sand_triaxial_peak.toml"):
        load_case(CASES / name)


def test_categorical_observable_with_a_value_the_deck_cannot_produce(tmp_path):
    """primary_creep is a yes/no observable (0 or 1): a case that declares it on a column holding
    other values (here the creep shares 0.47/0.69) asks for something no run can produce."""
    assert categories("primary_creep") == (0.0, 1.0)
    add = ('\n[[observables]]\nname = "primary_creep"\ndataset = "creep"\ncolumn = "creep_share_1"\n'
           'noise_rel = 0.0\nnoise_abs = 0.1\n')
    p = _case_copy(tmp_path, "mudstone_shear_creep_box100.toml",
                   lambda s: s.replace("\n[split]", add + "\n[split]", 1))
    with pytest.raises(SchemaError) as e:
        load_case(p)
    assert e.value.file == str(p) and e.value.field == "observables[3].column"
    assert "mudstone_creep_stages.csv row 2, column 'creep_share_1': 0.47" in str(e.value)
    assert "categorical observable 'primary_creep' (its categories: 0, 1)" in str(e.value)
    # the same observable on a 0/1 column loads (control)
    p2 = _case_copy(tmp_path / "ok", "mudstone_shear_creep_box100.toml",
                    lambda s: s.replace("\n[split]", add.replace("creep_share_1", "held_1") + "\n[split]", 1),
                    edit_csv=lambda t: _add_column(t, "held_1", ["1", "1", "", "", ""]))
    _add_unit(tmp_path / "ok" / "data" / "mudstone_creep_stages.meta.json", "held_1")
    assert [o.name for o in load_case(p2).observables][-1] == "primary_creep"


def _add_column(text, name, values):
    lines = text.strip().split("\n")
    out = [lines[0] + f",{name}"] + [ln + f",{v}" for ln, v in zip(lines[1:], values)]
    return "\n".join(out) + "\n"


def _add_unit(meta_path, column):
    meta = json.loads(meta_path.read_text())
    meta["columns"][column] = {"unit": "1", "description": "1 = stage held (test)"}
    meta_path.write_text(json.dumps(meta))


def test_observable_of_a_test_the_deck_does_not_run(tmp_path):
    """The 288-sphere mudstone case on a triaxial deck: its quick-shear peak (tau_peak) is a
    quick_shear test, which the triaxial adaptor family does not run."""
    p = _case_copy(tmp_path, "mudstone_shear_creep.toml",
                   lambda s: s.replace('deck_template = "mudstone_shear_creep"',
                                       'deck_template = "sand_triaxial"'))
    shutil.copy(DATA / "mudstone_quick_shear.csv", tmp_path / "data")
    shutil.copy(DATA / "mudstone_quick_shear.meta.json", tmp_path / "data")
    with pytest.raises(SchemaError) as e:
        load_case(p)
    assert e.value.file == str(p) and e.value.field.startswith("observables[")
    assert e.value.field.endswith("].name")
    assert ("observable 'tau_peak' reads a 'quick_shear' test, which deck template 'sand_triaxial' "
            "(adaptor family 'triaxial') cannot produce") in str(e.value)


def test_stage_longer_than_the_creep_clock_allows(tmp_path):
    """box100 runs the clock at fixed 8 h increments (creep_cap 28800 s), >= 10 steps each
    (cc_every), and a stage stops after 12,000 DEM steps (max_steps_stage, CI): 168 h stages need
    21 increments (>= 201 steps) and load; 20,000 h stages need 2,500 increments, >= 24,991
    steps: refused, naming the case file, the field and the row."""
    p = _case_copy(tmp_path, "mudstone_shear_creep_box100.toml",
                   edit_csv=lambda t: t.replace(",200,168,", ",200,20000,"))
    with pytest.raises(SchemaError) as e:
        load_case(p)
    assert e.value.file == str(p) and e.value.field == "datasets[0].conditions.duration"
    msg = str(e.value)
    assert "mudstone_creep_stages.csv row 2, column 'stage_duration_h'" in msg
    assert ">= 2500 increments of at most creep_cap = 28800 s" in msg
    assert "need >= 24991 DEM steps, the stage stops after 12000" in msg
    # the limit moves with the deck parameters: a longer step cap in [dem].overrides loads
    p2 = _case_copy(tmp_path / "ok", "mudstone_shear_creep_box100.toml",
                    lambda s: s.replace('overrides = { contact_law = "linear",',
                                        'overrides = { max_steps_stage = 25000, contact_law = "linear",'),
                    edit_csv=lambda t: t.replace(",200,168,", ",200,20000,"))
    load_case(p2)
    # 168 h stages at a 60 s step: 10,080 increments, >= 100,791 steps > 12,000
    p3 = _case_copy(tmp_path / "b", "mudstone_shear_creep_box100.toml",
                    lambda s: s.replace("creep_cap = 28800.0", "creep_cap = 60.0"))
    with pytest.raises(SchemaError, match=r"datasets\[0\].conditions.duration: .*>= 10080 increments"):
        load_case(p3)


def test_zero_length_stage_is_refused(tmp_path):
    p = _case_copy(tmp_path, "mudstone_shear_creep_box100.toml",
                   edit_csv=lambda t: t.replace("300,200,168,", "300,200,0,"))
    with pytest.raises(SchemaError, match=r"datasets\[0\].conditions.duration: mudstone_creep_stages.csv "
                                          r"row 4, column 'stage_duration_h': stage length .*duration > 0"):
        load_case(p)


def test_first_packing_is_the_decks_own():
    """The blind predictions' fields are those of PACKINGS[0]: it must be the packing the
    committed decks render (the template defaults seed / seed_sizes), else a user running
    decks/mudstone_shear_creep by hand gets another specimen than the predictions."""
    from tools.seeds.seed000_direct_shear import PACKINGS
    ps = D.ParamSet(D.params_file("mudstone_shear_creep"))
    vals = ps.resolve("ci", {})
    assert (int(vals["seed"]), int(vals["seed_sizes"])) == tuple(PACKINGS[0])
    assert len(set(PACKINGS)) == len(PACKINGS) >= 3


def test_predictions_carry_the_replica_spread():
    """with_replicas keeps the decks' packing's stage fields and adds, per stage, how many
    packings reached and held it and each field's values, min, max and sample SD; a packing
    that failed before a stage counts as not reaching it (None), not as a zero."""
    import numpy as np
    from tools.seeds.seed000_direct_shear import SPREAD_FIELDS, with_replicas

    def doc(run, vals, held, stages=(100.0, 200.0, 300.0)):
        rows = []
        for k, tau in enumerate(stages):
            r = {"stage": k + 1, "tau_kPa": tau, "stress_held": held[k], "prediction": "creep"}
            r.update({f: vals * (k + 1) for f in SPREAD_FIELDS})
            rows.append(r)
        return {"run": run, "predictions": rows}
    docs = [doc("a", 1.0, [True, True, False]), doc("b", 2.0, [True, False, False]),
            doc("c", 4.0, [True, True], stages=(100.0, 200.0))]
    out = with_replicas(docs)
    rows = {round(r["tau_kPa"]): r for r in out["predictions"]}
    assert [rows[k]["replicas"] for k in (100, 200, 300)] == [3, 3, 2]
    assert [rows[k]["stress_held_replicas"] for k in (100, 200, 300)] == [3, 2, 0]
    sp = rows[200]["creep_share_spread"]
    assert sp["values"] == [2.0, 4.0, 8.0] and sp["min"] == 2.0 and sp["max"] == 8.0
    assert sp["sd"] == pytest.approx(np.std([2.0, 4.0, 8.0], ddof=1))
    assert rows[300]["creep_share_spread"]["values"] == [3.0, 6.0, None]
    assert rows[200]["creep_share"] == 2.0          # the decks' packing's own value, unchanged
    assert out["replica_runs"] == ["a", "b", "c"]


STATEMENTS = ('\n[[datasets]]\nid = "statements"\nfile = "../data/mudstone_stage_statements.csv"\n'
              'test = "creep_stage"\n'
              'conditions = { tau = "tau_kPa", sigma_n = "sigma_n_kPa", duration = "stage_duration_h" }\n'
              '\n[[observables]]\nname = "stage_held"\ndataset = "statements"\ncolumn = "stage_held_1"\n'
              'noise_rel = 0.0\nnoise_abs = 0.5\n')


def test_stage_held_is_a_categorical_observable_of_the_paper_statements(tmp_path):
    """The paper's yes/no statements (stages 100-400 kPa held, creep failure at 500 kPa;
    validation/data/mudstone_stage_statements.csv) load as the categorical observable
    stage_held next to the measured creep numbers; a value other than 0/1 is refused."""
    from tools.validation import observables as OBS
    assert categories("stage_held") == (0.0, 1.0)
    t = (DATA / "mudstone_stage_statements.csv").read_text().strip().split("\n")
    assert [ln.split(",")[3] for ln in t[1:]] == ["1", "1", "1", "1", "0"]

    def copy(dst, edit=lambda s: s):
        p = _case_copy(dst, "mudstone_shear_creep_box100.toml",
                       lambda s: s.replace("\n[split]", STATEMENTS + "\n[split]", 1))
        for suffix in (".csv", ".meta.json"):
            f = dst / "data" / f"mudstone_stage_statements{suffix}"
            f.write_text(edit((DATA / f"mudstone_stage_statements{suffix}").read_text()) if suffix == ".csv"
                         else (DATA / f"mudstone_stage_statements{suffix}").read_text())
        return p
    case = load_case(copy(tmp_path / "ok"))
    assert [o.name for o in case.observables][-1] == "stage_held"
    bad = copy(tmp_path / "bad", lambda s: s.replace("\n500,200,168,0,", "\n500,200,168,0.5,", 1))
    with pytest.raises(SchemaError) as e:
        load_case(bad)
    assert "categorical observable 'stage_held'" in str(e.value) and "0.5" in str(e.value)
    # the observable: the record's own verdict where the deck measures it, else no failure
    rec = {"t": [0.0, 1.0], "strain": [0.0, 0.0], "duration": 10.0}
    assert OBS.compute("stage_held", {**rec, "stage_held": True, "t_failure": 3.0}) == 1.0
    assert OBS.compute("stage_held", {**rec, "stage_held": False}) == 0.0
    assert OBS.compute("stage_held", {**rec, "t_failure": float("inf")}) == 1.0
    assert OBS.compute("stage_held", {**rec, "t_failure": 4.0}) == 0.0


def test_held_stress_is_the_median_of_the_creep_phase_against_95_percent():
    import numpy as np
    from tools.seeds.seed000_predict import STAGE_HELD_FRACTION, held_stress
    assert STAGE_HELD_FRACTION == 0.95
    tau = np.array([1.0e5, 1.0e5, 0.99e5, 2.0e5, 1.96e5, 1.80e5, 1.93e5, 1.94e5])
    pr = {"phase": np.array([1, 2, 2, 1, 2, 2, 2, 2]), "tau_target_Pa": np.array([1e5] * 3 + [2e5] * 5),
          "tau_Pa": tau}
    assert held_stress(pr, 1.0e5) == (True, pytest.approx(0.995e5))
    held, med = held_stress(pr, 2.0e5)          # median of 1.96, 1.80, 1.93, 1.94 = 1.935e5 >= 1.9e5
    assert med == pytest.approx(1.935e5) and held is True
    pr["tau_Pa"] = np.where(pr["tau_target_Pa"] == 2e5, tau * 0.97, tau)
    held, med = held_stress(pr, 2.0e5)          # 1.877e5 < 0.95 x 2e5 = 1.9e5
    assert med == pytest.approx(0.97 * 1.935e5) and held is False
    held, med = held_stress(pr, 3.0e5)          # a stage never reached
    assert held is False and med != med
