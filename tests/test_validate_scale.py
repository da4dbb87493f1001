"""`validate --scale`: a case runs at its own [dem].scale unless --scale names another, and then
only with a [dem.<scale>] table saying what the decks at that scale use (the CI shrinkers, e.g.
a 400-sphere specimen, must not run under the name 'paper')."""
import pytest

from tools import ROOT
from tools.validation import schema as S
from tools.validation.adaptors import common as K
from tools.validation.adaptors.common import Context
from tools.validation.cli import main_validate

PEAK = ROOT / "validation" / "cases" / "sand_triaxial_peak.toml"
CREEP = ROOT / "validation" / "cases" / "sand_triaxial_creep.toml"


def test_no_scale_or_own_scale_keeps_the_case():
    c = S.load_case(PEAK)
    assert S.at_scale(c, None) is c and S.at_scale(c, "ci") is c
    assert K.scale(Context(), c) == "ci" and K.cfg(c)["specimen"] == {"n_particles": 400}


def test_paper_table_replaces_the_ci_keys():
    c = S.at_scale(S.load_case(PEAK), "paper")
    dem = K.cfg(c)
    assert K.scale(Context(), c) == "paper"
    assert "specimen" not in dem                      # the paper specimen: the template's paper value
    assert dem["overrides"] == {"eps_end": 0.05} and dem["response_surface"] == {"cells": 12}
    assert dem["runs"] == "build/validation_runs"     # not a scale key: kept
    assert "paper" not in dem


def test_other_scale_without_a_table_is_an_error_naming_the_field():
    with pytest.raises(S.SchemaError, match=r"dem\.paper.*--scale paper.*\[dem\.paper\] table"):
        S.at_scale(S.load_case(CREEP), "paper")


def test_unknown_key_in_a_scale_table(tmp_path):
    text = PEAK.read_text().replace("[dem.paper]\n", "[dem.paper]\nn_particles = 3\n")
    bad = tmp_path / "sand_triaxial_peak.toml"
    bad.write_text(text)
    for f in PEAK.parent.glob("sand_peak_friction*"):
        (tmp_path / f.name).write_text(f.read_text())
    with pytest.raises(S.SchemaError, match=r"dem\.paper\.n_particles.*unknown key"):
        S.load_case(bad)


def test_cli_exit_code_and_message(capsys):
    assert main_validate(["--check", "--scale", "paper", "--case", str(CREEP)]) == 2
    assert "dem.paper" in capsys.readouterr().err
    assert main_validate(["--check", "--scale", "paper", "--case", str(PEAK)]) == 0
    assert "paper scale" in capsys.readouterr().out
