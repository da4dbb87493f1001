"""tools/bench_decks.py without LIGGGHTS: the cut of a deck at its loading phase, the timing
breakdown parser and the split of 'Other' by perf symbol classes."""
import pytest

from tools import bench_decks as B
from tools.deck import render

LOG = """Loop time of 1.5 on 1 procs for 250 steps with 2000 atoms
Pair  time (%) = 0.1 (6.6)
Loop time of 4.0 on 1 procs for 1000 steps with 2000 atoms, finish time Fri Dec 18 14:16:33 2026

Pair  time (%) = 1.0 (25)
Neigh time (%) = 0.1 (2.5)
Comm  time (%) = 0 (0)
Outpt time (%) = 0.2 (5)
Other time (%) = 2.7 (67.5)
"""


def test_parse_breakdown_takes_the_last_run():
    r = B.parse_breakdown(LOG)
    assert (r["steps"], r["atoms"], r["loop_s"]) == (1000, 2000, 4.0)
    assert (r["pair"], r["neigh"], r["outpt"], r["other"]) == (1.0, 0.1, 0.2, 2.7)


def test_split_gives_other_to_wall_fixes_variables():
    r = B.parse_breakdown(LOG)
    r["perf"] = {"LAMMPS_NS::FixWallGran::post_force_mesh": 30.0, "__strcmp_avx2": 10.0,
                 "LAMMPS_NS::FixServoWallStress::end_of_step": 5.0, "LIGGGHTS::PairStyles::Granular<x>::compute_force": 25.0,
                 "LIGGGHTS::ContactModels::NormalModel<3>::surfacesIntersect": 25.0, "mystery": 5.0}
    u = B.split(r)
    ps = 1000 * 2000
    assert u["whole"] == pytest.approx(4.0e6 / ps) and u["pair"] == pytest.approx(1.0e6 / ps)
    assert u["fixes"] == pytest.approx(0.05 * u["whole"])
    assert u["variables_output"] == pytest.approx(0.2e6 / ps + 0.10 * u["whole"])
    # the wall gets Other minus fixes, variables and the unclassified rest
    assert u["wall"] == pytest.approx(u["other"] - 0.05 * u["whole"] - 0.10 * u["whole"] - 0.05 * u["whole"])


@pytest.mark.parametrize("case", list(B.MARKERS))
def test_every_marker_is_in_its_ci_deck(case, tmp_path):
    deck = render(case, "ci", {}, outdir=tmp_path)
    cut = B.cut_deck(deck.read_text(), B.MARKERS[case][0], 77)
    assert cut.rstrip().endswith("run 77") and f"shell touch {B.START_FLAG}" in cut
    assert len(cut) < len(deck.read_text())


def test_missing_marker_is_an_error():
    with pytest.raises(ValueError, match="not found"):
        B.cut_deck("run 10\n", r"^label\s+shear\b", 5)


LOG2 = """  1 by 1 by 2 MPI processor grid
Loop time of 2.5 on 2 procs for 1000 steps with 2000 atoms

Pair  time (%) = 0.6 (24)
Neigh time (%) = 0.05 (2)
Comm  time (%) = 0.25 (10)
Outpt time (%) = 0.1 (4)
Other time (%) = 1.5 (60)

Nlocal:    1000 ave 1200 max 800 min
"""


def test_rank_row_speedup_grid_and_balance():
    r1, r2 = B.parse_breakdown(LOG), B.parse_breakdown(LOG2)
    assert r2["grid"] == "1x1x2" and r2["nlocal"] == {"ave": 1000.0, "max": 1200.0, "min": 800.0}
    row = B.rank_row("x", {1: r1, 2: r2})
    two = row["ranks"][2]
    assert two["speedup"] == pytest.approx(4.0 / 2.5)
    assert two["imbalance"] == pytest.approx(1.2) and two["comm_share"] == pytest.approx(0.1)
    assert two["grid"] == "1x1x2" and row["atoms"] == 2000


def test_unknown_case_is_an_error_naming_it():
    with pytest.raises(ValueError, match="nosuchdeck"):
        B.select_cases("paper", ["nosuchdeck"])
    # the driver-built specimens are CI only
    assert "rock_compaction" in B.select_cases("ci") and "rock_compaction" not in B.select_cases("paper")


def test_case_selection_keeps_the_other_rows_of_the_last_run():
    class Ctx:
        cases = ["specimen_box"]
        previous = {"ranks": {"decks": {"sand_triaxial": {"old": 1}, "specimen_box": {"old": 2}}}}
    rows = B._merge_previous(Ctx, "ranks", "paper", {"specimen_box": {"new": 3}})
    assert rows == {"sand_triaxial": {"old": 1}, "specimen_box": {"new": 3}}
    assert list(rows) == [c for c in B.select_cases("paper") if c in rows]     # template order
    Ctx.cases = None                                    # a full run replaces every row
    assert B._merge_previous(Ctx, "ranks", "paper", {"x": {}}) == {"x": {}}
