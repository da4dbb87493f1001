"""Deck renderer: strict parameters, -var overridable decks, errors that name key and template."""
import pytest

from tools.deck import DeckError, ParamSet, params_file, render


def test_render_ci_and_paper(tmp_path):
    ci = render("specimen_box", "ci", outdir=tmp_path / "ci").read_text()
    paper = render("specimen_box", "paper", outdir=tmp_path / "paper").read_text()
    assert "variable n_particles index 2000" in ci
    assert "variable n_particles index 12598" in paper
    assert (tmp_path / "ci" / "unit_plate.stl").exists()


def test_override_is_typed(tmp_path):
    deck = render("specimen_box", "ci", {"sigma_target": "2e5", "n_particles": "500"},
                  outdir=tmp_path).read_text()
    assert "variable sigma_target index 200000.0" in deck
    assert "variable n_particles index 500" in deck


def test_unknown_key_names_key_and_template(tmp_path):
    with pytest.raises(DeckError, match=r"specimen.in.j2.*unknown key 'sigma_targt'"):
        render("specimen_box", "ci", {"sigma_targt": "1"}, outdir=tmp_path)


def test_wrong_type_and_range(tmp_path):
    with pytest.raises(DeckError, match=r"'n_particles' must be int"):
        render("specimen_box", "ci", {"n_particles": "many"}, outdir=tmp_path)
    with pytest.raises(DeckError, match=r"'poisson' = 0.7 above its maximum 0.5"):
        render("specimen_box", "ci", {"poisson": "0.7"}, outdir=tmp_path)


def test_missing_parameter_in_template(tmp_path, monkeypatch):
    import tools.deck as deck
    tdir = tmp_path / "templates"
    tdir.mkdir()
    (tdir / "t.in.j2").write_text("run {{ steps }}\nprint {{ undefined_thing }}\n")
    (tdir / "t.params.toml").write_text(
        '[meta]\ntemplate = "t.in.j2"\ncase = "t"\n[params.steps]\ntype = "int"\nvalue = 3\ndoc = "steps"\n')
    monkeypatch.setattr(deck, "TEMPLATES", tdir)
    with pytest.raises(DeckError, match=r"template 't.in.j2'.*undefined_thing"):
        deck.render("t", "ci", outdir=tmp_path / "out")


def test_param_file_needs_doc(tmp_path):
    p = tmp_path / "x.params.toml"
    p.write_text('[meta]\ntemplate = "a"\ncase = "x"\n[params.k]\ntype = "float"\nvalue = 1.0\n')
    with pytest.raises(DeckError, match=r"\[params.k\].*needs 'doc'"):
        ParamSet(p)


def test_committed_decks_are_current(tmp_path):
    """decks/ is committed for users without Python: it must equal a fresh render."""
    from tools import DECKS, TEMPLATES
    names = sorted(p.name[: -len(".params.toml")] for p in TEMPLATES.glob("*.params.toml"))
    assert "specimen_box" in names and len(names) >= 2
    for name in names:
        for scale, sub in (("ci", name), ("paper", name + "_paper")):
            fresh = render(name, scale, outdir=tmp_path / sub)
            committed = DECKS / sub / fresh.name
            assert committed.read_text() == fresh.read_text(), \
                f"{committed} is stale: run `make decks`"


@pytest.mark.parametrize("raw", ["nan", "NaN", "inf", "-inf", "1e400", "-1e400"])
def test_non_finite_override_is_refused_naming_key_and_template(tmp_path, raw):
    """float() parses all of these; NaN passes every min/max check (comparisons are False) and
    1e400 is inf. None may reach a deck: the error names the key and the template, and no deck
    file is written."""
    with pytest.raises(DeckError, match=r"template 'specimen.in.j2': parameter 'sigma_target' "
                                        r"must be a finite number"):
        render("specimen_box", "ci", {"sigma_target": raw}, outdir=tmp_path)
    with pytest.raises(DeckError, match=r"template 'specimen.in.j2': parameter 'n_particles' must be int"):
        render("specimen_box", "ci", {"n_particles": raw}, outdir=tmp_path)
    assert not list(tmp_path.glob("in.*"))


def test_non_finite_value_in_params_file_is_refused(tmp_path):
    """TOML itself allows nan and inf as float literals."""
    for lit in ("nan", "inf", "-inf"):
        p = tmp_path / "x.params.toml"
        p.write_text('[meta]\ntemplate = "a"\ncase = "x"\n'
                     f'[params.k]\ntype = "float"\nvalue = {lit}\ndoc = "k"\n')
        with pytest.raises(DeckError, match=r"x.params.toml \[params.k\]: parameter 'k' must be a finite"):
            ParamSet(p)


def test_cli_render_with_nan_exits_with_the_error(tmp_path):
    import subprocess
    import sys
    from tools import ROOT
    r = subprocess.run([sys.executable, "-m", "tools", "deck", "render", "specimen_box",
                        "--set", "sigma_target=nan", "--out", str(tmp_path)],
                       cwd=ROOT, capture_output=True, text=True)
    assert r.returncode != 0
    assert "parameter 'sigma_target' must be a finite number" in r.stdout + r.stderr
    assert not list(tmp_path.glob("in.*"))
