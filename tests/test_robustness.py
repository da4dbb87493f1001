"""Robustness of the deck templates under overload (issue 17 item 6).

Each deck template, at CI scale, loaded to 3x its target stress or driven at 3x its loading rate
(tests/robustness/overload.py: which parameter is the load and which the rate, per template; the
experiment shortened where the template has a parameter for it) must either complete with finite
outputs and every atom kept, or stop with a named ERROR -- never NaN, atoms lost without a
message, a crash or a hang (the wall-clock limit).

* the classifier itself (no binary): a nan/inf in a print or thermo table, an atom count that
  falls without a message, a timeout and a signal are each told apart from a completed run, so the
  overload tests below fail on any of them;
* the overload runs of the templates with guards (direct_shear -> mudstone_quick_shear and
  mudstone_shear_creep, rock_compaction, clustered_biaxial, aggregate_oedometer,
  aggregate_direct_shear): outcome completed (finite, all atoms) or stopped (named ERROR), and a
  completed run really carried the overload (the measured stress is the 3x target);
* the lost-atom guard: a compaction whose discs are given a near-zero mass (-var mass_scale 1e-12:
  a hand run bypasses the deck's range checks) flies apart; without the guard LIGGGHTS dropped
  604 of 760 discs and wrote its compacted.txt as if nothing happened, with it the run stops with
  LIGGGHTS's "ERROR: Lost atoms".
* the guard expression (g_bad) of each rendered deck flags an rms speed above its limit, an
  infinite and a NaN controlled stress, and nothing else (two spheres, no physics).
The decks owned elsewhere (specimen, triaxial, rockfill, periodic) are measured by
``python tests/robustness/overload.py ROOT CASE...`` (same classifier), not asserted here.
"""
import re
import sys
from pathlib import Path

import pytest

from tools import scripted

sys.path.insert(0, str(Path(__file__).resolve().parent / "robustness"))
import overload as O  # noqa: E402

TIMEOUT = 300          # wall-clock limit of one overload run [s] (a hang is a failure, not a wait)


# ------------------------------------------------------------------ the classifier (no binary)
LOG_OK = """LIGGGHTS (Version LIGGGHTS-PUBLIC 3.8.0)
  760 atoms
    Step    Atoms         KinEng            s1
       0      760              0             0
    1000      760      1.0e-6          2.0e5
Loop time of 0.5 on 1 procs for 1000 steps with 760 atoms
"""


def _folder(tmp_path, log=LOG_OK, table="# step s\n0 1.0\n10 2.0\n"):
    tmp_path.mkdir(parents=True, exist_ok=True)
    (tmp_path / "log.liggghts").write_text(log)
    (tmp_path / "out.print").write_text(table)
    return tmp_path


def test_classifier_completed(tmp_path):
    r = O.classify(_folder(tmp_path))
    assert r["outcome"] == "completed" and r["atoms"] == [760, 760]


@pytest.mark.parametrize("row", ["20 nan", "20 -nan", "20 inf", "20 -inf", "20 1.0 NaN"])
def test_classifier_nan_in_print_table(tmp_path, row):
    r = O.classify(_folder(tmp_path, table=f"# step s\n0 1.0\n{row}\n"))
    assert r["outcome"] == "nan" and row.split()[-1] in r["message"]


def test_classifier_nan_in_thermo(tmp_path):
    r = O.classify(_folder(tmp_path, log=LOG_OK.replace("2.0e5", "nan")))
    assert r["outcome"] == "nan"


def test_classifier_names_are_not_nan(tmp_path):
    # words that contain "nan"/"inf" (a column title, a file name) are not values
    r = O.classify(_folder(tmp_path, table="# step info nanometre\n0 1.0 2.0\n"))
    assert r["outcome"] == "completed"


def test_classifier_lost_atoms(tmp_path):
    log = LOG_OK + "Loop time of 0.5 on 1 procs for 1000 steps with 156 atoms\n"
    r = O.classify(_folder(tmp_path, log=log))
    assert r["outcome"] == "lost_silently" and r["atoms"] == [760, 156]
    # the same count with LIGGGHTS's warning is a named loss, not a silent one
    r = O.classify(_folder(tmp_path, log=log + "WARNING: Lost atoms: original 760 current 156\n"))
    assert r["outcome"] == "completed" and "Lost atoms" in r["message"]


@pytest.mark.parametrize("err,outcome", [
    ("LIGGGHTS timed out after 300 s on in.x", "hang"),
    ("ERROR: Lost atoms: original 760 current 700 (build/src/thermo.cpp:443)", "stopped"),
    ("exit code 139\n--- last output ---\nSegmentation fault", "crash"),
])
def test_classifier_errors(tmp_path, err, outcome):
    assert O.classify(_folder(tmp_path), err)["outcome"] == outcome


# ------------------------------------------------------------------ overload runs of the guarded templates
def _named(case, message):
    """A stop is acceptable only with a named message: LIGGGHTS's own (lost atoms, a fix naming its
    keyword) or the template's guard (ERROR: <template>: ...)."""
    tpl = {"mudstone_quick_shear": "direct_shear", "mudstone_shear_creep": "direct_shear"}.get(case, case)
    return bool(re.match(rf"ERROR: (Lost atoms|{tpl}: |Fix \S+ \(id \S+\): keyword ')", message))


def _kv(path):
    return {ln.split()[0]: float(ln.split()[1]) for ln in Path(path).read_text().splitlines() if ln.strip()}


def _kv_records(path):
    """prep.txt lines 'name key value key value ...' -> {name: {key: value}}."""
    out = {}
    for ln in Path(path).read_text().splitlines():
        w = ln.split()
        if w:
            out[w[0]] = {w[i]: float(w[i + 1]) for i in range(1, len(w) - 1, 2)}
    return out


def _applied(case, kind, folder):
    """The measured stress(es) of a completed run against the (overloaded) target, as a list of
    (value, target, rel tol): the load was applied (and, for the creep decks, held to the end)."""
    f = Path(folder)
    if case == "mudstone_quick_shear":
        target = O.FACTOR * O.ci_value(case, "sigma_n") if kind == "stress" else O.ci_value(case, "sigma_n")
        return [(_kv(f / "specimen.summary")["sigma_n_Pa"], target, 0.05)]
    if case == "mudstone_shear_creep":
        t = O.read_table(f / "shear.print")
        target = (O.FACTOR if kind == "stress" else 1.0) * O.ci_value(case, "tau_step")
        loaded = t[(t[:, 1] == 1) & (t[:, 2] == 1)]              # stage 1, end of its loading phase
        return [(float(loaded[-1, 4]), target, 0.02)]
    if case == "rock_compaction":
        xl, xh, zl, zh, s1, s3, ymax = [float(v) for v in (f / "compacted.txt").read_text().split()]
        target = (O.FACTOR if kind == "stress" else 1.0) * O.ci_value(case, "sigma0")
        return [(s1, target, 0.02), (s3, target, 0.02)]
    if case == "aggregate_oedometer":
        target = (O.FACTOR if kind == "stress" else 1.0) * O.ci_value(case, "sigma_v")
        rec = _kv_records(f / "prep.txt")
        return [(rec["load"]["sigma"], target, 0.02), (rec["creep"]["sigma"], target, 0.02)]
    if case == "aggregate_direct_shear":
        target = (O.FACTOR if kind == "stress" else 1.0) * O.ci_value(case, "tau_target")
        rec = _kv_records(f / "prep.txt")
        if rec["creep"]["failed"] == 1:              # shear failure: the displacement limit, not tau
            return []
        sn = O.ci_value(case, "sigma_n")
        return [(rec["shear"]["tau"], target, 0.02), (rec["creep"]["tau"], target, 0.02),
                (rec["creep"]["sigma"], sn, 0.02)]
    if case == "clustered_biaxial":
        t = O.read_table(f / "biax.print")
        return [(float(t[0, 4]), (O.FACTOR if kind == "stress" else 1.0) * O.ci_value(case, "sigma3"), 0.02)]
    raise KeyError(case)


GUARDED = ["mudstone_quick_shear", "mudstone_shear_creep", "rock_compaction", "clustered_biaxial",
           "aggregate_oedometer", "aggregate_direct_shear"]


@pytest.fixture(scope="module")
def root(tmp_path_factory, liggghts_bin):
    return tmp_path_factory.mktemp("overload")


# 3 x stress for every guarded template; 3 x rate where the rate run is short (the others' rate
# runs are in the measured table: rock_compaction 50-76 s, mudstone_shear_creep ~60 s here)
CASES = [(c, "stress") for c in GUARDED] + [(c, "rate") for c in (
    "mudstone_quick_shear", "clustered_biaxial", "aggregate_oedometer", "aggregate_direct_shear")]


# `make test` (CI, 45-minute budget) runs two of them, the fastest stress and rate cases measured;
# the whole matrix (about 10 minutes) runs with `make test-robustness` (pytest -m overload)
CI_SUBSET = {("aggregate_oedometer", "stress"), ("mudstone_quick_shear", "rate")}


@pytest.mark.slow
@pytest.mark.parametrize("case,kind", [c if c in CI_SUBSET else pytest.param(*c, marks=pytest.mark.overload)
                                       for c in CASES])
def test_overload_completes_or_stops_named(case, kind, root):
    rec = O.run_overload(case, kind, root, timeout=TIMEOUT)
    print(case, kind, rec["outcome"], rec["wall_s"], "s", rec["atoms"], rec["message"])
    assert rec["outcome"] in ("completed", "stopped"), rec
    if rec["outcome"] == "stopped":
        assert _named(case, rec["message"]), rec["message"]
        return
    assert not rec["bad_rows"] and rec["atoms"] and rec["atoms"][0] == rec["atoms"][1], rec
    tpl = {"mudstone_quick_shear": "direct_shear", "mudstone_shear_creep": "direct_shear"}.get(case, case)
    # the inertia-number WARNING (issue 15) is about the rate, not the target: it cannot excuse a miss
    named = [w for w in rec["warnings"] if w.startswith(f"WARNING: {tpl}: ") and "inertia number" not in w]
    for value, target, tol in _applied(case, kind, rec["folder"]):
        # off the overloaded target only with the deck's own WARNING saying so
        assert abs(value / target - 1.0) <= tol or named, (case, kind, value, target, rec["warnings"])


@pytest.mark.slow
def test_lost_atom_guard_names_the_loss(root):
    """Near-zero disc mass (-var: past the deck's range checks) blows the compaction apart; the
    deck must stop with LIGGGHTS's lost-atom error, not end with a quarter of the discs."""
    rec = O.run_overload("rock_compaction", "nominal", root / "lost", timeout=TIMEOUT,
                         extra={"steps": 5000}, variables={"mass_scale": "1e-12"})
    print(rec["outcome"], rec["atoms"], rec["message"])
    assert rec["outcome"] == "stopped", rec
    # LIGGGHTS 3.8.0 names the loss; its counts are both the new total (thermo.cpp compares with
    # the last thermo count after the insertion bookkeeping has updated atom->natoms)
    assert rec["message"].startswith("ERROR: Lost atoms"), rec["message"]
    assert not (Path(rec["folder"]) / "compacted.txt").exists()      # no result written from the debris


# ------------------------------------------------------------------ the guard expression itself


@pytest.mark.slow
@pytest.mark.parametrize("template", ["mudstone_quick_shear", "rock_compaction", "clustered_biaxial",
                                      "aggregate_oedometer", "aggregate_direct_shear"])
def test_guard_expression_flags_nan_inf_and_runaway(template, run_deck, tmp_path):
    """The g_bad line of each rendered deck, on two spheres: 0 for a finite state below the speed
    limit, 1 for an rms speed above it, an infinite or a NaN controlled stress (inf x 0)."""
    from tools.deck import render
    deck = render(template, "ci", {}, outdir=tmp_path / "deck").read_text()
    gbad = [ln for ln in deck.splitlines() if ln.startswith("variable  g_bad ")]
    assert len(gbad) == 1, gbad
    n_checks = sum(1 for ln in deck.splitlines() if ln.startswith('if "${g_bad} == 1" then'))
    assert n_checks >= 1
    text = scripted.render("test_guard", gbad=gbad[0])
    cases = {("1", "1", "1"): "0", ("60", "1", "1"): "1", ("1", "1e400", "1"): "1",
             ("1", "-1e400", "1"): "1", ("1", "1e400", "0"): "1"}
    for (vx, s, z), want in cases.items():
        r = run_deck(text, variables={"vx": vx, "s": s, "z": z}, subdir=f"g_{vx}_{s}_{z}")
        got = [ln.split()[1] for ln in r.stdout.splitlines() if ln.startswith("RESULT")]
        assert got == [want], (template, vx, s, z, got)
