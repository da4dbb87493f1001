"""Hidden-effect tests of the validation loop, against the SURROGATE simulator.

Synthetic 'measured' data are generated with one hidden mechanism switched on (parameters drawn
from a seeded RNG, measurement noise added) and written to neutrally named files; the loop gets
only the data, the case file and the catalogue, and must name the mechanism and show a held-out
gain above GAIN_MIN. A no-effect control must report 'no significant discrepancy'; one case has
hidden parameters far outside the default calibration start.
"""
import json
import math

import numpy as np
import pandas as pd
import pytest

from tools.validation import load_case, run_case, NO_DISCREPANCY
from tools.validation import surrogate
from tools.validation.schema import SchemaError

GAIN_MIN = 0.5          # held-out RMS z must fall by at least half
HOUR = 3600.0
D = 168 * HOUR
TAUS_KPA = [80, 160, 240, 320, 400]
SIGMAS_MPA = [0.2, 0.4, 0.6, 0.8, 1.0]


def hidden_params(effect, rng):
    """Hidden truth: baseline material + the effect's parameters (drawn, physically sized)."""
    p = {"G": 10 ** rng.uniform(7.7, 8.3), "c": rng.uniform(3.5e5, 4.5e5), "mu_p": 0.5}
    sw = {}
    s_top = None
    tp_200 = lambda q: p["c"] + (0.2 + 0.8 * 0.5 + q) * 200e3
    if effect == "burgers_contact_creep":
        sw = {"tangential_model": "burgers"}
        Tk = rng.uniform(5, 20) * HOUR
        p["Ck"] = Tk * 2 * p["G"] * surrogate.L_C
        steady = rng.uniform(0.2, 0.6)           # steady creep over a stage / elastic strain
        p["Cm"] = D * p["G"] / steady * surrogate.L_C
    elif effect == "rolling_resistance":
        sw = {"rolling_model": "iwashita_oda"}
        p["eta_r"] = rng.uniform(0.12, 0.3)
    elif effect == "bond_stress_corrosion":
        sw = {"bond_model": "psc"}
        p["psc_beta2"] = rng.uniform(6, 12)
        p["psc_sigma_a_ratio"] = rng.uniform(0.1, 0.25)
        s_top = 240e3 / tp_200(0.0)               # the 3rd stage fails within the stage
        tf = rng.uniform(0.3, 0.7) * D
        p["psc_beta1"] = (1 - math.sqrt(s_top)) / (tf * math.exp(p["psc_beta2"] * s_top))
    elif effect == "bond_ageing":
        sw = {"bond_model": "ageing"}
        p["ageing_beta1"] = rng.uniform(0.3, 0.45)
        p["ageing_beta2"] = rng.uniform(15, 30)
        s_top = 240e3 / tp_200(0.0)
        tf = rng.uniform(0.3, 0.7) * D
        p["ageing_beta3"] = (1 - s_top) / (tf * math.exp(p["ageing_beta2"] * (s_top - p["ageing_beta1"])))
    elif effect == "boundary_type":
        sw = {"boundary": "flexible"}
        p["membrane_E"] = 10 ** rng.uniform(6.5, 7.2)
    elif effect is None:
        pass
    else:
        raise KeyError(effect)
    return sw, p


CASE = """
[case]
name = "synthetic_{tag}"
title = "synthetic specimen {tag}"
deck_template = "surrogate_bonded_shear"
simulator = "surrogate"
replicas = 2
# every catalogue candidate the surrogate expresses (burgers_rate_process_creep needs dashpots
# scaled by the contact normal force, which the closed-form surrogate does not model)
candidates = ["burgers_contact_creep", "rolling_resistance", "bond_stress_corrosion", "bond_ageing", "boundary_type"]

[[datasets]]
id = "creep"
file = "{creep}"
test = "creep_stage"
conditions = {{ tau = "tau_kPa", sigma_n = "sigma_n_kPa", duration = "stage_duration_h" }}

[[datasets]]
id = "shear"
file = "{shear}"
test = "quick_shear"
conditions = {{ sigma_n = "sigma_n_MPa" }}

[[observables]]
name = "instantaneous_strain"
dataset = "creep"
column = "eps_inst_1"
noise_rel = 0.03
[[observables]]
name = "creep_strain_end"
dataset = "creep"
column = "eps_creep_1"
noise_rel = 0.05
noise_abs = 2e-6
[[observables]]
name = "steady_rate"
dataset = "creep"
column = "rate_per_h"
noise_rel = 0.1
noise_abs = 1e-8
[[observables]]
name = "time_to_failure"
dataset = "creep"
column = "t_end_h"
noise_rel = 0.05
noise_abs = 0.02
[[observables]]
name = "tau_peak"
dataset = "shear"
column = "tau_peak_MPa"
noise_rel = 0.03

[split]
held_out = [ {{ dataset = "creep", column = "tau_kPa", values = [160, 320] }},
             {{ dataset = "shear", column = "sigma_n_MPa", values = [0.8, 1.0] }} ]

[baseline]
switches = {{}}
fixed = {{ mu_p = 0.5 }}
[baseline.params.G]
value = 1.0e8
min = 1.0e6
max = 1.0e10
scale = "log"
unit = "Pa"
[baseline.params.c]
value = 3.0e5
min = 1.0e4
max = 2.0e6
scale = "log"
unit = "Pa"
"""

COLUMNS = {"creep": [("eps_inst_1", "instantaneous_strain", 1.0), ("eps_creep_1", "creep_strain_end", 1.0),
                     ("rate_per_h", "steady_rate", HOUR), ("t_end_h", "time_to_failure", 1 / HOUR)],
           "shear": [("tau_peak_MPa", "tau_peak", 1e-6)]}


def make_synthetic(tmp_path, effect, seed, tag="a"):
    """Write neutral files (data_<tag>_1.csv, data_<tag>_2.csv, case_<tag>.toml); returns the case path."""
    rng = np.random.default_rng(seed)
    sw, hidden = hidden_params(effect, rng)
    creep = pd.DataFrame({"tau_kPa": TAUS_KPA, "sigma_n_kPa": 200, "stage_duration_h": 168})
    shear = pd.DataFrame({"sigma_n_MPa": SIGMAS_MPA})
    for df, name in ((creep, "creep"), (shear, "shear")):
        for col, _, _ in COLUMNS[name]:
            df[col] = np.nan
        df["seed"], df["source"], df["kind"] = "synthetic", "generated", "measured"
    f1, f2 = tmp_path / f"data_{tag}_1.csv", tmp_path / f"data_{tag}_2.csv"
    creep.to_csv(f1, index=False)
    shear.to_csv(f2, index=False)
    case_path = tmp_path / f"case_{tag}.toml"
    case_path.write_text(CASE.format(tag=tag, creep=f1.name, shear=f2.name))
    case = load_case(case_path)
    truth = surrogate.simulate(case, sw, hidden, seed=1000 + seed)
    noise = {o.name: (o.noise_rel, o.noise_abs) for o in case.observables}
    for df, name, f in ((creep, "creep", f1), (shear, "shear", f2)):
        for col, obs, to_edge in COLUMNS[name]:
            v = truth[f"{name}.{obs}"]
            rel, ab = noise[obs]
            if obs == "time_to_failure":
                v = v * 10 ** rng.normal(0, math.hypot(ab, rel / math.log(10)), v.size)
                v = np.minimum(v, D)
            else:
                v = v + rng.normal(0, 1, v.size) * np.sqrt((rel * v) ** 2 + ab ** 2)
            df[col] = v * to_edge
        df.to_csv(f, index=False)
    return case_path, sw, hidden


EFFECTS = ["burgers_contact_creep", "rolling_resistance", "bond_stress_corrosion", "bond_ageing",
           "boundary_type"]


@pytest.mark.parametrize("effect", EFFECTS)
def test_loop_names_hidden_effect(tmp_path, effect):
    case_path, _, _ = make_synthetic(tmp_path, effect, seed=EFFECTS.index(effect) + 7)
    # the case's candidate line lists every candidate (the same in every test), so it is not checked
    case_text = "\n".join(ln for ln in case_path.read_text().splitlines()
                          if not ln.startswith(("candidates", "#")))
    text = case_text + "".join(p.read_text() for p in tmp_path.glob("*.csv"))
    assert effect not in text and "hidden" not in text
    res = run_case(load_case(case_path), surrogate.simulate)
    v = res["verdict"]
    assert v["discrepancy"], res["baseline"]["signature_calibration"]
    assert v["cause"] == effect, (v, {k: c.get("delta_bic") for k, c in res["candidates"].items()})
    assert v["gain"] >= GAIN_MIN, v


def test_no_effect_control(tmp_path):
    case_path, _, _ = make_synthetic(tmp_path, None, seed=3)
    res = run_case(load_case(case_path), surrogate.simulate)
    assert res["baseline"]["signature_calibration"] == [NO_DISCREPANCY]
    assert res["baseline"]["signature_held_out"] == [NO_DISCREPANCY]
    assert res["verdict"]["cause"] is None
    assert res["verdict"]["statement"] == NO_DISCREPANCY


def test_hidden_parameters_far_from_default_start(tmp_path):
    """Burgers creep with Kelvin viscosity > 100 x the catalogue's start value."""
    case_path, _, hidden = make_synthetic(tmp_path, "burgers_contact_creep", seed=21, tag="b")
    from tools.validation import load_catalogue
    cat = load_catalogue()
    ck0 = cat["burgers_contact_creep"].params["Ck"].default
    assert hidden["Ck"] > 100 * ck0
    res = run_case(load_case(case_path), surrogate.simulate)
    assert res["verdict"]["cause"] == "burgers_contact_creep"
    assert res["verdict"]["gain"] >= GAIN_MIN
    got = res["candidates"]["burgers_contact_creep"]["params"]["Ck"]
    assert abs(math.log10(got / hidden["Ck"])) < 0.5
