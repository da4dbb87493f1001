"""Hidden-effect tests of the validation loop on the REAL DEM model (LIGGGHTS decks).

Synthetic 'measured' data are made by the DEM model itself with one hidden mechanism switched
on (its parameter drawn from a seeded RNG, a packing seed that no replica uses, measurement
noise added), written to neutrally named files. The loop gets only the data, the case file
(baseline model + the candidate list, the same in every test) and the catalogue; it must name
the mechanism and show a held-out gain of at least GAIN_MIN. A no-effect control must report no
significant discrepancy; one case has its hidden rate far outside the default calibration start.

Deck: templates/mudstone_shear_creep at CI particle sizes in a 50 mm box (288 spheres, ~850
parallel bonds), stepwise shear creep at sigma_n = 200 kPa, 5 stages tau = 80...400 kPa of
168 h each, the 320 kPa stage held out (creep clock, fixed 8 h increments; 2,000 loading steps
per stage).  Weak bonds (c = 8e4 Pa: sigma_c = 4.8 MPa) so
that the catalogue's default thresholds (PSC sigma_a/sigma_c = 0.3, ageing beta1 = 0.4) are
reached by some bonds at these stresses.  Baseline = the bonded model WITHOUT degradation run
through the same creep schedule (bond_model psc with psc_beta1 = 0: the creep clock and its
mechanical cycling run, no bond degrades); the 'parallel' deck runs no creep stage at all, and
the settling during the clock's cycling (~2e-4 shear strain at 320 kPa) would otherwise be
mistaken for a mechanism.  The FIRST model is pinned in [dem].overrides (Hertz contacts, no
rolling resistance, PSC shape beta2 10 and sigma_a 0.3 sigma_c where the loop does not set it):
the templates' defaults before 997209c made the calibrated model R' the default; with the pins
every deck of this test has the variable lines of the decks its gains were measured with.

PSC and ageing act only through bond breakage in this implementation (a shrinking PSC bond keeps
its force until it breaks), so at these observables the two can be indistinguishable: the loop
then lists them as such (ambiguous_with: dBIC within 2, or a ranking that not every replica
packing agrees on, loop._ambiguity) and the test accepts the hidden mechanism as the cause or as
indistinguishable from it -- and requires the hidden mechanism's OWN fit to carry the gain.

Why 5 stages with 320 kPa held out (measured, validation/README.md): ageing with the
catalogue's activation ratio beta1 = 0.4 does not act below 320 kPa on the replica packings 1-3
(creep strain at 240 kPa unchanged for beta3 5e-7...3e-6; truth packing: z 2.7); with the
earlier 4 stages and 240 kPa held out the held-out row had no ageing in it (RMS z 1.33) and the
test could not pass (it was a strict xfail).

Calibration budget: one rate parameter per candidate (psc_beta1, ageing_beta3; the shape
parameters stay at the catalogue defaults: ``[loop].catalogue_fixed``), on a
response surface whose nodes are DEM runs (tools.validation.dem.surface_nodes: 12 cells over the
calibration range, narrowed for this case to 6 decades: 0.5 decade per cell, linear
interpolation in log10 of the rate; the pre-search evaluates every one of the 13 nodes, and the
calibration z-scores average over all 3 replicas).  Runs are cached on disk under
build/validation_runs/ (deck hash), so a second session re-uses them.

The candidates that act in this deck are the two bond laws; Burgers creep and rolling
resistance need a granular deck: tests/test_hidden_study_ci.py (external truth, periodic cells).
"""
import math
import re

import numpy as np
import pandas as pd
import pytest

from tools import ROOT
from tools.validation import load_case, load_catalogue, run_case, NO_DISCREPANCY
from tools.validation import dem

GAIN_MIN = 0.25           # the held-out RMS z must fall by at least a quarter (stated threshold:
                          # the truth is a packing no replica uses, and the scatter between
                          # 288-sphere packings limits the gain; measured gains in validation/README.md)
TRUTH_SEED = 4            # packing of the 'measured' specimen (replicas use 1..3)
HOUR = 3600.0
TAUS_KPA = [80, 160, 240, 320, 400]
HELD_OUT_KPA = [320]
# hidden rate ranges (log10 uniform), chosen where the effect is visible at these stresses
# without failing the specimen in the first stage
# (with 8 h creep increments a faster rate breaks every activated bond in the first increment:
# the response then saturates and no longer depends on the rate)
HIDDEN = {"bond_stress_corrosion": ("psc_beta1", 1e-8, 1e-7),
          # ageing: the top of the case's range, where ageing is visible on the truth packing
          # (below 5e-7 it is not even a discrepancy: measured with 1e-7...1e-6, drawn 1.8e-7)
          "bond_ageing": ("ageing_beta3", 5e-7, 1e-6)}
BASE = {"G": 1.0e8, "c": 8.0e4, "mu_p": 0.2}

CASE = """
[case]
name = "specimen_{tag}"
title = "bonded specimen {tag}"
deck_template = "mudstone_shear_creep"
simulator = "dem"
replicas = 3
candidates = ["bond_stress_corrosion", "bond_ageing"]

[[datasets]]
id = "creep"
file = "{data}"
test = "creep_stage"
conditions = {{ tau = "tau_kPa", sigma_n = "sigma_n_kPa", duration = "stage_duration_h" }}

[[observables]]
name = "instantaneous_strain"
dataset = "creep"
column = "eps_inst_1"
noise_rel = 0.15
[[observables]]
name = "creep_strain_end"
dataset = "creep"
column = "eps_creep_1"
noise_rel = 0.15
noise_abs = 1.0e-4
[[observables]]
name = "steady_rate"
dataset = "creep"
column = "rate_per_h"
noise_rel = 0.2
noise_abs = 2.0e-7
[[observables]]
name = "time_to_failure"
dataset = "creep"
column = "t_end_h"
noise_rel = 0.1
noise_abs = 0.05

[split]
held_out = [ {{ dataset = "creep", column = "tau_kPa", values = {held} }} ]

[baseline]
switches = {{ bond_model = "psc" }}
fixed = {{ G = {G}, c = {c}, mu_p = {mu_p}, psc_beta1 = 0.0 }}

[loop]
catalogue_fixed = ["psc_beta2", "psc_sigma_a_ratio", "ageing_beta1", "ageing_beta2"]
catalogue_ranges = {{ psc_beta1 = [1.0e-11, 1.0e-5], ageing_beta3 = [1.0e-12, 1.0e-6] }}
ci_replicas = 3
calibration_replicas = 3
presearch_grid = 12
n_presearch = 13
n_starts = 1
max_nfev = 6
bic_threshold = 10.0

[dem]
scale = "ci"
runs = "build/validation_runs"
overrides = {{ contact_law = "hertz", rolling_model = "off", rolling_eta = 0.15, psc_beta2 = 10.0, psc_sigma_a_ratio = 0.3, L = 0.05, creep_cap = 28800.0, load_steps = 2000, hold_steps = 1500 }}
response_surface = {{ cells = 12 }}
jobs = 2
"""

# words that would name a mechanism (checked against the data files)
NEUTRAL_WORDS = ("psc", "ageing", "aging", "corrosion", "hidden", "beta", "burgers", "rolling")

COLUMNS = [("eps_inst_1", "instantaneous_strain", 1.0), ("eps_creep_1", "creep_strain_end", 1.0),
           ("rate_per_h", "steady_rate", HOUR), ("t_end_h", "time_to_failure", 1 / HOUR)]


def hidden_truth(effect, rng, rate=None):
    sw, p = {"bond_model": "psc"}, {**BASE, "psc_beta1": 0.0}
    if effect is not None:
        name, lo, hi = HIDDEN[effect]
        sw = {"bond_model": {"bond_stress_corrosion": "psc", "bond_ageing": "ageing"}[effect]}
        p[name] = rate if rate is not None else 10 ** rng.uniform(math.log10(lo), math.log10(hi))
    return sw, p


def make_synthetic(tmp_path, effect, seed, tag="a", rate=None):
    """Neutral files data_<tag>.csv and case_<tag>.toml; returns (case path, hidden params)."""
    rng = np.random.default_rng(seed)
    sw, hidden = hidden_truth(effect, rng, rate)
    df = pd.DataFrame({"tau_kPa": TAUS_KPA, "sigma_n_kPa": 200, "stage_duration_h": 168})
    for col, _, _ in COLUMNS:
        df[col] = np.nan
    df["seed"], df["source"], df["kind"] = "synthetic", "generated", "measured"
    f = tmp_path / f"data_{tag}.csv"
    df.to_csv(f, index=False)
    case_path = tmp_path / f"case_{tag}.toml"
    case_path.write_text(CASE.format(tag=tag, data=f.name, held=HELD_OUT_KPA,
                                     **BASE))
    case = load_case(case_path)
    truth = dem.simulate_direct(case, sw, hidden, seed=TRUTH_SEED)   # DEM runs, no response surface
    for o in case.observables:
        col, _, to_edge = next(c for c in COLUMNS if c[1] == o.name)
        v = np.asarray(truth[f"creep.{o.name}"], float)
        if o.name == "time_to_failure":      # a stage that did not fail stays censored at its end
            noisy = v * 10 ** rng.normal(0, math.hypot(o.noise_abs, o.noise_rel / math.log(10)), v.size)
            v = np.where(v < 168 * HOUR, np.minimum(noisy, 168 * HOUR), v)
        else:
            v = v + rng.normal(0, 1, v.size) * np.sqrt((o.noise_rel * v) ** 2 + o.noise_abs ** 2)
        df[col] = v * to_edge
    df.to_csv(f, index=False)
    return case_path, hidden


def _neutral(tmp_path, case_path, effect):
    """Nothing in the files names the mechanism: the data carry numbers and neutral provenance
    only, and the case file is the same text for every hidden effect."""
    data = "".join(p.read_text() for p in tmp_path.glob("data_*.csv")).lower()
    for word in NEUTRAL_WORDS:
        assert word not in data, word
    tag = re.search(r'name = "specimen_(\w+)"', case_path.read_text()).group(1)
    assert case_path.read_text() == CASE.format(tag=tag, data=f"data_{tag}.csv", held=HELD_OUT_KPA,
                                                **BASE)


def _run(case_path):
    return run_case(load_case(case_path), dem.simulate)


def _surface_is_dem(res):
    """Every evaluation the loop made went through DEM runs (memo of dem._direct)."""
    assert dem.CALLS and all(c["runs"] for c in dem.CALLS)


@pytest.mark.slow
@pytest.mark.parametrize("effect", ["bond_stress_corrosion", "bond_ageing"])
def test_dem_loop_names_hidden_effect(tmp_path, effect):
    case_path, hidden = make_synthetic(tmp_path, effect, seed=11 + list(HIDDEN).index(effect))
    _neutral(tmp_path, case_path, effect)
    res = _run(case_path)
    _surface_is_dem(res)
    v = res["verdict"]
    assert v["discrepancy"], res["baseline"]["signature_calibration"]
    named = [v["cause"]] + v["ambiguous_with"]
    assert effect in named, (v, {k: c.get("delta_bic") for k, c in res["candidates"].items()})
    assert v["gain"] >= GAIN_MIN, v
    # the hidden mechanism's own fit carries the gain too (not only the candidate ranked first)
    own = res["candidates"][effect]
    base = res["baseline"]["rms_z"]
    assert (base - own["rms_z"]) / base >= GAIN_MIN, (base, own["rms_z"])
    # the rate found is not the calibration floor (the gain comes from the mechanism acting)
    name, lo, hi = HIDDEN[effect]
    spec = load_case(case_path).candidates[list(HIDDEN).index(effect)].params[name]
    assert res["candidates"][effect]["params"][name] > spec.vmin * 10


@pytest.mark.slow
def test_dem_no_effect_control(tmp_path):
    case_path, _ = make_synthetic(tmp_path, None, seed=5)
    _neutral(tmp_path, case_path, None)
    res = _run(case_path)
    assert res["baseline"]["signature_calibration"] == [NO_DISCREPANCY], res["baseline"]["details_calibration"]
    assert res["baseline"]["signature_held_out"] == [NO_DISCREPANCY], res["baseline"]["details_held_out"]
    assert res["verdict"]["cause"] is None and res["verdict"]["statement"] == NO_DISCREPANCY


@pytest.mark.slow
def test_dem_hidden_rate_far_from_default_start(tmp_path):
    """PSC with beta1 ~ 100 x the catalogue's calibration start (1e-9 1/s)."""
    start = load_catalogue()["bond_stress_corrosion"].params["psc_beta1"].default
    rate = 10 ** 2.0 * start * 10 ** np.random.default_rng(31).uniform(-0.1, 0.1)
    case_path, hidden = make_synthetic(tmp_path, "bond_stress_corrosion", seed=31, tag="b", rate=rate)
    assert hidden["psc_beta1"] > 50 * start
    _neutral(tmp_path, case_path, "bond_stress_corrosion")
    res = _run(case_path)
    assert "bond_stress_corrosion" in [res["verdict"]["cause"]] + res["verdict"]["ambiguous_with"], res["verdict"]
    assert res["verdict"]["gain"] >= GAIN_MIN
    got = res["candidates"]["bond_stress_corrosion"]["params"]["psc_beta1"]
    assert abs(math.log10(got / hidden["psc_beta1"])) < 1.0, (got, hidden)
