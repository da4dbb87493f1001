"""Cross-validation by condition ([loop].split = "by_condition"): every condition of a dataset is
held out in turn, predicted by a fit that did not see it; the gain is taken on those predictions,
the information criterion over all points. Fake simulator (no DEM): values = measured x factor."""
from pathlib import Path

import numpy as np
import pytest

from tools.validation import load_case, run_case
from tools.validation import loop as L

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "validation" / "cases" / "example_user_case.toml"


def _case(**loop):
    c = load_case(EXAMPLE, simulator="surrogate")
    c.loop.update({"n_presearch": 0, "n_starts": 0, "max_nfev": 2, "split": "by_condition", **loop})
    c.candidates = [x for x in c.candidates if x.name == "burgers_contact_creep"]
    for ds in c.datasets.values():              # no fixed held-out rows: the folds hold out
        ds.held_out[:] = False
    return c


def _fake(f_base, f_cand):
    def simulate(case, switches, params, seed):
        burg = switches.get("tangential_model") == "burgers"
        out = {}
        for m in L.measured(case):
            v = np.where(np.isfinite(m.values), m.values, 1.0)
            out[m.key] = v * (f_cand if burg else f_base)
        return out
    return simulate


def test_every_usable_row_is_held_out_exactly_once():
    c = _case()
    meas = L.measured(c)
    fl = L.folds(meas)
    assert len(fl) >= 2
    count = {m.key: np.zeros(len(m.values), int) for m in meas}
    for _, fm in fl:
        for m in fm:
            count[m.key] += m.held_out
            # a fold holds out one condition value of one dataset only
            x = np.asarray(next(iter(m.conditions.values())), float)[m.held_out]
            assert len(set(x.tolist())) <= 1
    for m in meas:
        assert np.all(count[m.key][m.usable] == 1) and np.all(count[m.key][~m.usable] == 0)


@pytest.mark.parametrize("f_cand, named", [(1.02, True), (1.45, False)])
def test_gain_on_cross_validated_predictions(f_cand, named):
    res = run_case(_case(), _fake(1.5, f_cand))
    assert res["gain_on"] == "cross_validation" and res["compare_on"] == "calibration"
    b, cnd = res["baseline"], res["candidates"]["burgers_contact_creep"]
    # parameters have no effect here: each fold predicts what the full fit predicts
    assert b["rms_z_cv"] == pytest.approx(b["rms_z"], rel=1e-9)
    assert cnd["rms_z_cv"] == pytest.approx(cnd["rms_z"], rel=0.05)
    assert len(cnd["cv_folds"]) == len(L.folds(L.measured(_case())))
    v = res["verdict"]
    assert (v["cause"] == "burgers_contact_creep") is named
    if named:
        assert "cross-validation RMS z" in v["statement"]
        assert v["rms_z_before"] == pytest.approx(b["rms_z_cv"])
    # the per-condition gain covers every usable row (each from its own fold)
    n_usable = sum(int(m.usable.sum()) for m in L.measured(_case()))
    assert len(v["per_condition"]) == n_usable
