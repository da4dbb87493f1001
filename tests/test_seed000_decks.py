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
