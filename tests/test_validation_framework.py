"""Validation framework: schema errors before any simulation, datasets, report, CLI."""
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from tools import ROOT
from tools.validation import load_case, load_catalogue, load_dataset, run_case, SchemaError, DatasetError
from tools.validation import surrogate
from tools.validation.cli import main_validate
from tools.validation.report import write_report

CASES = ROOT / "validation" / "cases"
DATA = ROOT / "validation" / "data"


def test_every_dataset_loads_with_units_and_provenance():
    files = sorted(DATA.glob("*.csv"))
    assert len(files) >= 15
    for f in files:
        ds = load_dataset(f)
        assert (f.with_name(f.stem + ".meta.json")).exists()
        for col, unit in ds.units.items():
            if col not in ("seed", "source", "kind", "note", "status") and col in ds.meta.get("columns", {}):
                assert "unit" in ds.meta["columns"][col]
        for i in range(len(ds)):
            prov = ds.provenance(i)
            assert prov["seed"] and prov["source"] and prov["kind"]


def test_withheld_values_are_null():
    ds = load_dataset(DATA / "mudstone_creep_stages.csv")
    st = ds.status()
    w = st == "withheld"
    assert w.sum() == 2
    for col in ("decel_duration_h", "creep_strain_after_decel_1", "creep_share_1"):
        assert all(v != v for v in ds.si(col)[w])          # NaN
    assert list(ds.si("creep_strain_after_decel_1")[:2]) == [8.95e-4, 40.91e-4]
    assert list(ds.si("decel_duration_h")[:2]) == [40 * 3600.0, 90 * 3600.0]


def _copy_example(tmp_path):
    for f in CASES.glob("example_user_*"):
        shutil.copy(f, tmp_path / f.name)
    return tmp_path / "example_user_case.toml"


def test_example_case_loads():
    case = load_case(CASES / "example_user_case.toml")
    assert case.simulator == "surrogate" and len(case.candidates) == 5
    assert case.datasets["creep"].held_out.sum() == 1


def test_seed000_case_loads_with_its_dem_deck_template():
    case = load_case(CASES / "mudstone_shear_creep.toml")
    assert case.simulator == "dem"
    assert {c.name for c in case.candidates} == {"bond_stress_corrosion", "bond_ageing"}
    case = load_case(CASES / "mudstone_shear_creep.toml", simulator="surrogate")
    assert case.datasets["creep"].held_out.sum() == 3


def _case_with_missing_template(tmp_path):
    src = (CASES / "mudstone_shear_creep.toml").read_text()
    assert 'deck_template = "mudstone_shear_creep"' in src
    tmp_path.mkdir(parents=True, exist_ok=True)
    p = tmp_path / "mudstone_shear_creep.toml"
    p.write_text(src.replace('deck_template = "mudstone_shear_creep"',
                             'deck_template = "no_such_template"')
                 .replace('file = "../data/', f'file = "{CASES.parent / "data"}/'))
    return p


def test_case_with_a_missing_deck_template_is_a_schema_error(tmp_path):
    with pytest.raises(SchemaError) as e:
        load_case(_case_with_missing_template(tmp_path))
    assert "mudstone_shear_creep.toml" in str(e.value) and "case.deck_template" in str(e.value)


def test_dataset_without_units_is_a_schema_error(tmp_path):
    case = _copy_example(tmp_path)
    (tmp_path / "example_user_shear.meta.json").unlink()
    (tmp_path / "example_user_shear.csv").write_text(
        "sigma_n,tau_peak_kPa,seed,source,kind\n100,340,x,y,measured\n")
    with pytest.raises(SchemaError) as e:
        load_case(case)
    assert "datasets[1].file" in str(e.value) and "'sigma_n' has no unit" in str(e.value)


def test_dataset_without_provenance_is_a_schema_error(tmp_path):
    case = _copy_example(tmp_path)
    (tmp_path / "example_user_shear.csv").write_text("sigma_n_kPa,tau_peak_kPa\n100,340\n")
    with pytest.raises(SchemaError) as e:
        load_case(case)
    assert "example_user_case.toml: datasets[1].file" in str(e.value) and "provenance" in str(e.value)


def test_unknown_observable_is_a_schema_error(tmp_path):
    case = _copy_example(tmp_path)
    case.write_text(case.read_text().replace('name = "tau_peak"', 'name = "tau_peek"'))
    with pytest.raises(SchemaError) as e:
        load_case(case)
    assert "observables[3].name" in str(e.value) and "tau_peek" in str(e.value)


def test_candidate_switch_not_declared_is_a_schema_error(tmp_path):
    case = _copy_example(tmp_path)
    cat = (ROOT / "validation" / "catalogue.toml").read_text().replace(
        'switches = { boundary = "flexible" }', 'switches = { membrane = "shell" }')
    (tmp_path / "cat.toml").write_text(cat)
    case.write_text(case.read_text().replace('# catalogue = "../catalogue.toml"', 'catalogue = "cat.toml"'))
    with pytest.raises(SchemaError) as e:
        load_case(case)
    assert "candidates.boundary_type.switches" in str(e.value) and "membrane" in str(e.value)


def test_dataset_kind_must_be_known(tmp_path):
    (tmp_path / "d.csv").write_text("x_kPa,seed,source,kind\n1,a,b,guessed\n")
    with pytest.raises(DatasetError):
        load_dataset(tmp_path / "d.csv")


def test_catalogue_has_the_required_candidates():
    cat = load_catalogue()
    for name in ("burgers_contact_creep", "rolling_resistance", "bond_stress_corrosion",
                 "bond_ageing", "bond_creep", "boundary_type"):
        c = cat[name]
        assert c.switches and c.signature and c.params
        for p in c.params.values():
            assert p.vmin <= p.default <= p.vmax


def test_cli_check_and_run_write_report(tmp_path, capsys):
    out = tmp_path / "report"
    assert main_validate(["--case", str(CASES / "example_user_case.toml"), "--check"]) == 0
    assert main_validate(["--case", str(_case_with_missing_template(tmp_path / "bad"))]) == 2
    assert main_validate(["--case", str(CASES / "example_user_case.toml"), "--out", str(out)]) == 0
    res = json.loads((out / "results.json").read_text())
    assert res[0]["simulator"] == "surrogate"
    # the shipped example's generating mechanism and parameters are recorded nowhere, so its
    # verdict is not asserted here (see test_cli_names_the_mechanism_that_made_the_data)
    assert res[0]["verdict"]["cause"] in [None, *res[0]["candidates"]]
    md = (out / "example_user_case.md").read_text()
    assert "SURROGATE" in md
    assert len(list(out.glob("*.png"))) == 4 and (out / "index.md").exists()


# truth of the regenerated example data: recorded here, next to the assertion that uses it
TRUTH_PARAMS = {"G": 1.25e8, "c": 2.9e5, "mu_p": 0.5, "Ck": 3.8e7, "Cm": 2.0e11}
TRUTH_NOISE = 0.02          # relative, below the case's noise_rel (0.05-0.1)


def _regenerate_example(tmp_path, switches):
    """The worked example's CSVs rewritten with values made by the surrogate with `switches`
    (TRUTH_PARAMS, replica seed 1, 2 % seeded noise, 3 significant digits as in the file)."""
    import numpy as np
    import pandas as pd
    tmp_path.mkdir(parents=True, exist_ok=True)
    path = _copy_example(tmp_path)
    case = load_case(path)
    sim = surrogate.simulate(case, switches, TRUTH_PARAMS, seed=1)
    rng = np.random.default_rng(20261218)
    for ds_id, ds in case.datasets.items():
        raw = pd.read_csv(ds.data.path)
        for o in case.observables:
            if o.dataset != ds_id:
                continue
            v = sim[f"{ds_id}.{o.name}"]
            if o.name != "time_to_failure":          # no failure: the stage duration, exact
                v = v * np.exp(rng.normal(0.0, TRUTH_NOISE, len(v)))
            raw[o.column] = [float(f"{x / {'kPa': 1e3, 'h': 3600.0}.get(ds.data.units[o.column], 1.0):.3g}")
                             for x in v]
        raw["source"] = f"tests/test_validation_framework.py: surrogate {switches or 'baseline'}"
        raw.to_csv(ds.data.path, index=False)
    return path


@pytest.mark.parametrize("switches,cause", [({"tangential_model": "burgers"}, "burgers_contact_creep"),
                                            ({}, None)], ids=["burgers", "no_effect"])
def test_cli_names_the_mechanism_that_made_the_data(tmp_path, switches, cause):
    """The example case on data whose generating mechanism is known: Burgers contact creep is
    named when it made the data, and nothing is named when the baseline made it (control)."""
    case = _regenerate_example(tmp_path / "case", switches)
    out = tmp_path / "report"
    assert main_validate(["--case", str(case), "--out", str(out)]) == 0
    res = json.loads((out / "results.json").read_text())[0]
    assert res["verdict"]["cause"] == cause, res["verdict"]


def test_blind_points_reported_as_predictions(tmp_path):
    case = load_case(CASES / "mudstone_shear_creep.toml", simulator="surrogate")
    case.loop.update({"n_presearch": 8, "n_starts": 1, "max_nfev": 30})
    case.candidates = [c for c in case.candidates if c.name == "bond_stress_corrosion"]
    res = run_case(case, surrogate.simulate)
    assert res["compare_on"] == "calibration" and res["blind_points"] == 9
    write_report([res], tmp_path)
    assert "Blind predictions" in (tmp_path / "mudstone_shear_creep.md").read_text()


def test_dem_quick_deck_gets_mechanical_switches_but_no_degradation_law():
    """The quick-shear deck of the DEM adaptor: contact law and rolling switches reach it (a
    candidate that changes the mechanics must change the quick shear too), the bond degradation
    parameters do not (no creep time), and psc/ageing run as the plain parallel bond."""
    from tools.validation import dem
    ov = dem._overrides(dem.QUICK, {"bond_model": "psc", "rolling_model": "iwashita_oda"},
                        {"G": 8e8, "c": 5e4, "psc_beta1": 1e-7, "rolling_eta": 0.08}, seed=1,
                        mechanical_only=True, deck={"contact_law": "linear", "L": 0.05})
    assert ov["contact_law"] == "linear" and ov["rolling_model"] == "iwashita_oda"
    assert ov["rolling_eta"] == 0.08 and ov["G"] == 8e8 and ov["L"] == 0.05
    assert ov["bond_model"] == "parallel" and "psc_beta1" not in ov
    with pytest.raises(KeyError, match="does not declare 'no_such_key'"):
        dem._overrides(dem.QUICK, {}, {"no_such_key": 1.0}, seed=1, mechanical_only=True)


def test_ambiguity_margin_and_replica_ranking():
    """A runner-up is 'not distinguishable' when its dBIC is within the margin, or when it also
    explains the discrepancy and fits some replica packing at least as well as the best one."""
    from tools.validation.loop import DEFAULT_LOOP, _ambiguity
    best = {"delta_bic": -40.0, "rms_z_replicas": [1.0, 1.2, 1.1]}
    near = {"delta_bic": -39.0, "rms_z_replicas": [3.0, 3.0, 3.0]}       # margin rule
    packing = {"delta_bic": -30.0, "rms_z_replicas": [1.5, 1.1, 2.0]}    # wins replica 2
    clear = {"delta_bic": -30.0, "rms_z_replicas": [1.5, 1.3, 2.0]}      # loses every replica
    weak = {"delta_bic": -5.0, "rms_z_replicas": [0.9, 0.9, 0.9]}        # explains nothing
    names = {id(near): "near", id(packing): "packing", id(clear): "clear", id(weak): "weak"}
    out = _ambiguity(best, [near, packing, clear, weak], names, DEFAULT_LOOP)
    assert set(out) == {"near", "packing"}
    assert "replica 2" in out["packing"] and "dBIC within" in out["near"]
    # one replica: the ranking rule has nothing to compare
    one = {"delta_bic": -30.0, "rms_z_replicas": [0.5]}
    assert _ambiguity({"delta_bic": -40.0, "rms_z_replicas": [1.0]}, [one], {id(one): "one"},
                      DEFAULT_LOOP) == {}


def test_presearch_covers_every_surface_node_when_the_budget_allows():
    """presearch_grid = g and n_presearch >= (g+1)^d: every node of the grid is evaluated once."""
    import numpy as np
    from tools.validation import loop as L
    from tools.validation.schema import ParamSpec
    case = load_case(ROOT / "validation/cases/example_user_case.toml")
    seen = []

    def sim(case_, switches, params, seed):
        seen.append(round(params["x"], 12))
        out = {}
        for m in L.measured(case_):
            out[m.key] = np.zeros_like(m.values)
        return out

    spec = ParamSpec(name="x", default=0.5, vmin=0.0, vmax=1.0, scale="linear", unit="1", doc="")
    opts = {**L.DEFAULT_LOOP, "presearch_grid": 4, "n_presearch": 5, "max_nfev": 1, "n_starts": 1}
    L.calibrate(case, sim, {}, {}, {"x": spec}, [1], opts)
    assert {0.0, 0.25, 0.5, 0.75, 1.0} <= set(seen)


def test_catalogue_values_set_start_and_held_values(tmp_path):
    """[loop].catalogue_values = {p = v}: the candidate's p starts at (or, with catalogue_fixed,
    is held at) v; an unknown name, a non-number or a value outside the range is a schema error
    naming the field."""
    case = _copy_example(tmp_path)
    base = case.read_text()
    case.write_text(base.replace("[loop]\n", '[loop]\ncatalogue_fixed = ["psc_beta2"]\n'
                                 'catalogue_values = { psc_beta2 = 15.0, psc_beta1 = 3.0e-6 }\n'))
    c = load_case(case)
    psc = next(cd for cd in c.candidates if cd.name == "bond_stress_corrosion")
    assert psc.params["psc_beta2"].default == 15.0 and not psc.params["psc_beta2"].calibrate
    assert psc.params["psc_beta1"].default == 3.0e-6 and psc.params["psc_beta1"].calibrate
    for bad, msg in [("psc_beta9 = 1.0", "not a parameter"), ('psc_beta2 = "x"', "must be a number"),
                     ("psc_beta2 = 1000.0", "outside the range")]:
        case.write_text(base.replace("[loop]\n", f"[loop]\ncatalogue_values = {{ {bad} }}\n"))
        with pytest.raises(SchemaError) as e:
            load_case(case)
        assert "loop.catalogue_values." in str(e.value) and msg in str(e.value), str(e.value)


@pytest.mark.parametrize("path", sorted(CASES.glob("*.toml")), ids=lambda p: p.stem)
def test_every_shipped_case_passes_the_schema_check(path):
    """Every case make validate runs (and the worked example) loads: data with units and
    provenance, observables, deck switches and parameters, loop options -- no simulation."""
    case = load_case(path)
    assert case.candidates and case.observables


def test_a_case_can_leave_the_default_list_and_the_key_is_checked(tmp_path):
    """[case].in_default_list = false keeps a long study out of a bare `make validate` (it runs
    when named); anything but a boolean is a schema error naming the key."""
    from tools.validation.cli import in_default_list
    assert not in_default_list(CASES / "mudstone_stage_pattern.toml")
    assert in_default_list(CASES / "mudstone_shear_creep_box100.toml")
    for f in CASES.glob("example_user_*"):
        shutil.copy(f, tmp_path / f.name)
    text = (tmp_path / "example_user_case.toml").read_text()
    bad = tmp_path / "example_user_case.toml"
    bad.write_text(text.replace("[case]\n", '[case]\nin_default_list = "no"\n', 1))
    assert in_default_list(bad)           # not `false`: it stays listed, and its error is reported
    with pytest.raises(SchemaError) as e:
        load_case(bad)
    assert "case.in_default_list" in str(e.value) and "true or false" in str(e.value)


def test_verify_fitted_judges_candidates_on_direct_runs_not_the_surface(tmp_path):
    """[loop].verify_fitted: every prediction at a fitted point comes from the simulator's direct
    runs (``simulate.direct``), the surface's is kept beside it. A fake surface that is off by a
    factor 3 in every observable: without verification the loop scores the surface, with it the
    direct runs (here the surrogate itself), and the chi2 differ accordingly."""
    case = load_case(CASES / "mudstone_shear_creep.toml", simulator="surrogate")
    case.loop.update({"n_presearch": 4, "n_starts": 1, "max_nfev": 10})
    case.candidates = [c for c in case.candidates if c.name == "bond_stress_corrosion"]

    def surface(case_, sw, p, seed):
        out = surrogate.simulate(case_, sw, p, seed)
        return {k: 3.0 * np.asarray(v, float) for k, v in out.items()}
    surface.direct = surrogate.simulate
    plain = run_case(case, surface)
    case.loop["verify_fitted"] = True
    checked = run_case(case, surface)
    a, b = plain["candidates"]["bond_stress_corrosion"], checked["candidates"]["bond_stress_corrosion"]
    assert "verified" not in a and b["verified"] and checked["verified_fitted"]
    key = next(k for k in b["prediction"] if np.any(np.asarray(b["prediction"][k]) != 0))
    assert b["prediction_surface"][key] != b["prediction"][key]
    # the verified prediction is the direct runs' own: the surrogate at the fitted point
    seeds = checked["replicas"]
    want = np.mean([surrogate.simulate(case, {**case.baseline_switches, **case.candidates[0].switches},
                                       {**checked["baseline"]["params"], **b["params"]}, s)[key] for s in seeds], axis=0)
    assert np.allclose(b["prediction"][key], want)
    assert a["ic"]["chi2"] != b["ic"]["chi2"]


def test_unknown_loop_key_is_an_error_naming_it(tmp_path):
    for f in CASES.glob("example_user_*"):
        shutil.copy(f, tmp_path / f.name)
    case = tmp_path / "example_user_case.toml"
    text = case.read_text()
    assert "[loop]" in text
    case.write_text(text.replace("[loop]\n", "[loop]\nverify_fited = true\n", 1))
    with pytest.raises(SchemaError) as e:
        load_case(case)
    assert "loop.verify_fited" in str(e.value) and "unknown key" in str(e.value) and "verify_fitted" in str(e.value)
    case.write_text(text.replace("[loop]\n", '[loop]\nverify_fitted = "yes"\n', 1))
    with pytest.raises(SchemaError) as e:
        load_case(case)
    assert "loop.verify_fitted" in str(e.value) and "true or false" in str(e.value)
