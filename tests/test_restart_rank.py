"""Restart and rank tests that assert BIT-IDENTITY of the state the new styles keep (issue 17 item 3).

Each restart test runs a tiny deck twice: straight through (N + M steps in one process) and in
two processes (N steps, write_restart; read_restart in a new process, M steps). Both end with
``write_dump`` of every per-atom quantity (x, v, omega, f, torque, radius) and of every pair's
contact history (``compute pair/gran/local id history``: the 15 parallel-bond values -- state,
bond radius, strengths, ageing integral G, bond forces and moments -- and the tangential /
Burgers / rolling history), all printed with ``%.17g`` (enough digits to round-trip a double),
plus the fixes' global vectors with ``thermo_modify format float %.17g``. The comparison is
exact equality of the parsed doubles: any state the restart loses or re-initialises (a bond
diameter, a corrosion clock, a creep-clock counter, a servo integral) changes digits.

* PSC and ageing bond state under a constant creep increment (fix parallel/bond creep_dt);
* fix creep/clock in the middle of a stage (stage time, increments, step counters, done flag);
* Burgers contact creep + Iwashita-Oda rolling history of a small settling assembly;
* fix servo/wall/stress with an integral term (integral T) on a platen over a bed;
* 1 vs 2 MPI ranks for a creep-clock stage of a bonded block with bond breaks;
* kill-and-resume of a creep-clock stage from its last restart file;
* fix membrane/flexible in motion (all 18 global outputs).

The decks are templates/scripted/test_restart_*.in.j2 (bond, clock with its straight / restart /
pause / resume variants, head, block, dynamics, state_dump; burgers, servo and membrane on the
decks of test_contact_creep, servo_decks and membrane_decks) rendered by tools.scripted; this
module passes them the numbers and the choices.
"""
import math
import os
import signal
import subprocess
import time

import numpy as np
import pytest

import servo_decks as sd
from tools import scripted
from test_contact_creep import assembly_deck
from test_parallel_bond import A, GAP, R, SC, header, thermo_rows
from tools.runner import mpi_env

pytestmark = pytest.mark.slow

DENSITY = 2500.0
MASS = DENSITY * 4 / 3 * math.pi * R**3
KN_BOND = 1e12
GAMMA = 0.5 * 2 * math.sqrt(KN_BOND * A * MASS)        # half-critical damping of one axial bond
NB = 4                                                # NB^3 atoms on a simple cubic lattice
FMT17 = "%.17g"


# ---------------------------------------------------------------- full-precision state output
ATOM_COLS = "x y z vx vy vz omegax omegay omegaz fx fy fz tqx tqy tqz radius"


def dump_context(pair_cols: int) -> dict:
    """The context of test_restart_state_dump (included at the end of every deck of this file):
    write_dump of every atom and every pair history, full precision, sorted by atom id."""
    return dict(atom_cols=ATOM_COLS, pair_cols=pair_cols, fmt=FMT17)


def read_atoms(workdir):
    lines = (workdir / "atoms.dump").read_text().splitlines()
    k = next(i for i, ln in enumerate(lines) if ln.startswith("ITEM: ATOMS"))
    return np.array([[float(v) for v in ln.split()] for ln in lines[k + 1:]])


# columns of a bonded pair row that are vectors "on atom 1" (bond shear force Fs, bending moment
# Mb, Kelvin shear state Ks, tangential shear history): they change sign when the pair is listed as (id2, id1), as it is
# for some pairs on 2 ranks (measured: the scalars Fn, Mt, R, strengths, G are the same)
BOND_FLIP = [11, 12, 13, 15, 16, 17, 19, 20, 21, 22, 23, 24]


def read_pairs(workdir, flip=()):
    """Pair rows as (id1 < id2), sorted by (id1, id2): neighbour-list order and orientation are
    not state. A row listed as (id2, id1) has its `flip` columns negated."""
    lines = (workdir / "pairs.dump").read_text().splitlines()
    k = next(i for i, ln in enumerate(lines) if ln.startswith("ITEM: ENTRIES"))
    rows = []
    for ln in lines[k + 1:]:
        r = [float(v) for v in ln.split()]
        if r[0] > r[1]:
            r[0], r[1] = r[1], r[0]
            for c in flip:
                r[c] = -r[c]
        rows.append(r)
    rows.sort(key=lambda r: (r[0], r[1]))
    return np.array(rows)


def crack_rows(workdir):
    p = workdir / "cracks.txt"
    if not p.exists():
        return []
    return [tuple(float(v) for v in ln.split()) for ln in p.read_text().splitlines()
            if ln.strip() and not ln.startswith("#")]


def assert_identical(a, b, what):
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape, f"{what}: shapes {a.shape} vs {b.shape}"
    diff = np.abs(a - b)
    if not np.array_equal(a, b):
        i = np.unravel_index(np.argmax(diff), diff.shape)
        pytest.fail(f"{what}: not bit-identical, {int((a != b).sum())} of {a.size} values differ, "
                    f"max |diff| {diff.max():.3g} at {i} ({a[i]!r} vs {b[i]!r})")


# ---------------------------------------------------------------- bonded block decks
def psc_props(sigma_a, rate, exponent):
    return scripted.render("test_bond_degradation", law="psc", sigma_a=sigma_a, rate=rate, exponent=exponent)


def block_props(degradation):
    if degradation == "psc":
        return psc_props(0.2 * SC, 1e-9, 4.0)
    return scripted.render("test_bond_degradation", law="ageing", threshold="0.2", exponent="10.0", rate="5e-5")


def block_setup(degradation, procs="", strength_sd=0.15, props=None):
    """NB^3 bonded atoms, bottom layer held, top layer pulled: the model lines of the deck.
    props: the degradation property lines (default block_props(degradation))."""
    L = 2 * R + GAP
    sites = [((i - NB/2)*L, (j - NB/2)*L, (k - NB/2)*L) for k in range(NB) for j in range(NB) for i in range(NB)]
    zb, zt = (-NB/2) * L, (NB/2 - 1) * L
    deck = header(extra_props=block_props(degradation) if props is None else props, box=0.02, procs=procs,
                  sc_sd=strength_sd * SC)
    return deck + scripted.render("test_restart_block", sites=sites, diameter=2 * R, density=DENSITY,
                                  zbot=zb + 0.5*L, ztop=zt - 0.5*L)


def dynamics_context(load_frac):
    """The context of test_restart_dynamics (viscous damping gamma, top-layer pull force)."""
    return dict(gamma=GAMMA, force=load_frac * SC * A)


def model_lines(deck):
    """The fix property/global, pair, timestep, neighbour and group lines of a block setup: the
    `keep` of test_restart_head (redefined after read_restart)."""
    keep = ("fix m", "fix p", "pair_", "timestep", "neighbor", "neigh_modify", "newton", "communicate",
            "group ", "region bot", "region top")
    return "\n".join(ln for ln in deck.splitlines() if ln.startswith(keep))


# ---------------------------------------------------------------- (a) PSC / ageing bond state
# compute pair/gran/local id history of `hertz tangential history cohesion parallel/bond`:
# id1 id2 periodic-flag, then 19 bond values (15 + the Kelvin state) and 3 tangential values
# (measured: c_pgl[26] is "accessed out-of-range")
BOND_PAIR_COLS = 3 + 19 + 3
N_A, M_A = 1500, 1500
CREEP_DT = {"psc": 20.0, "ageing": 0.5}     # s of creep time per step (constant increment)
LOAD_A = 0.3                                 # top-layer pull / (sigma_c A)
PB_THERMO = "step f_pb[1] f_pb[2] f_pb[3] f_pb[4] f_pb[5] f_pb[6]"


def bond_deck(degradation, runs, restart=False, resume=False):
    """runs: the `run` lengths of this process; restart: write rst.restart after them; resume:
    continue from rst.restart (templates/scripted/test_restart_bond.in.j2)."""
    setup = block_setup(degradation)
    return scripted.render("test_restart_bond", resume=resume, setup=setup, procs="", restart_file="rst.restart",
                           keep=model_lines(setup), creep_dt=CREEP_DT[degradation], thermo_cols=PB_THERMO,
                           runs=runs, restart=restart, **dynamics_context(LOAD_A), **dump_context(BOND_PAIR_COLS))


# ---------------------------------------------------------------- (b) creep/clock mid-stage
CC_COLS = "step " + " ".join(f"f_cc[{k}]" for k in range(1, 11)) + " " + \
    " ".join(f"f_pb[{k}]" for k in range(1, 7))
CHUNK = 500
STAGE_H = 168.0
BLOCK_BETA1 = 1e-10     # [m/s]: a few bonds of the block fail within the 168 h stage (as in test_creep_clock)
LOAD_CC = 0.45
N_LOAD = 4000


def clock_props():
    return psc_props(0.3 * SC, BLOCK_BETA1, 4.0)


def clock_deck(chunks_first=0, restart=False, resume=False, procs="", save_chunks=False,
               pause=None, restart_file="rst.restart", chunk_run="pre no post no"):
    """A 168 h PSC creep-clock stage of the bonded block, in chunks of CHUNK steps.

    chunks_first: number of chunks run before write_restart (restart=True) or before the loop to
    the end of the stage (0: straight to the end). resume: continue from `restart_file`.
    save_chunks: write_restart rst.<step>.restart after every chunk (a resumable schedule).
    pause: after the chunks_first chunks, print PAUSED and sleep (a process to kill)."""
    setup = block_setup("psc", procs=procs, props=clock_props())
    return scripted.render("test_restart_clock", resume=resume, setup=setup, procs=procs, restart_file=restart_file,
                           keep=model_lines(setup), n_load=N_LOAD, stage_h=STAGE_H, thermo_cols=CC_COLS,
                           chunk=CHUNK, chunk_args=chunk_run, save_chunks=save_chunks,
                           chunks_first=chunks_first, restart=restart, pause=pause,
                           **dynamics_context(LOAD_CC), **dump_context(BOND_PAIR_COLS))


# ================================================================= tests
def _last(res, ncols):
    return thermo_rows(res, ncols)[-1]


@pytest.mark.parametrize("degradation", ["psc", "ageing"])
def test_bond_degradation_state_survives_restart(run_deck, tmp_path, degradation):
    """(a) N + M steps in one process vs N steps, write_restart, read_restart in a new process,
    M steps: every atom value and every bond history value (bond radius of PSC, strength and
    integral G of ageing, forces, moments) bit-identical; the same breaks after the restart.
    The straight run is `run N` + `run M` (one process): a new `run` re-evaluates the forces in
    its setup with full-step velocities (fix viscous, damping) where the step used half-step ones,
    so `run N+M` differs from `run N; run M` (measured on this nearly static block: 1e-17 m in x,
    1e-13 relative in f; 5e-4 in v for a moving damped bond, see test (f)) whether or not a
    restart is involved; the restart is compared with the same run boundary."""
    straight = run_deck(bond_deck(degradation, [N_A, M_A]), subdir="straight")
    part = run_deck(bond_deck(degradation, [N_A], restart=True), subdir="part")
    (tmp_path / "resumed").mkdir()
    (tmp_path / "resumed" / "rst.restart").write_bytes((part.workdir / "rst.restart").read_bytes())
    resumed = run_deck(bond_deck(degradation, [M_A], resume=True), subdir="resumed")
    assert_identical(read_atoms(straight.workdir), read_atoms(resumed.workdir), "atoms")
    ps, pr = read_pairs(straight.workdir), read_pairs(resumed.workdir)
    assert_identical(ps, pr, "pair histories")
    ncol = len(PB_THERMO.split())
    assert _last(straight, ncol) == _last(resumed, ncol)          # breaks, bonds, creep time, dt_safe
    after = [r for r in crack_rows(straight.workdir) if r[0] > N_A]
    assert after == crack_rows(resumed.workdir)
    # the state the restart carried was evolving: degradation went on and bonds broke after it
    assert len(after) >= 3
    assert _last(resumed, ncol)[4] == pytest.approx((N_A + M_A) * CREEP_DT[degradation], rel=1e-12)
    bonded = ps[ps[:, 3] == 1]
    if degradation == "psc":
        assert bonded[:, 4].min() < 0.999 * R                     # bond radius shrank
    else:
        assert bonded[:, 9].max() > 0 and np.all(bonded[:, 5] <= bonded[:, 7])   # G > 0, sigma_c <= sigma_c0
    print(f"{degradation}: {len(ps)} pairs, {len(after)} breaks after the restart, "
          f"min bond radius {bonded[:, 4].min():.9g} m, max G {bonded[:, 9].max():.6g}: bit-identical")


CC_NCOL = len(CC_COLS.split())
CC_RESTART_CHUNKS = 3      # restart at step N_LOAD + 3*CHUNK = 5500, before the break cascade


def test_creep_clock_state_survives_restart(run_deck, tmp_path):
    """(b) a 168 h PSC creep-clock stage restarted in its middle (stage time 23.5 h of 168, 14 of
    its 24 increments, one break behind it and 16 ahead): the stage ends at the same step with
    every clock counter (time, increments, steps since the last one, breaks, steps at the cap)
    and every atom and bond value bit-identical, and the same breaks."""
    straight = run_deck(clock_deck(CC_RESTART_CHUNKS), subdir="straight")
    part = run_deck(clock_deck(CC_RESTART_CHUNKS, restart=True), subdir="part")
    (tmp_path / "resumed").mkdir()
    (tmp_path / "resumed" / "rst.restart").write_bytes((part.workdir / "rst.restart").read_bytes())
    resumed = run_deck(clock_deck(resume=True), subdir="resumed")
    at_restart = _last(part, CC_NCOL)
    s_end, r_end = _last(straight, CC_NCOL), _last(resumed, CC_NCOL)
    assert s_end == r_end
    assert_identical(read_atoms(straight.workdir), read_atoms(resumed.workdir), "atoms")
    assert_identical(read_pairs(straight.workdir), read_pairs(resumed.workdir), "pair histories")
    brk = N_LOAD + CC_RESTART_CHUNKS * CHUNK
    assert [r for r in crack_rows(straight.workdir) if r[0] > brk] == crack_rows(resumed.workdir)
    # the restart fell inside the stage, with increments and breaks on both sides
    assert 0 < at_restart[1] < STAGE_H * 3600 and at_restart[4] >= 1 and at_restart[6] == 0
    assert r_end[6] == 1 and r_end[1] == pytest.approx(STAGE_H * 3600, rel=1e-12)
    assert r_end[4] > at_restart[4] and len(crack_rows(resumed.workdir)) >= 3
    print(f"creep clock: restart at {at_restart[2]:.4g} h ({at_restart[4]:.0f} increments, "
          f"{at_restart[8]:.0f} breaks), end {r_end[2]:.4g} h at step {r_end[0]:.0f} "
          f"({r_end[4]:.0f} increments, {r_end[8]:.0f} breaks): bit-identical")


def test_creep_clock_stage_one_vs_two_ranks(run_deck):
    """(e) The creep-clock stage on 1 and on 2 ranks (the block is cut across its bonds): the same
    bonds break at the same steps in the same mode, the stage ends at the same step after the same
    number of increments and creep time. Not bit-identical: on 2 ranks the six bond forces of an
    atom are summed in another order and R (the unbalanced-force ratio) is an MPI sum, so the
    doubles differ by round-off; measured max |diff| / column scale 1.4e-13 over the atom values
    (positions 1 ulp), 1.6e-13 over the bond histories, 2e-15 in the clock's R and dt_safe. The
    bound 1e-12 of the column scale is that round-off with a margin of 6; a lost or doubled
    ghost-bond contribution changes values at the 1e-3 level and moves the breaks."""
    one = run_deck(clock_deck(), np=1, subdir="np1")
    two = run_deck(clock_deck(procs="processors 2 1 1"), np=2, subdir="np2")
    key = lambda rows: sorted((int(r[0]), int(r[5]), int(r[6]), int(r[7])) for r in rows)
    c1, c2 = crack_rows(one.workdir), crack_rows(two.workdir)
    assert len(c1) >= 5 and key(c1) == key(c2)
    np.testing.assert_allclose(sorted(r[1] for r in c1), sorted(r[1] for r in c2), rtol=1e-12)
    e1, e2 = _last(one, CC_NCOL), _last(two, CC_NCOL)
    exact = [0, 1, 2, 4, 6, 7, 8, 9, 10, 11, 12, 13, 14, 16]      # step, time, counts, done, bonds
    assert [e1[i] for i in exact] == [e2[i] for i in exact]
    assert e2[5] == pytest.approx(e1[5], rel=1e-12) and e2[15] == pytest.approx(e1[15], rel=1e-12)
    worst = {}
    for what, a, b, nid in (("atoms", read_atoms(one.workdir), read_atoms(two.workdir), 1),
                            ("pairs", read_pairs(one.workdir, BOND_FLIP), read_pairs(two.workdir, BOND_FLIP), 2)):
        assert a.shape == b.shape
        assert np.array_equal(a[:, :nid], b[:, :nid])              # same atoms / same bonded pairs
        scale = np.maximum(np.abs(a).max(axis=0), 1e-300)
        rel = (np.abs(a - b) / scale).max()
        worst[what] = rel
        assert rel < 1e-12, f"{what}: max |diff|/scale {rel:.3g}"
    print(f"1 vs 2 ranks: {len(c1)} breaks identical, max |diff|/scale atoms {worst['atoms']:.3g}, "
          f"pairs {worst['pairs']:.3g}")


# ---------------------------------------------------------------- (c) Burgers + rolling history
# compute pair/gran/local id history of `tangential burgers rolling_friction iwashita_oda`:
# id1 id2 periodic-flag, 8 Burgers values, 4 rolling values
BURGERS_PAIR_COLS = 3 + 8 + 4


def burgers_deck(**kw):
    """test_contact_creep.assembly_deck (n_creep 1000, restart_out / restart_in in kw) with the
    history compute before its first run and the state dump (test_restart_burgers)."""
    return scripted.render("test_restart_burgers", assembly=assembly_deck(n_creep=1000, **kw),
                           **dump_context(BURGERS_PAIR_COLS))


def test_burgers_and_rolling_history_survive_restart(run_deck, tmp_path):
    """(c) A settling assembly with Burgers contact creep and Iwashita-Oda rolling resistance
    (test_contact_creep.assembly_deck: 20000 Hertz-Mindlin steps, then creep): 1000 creep steps,
    write_restart, 1000 more, against the same deck continued from the restart file in a new
    process. Every atom value and every contact's 12 history values (shear, Kelvin and Maxwell
    slots, rolling moment) bit-identical."""
    a = run_deck(burgers_deck(restart_out="mid.restart"), subdir="straight")
    b = run_deck(burgers_deck(restart_in=str(a.workdir / "mid.restart")), subdir="resumed")
    pa, pb = read_pairs(a.workdir), read_pairs(b.workdir)
    assert len(pa) > 30
    assert np.abs(pa[:, 6:11]).max() > 0          # Kelvin/Maxwell slots in use (creep phase)
    assert np.abs(pa[:, 11:14]).max() > 0         # rolling moments
    assert_identical(read_atoms(a.workdir), read_atoms(b.workdir), "atoms")
    assert_identical(pa, pb, "contact histories")
    print(f"burgers + rolling: {len(pa)} contacts, bit-identical after the restart")


# ---------------------------------------------------------------- (d) servo integral term
SERVO_N, SERVO_M = 14000, 4000
SERVO_TARGET = 1.0e5
SERVO_INTEGRAL = "integral 1e-4"          # integral time T [s]: the PI law of the doc page
SERVO_PAIR_COLS = 3 + 3                    # id1 id2 periodic, tangential shear history


def _servo_decks(servo_line_extra, mover_vz=None):
    """(straight, resumed) decks of the platen on a 500-sphere bed: the straight one runs SERVO_N
    steps, writes servo.restart and runs SERVO_M more; the resumed one continues the restart
    file for SERVO_M steps. mover_vz: replace the servo by fix move/mesh at this z velocity (control).
    templates/scripted/test_restart_servo.in.j2 on servo_decks.platen_bed_deck / restart_deck."""
    straight = sd.platen_bed_deck("own", SERVO_TARGET, SERVO_N, extra=servo_line_extra)
    resumed = sd.restart_deck(SERVO_TARGET, SERVO_M)
    assert f"vmax {sd.VMAX}\n" in resumed
    ctx = dict(extra=servo_line_extra, vmax=sd.VMAX, mover_vz=mover_vz, n=SERVO_N, m=SERVO_M,
               **dump_context(SERVO_PAIR_COLS))
    return (scripted.render("test_restart_servo", base=straight, resumed=False, **ctx),
            scripted.render("test_restart_servo", base=resumed, resumed=True, **ctx))


def _servo_pair(run_deck, tmp_path, extra, mover_vz=None):
    straight_deck, resumed_deck = _servo_decks(extra, mover_vz)
    for sub in ("straight", "resumed"):
        sd.write_platen(tmp_path / sub)
    a = run_deck(straight_deck, subdir="straight")
    (tmp_path / "resumed" / "servo.restart").write_bytes((a.workdir / "servo.restart").read_bytes())
    b = run_deck(resumed_deck, subdir="resumed")
    return a, b


def test_mesh_moved_by_core_fix_survives_restart(run_deck, tmp_path):
    """Control of the servo test: the same bed, platen mesh and restart decks with the platen
    moved by LIGGGHTS's own fix move/mesh (pushing in at 5 mm/s): bit-identical after the
    restart, so the deck pair and the mesh, wall and contact restart carry everything."""
    a, b = _servo_pair(run_deck, tmp_path, "", mover_vz=-0.005)
    pa = read_pairs(a.workdir)
    assert len(pa) > 500
    assert_identical(read_atoms(a.workdir), read_atoms(b.workdir), "atoms")
    assert_identical(pa, read_pairs(b.workdir), "contact histories")


def test_servo_integral_survives_restart(run_deck, tmp_path):
    """(d) fix servo/wall/stress with an integral term holding a platen at 100 kPa on a
    500-sphere bed: SERVO_N servo steps (the wall has reached the target and holds it), write_restart,
    SERVO_M more, against SERVO_M steps continued from the restart file in a new process (the fix
    redefined with the same ID): the wall's stress, velocity, position and every atom and contact
    value bit-identical. The error integral is not an output; a lost or re-zeroed integral
    changes the wall velocity of the first step after the restart and with it everything after.
    (Before b62d61e the mesh velocity of the last move was not in the restart file: measured then
    at the first print 50 steps after the restart wall velocity -3.14837e-5 vs -3.14924e-5 m/s,
    sigma 187.93 vs 187.58 Pa (0.19 %) in the approach at vmax.)"""
    a, b = _servo_pair(run_deck, tmp_path, SERVO_INTEGRAL)
    ra, rb = _last(a, 9), _last(b, 9)
    assert ra[4] > 10 and abs(ra[1] / SERVO_TARGET - 1) < 0.05     # contacts; wall holds the target
    print(f"servo with integral: straight sigma {ra[1]!r} Pa, v {ra[3]!r}; resumed {rb[1]!r} Pa, v {rb[3]!r}")
    assert ra[0] == rb[0]
    assert ra == rb                                         # sigma, target, v, Nc, position, kn, area, cn
    assert_identical(read_atoms(a.workdir), read_atoms(b.workdir), "atoms")
    assert_identical(read_pairs(a.workdir), read_pairs(b.workdir), "contact histories")


# ---------------------------------------------------------------- (f) kill and resume
KILL_AFTER_CHUNKS = 4       # the process is killed at step N_LOAD + 4*CHUNK = 6000, mid-cascade
FULL_CHUNK = "post no"      # chunks that are full runs: a resume adds no other setup


def test_creep_stage_killed_and_resumed_from_last_restart(run_deck, liggghts_bin, tmp_path):
    """(f) The creep-clock stage writes a restart file after every chunk of CHUNK steps
    (`write_restart rst.${s}.restart` in the chunk loop); the process is killed (SIGKILL) in the
    middle of the stage, in the middle of its break cascade; the stage is resumed from the newest restart file in a new process. Nothing
    is lost: the breaks before the restart step (killed run's crack log) plus those of the resumed
    run are exactly the breaks of the uninterrupted stage, and the final clock counters, atom
    and bond values are bit-identical to it.

    The chunks are full runs (`run C post no`). With the doc page's `run C pre no post no`
    chunks the resumed stage is NOT the uninterrupted one: the first run after read_restart must
    be a full run, whose setup evaluates fix viscous (any velocity-dependent force) with the
    full-step velocities where the uninterrupted step used half-step ones (LIGGGHTS core
    behaviour, not a lost state: measured on a loaded, damped bond 5e-4 relative in v five steps
    after a `run 0`, nothing without fix viscous, nothing after `run 0 pre no`); in this cascade
    that moved a break from step 6216 to 6218.
    The restart files are written by write_restart between the chunks, not by the `restart N`
    command: a file that `restart N` writes in the middle of a run carries pair contact
    histories that do not belong to its positions (LIGGGHTS core, pristine models too: a
    Hertz-Mindlin assembly resumed from such a file is 2.5e-10 m / 1e-3 in v off after 1000
    steps, from a write_restart file bit-identical); the bond forces of the block differed by
    1e-2 of their scale right after such a resume."""
    straight = run_deck(clock_deck(chunk_run=FULL_CHUNK), subdir="straight")
    work = tmp_path / "killed"
    work.mkdir()
    (work / "in.deck").write_text(clock_deck(KILL_AFTER_CHUNKS, save_chunks=True, pause=600,
                                                   chunk_run=FULL_CHUNK))
    proc = subprocess.Popen(["mpirun", "-np", "1", str(liggghts_bin), "-in", "in.deck", "-echo", "screen"],
                            cwd=work, env=mpi_env(), stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, start_new_session=True)
    t0, out = time.time(), []
    try:
        for line in proc.stdout:                 # wait until the stage is paused mid-way
            out.append(line)
            if line.startswith("PAUSED") or time.time() - t0 > 120:
                break
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
    assert any(ln.startswith("PAUSED") for ln in out), "".join(out[-20:])
    assert proc.returncode != 0                  # killed, not finished
    files = sorted(work.glob("rst.*.restart"), key=lambda p: int(p.name.split(".")[1]))
    last = files[-1]
    step_last = int(last.name.split(".")[1])
    assert step_last == N_LOAD + KILL_AFTER_CHUNKS * CHUNK and len(files) == KILL_AFTER_CHUNKS
    before = [r for r in crack_rows(work) if r[0] <= step_last]
    assert crack_rows(work) == before            # nothing after the restart step was logged
    (tmp_path / "resumed").mkdir()
    (tmp_path / "resumed" / last.name).write_bytes(last.read_bytes())
    resumed = run_deck(clock_deck(resume=True, restart_file=last.name, chunk_run=FULL_CHUNK), subdir="resumed")
    assert before + crack_rows(resumed.workdir) == crack_rows(straight.workdir)
    assert len(before) >= 2 and len(crack_rows(resumed.workdir)) >= 3     # breaks on both sides
    assert _last(straight, CC_NCOL) == _last(resumed, CC_NCOL)
    assert_identical(read_atoms(straight.workdir), read_atoms(resumed.workdir), "atoms")
    assert_identical(read_pairs(straight.workdir), read_pairs(resumed.workdir), "pair histories")
    print(f"killed at step {step_last} after {len(before)} breaks, resumed from {last.name}: "
          f"{len(crack_rows(resumed.workdir))} more, same {len(crack_rows(straight.workdir))} breaks, bit-identical")


# ---------------------------------------------------------------- membrane (fix membrane/flexible)
def membrane_restart_deck(**kw):
    """membrane_decks.empty_membrane_deck(**kw) and a `run 0` printing the 18 outputs of the fix
    at %.17g (test_restart_membrane)."""
    import membrane_decks as md
    return scripted.render("test_restart_membrane", membrane=md.empty_membrane_deck(**kw), fmt=FMT17)


def test_membrane_state_survives_restart(run_deck, tmp_path):
    """A membrane in motion (top platen moved, internal pressure, not yet at rest; the deck of
    test_membrane.test_restart_round_trip): 1500 steps, write_restart, 1500 more, against 1500
    steps continued from the restart file in a new process. All 18 global outputs of the fix
    (volume, area, pressure force, height, radii, platen forces, energy, hoop strain) at %.17g
    bit-identical (that test compares 8 of them at rel 1e-10)."""
    import membrane_decks as md
    p_in = 2.0e4
    for sub in ("straight", "resumed"):
        md.write_assets(tmp_path / sub)
    a = run_deck(membrane_restart_deck(pressure=-p_in, steps=1500, top_velocity=0.02, move_steps=500,
                                       restart_out="mem.restart"), subdir="straight")
    (tmp_path / "resumed" / "mem.restart").write_bytes((a.workdir / "mem.restart").read_bytes())
    b = run_deck(membrane_restart_deck(pressure=-p_in, steps=1500, restart_in="mem.restart"), subdir="resumed")
    ra, rb = _last(a, 19), _last(b, 19)
    assert ra[0] == rb[0] == 3500
    assert ra[2] != 0.0 and ra[17] != 0.0             # strained membrane with elastic energy
    assert ra == rb
