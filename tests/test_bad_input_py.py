"""Python-side bad-input corpus (issue 17 item 2, issue 14 "Bad input"): each folder under
tests/bad_input_py/ is a case file + a small CSV and sidecar with one defect; loading the case
(schema check only, before any simulation) must stop with the error in expected_error.txt, which
names the file, the row and the column (or the case field). `ok/` is the control: the same case
without a defect loads, so each failure is caused by its one defect."""
from pathlib import Path

import numpy as np
import pytest

from tools.validation import DatasetError, SchemaError, load_case, load_dataset
from tools.validation.datasets import check_noise

CORPUS = Path(__file__).parent / "bad_input_py"
CASES = sorted(p for p in CORPUS.iterdir() if (p / "case.toml").exists())


def _params(p):
    marks = []
    if (p / "xfail.txt").exists():
        marks.append(pytest.mark.xfail(strict=True, reason=(p / "xfail.txt").read_text().strip()))
    return pytest.param(p, id=p.name, marks=marks)


def test_corpus_is_complete():
    names = {p.name for p in CASES}
    assert "ok" in names and len(names) >= 12
    for p in CASES:
        assert (p / "expected_error.txt").exists(), p


@pytest.mark.parametrize("case", [_params(p) for p in CASES])
def test_bad_input_case(case):
    expected = (case / "expected_error.txt").read_text().strip()
    if not expected:                       # the control
        c = load_case(case / "case.toml")
        assert c.datasets["shear"].held_out.sum() == 1
        return
    with pytest.raises(SchemaError) as e:
        load_case(case / "case.toml")
    msg = str(e.value)
    assert expected in msg, msg
    assert "case.toml" in msg              # the case file that pulled the data in


# ---- the same checks on the dataset layer directly (no case file)

def _write(tmp_path, header, rows, meta=None, name="d"):
    import json
    f = tmp_path / f"{name}.csv"
    f.write_text(",".join(header) + "\n" + "".join(",".join(map(str, r)) + "\n" for r in rows))
    m = {"seed": "none (test)", "source": "test", "kind": "synthetic"}
    m.update(meta or {})
    (tmp_path / f"{name}.meta.json").write_text(json.dumps(m))
    return f


def test_equivalent_sidecar_unit_is_not_a_contradiction(tmp_path):
    """per_h and 1/h are the same unit: only a different factor is a contradiction."""
    f = _write(tmp_path, ["rate_per_h", "sigma_n_kPa"], [[1e-3, 100]],
               {"columns": {"rate_per_h": {"unit": "1/h"}}})
    assert load_dataset(f).si("rate_per_h")[0] == pytest.approx(1e-3 / 3600.0)


def test_empty_cell_is_missing_not_an_error(tmp_path):
    f = _write(tmp_path, ["sigma_n_kPa", "tau_kPa"], [[100, ""], [200, 150]])
    v = load_dataset(f).si("tau_kPa")
    assert np.isnan(v[0]) and v[1] == 150e3


def test_negative_stress_in_long_format_names_row(tmp_path):
    f = _write(tmp_path, ["quantity", "value", "unit"],
               [["cohesion", 0.3, "MPa"], ["tan_phi", -0.8, "1"], ["ucs", -137, "MPa"]])
    with pytest.raises(DatasetError, match=r"d.csv: row 4, column 'value': negative stress -137"):
        load_dataset(f)


def test_signed_column_may_be_negative(tmp_path):
    f = _write(tmp_path, ["sigma_n_kPa", "q_kPa"], [[100, -20.0]],
               {"columns": {"q_kPa": {"unit": "kPa", "signed": True}}})
    assert load_dataset(f).si("q_kPa")[0] == -20e3


def test_non_numeric_in_long_value_names_row(tmp_path):
    f = _write(tmp_path, ["quantity", "value", "unit"], [["a", 1.0, "1"], ["b", "n/a", "1"]])
    with pytest.raises(DatasetError, match=r"d.csv: row 3, column 'value': 'n/a' is not a finite"):
        load_dataset(f)


def test_monotonic_curves_load_decreasing_too(tmp_path):
    f = _write(tmp_path, ["sigma_3_kPa", "eps_a_pct", "q_kPa"],
               [[100, 0, 0], [100, 1, 50], [100, 2, 60], [200, 3, 0], [200, 2, 80]],
               {"curves": {"abscissa": "eps_a_pct", "by": ["sigma_3_kPa"]}})
    assert len(load_dataset(f)) == 5     # the 200 kPa curve decreases strictly: monotonic


def test_curve_without_groups_and_bad_curves_spec(tmp_path):
    f = _write(tmp_path, ["t_h", "strain_1"], [[0, 0], [1, 1e-3], [1, 2e-3]],
               {"curves": {"abscissa": "t_h"}})
    with pytest.raises(DatasetError, match=r"d.csv: row 4, column 't_h'.*within the curve of the file"):
        load_dataset(f)
    f = _write(tmp_path, ["t_h", "strain_1"], [[0, 0]], {"curves": {"abscissa": "time_h"}})
    with pytest.raises(DatasetError, match=r"d.meta.json: curves: no column 'time_h'"):
        load_dataset(f)


def test_rows_with_selects_and_refuses_absent_values(tmp_path):
    f = _write(tmp_path, ["sigma_n_kPa", "tau_kPa", "label"], [[100, 1, "A"], [300, 2, "B"]])
    ds = load_dataset(f)
    assert ds.rows_with("sigma_n_kPa", [300]).tolist() == [False, True]
    assert ds.rows_with("label", ["A"]).tolist() == [True, False]
    with pytest.raises(DatasetError, match=r"split.held_out\[0\]: d.csv: column 'sigma_n_kPa': "
                                           r"no row has the value 250.0 .*\[100.0, 300.0\]"):
        ds.rows_with("sigma_n_kPa", [300, 250], where="split.held_out[0]")
    with pytest.raises(DatasetError, match=r"no column 'sigma_kPa'"):
        ds.rows_with("sigma_kPa", [1])


@pytest.mark.parametrize("rel,abs_,bad", [(-0.05, None, "noise_rel"), (0.05, -1.0, "noise_abs"),
                                          (float("nan"), None, "noise_rel"), ("x", None, "noise_rel")])
def test_check_noise(rel, abs_, bad):
    check_noise("c.toml: observables[0]", 0.05, 0.0)
    with pytest.raises(DatasetError, match=rf"c.toml: observables\[0\].{bad}"):
        check_noise("c.toml: observables[0]", rel, abs_)
