"""Triaxial curves as a lab writes them: a `triaxial_curve` dataset reduced to the usual scalars by
the observables' own functions, with bad curves refused before any run.

The curves are closed forms (a hyperbola with post-peak softening for q, a parabola for eps_v), so
each derived scalar has a value computed here by hand: q_peak and its strain from the formula's
maximum, E50 from the hyperbola's inverse, phi from asin(q/(q + 2 s3)).
"""
import math

import numpy as np
import pandas as pd
import pytest

from tools.validation import load_case, run_case
from tools.validation import loop as L
from tools.validation.schema import SchemaError

S3 = [100.0, 200.0, 400.0]           # kPa
EA = np.linspace(0.0005, 0.15, 300)  # axial strain, 1


def q_of(ea, s3, e_peak=0.03, soft=0.25):
    """q (kPa): rises as a hyperbola-like curve to the peak at e_peak, then softens to (1-soft) q_p."""
    qp = 2.0 * s3
    x = ea / e_peak
    rise = qp * 2 * x / (1 + x ** 2)                  # max qp at x = 1
    return np.where(x <= 1, rise, qp * (1 - soft * (1 - np.exp(-(x - 1)))))


def ev_of(ea, psi_deg=10.0):
    """eps_v (contraction positive): contraction to 0.005 at eps_a 0.01, then dilation at a
    constant rate d eps_v / d eps_a = -0.3 (psi from sin psi = 0.3 / 2.3)."""
    return np.where(ea < 0.01, 0.005 - 0.005 * ((ea - 0.01) / 0.01) ** 2, 0.005 - 0.3 * (ea - 0.01))


def _write(tmp_path, s3_list=S3, *, ev=True, mutate=None, observables=("q_peak", "phi_peak")):
    rows = []
    for s3 in s3_list:
        for e, q, v in zip(EA, q_of(EA, s3), ev_of(EA)):
            rows.append({"sigma3_kPa": s3, "axial_strain_pct": 100 * e, "q_kPa": q,
                         "vol_strain_pct": 100 * v, "seed": "synthetic", "source": "closed form",
                         "kind": "synthetic"})
    df = pd.DataFrame(rows)
    if not ev:
        df = df.drop(columns=["vol_strain_pct"])
    if mutate:
        mutate(df)
    df.to_csv(tmp_path / "tx.csv", index=False)
    curve = '{ eps_a = "axial_strain_pct", q = "q_kPa"' + (', eps_v = "vol_strain_pct" }' if ev else " }")
    obs = "".join(f'\n[[observables]]\nname = "{n}"\ndataset = "tx"\nnoise_rel = 0.02\n' for n in observables)
    (tmp_path / "case.toml").write_text(f"""
[case]
name = "user_triaxial"
title = "user triaxial curves"
deck_template = "surrogate_bonded_shear"
simulator = "surrogate"
replicas = 2
candidates = ["rolling_resistance"]

[[datasets]]
id = "tx"
file = "tx.csv"
test = "triaxial_curve"
conditions = {{ sigma3 = "sigma3_kPa" }}
curve = {curve}
{obs}
[baseline]
switches = {{}}
""")
    return tmp_path / "case.toml"


def test_curves_reduce_to_the_closed_form_scalars(tmp_path):
    case = load_case(_write(tmp_path, observables=("q_peak", "eps_a_peak", "phi_peak", "E50",
                                                   "softening", "psi_max", "eps_v_end")))
    ds = case.datasets["tx"]
    assert ds.test == "triaxial_shear" and len(ds.data) == 3 and len(ds.curves) == 3
    for i, s3 in enumerate(S3):
        qp = 2.0 * s3 * 1e3
        assert ds.data.si("q_peak")[i] == pytest.approx(qp, rel=1e-3)          # sampled max
        assert ds.data.si("eps_a_peak")[i] == pytest.approx(0.03, abs=EA[1] - EA[0])
        assert ds.data.si("phi_peak")[i] == pytest.approx(math.asin(qp / (qp + 2 * s3 * 1e3)), rel=1e-3)
        # E50: q = qp/2 on the rise where 2x/(1+x^2) = 1/2 -> x = 2 - sqrt(3)
        e50 = 0.5 * qp / (0.03 * (2 - math.sqrt(3)))
        assert ds.data.si("E50")[i] == pytest.approx(e50, rel=0.01)
        # softening to the tail mean: 0.25 (1 - exp(-(x-1))) over x in [4.5, 5]
        xs = EA[EA >= 0.15 - 0.1 * (0.15 - EA[0]) - 1e-12] / 0.03
        assert ds.data.si("softening")[i] == pytest.approx(np.mean(0.25 * (1 - np.exp(-(xs - 1)))), rel=1e-3)
        assert ds.data.si("psi_max")[i] == pytest.approx(math.asin(0.3 / 2.3), rel=1e-3)
        assert ds.data.si("eps_v_end")[i] == pytest.approx(ev_of(EA[-1:])[0], rel=1e-9)


def test_held_out_condition_selects_one_curve(tmp_path):
    p = _write(tmp_path)
    p.write_text(p.read_text() + '\n[split]\nheld_out = [{ dataset = "tx", column = "sigma3_kPa", values = [200] }]\n')
    case = load_case(p)
    assert case.datasets["tx"].held_out.tolist() == [False, True, False]
    d = L.design(case)
    assert d["compare_on"] == "held_out" and d["n"] == 2          # q_peak and phi_peak at 200 kPa


def test_non_monotonic_strain_is_refused_naming_the_rows(tmp_path):
    def swap(df):
        df.loc[10, "axial_strain_pct"], df.loc[11, "axial_strain_pct"] = \
            df.loc[11, "axial_strain_pct"], df.loc[10, "axial_strain_pct"]
    with pytest.raises(Exception) as exc:
        load_case(_write(tmp_path, mutate=swap))
    assert "tx.csv" in str(exc.value) and "axial_strain_pct" in str(exc.value)


def test_dilatancy_observable_needs_eps_v(tmp_path):
    with pytest.raises(SchemaError, match="eps_v"):
        load_case(_write(tmp_path, ev=False, observables=("psi_max",)))


def test_curve_observable_takes_no_column(tmp_path):
    p = _write(tmp_path)
    p.write_text(p.read_text().replace('name = "q_peak"\n', 'name = "q_peak"\ncolumn = "q_kPa"\n'))
    with pytest.raises(SchemaError, match="derived"):
        load_case(p)


def test_curve_needs_its_column_map(tmp_path):
    p = _write(tmp_path)
    p.write_text(p.read_text().replace('curve = { eps_a = "axial_strain_pct", ', 'curve = { '))
    with pytest.raises(SchemaError, match="curve"):
        load_case(p)


def test_steeper_pressure_dependence_of_phi_is_named_as_such(tmp_path):
    """The issue's pattern: measured phi_p falls 31.4 -> 29.1 deg over 100..400 kPa, the model's
    26.7 -> 20.7 deg: the residual grows with sigma3 although the model is too STEEP."""
    case = load_case(_write(tmp_path, s3_list=[100.0, 200.0, 300.0, 400.0], observables=("phi_peak",)))
    meas = L.measured(case)[0]
    x = np.array([100.0, 200.0, 300.0, 400.0])
    m = np.radians(31.4 + (29.1 - 31.4) * (x - 100) / 300)
    model = np.radians(26.7 + (20.7 - 26.7) * (x - 100) / 300)
    meas.values[:] = m
    z = {meas.key: (m - model) / np.radians(0.3)}
    labels, det = L.signature([meas], z, {meas.key: model})
    assert "peak too low" in labels
    assert "stress-dependence too strong (phi_peak)" in labels, labels
