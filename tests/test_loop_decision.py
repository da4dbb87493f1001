"""When the loop may name a cause: reachable dBIC, minimum effect, gains in the data's units.

A fake simulator (no DEM, no surrogate physics) returns each measured value times a factor chosen
per row and per candidate, so the z-scores, hence dBIC and the RMS-z gain, follow from the case's
own noise model by hand. Parameters have no effect on it: calibration is trivial and the decision
rules are what is tested.
"""
import math
from pathlib import Path

import numpy as np
import pytest

from tools.validation import load_case, run_case
from tools.validation import loop as L

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "validation" / "cases" / "example_user_case.toml"


def _fake(factors):
    """factors(switches, m) -> per-row multiplicative factor array for measured observable m."""
    def simulate(case, switches, params, seed):
        out = {}
        for m in L.measured(case):
            v = np.where(np.isfinite(m.values), m.values, 1.0)
            out[m.key] = v * factors(switches, m)
        return out
    return simulate


def _case(**loop):
    c = load_case(EXAMPLE, simulator="surrogate")
    c.loop.update({"n_presearch": 0, "n_starts": 0, "max_nfev": 2, **loop})
    c.candidates = [x for x in c.candidates if x.name == "burgers_contact_creep"]
    return c


def test_required_chi2_is_threshold_plus_bic_penalty():
    assert L.required_chi2(1, 3, 10.0) == 10.0                # ln 1 = 0: no penalty at all
    assert L.required_chi2(8, 2, 10.0) == pytest.approx(10.0 + 2 * math.log(8))


def test_design_reports_the_misfit_a_split_demands():
    d = L.design(_case())
    n = d["n"]
    assert d["compare_on"] == "held_out" and n > 0
    need = d["candidates"]["burgers_contact_creep"]
    assert need["k"] == 2
    assert need["required_chi2"] == pytest.approx(10.0 + 2 * math.log(n))
    assert need["required_rms_z"] == pytest.approx(math.sqrt(need["required_chi2"] / n))


def test_undecidable_reason_only_when_no_candidate_can_reach_the_threshold():
    # one held-out point, baseline chi2 5.6 (the case): -5.6 + k ln 1 > -10 for any k
    assert "cannot decide" in L._undecidable_reason(5.6, 1, {"a": 1, "b": 3}, 10.0, "held_out")
    assert L._undecidable_reason(12.0, 1, {"a": 1}, 10.0, "held_out") is None
    # the penalty k ln n can make an otherwise large misfit unreachable
    assert L._undecidable_reason(12.0, 20, {"a": 1}, 10.0, "held_out") is not None


def test_misfit_only_on_calibration_rows_is_reported_undecidable_and_candidates_skipped():
    # baseline 30 % off on calibration rows (significant) but only 1 % off on the held-out rows
    sim = _fake(lambda sw, m: np.where(m.held_out, 1.01, 1.3) if "tangential_model" not in sw
                or sw["tangential_model"] != "burgers" else np.ones_like(m.values))
    res = run_case(_case(), sim)
    v = res["verdict"]
    assert v["discrepancy"] and v.get("undecidable") and v["cause"] is None
    assert "cannot decide" in v["statement"]
    assert "skipped" in res["candidates"]["burgers_contact_creep"]


@pytest.mark.parametrize("f_cand, named", [(1.45, False), (1.02, True)])
def test_cause_named_only_with_the_minimum_effect(f_cand, named):
    # baseline 50 % off everywhere; the candidate removes 10 % (f 1.45) or 96 % (f 1.02) of it
    def factors(sw, m):
        burg = sw.get("tangential_model") == "burgers"
        return np.full(m.values.shape, f_cand if burg else 1.5)
    res = run_case(_case(), _fake(factors))
    v = res["verdict"]
    c = res["candidates"]["burgers_contact_creep"]
    assert c["delta_bic"] < -10.0                    # the IC alone would name it in both cases
    if named:
        assert v["cause"] == "burgers_contact_creep" and v["gain"] >= 0.30
    else:
        assert v["cause"] is None and v.get("below_min_gain")
        assert 0 < v["gain"] < 0.30 and "minimum effect 30 %" in v["statement"]
    # the gain in the data's units: per compared row, |candidate - measured| vs |baseline - measured|
    rows = v["per_condition"]
    assert rows and all(r["error_after"] < r["error_before"] or r["error_before"] == 0 for r in rows)
    lin = [r for r in rows if res["observables"][r["key"]]["space"] == "linear" and r["measured"] != 0]
    for r in lin:
        assert r["error_before"] == pytest.approx(0.5 * abs(r["measured"]), rel=1e-9)
        assert r["error_after"] == pytest.approx((f_cand - 1) * abs(r["measured"]), rel=1e-9)


def test_a_users_case_writes_only_into_its_own_folder(tmp_path, capsys):
    import shutil
    from tools.validation.cli import main_validate
    for f in (ROOT / "validation" / "cases").glob("example_user_*"):
        shutil.copy(f, tmp_path / f.name)
    case = tmp_path / "example_user_case.toml"
    assert main_validate(["--case", str(case), "--check"]) == 0
    out = capsys.readouterr().out
    assert "reachable only if the baseline misses by chi2 >" in out
    assert main_validate(["--case", str(case), "--simulator", "surrogate"]) == 0
    assert (tmp_path / "report" / "example_user_case" / "index.md").exists()
    md = (tmp_path / "report" / "example_user_case" / "example_user_case.md").read_text()
    assert md.index("## Answer") < md.index("## Verdict")
