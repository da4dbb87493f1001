"""tools/paper_scale.py without LIGGGHTS: the experiments it offers, bad arguments, and the
report's side-by-side table (difference paper - CI, booleans and missing values)."""
import json
import math

import pytest

from tools import paper_scale as P


def test_every_experiment_names_its_seed_and_functions():
    assert set(P.EXPERIMENTS) >= {"seed001_triaxial", "seed003_creep", "seed004_creep"}
    for e in P.EXPERIMENTS.values():
        assert e.seed in {"000", "001", "002", "003", "004"} and callable(e.runs) and callable(e.numbers)


def test_unknown_experiment_and_bad_ranks_are_errors(capsys):
    with pytest.raises(SystemExit):
        P.main(["run", "seed999"])
    assert "unknown experiment 'seed999'" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        P.main(["run", "seed003_creep", "--np", "0"])
    assert "--np must be >= 1" in capsys.readouterr().err


def test_report_table(tmp_path):
    exp = P.Experiment("003", "a test", None, None, ("a note",))
    run = {"folder": "runs/x", "ranks": 1, "particles": 2000, "steps": 1000, "wall_s": 12.0,
           "started_utc": "t0", "finished_utc": "t1", "cached": True}
    info = {"ci": [run], "paper": [dict(run, ranks=2, particles=12598, steps=400000)]}
    nums = {"ci": {"eps": 0.01, "held": True, "stage": "primary", "gone": 1.0},
            "paper": {"eps": 0.015, "held": False, "stage": "primary", "gone": math.nan}}
    p = P.write_report("t", exp, info, nums, (0.5, 1.5), tmp_path)
    md = p.read_text()
    assert "| eps | 0.01 | 0.015 | +0.005 (+50 %) |" in md
    assert "| held | yes | no | differs |" in md and "| stage | primary | primary |  |" in md
    assert "| gone | 1 | — |  |" in md and "400,000" in md and "a note" in md
    doc = json.loads((tmp_path / "paper_scale_t.json").read_text())
    assert doc["runs"]["paper"][0]["particles"] == 12598 and doc["command"].endswith("--np 2")
