"""Binary tests of cohesion model parallel/bond + fix parallel/bond against closed forms.

One bond: axial k̄n·A, shear k̄s·A, bending k̄n·I, twisting k̄s·J; breaks at σ̄c (tension) and τ̄c
(shear); a bonded chain as a cantilever (F·L³/(3EI)); PSC and ageing under constant load against
the integrals of their rate laws; 1 vs 2 ranks; restart; no re-bonding; crack-log counts.
"""
import math
import re
import subprocess

import pytest

from tools import scripted
from tools.runner import mpi_env

pytestmark = pytest.mark.slow

R = 1e-3            # particle radius [m]
KN, KS = 1e12, 4e11  # bond stiffness per area [Pa/m]
SC, TC = 1e7, 1.5e7  # tensile / shear strength [Pa]
A = math.pi * R**2
I = math.pi * R**4 / 4
J = math.pi * R**4 / 2
GAP = 1e-6          # initial surface gap of bonded neighbours [m]
DT = 1e-7


def header(ntypes=1, extra_props="", box=0.01, boundary="f f f", procs="", sc_sd=0):
    return scripted.render("test_bond_header", ntypes=ntypes, extra_props=extra_props, box=box,
                           boundary=boundary, procs=procs, kn=KN, ks=KS, sc=SC, sc_sd=sc_sd, tc=TC,
                           dt=DT)


def pair_deck(moves, nsteps, extra="", fixpb="fix pb all parallel/bond seed 1 gap 1e-5 file cracks.txt"):
    """Two atoms along x: 1 at the origin (not integrated), 2 at 2R+GAP; `moves` = fix move lines."""
    return header() + scripted.render("test_bond_pair", x2=2 * R + GAP, diameter=2 * R, fixpb=fixpb,
                                      moves=moves, extra=extra, nsteps=nsteps)


def last_thermo(log_text, ncols=None):
    rows = []
    for ln in log_text.splitlines():
        p = ln.split()
        if not p:
            continue
        try:
            vals = [float(v) for v in p]
        except ValueError:
            continue
        if ncols is None or len(vals) == ncols:
            rows.append(vals)
    return rows


def thermo_rows(res, ncols):
    return last_thermo(res.log.read_text(), ncols)


def cracks(res):
    path = res.workdir / "cracks.txt"
    return [ln.split() for ln in path.read_text().splitlines() if ln and not ln.startswith("#")]


# ---------------------------------------------------------------- stiffness of one bond
N_STIFF = 1000


@pytest.mark.parametrize("case", ["axial", "shear", "bending", "twisting"])
def test_single_bond_stiffness(run_deck, case):
    v, w = 1e-3, 1.0          # [m/s], [rad/s]
    period = 2 * math.pi / w
    x2 = 2 * R + GAP
    d = x2 / 2
    if case == "axial":
        moves = "fix mv a2 move linear 1e-3 0 0"
    elif case == "shear":
        moves = "fix mv a2 move linear 0 1e-3 0"
    elif case == "bending":   # opposite spins about y: relative rotation 2θ, no shear at the centre
        moves = (f"fix mv1 a1 move rotate 0 0 0 0 -1 0 {period}\n"
                 f"fix mv2 a2 move rotate {x2} 0 0 0 1 0 {period}")
    else:
        moves = f"fix mv a2 move rotate {x2} 0 0 1 0 0 {period}"
    res = run_deck(pair_deck(moves, N_STIFF), subdir=case)
    step, f2x, f2y, t2x, t2y, nt, ns, nb, ct, nc = thermo_rows(res, 10)[-1]
    assert nb == 1 and nc == 1 and nt == 0 and ns == 0
    t = N_STIFF * DT
    if case == "axial":
        measured, expected = -f2x / (v * t), KN * A
    elif case == "shear":
        measured, expected = -f2y / (v * t), KS * A
    elif case == "bending":
        measured, expected = -t2y / (2 * w * t), KN * I
    else:
        measured, expected = -t2x / (w * t), KS * J
    print(f"{case}: measured {measured:.6g} expected {expected:.6g}")
    assert measured == pytest.approx(expected, rel=0.01)


# ---------------------------------------------------------------- strength of one bond
@pytest.mark.parametrize("case", ["tension", "shear"])
def test_single_bond_breaks_at_strength(run_deck, case):
    v = 1e-2
    moves = "fix mv a2 move linear 1e-2 0 0" if case == "tension" else "fix mv a2 move linear 0 1e-2 0"
    strength, k = (SC, KN) if case == "tension" else (TC, KS)
    n_break = strength / (k * v * DT)          # steps to reach the strength
    nsteps = int(n_break * 1.2)
    res = run_deck(pair_deck(moves, nsteps), subdir=case)
    step, f2x, f2y, t2x, t2y, nt, ns, nb, ct, nc = thermo_rows(res, 10)[-1]
    assert nb == 0 and f2x == 0 and f2y == 0
    rec = cracks(res)
    assert len(rec) == 1
    st, ctime, x, y, z, mode, id1, id2, sig, tau, sc, tc = rec[0]
    assert (int(id1), int(id2)) == (1, 2)
    if case == "tension":
        assert (nt, ns, int(mode)) == (1, 0, 1)
        assert float(sig) == pytest.approx(SC, rel=0.01)
    else:
        assert (nt, ns, int(mode)) == (0, 1, 2)
        assert float(tau) == pytest.approx(TC, rel=0.01)
    assert int(st) == pytest.approx(n_break, rel=0.01)
    assert float(x) == pytest.approx(R + GAP / 2, rel=0.02)


# ---------------------------------------------------------------- cantilever
def test_cantilever_tip_deflection(run_deck):
    nb = 10
    L = 2 * R + GAP
    E = KN * L                 # equivalent beam modulus of a bond segment of length L
    EI = E * I
    Ltot = nb * L
    delta_target = 2e-5
    F = 3 * EI * delta_target / Ltot**3
    mass = 2500 * 4 / 3 * math.pi * R**3
    omega1 = 1.875**2 * math.sqrt(EI / (mass / L * Ltot**4))
    gamma = 2 * omega1 * mass           # viscous damping ~ critical for mode 1
    deck = header(box=0.03) + scripted.render("test_bond_cantilever", xs=[k*L for k in range(nb + 1)], diameter=2 * R,
                                             tip=nb + 1, gamma=gamma, force=F)
    res = run_deck(deck, subdir="cantilever")
    rows = thermo_rows(res, 3)
    step, dy, nbond = rows[-1]
    assert nbond == nb
    expected = F * Ltot**3 / (3 * EI)
    print(f"cantilever: tip deflection {dy:.6g} m, F L^3/(3EI) = {expected:.6g} m, ratio {dy/expected:.4f}")
    assert abs(rows[-2][1] - dy) < 1e-3 * abs(dy)      # static
    assert dy == pytest.approx(expected, rel=0.05)


# ---------------------------------------------------------------- degradation under constant load
def creep_deck(load_frac, degr_props, n_load=4000, n_creep=6000, creep_fraction=1e-4):
    F = load_frac * SC * A
    mass = 2500 * 4 / 3 * math.pi * R**3
    gamma = 3 * 2 * math.sqrt(KN * A * mass)       # overdamped loading (3x critical): no overshoot
    return header(extra_props=degr_props) + scripted.render(
        "test_bond_creep", x2=2 * R + GAP, diameter=2 * R, creep_fraction=creep_fraction, gamma=gamma,
        force=F, n_load=n_load, n_creep=n_creep), F


def psc_props(sigma_a, beta1, beta2):
    return scripted.render("test_bond_psc_props", sigma_a=sigma_a, beta1=beta1, beta2=beta2)


def test_psc_time_to_failure_matches_integral(run_deck):
    beta1, beta2, sigma_a = 1e-9, 4.0, 0.3 * SC
    deck, F = creep_deck(0.6, psc_props(sigma_a, beta1, beta2))
    res = run_deck(deck, subdir="psc")
    rec = cracks(res)
    assert len(rec) == 1 and int(rec[0][5]) == 1
    t_fail = float(rec[0][1])
    D0 = 2 * R
    Dc = math.sqrt(4 * F / (math.pi * SC))
    nq = 20000
    T = sum((D0 - Dc) / nq / (beta1 * math.exp(beta2 * 4 * F / (math.pi * (Dc + (q + 0.5) * (D0 - Dc) / nq)**2) / SC))
            for q in range(nq))
    print(f"PSC: creep time to failure {t_fail:.6g} s, integral of Eq 1 {T:.6g} s")
    assert t_fail == pytest.approx(T, rel=0.02)


def test_psc_nothing_below_threshold(run_deck):
    deck, F = creep_deck(0.25, psc_props(0.3 * SC, 1e-9, 4.0), n_creep=2000)
    deck = deck.replace("variable cdt equal v_on*f_pb[5]", "variable cdt equal v_on*1e6")
    res = run_deck(deck, subdir="psc_below")
    rows = thermo_rows(res, 6)
    step, f2x, nt, nb, ct, maxdt = rows[-1]
    assert nt == 0 and nb == 1 and ct == pytest.approx(2000 * 1e6)   # 2e9 s of creep time
    assert cracks(res) == []
    assert abs(f2x) < 1e-6 * F                        # static: the bond still carries the load
    assert maxdt > 1e300                              # no bond degrades (rate exactly 0)


def test_ageing_time_to_failure_matches_integral(run_deck):
    b1, b2, b3, s = 0.4, 40.0, 5e-11, 0.73          # seed 004 Table I
    props = scripted.render("test_bond_ageing_old_names", b1=b1, b2=b2, b3=b3)
    deck, F = creep_deck(s, props, n_creep=3000, creep_fraction=1e-3)
    res = run_deck(deck, subdir="ageing")
    rec = cracks(res)
    assert len(rec) == 1
    t_fail = float(rec[0][1])
    tf = (1 - s) / (b3 * math.exp(b2 * (s - b1)))
    print(f"ageing: creep time to failure {t_fail:.6g} s, closed form {tf:.6g} s")
    assert t_fail == pytest.approx(tf, rel=0.01)


# ---------------------------------------------------------------- parallel, restart, no re-bonding
def moving_chain_deck(nsteps, procs="", restart_write=None):
    n = 5
    L = 2 * R + GAP
    return header(procs=procs, box=0.012) + scripted.render(
        "test_bond_chain", xs=[-0.006 + k*L for k in range(n)], diameter=2 * R, nsteps=nsteps,
        restart_write=restart_write)


def read_dump(res):
    lines = (res.workdir / "final.dump").read_text().splitlines()
    k = lines.index(next(l for l in lines if l.startswith("ITEM: ATOMS")))
    return {int(p[0]): [float(v) for v in p[1:]] for p in (l.split() for l in lines[k+1:])}


def test_one_vs_two_ranks(run_deck):
    nsteps = 40000      # the chain crosses x = 0, the boundary between the two sub-domains
    r1 = run_deck(moving_chain_deck(nsteps), np=1, subdir="np1")
    r2 = run_deck(moving_chain_deck(nsteps, procs="processors 2 1 1"), np=2, subdir="np2")
    d1, d2 = read_dump(r1), read_dump(r2)
    assert all(v[0] > 0.002 for v in d1.values())        # crossed
    # bit-identical (%.17g round-trips a double): a 4-atom chain has no summation-order freedom
    assert d2 == d1
    row1, row2 = thermo_rows(r1, 5)[-1], thermo_rows(r2, 5)[-1]
    assert row1[1:4] == row2[1:4]
    assert row1[3] > 0             # bonds survived the migration


def test_restart_continues_identically(run_deck):
    full = run_deck(moving_chain_deck(20000), subdir="full")
    first = run_deck(moving_chain_deck(10000, restart_write="pb.restart"), subdir="part")
    keep = "\n".join(l for l in header().splitlines() if l.startswith("fix ") or l.startswith("pair_")
                     or l.startswith("timestep"))
    cont = scripted.render("test_bond_chain_resume", restart=first.workdir / "pb.restart", keep=keep)
    second = run_deck(cont, subdir="cont")
    d1, d2 = read_dump(full), read_dump(second)
    assert d2 == d1              # bit-identical: every bond history value is in the restart file


def test_broken_bonds_never_reform_and_log_counts(run_deck):
    # pull a 4-atom chain apart at both ends, then push it back into contact, then pull again
    n = 4
    L = 2 * R + GAP
    deck = header(box=0.02) + scripted.render("test_bond_reform", xs=[k*L for k in range(n)], diameter=2 * R, last=n)
    res = run_deck(deck, subdir="reform")
    rows = thermo_rows(res, 5)
    created = rows[-1][4]
    assert created == n - 1
    intact = [r[3] for r in rows]
    first_zero = intact.index(min(intact))
    assert all(b <= intact[k - 1] for k, b in enumerate(intact) if k > 0)   # never increases
    nt, ns, nb = rows[-1][1:4]
    assert nt + ns == created - nb and nt + ns > 0
    assert len(cracks(res)) == nt + ns
    assert first_zero < len(rows)


# ---------------------------------------------------------------- parameter checks
def error_lines(liggghts_bin, deck, workdir):
    """Run a deck that must fail; decode leniently (LIGGGHTS 3.8.0's Error::all may print a
    dangling 'tip of the day' pointer, i.e. random bytes, after the ERROR line)."""
    workdir.mkdir(parents=True, exist_ok=True)
    (workdir / "in.deck").write_text(deck)
    p = subprocess.run(["mpirun", "-np", "1", str(liggghts_bin), "-in", "in.deck", "-echo", "none"],
                       cwd=workdir, env=mpi_env(), capture_output=True, timeout=120)
    out = (p.stdout + p.stderr).decode("utf-8", errors="replace")
    assert p.returncode != 0
    return [ln.strip() for ln in out.splitlines() if ln.strip().startswith("ERROR")]


@pytest.mark.parametrize("prop,value,needle", [
    ("pbRadiusMultiplier", "0", "pbRadiusMultiplier must be > 0"),
    ("pbNormalStiffness", "-1", "pbNormalStiffness must be >= 0"),
    ("pbTensileStrength", "-5", "pbTensileStrength must be >= 0"),
])
def test_parameter_errors(liggghts_bin, tmp_path, prop, value, needle):
    deck = pair_deck("", 10)
    deck = re.sub(rf"(fix p\d+ all property/global {prop} peratomtypepair 1) \S+", rf"\1 {value}", deck)
    errors = error_lines(liggghts_bin, deck, tmp_path / prop)
    assert any(needle in e and "cohesion model parallel/bond" in e for e in errors), errors


def test_psc_threshold_above_strength_is_an_error(liggghts_bin, tmp_path):
    deck = pair_deck("", 10).replace("pair_style gran", psc_props(2 * SC, 1e-9, 4.0) + "\npair_style gran")
    errors = error_lines(liggghts_bin, deck, tmp_path / "sa")
    assert any("pbCorrosionThreshold must be below pbTensileStrength" in e for e in errors), errors


def test_missing_fix_is_an_error(liggghts_bin, tmp_path):
    deck = re.sub(r"thermo_style.*", "thermo_style custom step", pair_deck("", 10, fixpb=""))
    errors = error_lines(liggghts_bin, deck, tmp_path / "nofix")
    assert any("requires a fix parallel/bond" in e for e in errors), errors


def test_missing_atom_style_sphere_is_an_error(liggghts_bin, tmp_path):
    """atom_style atomic (no radius, omega, torque) is refused by fix parallel/bond itself, at the
    command, before a core command (here `set diameter`) can stop the deck with its own error."""
    deck = pair_deck("", 10).replace("atom_style sphere", "atom_style atomic")
    deck = deck.replace(f"set atom * diameter {2*R} density 2500\n", "")
    errors = error_lines(liggghts_bin, deck, tmp_path / "atomic")
    assert errors and errors[0].startswith("ERROR: Illegal fix parallel/bond command: requires atom_style sphere"), errors


# ---------------------------------------------------------------- creation restricted by type pair and group
def test_creation_restricted_by_type_pair_and_group(run_deck):
    L = 2 * R + GAP
    deck = header(ntypes=2, extra_props="fix p13 all property/global pbBondable peratomtypepair 1 1")
    deck = re.sub(r"peratomtypepair 1 (\S+)", r"peratomtypepair 2 \1 \1 \1 \1", deck)
    deck = deck.replace("pbBondable peratomtypepair 2 1 1 1 1", "pbBondable peratomtypepair 2 1 1 1 0")
    deck = deck.replace("peratomtype 1e8", "peratomtype 1e8 1e8").replace("peratomtype 0.25", "peratomtype 0.25 0.25")
    # atoms 1(t1) 2(t2) 3(t2) 4(t1) 5(t1): 1-2 bond, 2-3 not (2-2 not bondable), 3-4 bond, 4-5 not (5 outside group)
    types = [1, 2, 2, 1, 1]
    deck += scripted.render("test_bond_restricted", types=types, spacing=L, diameter=2 * R)
    res = run_deck(deck, subdir="restrict")
    step, nb, nc = thermo_rows(res, 3)[-1]
    assert (nb, nc) == (2, 2)


# ---------------------------------------------------------------- break events for dump local
# Twelve dimers, each pulled apart by prescribed motions (fix move linear, both atoms, opposite
# velocities ±v_k): tension along the dimer axis (breaks when k̄n·Δu = σ̄c, Δu = 2·v_k·t), shear
# across it (k̄s·Δu = τ̄c; the normal stretch is second order, ~1e-3 σ̄c) or at rest (never
# breaks). The speeds differ per dimer so the breaks fall into several output windows; dimers at
# x ≈ 0 straddle the boundary of the 2-rank decomposition.
LOCAL_EVERY = 250
N_DIMERS = 12
V_PULL = 0.05                  # [m/s] of each atom, dimer k pulled at V_PULL*(1 + 0.15k)
LOCAL_COLS = "step creep_time x y z mode id1 id2 sigma tau sigma_c tau_c".split()


def dimer_kind(k):
    return ("tension", "shear", "rest")[k % 3]


def dimer_speed(k):
    return V_PULL * (1 + 0.15 * k)


def dimer_break_step(k):
    """closed form: the bond stress reaches the strength after this many steps (None: never)."""
    strength, stiff = {"tension": (SC, KN), "shear": (TC, KS)}.get(dimer_kind(k), (None, None))
    return None if strength is None else strength / (stiff * 2 * dimer_speed(k) * DT)


def dimer_centre(k):
    """bond centre of dimer k: fixed, the two atoms move with opposite velocities."""
    L = 2 * R + GAP
    return (k - 3) * 1.3 * L, (k % 4 - 1.5) * 3 * L     # dimer 3 (tension) straddles x = 0


def dimers_deck(nsteps, procs=""):
    L = 2 * R + GAP
    atoms, moves = [], []
    for k in range(N_DIMERS):
        xc, y0 = dimer_centre(k)
        x0 = xc - L / 2
        atoms += [(f"{x0:.10g}", f"{y0:.10g}"), (f"{x0 + L:.10g}", f"{y0:.10g}")]
        v = dimer_speed(k)
        vel = {"tension": (v, 0.0), "shear": (0.0, v), "rest": (0.0, 0.0)}[dimer_kind(k)]
        moves += [(a, f"{sgn * vel[0]:.10g}", f"{sgn * vel[1]:.10g}") for a, sgn in ((2 * k + 1, -1), (2 * k + 2, 1))]
    cols = " ".join(f"f_pb[{c + 1}]" for c in range(len(LOCAL_COLS)))
    return header(box=0.03, procs=procs) + scripted.render(
        "test_bond_dimers", atoms=atoms, moves=moves, diameter=2 * R, local_every=LOCAL_EVERY, cols=cols,
        nsteps=nsteps)


def read_dump_local(path):
    """[(dump step, row dict)] of every entry of every snapshot of a dump local file."""
    lines = path.read_text().splitlines()
    out, k = [], 0
    while k < len(lines):
        if lines[k].startswith("ITEM: TIMESTEP"):
            snap = int(lines[k + 1])
            n = int(lines[k + 3])
            head = next(j for j in range(k, len(lines)) if lines[j].startswith("ITEM: ENTRIES"))
            for ln in lines[head + 1: head + 1 + n]:
                out.append((snap, dict(zip(LOCAL_COLS, map(float, ln.split())))))
            k = head + 1 + n
        else:
            k += 1
    return out


def test_break_events_in_dump_local(run_deck):
    nsteps = int(1.1 * max(dimer_break_step(k) or 0 for k in range(N_DIMERS)))
    nsteps = (nsteps // LOCAL_EVERY + 1) * LOCAL_EVERY
    runs = {np_: run_deck(dimers_deck(nsteps, procs="processors 2 1 1" if np_ == 2 else ""),
                          np=np_, subdir=f"np{np_}") for np_ in (1, 2)}
    expected = {(2 * k + 1, 2 * k + 2): (1 if dimer_kind(k) == "tension" else 2)
                for k in range(N_DIMERS) if dimer_kind(k) != "rest"}
    sets = {}
    for np_, res in runs.items():
        entries = read_dump_local(res.workdir / "breaks.local")
        got = {(int(e["id1"]), int(e["id2"])): int(e["mode"]) for _, e in entries}
        assert len(entries) == len(expected), f"np {np_}: each break listed exactly once"
        assert got == expected, f"np {np_}"
        for snap, e in entries:
            k = int(e["id1"]) // 2
            # listed in the window that contains its step, at the predicted step (closed form)
            assert snap - LOCAL_EVERY < e["step"] <= snap
            assert e["step"] == pytest.approx(dimer_break_step(k), rel=0.01, abs=2)
            assert (e["x"], e["y"], e["z"]) == pytest.approx((*dimer_centre(k), 0.0), abs=1e-9)
            if e["mode"] == 1:
                assert e["sigma"] == pytest.approx(SC, rel=0.01)
            else:
                assert e["tau"] == pytest.approx(TC, rel=0.01)
        # same records as the crack log file, and as the running counts
        log = {(int(r[6]), int(r[7])): (int(r[0]), int(r[5])) for r in cracks(res)}
        assert log == {(int(e["id1"]), int(e["id2"])): (int(e["step"]), int(e["mode"])) for _, e in entries}
        step, nt, ns, nb, nc = thermo_rows(res, 5)[-1]
        assert (nt, ns) == (sum(m == 1 for m in expected.values()), sum(m == 2 for m in expected.values()))
        assert nb == nc - len(expected) and nc == N_DIMERS
        assert len({snap for snap, _ in entries}) >= 3          # spread over several windows
        sets[np_] = sorted((int(e["step"]), int(e["id1"]), int(e["id2"]), int(e["mode"])) for _, e in entries)
    assert sets[1] == sets[2]


@pytest.mark.parametrize("value", ["0", "-3"])
def test_local_every_must_be_positive(liggghts_bin, tmp_path, value):
    deck = pair_deck("", 10, fixpb=f"fix pb all parallel/bond seed 1 local_every {value}")
    errors = error_lines(liggghts_bin, deck, tmp_path / f"le{value}")
    assert any("parallel/bond" in e and "local_every must be > 0" in e for e in errors), errors
