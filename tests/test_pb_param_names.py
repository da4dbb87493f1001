"""Named degradation parameters of cohesion model parallel/bond (issue 18 item 6).

Until Dec 2026 PSC and ageing both read pbBeta1/2/3, so pbBeta1 was a rate [m/s] for PSC and a
stress ratio [-] for ageing. Now: pbPscRate, pbPscExponent (psc); pbAgeingThreshold,
pbAgeingExponent, pbAgeingRate (ageing). The old names are still read with a deprecation WARNING,
mapped by the type pair's law; old and new name of one quantity together is an ERROR.

Checked here on the single-bond creep decks of tests/test_parallel_bond.py: the new and the old
names give the same run bit for bit (same thermo, same crack record), the warning appears only for
the old names, and the errors name the parameters.
"""
import pytest

import test_parallel_bond as tpb

pytestmark = pytest.mark.slow

SIGMA_A = 0.3 * tpb.SC
PSC_RATE, PSC_EXP = 1e-9, 4.0
AGE_THR, AGE_EXP, AGE_RATE = 0.4, 40.0, 5e-11     # seed 004 Table I


def _props(pairs):
    return "\n".join(f"fix p{10 + k} all property/global {name} peratomtypepair 1 {value}"
                     for k, (name, value) in enumerate(pairs))


PSC_NEW = [("pbDegradation", 1), ("pbCorrosionThreshold", SIGMA_A), ("pbPscRate", PSC_RATE),
           ("pbPscExponent", PSC_EXP)]
PSC_OLD = [("pbDegradation", 1), ("pbCorrosionThreshold", SIGMA_A), ("pbBeta1", PSC_RATE),
           ("pbBeta2", PSC_EXP)]
AGE_NEW = [("pbDegradation", 2), ("pbAgeingThreshold", AGE_THR), ("pbAgeingExponent", AGE_EXP),
           ("pbAgeingRate", AGE_RATE)]
AGE_OLD = [("pbDegradation", 2), ("pbBeta1", AGE_THR), ("pbBeta2", AGE_EXP), ("pbBeta3", AGE_RATE)]


def _run(run_deck, pairs, subdir, law):
    if law == "psc":
        deck, _ = tpb.creep_deck(0.6, _props(pairs))
    else:
        deck, _ = tpb.creep_deck(0.73, _props(pairs), n_creep=3000, creep_fraction=1e-3)
    return run_deck(deck, subdir=subdir)


@pytest.mark.parametrize("law,new,old,renamed", [
    ("psc", PSC_NEW, PSC_OLD, ["pbBeta1 is deprecated; read as pbPscRate",
                               "pbBeta2 is deprecated; read as pbPscExponent"]),
    ("ageing", AGE_NEW, AGE_OLD, ["pbBeta1 is deprecated; read as pbAgeingThreshold",
                                  "pbBeta2 is deprecated; read as pbAgeingExponent",
                                  "pbBeta3 is deprecated; read as pbAgeingRate"]),
], ids=["psc", "ageing"])
def test_old_names_read_with_warning_same_run(run_deck, law, new, old, renamed):
    a = _run(run_deck, new, f"{law}_new", law)
    b = _run(run_deck, old, f"{law}_old", law)
    assert "deprecated" not in a.stdout
    for text in renamed:
        # once per run of the deck (the deck has two run commands)
        assert b.stdout.count(text) == 1, b.stdout[-3000:]
    ra, rb = tpb.cracks(a), tpb.cracks(b)
    assert len(ra) == 1 and ra == rb          # the bond breaks at the same creep time, bit for bit
    assert tpb.thermo_rows(a, 6) == tpb.thermo_rows(b, 6)


BAD = [
    (PSC_NEW + [("pbBeta1", PSC_RATE)], "both pbPscRate and its deprecated name pbBeta1 are given"),
    (AGE_NEW + [("pbBeta3", AGE_RATE)], "both pbAgeingRate and its deprecated name pbBeta3 are given"),
    (PSC_NEW[:2] + [("pbPscExponent", PSC_EXP)], "pbDegradation needs pbPscRate"),
    # a PSC-only name does not stand in for the ageing quantity
    ([("pbDegradation", 2), ("pbPscRate", 0.4), ("pbAgeingExponent", AGE_EXP), ("pbAgeingRate", AGE_RATE)],
     "pbDegradation needs pbAgeingThreshold"),
    ([("pbDegradation", 2), ("pbAgeingThreshold", 1.2), ("pbAgeingExponent", AGE_EXP),
      ("pbAgeingRate", AGE_RATE)], "pbAgeingThreshold (ageing activation ratio) must be >= 0 and < 1"),
    ([("pbDegradation", 2), ("pbBeta1", 1.2), ("pbBeta2", AGE_EXP), ("pbBeta3", AGE_RATE)],
     "pbBeta1 (read as pbAgeingThreshold) (ageing activation ratio) must be >= 0 and < 1"),
    (PSC_NEW[:2] + [("pbPscRate", -1e-9), ("pbPscExponent", PSC_EXP)], "pbPscRate must be >= 0"),
    ([("pbDegradation", 2), ("pbAgeingThreshold", AGE_THR), ("pbAgeingExponent", AGE_EXP),
      ("pbAgeingRate", -1.0)], "pbAgeingRate must be >= 0"),
]


@pytest.mark.parametrize("pairs,message", BAD, ids=["psc_both", "ageing_both", "psc_missing",
                                                    "ageing_missing", "threshold_1.2", "old_threshold_1.2",
                                                    "psc_rate_negative", "ageing_rate_negative"])
def test_parameter_errors(run_deck, pairs, message):
    deck, _ = tpb.creep_deck(0.6, _props(pairs), n_load=10, n_creep=10)
    res = run_deck(deck, subdir="bad", check=False)
    err = "\n".join(res.errors)
    assert res.returncode != 0 or res.errors
    assert "cohesion model parallel/bond" in err and message in err, err or res.stdout[-2000:]


def _restart_deck(restart, pairs, F, n, creep_fraction):
    """Continue a creep_deck run from its restart file (bond state in the pair history, creep clock
    in fix parallel/bond), with the degradation parameters given by `pairs`."""
    import math
    mass = 2500 * 4 / 3 * math.pi * tpb.R**3
    gamma = 3 * 2 * math.sqrt(tpb.KN * tpb.A * mass)
    hdr = tpb.header(extra_props=_props(pairs))
    keep = "\n".join(ln for ln in hdr.splitlines()
                     if ln.startswith("fix ") or ln.startswith("pair_") or ln.startswith("timestep"))
    from tools import scripted
    return scripted.render("test_bond_creep_restart", restart=restart, keep=keep, creep_fraction=creep_fraction,
                           gamma=gamma, force=F, n=n)


@pytest.mark.parametrize("law,old,new,split", [("psc", PSC_OLD, PSC_NEW, 1000), ("ageing", AGE_OLD, AGE_NEW, 100)],
                         ids=["psc", "ageing"])
def test_restart_of_old_name_run_continues_with_new_names(run_deck, law, old, new, split):
    """A run with the old names, written to a restart file part-way through the creep stage (bond
    diameter / ageing integral partly degraded), continued from it with the new names: the bond
    breaks at the same step and creep time, and the thermo rows after the restart are those of the
    uninterrupted run (bit for bit at the printed 12 digits)."""
    if law == "psc":
        n_creep, frac, load = 6000, 1e-4, 0.6
    else:
        n_creep, frac, load = 3000, 1e-3, 0.73
    full_deck, F = tpb.creep_deck(load, _props(old), n_creep=n_creep, creep_fraction=frac)
    full = run_deck(full_deck, subdir=f"{law}_full")
    part_deck = full_deck.replace(f"run {n_creep}\n", f"run {split}\nwrite_restart pb.restart\n")
    assert part_deck != full_deck
    part = run_deck(part_deck, subdir=f"{law}_part")
    cont = run_deck(_restart_deck(part.workdir / "pb.restart", new, F, n_creep - split, frac),
                    subdir=f"{law}_cont")
    rf, rc = tpb.cracks(full), tpb.cracks(cont)
    assert len(rf) == 1 and rc == rf
    by_step = {r[0]: r for r in tpb.thermo_rows(full, 6)}
    rows = tpb.thermo_rows(cont, 6)[1:]            # after the restart run's first (setup) row
    assert len(rows) >= 2
    for r in rows:
        assert r == by_step[r[0]], (r, by_step[r[0]])
    assert "deprecated" not in cont.stdout
