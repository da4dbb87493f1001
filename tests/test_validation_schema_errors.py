"""All schema errors of a case file come at once (issue 14, item 4): one line per error, each
naming the file and the field; an entry whose dataset failed is not reported twice."""
from pathlib import Path

import pytest

from tools.validation.schema import SchemaError, SchemaErrors, load_case

ROOT = Path(__file__).resolve().parents[1]
CASE = ROOT / "validation" / "truth" / "cases" / "lammps_beads_B.toml"


def _write(tmp_path, text):
    p = tmp_path / "case.toml"
    for f in ("triaxial_truth_B.csv", "creep_truth_B.csv"):
        text = text.replace(f'"../{f}"', f'"{CASE.parent.parent / f}"')
    p.write_text(text)
    return p


def test_three_independent_errors_reported_together(tmp_path):
    text = CASE.read_text()
    text = text.replace('name = "q_peak"', 'name = "q_peek"', 1)          # unknown observable
    text = text.replace("noise_rel = 0.1\n", "noise_rel = -0.1\n", 1)      # negative noise
    text = text.replace('candidates = ["rolling_resistance", ', 'candidates = ["no_such", "rolling_resistance", ')
    with pytest.raises(SchemaErrors) as ei:
        load_case(_write(tmp_path, text))
    e = ei.value
    assert len(e.errors) == 3, str(e)
    fields = [x.field for x in e.errors]
    assert "observables[0].name" in fields
    assert any(f.endswith(".noise") for f in fields)
    assert "case.candidates[0]" in fields
    assert str(e).startswith("3 errors in ")
    assert isinstance(e, SchemaError)              # callers catching SchemaError still do


def test_single_error_is_raised_as_itself(tmp_path):
    text = CASE.read_text().replace('name = "q_peak"', 'name = "q_peek"', 1)
    with pytest.raises(SchemaError) as ei:
        load_case(_write(tmp_path, text))
    assert not isinstance(ei.value, SchemaErrors)
    assert "observables[0].name: unknown observable 'q_peek'" in str(ei.value)


def test_observables_of_a_failed_dataset_are_not_reported_again(tmp_path):
    text = CASE.read_text().replace('file = "../triaxial_truth_B.csv"', 'file = "missing.csv"')
    with pytest.raises(SchemaError) as ei:
        load_case(_write(tmp_path, text))
    assert not isinstance(ei.value, SchemaErrors), str(ei.value)
    assert "datasets[0].file" in str(ei.value)
