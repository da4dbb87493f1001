"""Hidden-effect tests of the validation loop on the granular triaxial DEM decks (seed 003 family).

The two candidates that cannot act in the bonded shear box (tests/test_hidden_effects_dem.py):
**rolling resistance** and **Burgers contact creep** are hidden, in turn, in synthetic 'measured'
data made by the DEM model itself (templates/sand_triaxial and sand_triaxial_creep on a
specimen_cylinder restart): the hidden parameter is drawn from a seeded RNG, the 'measured'
specimen is a packing no replica uses (TRUTH_SEED), Gaussian measurement noise is added, and
the files are neutrally named (data_<tag>.csv, case_<tag>.toml; the neutrality check of
tests/test_hidden_effects_dem.py). The loop gets the data, the case (baseline + both candidates:
the same candidate list in both tests) and the catalogue; it must name the hidden mechanism and
show a held-out gain of at least GAIN_MIN.

* Shearing data (drained triaxial at sigma3 = 200 / 400 kPa, 400 kPa held out; observable
  phi_peak = max asin(q / (q + 2 sigma3)), tools.validation.observables): baseline Hertz-Mindlin
  contacts without rolling resistance; hidden rolling resistance (iwashita_oda, eta drawn
  uniformly in ETA_RANGE; Jn at Table 1's 0.8). Burgers creep cannot act in a shearing run (the
  adaptor drops its switches there, dem.CREEP_ONLY): the loop must find that it explains nothing.
* Creep data (shear to q = 300 / 500 kPa at sigma3 = 400 kPa, then N_CREEP creep steps at
  constant q on the creep clock; 500 kPa held out; observables instantaneous strain and creep
  strain at the end of the record): baseline Hertz-Mindlin with rolling resistance at Table 1's
  eta = 0.15 (seed 003's model without contact creep); hidden Burgers contacts (seed 003 Eq 3-8),
  the Maxwell dashpot Cm drawn log-uniformly in CM_RANGE, Ck at Table 1's 3.8e7 N s/m (held fixed
  in the loop: catalogue_fixed). Measured (validation/README.md): in this deck the Kelvin element
  is fully developed within the record for every Ck in [1e5, 1e11] N s/m (creep strain the same
  to 2 %), so Ck is not identifiable from these data; the Maxwell flow (proportional to 1/Cm) is.
  Rolling resistance (eta re-calibrated) competes: it changes the strain at load application and
  the settling.

Budget (CI, cold cache; stated, measured in validation/README.md): tiny specimens (N_PARTICLES
spheres in the CI cylinder D 24.5 x 49 mm), short schedules (N_HOLD hold steps, shearing to
EPS_END, N_CREEP creep steps), 2 replicas, a response surface of DEM runs with few cells over a
narrowed range, 2 pre-search points on the nodes, 3 least-squares evaluations, 2 DEM runs at once
([dem].jobs). Runs are cached under build/validation_runs/ (deck hash).
"""
import math
import re

import numpy as np
import pandas as pd
import pytest

from tools.validation import load_case, run_case
from tools.validation import dem

from test_hidden_effects_dem import NEUTRAL_WORDS

GAIN_MIN = 0.5            # held-out RMS z must at least halve: both effects are large against the
                          # noise here (measured gains in validation/README.md)
TRUTH_SEED = 3            # packing of the 'measured' specimen (replicas use 1 and 2)
N_PARTICLES = 250         # spheres of the specimen_cylinder restart (every run of both tests)
N_HOLD = 1000             # isotropic hold steps before shearing (template default 2000)
EPS_END = 0.04            # shearing runs stop at 4 % axial strain
N_CREEP = 3000            # creep steps at constant q
ETA_RANGE = (0.08, 0.30)  # hidden rolling coefficient eta (uniform; Table 1: 0.15)
CM_RANGE = (1.0e8, 1.0e9)  # hidden Maxwell dashpot Cm, N s/m (log-uniform; Table 1: 3.8e8)
SIGMA3_KPA, SIGMA3_HELD = [200, 400], [400]
Q_KPA, Q_HELD = [300, 500], [500]

COMMON = """
[loop]
bic_threshold = 10.0
ci_replicas = 2
n_presearch = 2
n_starts = 1
max_nfev = 3
catalogue_fixed = ["Ck"]
catalogue_ranges = {{ eta_r = [0.0, 0.4], Cm = [1.0e6, 1.0e12] }}
presearch_grid = {cells}

[dem]
scale = "ci"
runs = "build/validation_runs"
specimen = {{ n_particles = {n} }}
overrides = {{ {overrides} }}
response_surface = {{ cells = {cells} }}
jobs = 2
"""

SHEAR_CASE = """
[case]
name = "specimen_{tag}"
title = "granular specimen {tag}"
deck_template = "sand_triaxial"
simulator = "dem"
replicas = 2
candidates = ["rolling_resistance", "burgers_contact_creep"]

[[datasets]]
id = "shear"
file = "{data}"
test = "triaxial_shear"
conditions = {{ sigma3 = "sigma3_kPa" }}

[[observables]]
name = "phi_peak"
dataset = "shear"
column = "phi_peak_deg"
noise_rel = 0.02
noise_abs = 0.5

[split]
held_out = [ {{ dataset = "shear", column = "sigma3_kPa", values = {held} }} ]

[baseline]
switches = {{ tangential_model = "mindlin", rolling_model = "off" }}
fixed = {{}}
""" + COMMON

CREEP_CASE = """
[case]
name = "specimen_{tag}"
title = "granular specimen {tag}"
deck_template = "sand_triaxial_creep"
simulator = "dem"
replicas = 2
candidates = ["rolling_resistance", "burgers_contact_creep"]

[[datasets]]
id = "creep"
file = "{data}"
test = "creep_stage"
conditions = {{ q = "q_kPa", sigma3 = "sigma3_kPa" }}

[[observables]]
name = "instantaneous_strain"
dataset = "creep"
column = "eps_inst_1"
noise_rel = 0.1
noise_abs = 1.0e-4
[[observables]]
name = "creep_strain_end"
dataset = "creep"
column = "eps_creep_1"
noise_rel = 0.1
noise_abs = 1.0e-4

[split]
held_out = [ {{ dataset = "creep", column = "q_kPa", values = {held} }} ]

[baseline]
switches = {{ tangential_model = "mindlin", rolling_model = "iwashita_oda" }}
fixed = {{}}
""" + COMMON

FAMILIES = {
    # effect: (case text, held-out values, cells, deck overrides, rows, columns (col, observable))
    "rolling_resistance": (SHEAR_CASE, SIGMA3_HELD, 4, f"eps_end = {EPS_END}, n_hold = {N_HOLD}",
                           {"sigma3_kPa": SIGMA3_KPA}, [("phi_peak_deg", "phi_peak")]),
    "burgers_contact_creep": (CREEP_CASE, Q_HELD, 6, f"n_creep = {N_CREEP}, n_hold = {N_HOLD}",
                              {"q_kPa": Q_KPA, "sigma3_kPa": 400},
                              [("eps_inst_1", "instantaneous_strain"), ("eps_creep_1", "creep_strain_end")]),
}


def case_text(effect, tag):
    text, held, cells, ov, _, _ = FAMILIES[effect]
    return text.format(tag=tag, data=f"data_{tag}.csv", held=held, cells=cells, n=N_PARTICLES,
                       overrides=ov)


def hidden_truth(effect, rng):
    """Switches and parameters of the DEM truth (the catalogue's names; dem.ALIASES maps them)."""
    if effect == "rolling_resistance":
        return {"tangential_model": "mindlin", "rolling_model": "iwashita_oda"}, \
            {"eta_r": float(rng.uniform(*ETA_RANGE))}
    lo, hi = (math.log10(v) for v in CM_RANGE)
    return {"tangential_model": "burgers", "rolling_model": "iwashita_oda"}, \
        {"Cm": float(10 ** rng.uniform(lo, hi))}


def make_synthetic(tmp_path, effect, seed, tag="a"):
    """Neutral files data_<tag>.csv and case_<tag>.toml; returns (case path, hidden params)."""
    rng = np.random.default_rng(seed)
    sw, hidden = hidden_truth(effect, rng)
    _, _, _, _, rows, cols = FAMILIES[effect]
    df = pd.DataFrame(rows)
    for col, _ in cols:
        df[col] = np.nan
    df["seed"], df["source"], df["kind"] = "synthetic", "generated", "measured"
    f = tmp_path / f"data_{tag}.csv"
    df.to_csv(f, index=False)
    case_path = tmp_path / f"case_{tag}.toml"
    case_path.write_text(case_text(effect, tag))
    case = load_case(case_path)
    truth = dem.simulate_direct(case, sw, hidden, seed=TRUTH_SEED)    # DEM runs, no surface
    for o in case.observables:
        col = next(c for c, name in cols if name == o.name)
        v = np.asarray(truth[f"{o.dataset}.{o.name}"], float)
        if o.name == "phi_peak":
            v = np.degrees(v)                # the data column is in deg (SI: rad)
            sig = np.sqrt((o.noise_rel * v) ** 2 + o.noise_abs ** 2)
        else:
            sig = np.sqrt((o.noise_rel * v) ** 2 + o.noise_abs ** 2)
        df[col] = v + rng.normal(0, 1, v.size) * sig
    df.to_csv(f, index=False)
    return case_path, hidden


def _neutral(tmp_path, case_path, effect):
    """Nothing in the data names a mechanism; the case text is the family's, whatever is hidden."""
    data = "".join(p.read_text() for p in tmp_path.glob("data_*.csv")).lower()
    for word in NEUTRAL_WORDS + ("eta", "ck", "kelvin", "maxwell", "viscous"):
        assert word not in data, word
    tag = re.search(r'name = "specimen_(\w+)"', case_path.read_text()).group(1)
    assert case_path.read_text() == case_text(effect, tag)
    assert "rolling_resistance" in case_path.read_text() and "burgers_contact_creep" in case_path.read_text()


@pytest.mark.slow
@pytest.mark.parametrize("effect", ["rolling_resistance", "burgers_contact_creep"])
def test_dem_triaxial_names_hidden_effect(tmp_path, effect):
    case_path, hidden = make_synthetic(tmp_path, effect, seed=41 + list(FAMILIES).index(effect))
    _neutral(tmp_path, case_path, effect)
    n_calls = len(dem.CALLS)
    res = run_case(load_case(case_path), dem.simulate)
    assert len(dem.CALLS) > n_calls and all(c["runs"] for c in dem.CALLS[n_calls:])   # DEM runs
    v = res["verdict"]
    assert v["discrepancy"], res["baseline"]["details_calibration"]
    assert v["cause"] == effect, (v, {k: c.get("delta_bic") for k, c in res["candidates"].items()})
    assert v["gain"] >= GAIN_MIN, v
    other = next(k for k in FAMILIES if k != effect)
    assert res["candidates"][other]["delta_bic"] > v["delta_bic"] + 10.0, res["candidates"][other]
    (name, val), = hidden.items()
    got = res["candidates"][effect]["params"][name]
    if effect == "rolling_resistance":       # eta recovered (the surface is linear per 0.1 cell)
        assert abs(got - val) < 0.1, (got, hidden)
    else:                                    # Cm recovered within a decade (one surface cell)
        assert abs(math.log10(got / val)) < 1.0, (got, hidden)
