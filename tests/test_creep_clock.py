"""Binary tests of fix creep/clock (two-loop creep clock over fix parallel/bond).

A single PSC bond under a constant load fails at the creep time of the integral of seed 000
Eq 1 when the clock drives it with adaptive increments; the increments are far fewer than the
mechanical steps a direct integration would need; a fixed degradation step (seed 004: 100 s)
gives the expected number of increments; a 168-hour stage of a small bonded block under a
constant load completes in seconds; bad input stops with an error naming the fix and keyword.
Deck pieces (header, PSC properties, error runner) come from tests/test_parallel_bond.py.
"""
import math
import re

import pytest

from tools import scripted

from test_parallel_bond import A, DT, GAP, KN, R, SC, error_lines, header, psc_props, thermo_rows

pytestmark = pytest.mark.slow

DENSITY = 2500.0
MASS = DENSITY * 4 / 3 * math.pi * R**3
DAMP_RATIO = 0.5                          # viscous damping / critical of one axial bond
GAMMA = DAMP_RATIO * 2 * math.sqrt(KN * A * MASS)
PSC = dict(beta1=1e-9, beta2=4.0, sigma_a=0.3 * SC)
N_LOAD = 4000                             # mechanical steps to apply the load before the stage
CHUNK = 2000                              # steps per run of the deck loop
SECONDS_PER_HOUR = 3600.0
CLOCK_COLS = "step f_cc[1] f_cc[3] f_cc[4] f_cc[5] f_cc[6] f_cc[8] f_cc[10] f_pb[1] f_pb[3] f_pb[4]"
NCOLS = len(CLOCK_COLS.split())


def clock_loop(clock_line, chunk=CHUNK):
    """The stage: define the clock, then run chunks until its scalar (done) is 1."""
    return scripted.render("test_clock_loop", clock_line=clock_line, cols=CLOCK_COLS, chunk=chunk)


def single_bond_deck(load_frac, clock_line, props=None, creep_fraction=1e-3):
    F = load_frac * SC * A
    props = props if props is not None else psc_props(PSC["sigma_a"], PSC["beta1"], PSC["beta2"])
    return header(extra_props=props) + scripted.render(
        "test_clock_single_bond", x2=2 * R + GAP, diameter=2 * R, density=DENSITY, creep_fraction=creep_fraction,
        gamma=GAMMA, force=F, n_load=N_LOAD, clock=clock_line), F


def psc_failure_time(F):
    """Integral of Eq 1 for a bond of initial diameter 2R under a constant tensile force F."""
    D0, Dc = 2 * R, math.sqrt(4 * F / (math.pi * SC))
    nq = 20000
    h = (D0 - Dc) / nq
    return sum(h / (PSC["beta1"] * math.exp(PSC["beta2"] * 4 * F / (math.pi * (Dc + (q + 0.5) * h)**2) / SC))
               for q in range(nq))


def cracks(res):
    path = res.workdir / "cracks.txt"
    return [ln.split() for ln in path.read_text().splitlines() if ln and not ln.startswith("#")]


def test_adaptive_clock_psc_failure_time(run_deck):
    clock = clock_loop("fix cc a2 creep/clock bond pb duration 1e9 seconds fraction 1e-3 tol 1e-4 "
                       "every 10 stop_at_break yes progress 50")
    deck, F = single_bond_deck(0.6, clock)
    res = run_deck(deck, subdir="adaptive")
    rec = cracks(res)
    assert len(rec) == 1 and int(rec[0][5]) == 1
    t_fail = float(rec[0][1])
    T = psc_failure_time(F)
    step, ct, dtc, nincr, ratio, done, nbrk, nmech, nbreak_pb, nb, ct_pb = thermo_rows(res, NCOLS)[-1]
    mech_steps = nmech
    direct_steps = T / DT          # a direct integration advances creep time by the DEM step
    print(f"adaptive clock: failure at {t_fail:.6g} s, integral of Eq 1 {T:.6g} s "
          f"({100*(t_fail/T-1):+.3f} %); {nincr:.0f} increments in {mech_steps:.0f} mechanical steps, "
          f"direct integration would need {direct_steps:.3g} steps")
    assert t_fail == pytest.approx(T, rel=0.02)
    assert done == 1 and nbrk == 1 and nb == 0
    assert ct == pytest.approx(t_fail, rel=1e-9)       # the clock stopped at the break
    assert nincr < 1000 and nmech < 20 * nincr
    assert nincr < 1e-6 * direct_steps
    log = res.log.read_text()
    assert re.search(r"creep/clock cc: progress: increment 50, creep time [0-9.eE+-]+ h", log)
    assert "stage ended at a bond break" in log


def test_fixed_step_increments(run_deck):
    """Fixed degradation step (seed 004: 100 s) on an ageing bond: ceil(T/step) increments, and
    the same stage on 1 and on 2 ranks (the two atoms on different sub-domains) is bit-identical:
    every thermo value of the clock and the bond fix, and every atom value (%.17g). One bond per
    atom: no sum whose order the decomposition could change."""
    # ageing bond well below failure within the stage (seed 004 Table I parameters)
    props = scripted.render("test_bond_degradation", law="ageing", threshold="0.4", exponent="40.0", rate="5e-11")
    duration, step = 10000.0, 100.0                  # seed 004: 100 s degradation step
    clock = clock_loop(f"fix cc a2 creep/clock bond pb duration {duration} seconds step {step} every 10")
    dump = ('write_dump all custom final.dump id x y z vx vy vz omegax omegay omegaz fx fy fz '
            'modify sort id format "%d' + " %.17g" * 12 + '"\n')
    rows, atoms = {}, {}
    for np_ in (1, 2):
        deck, F = single_bond_deck(0.5, clock, props=props)
        # the pair straddles x = 0, where 2 ranks split the box: one atom on each
        deck = deck.replace("create_atoms 1 single 0 0 0 units box",
                            f"create_atoms 1 single {-R} 0 0 units box").replace(
                            f"create_atoms 1 single {2*R+GAP} 0 0 units box",
                            f"create_atoms 1 single {R+GAP} 0 0 units box")
        deck = deck.replace("thermo_modify format float %.12g", "thermo_modify format float %.17g") + dump
        if np_ > 1:
            deck = deck.replace("units si", "units si\nprocessors 2 1 1", 1)
        res = run_deck(deck, np=np_, subdir=f"fixed{np_}")
        rows[np_] = thermo_rows(res, NCOLS)
        lines = (res.workdir / "final.dump").read_text().splitlines()
        k = next(i for i, ln in enumerate(lines) if ln.startswith("ITEM: ATOMS"))
        atoms[np_] = [[float(v) for v in ln.split()] for ln in lines[k + 1:]]
    step_, ct, dtc, nincr, ratio, done, nbrk, nmech, nbreak_pb, nb, ct_pb = rows[1][-1]
    print(f"fixed step: {nincr:.0f} increments of {dtc:g} s, stage {ct:g} s, bond fix creep time {ct_pb:g} s")
    assert done == 1 and nb == 1 and nbrk == 0
    assert nincr == math.ceil(duration / step)
    assert dtc == step and ct == duration
    assert ct_pb == pytest.approx(duration, rel=1e-12)
    assert rows[2] == rows[1]                        # every printed row, bit for bit
    assert len(atoms[1]) == 2 and atoms[2] == atoms[1]


def test_fixed_step_truncated_at_stage_end(run_deck):
    props = psc_props(PSC["sigma_a"], PSC["beta1"], PSC["beta2"])
    clock = clock_loop("fix cc a2 creep/clock bond pb duration 0.25 hours step 100 every 10")
    deck, F = single_bond_deck(0.25, clock, props=props)     # below σ̄a: nothing degrades
    res = run_deck(deck, subdir="trunc")
    step_, ct, dtc, nincr, ratio, done, nbrk, nmech, nbreak_pb, nb, ct_pb = thermo_rows(res, NCOLS)[-1]
    assert done == 1 and nincr == 9 and dtc == pytest.approx(100.0)   # 900 s = 9 x 100 s
    assert ct == pytest.approx(900.0) and ct_pb == pytest.approx(900.0)


# ---------------------------------------------------------------- 168-hour stage of a bonded block
NB = 4                  # block of NB x NB x NB atoms on a simple cubic lattice (bonds to 6 neighbours)
STAGE_HOURS = 168.0
BLOCK_BETA1 = 1e-10     # [m/s]: a few bonds of the block fail within the 168 h stage


def block_deck(load_frac, clock_line):
    L = 2 * R + GAP
    sites = [((i - NB/2)*L, (j - NB/2)*L, (k - NB/2)*L) for k in range(NB) for j in range(NB) for i in range(NB)]
    zb, zt = (-NB/2) * L, (NB/2 - 1) * L
    F_atom = load_frac * SC * A          # tension carried by each vertical column of bonds
    props = psc_props(PSC["sigma_a"], BLOCK_BETA1, PSC["beta2"])
    deck = header(extra_props=props, box=0.02)
    deck = deck.replace("pbTensileStrengthSD peratomtypepair 1 0", f"pbTensileStrengthSD peratomtypepair 1 {0.15*SC}")
    return deck + scripted.render("test_clock_block", sites=sites, diameter=2 * R, density=DENSITY,
                                  zbot=zb + 0.5*L, ztop=zt - 0.5*L, gamma=GAMMA, force=F_atom, n_load=N_LOAD,
                                  clock=clock_line)


def test_168_hour_stage_of_bonded_block(run_deck):
    clock = clock_loop(f"fix cc free creep/clock bond pb duration {STAGE_HOURS} hours tol 1e-3 every 10 "
                       "max_steps 5000 progress 200", chunk=5000)
    res = run_deck(block_deck(0.45, clock), subdir="block")
    rows = thermo_rows(res, NCOLS)
    step, ct, dtc, nincr, ratio, done, nbrk, nmech, nbreak_pb, nb, ct_pb = rows[-1]
    rate = (ct / SECONDS_PER_HOUR) / (res.wall_s / 60.0)
    print(f"168 h stage of a {NB**3}-atom bonded block: {ct/SECONDS_PER_HOUR:.4g} h in {res.wall_s:.2f} s wall "
          f"({rate:.4g} creep hours per wall-clock minute), {nincr:.0f} increments, "
          f"{nmech:.0f} mechanical steps, {nbrk:.0f} breaks, {nb:.0f} bonds left")
    assert done == 1
    assert ct == pytest.approx(STAGE_HOURS * SECONDS_PER_HOUR, rel=1e-12)
    assert ct_pb == pytest.approx(ct, rel=1e-9)
    # affordability in mechanical steps, not wall time (a timed test fails on a loaded machine):
    # the 168 h stage takes a few thousand steps of the block, not the 1e14 of real time
    assert nmech < 200_000


# ---------------------------------------------------------------- bad input
GOOD = "fix cc a2 creep/clock bond pb duration 1 hours"


@pytest.mark.parametrize("clock,needle", [
    ("fix cc a2 creep/clock duration 1 hours", "keyword bond"),
    ("fix cc a2 creep/clock bond nope duration 1 hours", "keyword bond: no fix with ID nope"),
    ("fix cc a2 creep/clock bond nve duration 1 hours", "keyword bond: fix nve is not of style parallel/bond"),
    ("fix cc a2 creep/clock bond pb", "keyword duration"),
    ("fix cc a2 creep/clock bond pb duration -3 hours", "keyword duration must be > 0"),
    ("fix cc a2 creep/clock bond pb duration 3 weeks", "unit must be hours or seconds"),
    (GOOD + " fraction 1.5", "keyword fraction must be in (0,1)"),
    (GOOD + " fraction 0", "keyword fraction must be in (0,1)"),
    (GOOD + " tol 0", "keyword tol"),
    (GOOD + " step -100", "keyword step must be > 0"),
    (GOOD + " step 100 fraction 0.01", "keyword step (fixed increment) excludes"),
    (GOOD + " every 0", "keyword every must be >= 1"),
    (GOOD + " colour red", "unknown keyword colour"),
])
def test_bad_input_errors(liggghts_bin, tmp_path, clock, needle):
    deck, F = single_bond_deck(0.6, clock + "\nrun 10\n")
    name = re.sub(r"\W+", "_", needle)[:40]
    errors = error_lines(liggghts_bin, deck, tmp_path / name)
    assert any(needle in e and "creep/clock" in e for e in errors), errors


def test_no_time_dependent_bonds_is_an_error(liggghts_bin, tmp_path):
    deck, F = single_bond_deck(0.6, GOOD + "\nrun 10\n", props="")
    errors = error_lines(liggghts_bin, deck, tmp_path / "nodeg")
    assert any("not time-dependent" in e and "keyword bond" in e and "creep/clock" in e for e in errors), errors
    deck, F = single_bond_deck(0.6, GOOD + "\nrun 10\n",
                               props="fix p8 all property/global pbDegradation peratomtypepair 1 0")
    errors = error_lines(liggghts_bin, deck, tmp_path / "deg0")
    assert any("not time-dependent" in e for e in errors), errors
