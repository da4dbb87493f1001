"""The CI subset of the hidden-effect study (issue 14, item 5): one set per hidden effect and one
no-effect control, from a cold run cache, through the same loop as ``make hidden-study``.

Truth the loop did not make: the curves are LAMMPS 2025.7.22 periodic bead cells (another code,
its own packings, its own servo), the rolling term is LAMMPS's ``sds`` (not the project's
iwashita_oda), the creep is an empirical law in time (Singh-Mitchell, not Burgers contacts);
the bead properties are what a user would hand over, nothing is set at the truth. Every case is
the same experiment set (three shearing curves and three creep stages at q = 0.7 sigma3) and
offers the same two candidates, so neither the experiments nor the candidate list reveal the
answer. The sets are picked by this test from ``study_truth()`` (the first of each kind in name
order); the loop sees only the case files.

Budget (a CI box, 2 cores): the study's cases at a coarser response surface (CELLS cells per
parameter instead of 8; the ranges unchanged) and the pre-search on those nodes; 1,000-bead cells
as in the study (smaller cells change the packing's response: the loop would compare a 250-bead
cell's peak with the data's 1,000-bead one). The three cases share one cold run cache (the decks
are the same for every set, only the data differ), so the second and third set re-use most runs.
A set is right when the loop names its hidden effect (a significant baseline discrepancy, dBIC
below -10 and a cross-validated gain of at least 30 %: the case's own gates; a creep law is named
by either Burgers candidate, tools.validation.study.RIGHT) or, for the control, names nothing.
"""
import re

import pytest

from tools.validation import study as S

CELLS = 4


def _pick():
    truth = S.load_truth()
    first = {}
    for name in sorted(truth):
        first.setdefault(S.hidden_label(truth[name]), name)
    return first


def _ci_case(src, dst_dir, runs):
    text = src.read_text()
    text = re.sub(r"cells = \d+", f"cells = {CELLS}", text)
    text = re.sub(r"presearch_grid = \d+", f"presearch_grid = {CELLS}", text)
    text = re.sub(r'runs = "[^"]*"', f'runs = "{runs}"', text)
    # the data files stay where they are: absolute paths
    text = re.sub(r'file = "\.\./([^"]+)"', lambda m: f'file = "{(src.parent.parent / m.group(1)).resolve()}"', text)
    dst = dst_dir / src.name
    dst.write_text(text)
    return dst


@pytest.fixture(scope="module")
def scored(tmp_path_factory, liggghts_bin):
    tmp = tmp_path_factory.mktemp("hidden_ci")
    pick = _pick()
    assert set(pick) == {"rolling_resistance", "contact_creep", "none"}, pick
    cases = [_ci_case(S.STUDY_CASES / f"lammps_beads_{pick[k]}.toml", tmp, tmp / "runs")
             for k in ("rolling_resistance", "contact_creep", "none")]
    done = S.run_sets(cases, reports=tmp / "reports", binary=liggghts_bin)
    sc = S.score(done, S.load_truth())
    S.write_md(done, sc, len(cases), list(S.applicable_candidates("periodic_triaxial")[0]), [],
               tmp / "reports" / "hidden_study_ci.md")
    return done, sc


@pytest.mark.parametrize("hidden", ["rolling_resistance", "contact_creep", "none"])
def test_ci_subset_names_the_hidden_effect(scored, hidden):
    done, sc = scored
    s = next(d for d in done if d["hidden"] == hidden)
    assert s["right"], (s["set"], s["named"], s["statement"])     # S.RIGHT: the candidates that name it
    if hidden != "none":
        assert s["gain"] is not None and s["gain"] >= 0.30


def test_ci_subset_runs_were_quasi_static_and_converged(scored):
    done, _ = scored
    assert all(not d["flags"] for d in done), [d["flags"] for d in done]
