"""Creep stages as a lab writes them: a `creep_curve` dataset (strain against time per condition)
reduced to `creep_stage` rows by the observables' own functions, each row carrying its stage
duration as a condition (the simulator runs a stage for as long as the test lasted); bad curves
refused, naming the file, row and column, before any run.

Closed forms: a Kelvin transient c(t) = A (1 - exp(-t/tau)) on a steady rate r, so the creep strain
at the end is A (1 - exp(-T/tau)) + r T and the steady rate of the tail fit is r (the transient
has died out in the last 30 % of the record for T = 20 tau).
"""
import math

import numpy as np
import pandas as pd
import pytest

from tools.validation import load_case
from tools.validation.schema import SchemaError

A, TAU_H, RATE_PER_H, T_H = 1.0e-3, 0.5, 2.0e-5, 10.0
STAGES = [(100.0, 60.0), (200.0, 120.0)]         # (sigma3 kPa, q kPa)


def strain(t_h, k):
    return (k + 1) * (A * (1 - np.exp(-t_h / TAU_H)) + RATE_PER_H * t_h)


def _write(tmp_path, mutate=None, curve=None, conditions=None, unit_strain="pct"):
    t = np.concatenate([[0.0], np.logspace(-2, 1, 200)])
    rows = []
    for k, (s3, q) in enumerate(STAGES):
        for ti, ei in zip(t, strain(t, k)):
            rows.append({"sigma3_kPa": s3, "q_kPa": q, "t_h": ti, f"strain_{unit_strain}":
                         100 * ei if unit_strain == "pct" else ei, "seed": "synthetic",
                         "source": "closed form", "kind": "synthetic"})
    df = pd.DataFrame(rows)
    if mutate:
        mutate(df)
    df.to_csv(tmp_path / "cr.csv", index=False)
    curve = curve or f'{{ t = "t_h", strain = "strain_{unit_strain}" }}'
    conditions = conditions or '{ sigma3 = "sigma3_kPa", q = "q_kPa" }'
    (tmp_path / "case.toml").write_text(f"""
[case]
name = "user_creep"
deck_template = "surrogate_bonded_shear"
simulator = "surrogate"
candidates = ["burgers_contact_creep"]

[[datasets]]
id = "cr"
file = "cr.csv"
test = "creep_curve"
conditions = {conditions}
curve = {curve}

[[observables]]
name = "creep_strain_end"
dataset = "cr"
noise_rel = 0.05

[baseline]
switches = {{}}
""")
    return tmp_path / "case.toml"


def test_curves_reduce_to_the_closed_form_creep_scalars(tmp_path):
    case = load_case(_write(tmp_path))
    ds = case.datasets["cr"]
    assert ds.test == "creep_stage" and len(ds.data) == 2 and len(ds.curves) == 2
    assert ds.conditions["duration"] == pytest.approx([T_H * 3600.0] * 2, rel=1e-12)
    assert ds.conditions["q"] == pytest.approx([60e3, 120e3])
    for k in range(2):
        end = (k + 1) * (A * (1 - math.exp(-T_H / TAU_H)) + RATE_PER_H * T_H)
        assert ds.data.si("creep_strain_end")[k] == pytest.approx(end, rel=1e-9)
        # tail fit over the last 30 % of the time: the steady rate (the transient is e^-14 there)
        assert ds.data.si("steady_rate")[k] == pytest.approx((k + 1) * RATE_PER_H / 3600.0, rel=1e-4)
        assert ds.data.si("instantaneous_strain")[k] == 0.0


def test_non_monotonic_time_is_refused_naming_the_row(tmp_path):
    def swap(df):
        df.loc[10, "t_h"], df.loc[11, "t_h"] = df.loc[11, "t_h"], df.loc[10, "t_h"]
    with pytest.raises(SchemaError) as exc:
        load_case(_write(tmp_path, mutate=swap))
    msg = str(exc.value)
    assert "cr.csv" in msg and "'t_h'" in msg and "row 13" in msg and "increase strictly" in msg


def test_negative_time_is_refused(tmp_path):
    def shift(df):
        df["t_h"] = df["t_h"] - 0.001
    with pytest.raises(SchemaError, match="negative time"):
        load_case(_write(tmp_path, mutate=shift))


def test_strain_column_with_a_stress_unit_is_refused(tmp_path):
    p = _write(tmp_path)
    df = pd.read_csv(tmp_path / "cr.csv").rename(columns={"strain_pct": "strain_kPa"})
    df.to_csv(tmp_path / "cr.csv", index=False)
    p.write_text(p.read_text().replace('strain = "strain_pct"', 'strain = "strain_kPa"'))
    with pytest.raises(SchemaError, match="expected a '1' quantity"):
        load_case(p)


def test_unknown_curve_key_and_missing_map(tmp_path):
    with pytest.raises(SchemaError, match="unknown curve key"):
        load_case(_write(tmp_path, curve='{ t = "t_h", strain = "strain_pct", q = "q_kPa" }'))
    with pytest.raises(SchemaError, match="map the curve columns"):
        load_case(_write(tmp_path, curve='{ t = "t_h" }'))


def test_duration_is_not_a_mapped_condition(tmp_path):
    with pytest.raises(SchemaError, match="duration"):
        load_case(_write(tmp_path, conditions='{ sigma3 = "sigma3_kPa", duration = "t_h" }'))


def test_short_curve_is_refused(tmp_path):
    def cut(df):
        keep = (df["sigma3_kPa"] == 200.0) | (df.index < 4)
        df.drop(df.index[~keep], inplace=True)
    with pytest.raises(SchemaError, match=">= 5 points"):
        load_case(_write(tmp_path, mutate=cut))
