"""Binary tests of `tangential burgers` and `rolling_friction iwashita_oda` (seed 003 Eq 2-12).

Tiny decks (two spheres, or a small assembly) run by the built LIGGGHTS; closed forms from seed 003
and shared/design/verification-anchors.md.
"""
import math

import numpy as np
import pytest

from tools import scripted
from tools.runner import LiggghtsError

pytestmark = pytest.mark.slow

# material (seed 003 Table 1: G = 3 GPa, nu = 0.2) and geometry of the two-sphere decks
G_SHEAR = 3e9
NU = 0.2
YOUNG = 2 * G_SHEAR * (1 + NU)
DENSITY = 2650.0
MU = 0.5              # particle-particle friction (Table 1)
JN = 0.8              # rolling coefficient (Table 1)
ETA = 0.15            # coefficient of rotational sliding (Table 1)
RAD = 1e-3            # sphere radius [m]
N_LOAD = 1.0          # normal force [N]
# viscosities scaled down from Table 1 so that the Kelvin time Ck/Kk is ~2 ms (short decks)
CM_TEST = 12400.0
CK_TEST = 1240.0
DT = 1e-7

YEFF = YOUNG / (2 * (1 - NU ** 2))          # LIGGGHTS Yeff for identical materials
GEFF = G_SHEAR / (2 * (2 - NU))             # LIGGGHTS Geff for identical materials


def hertz_normal_force(reff, delta):
    return 4.0 / 3.0 * YEFF * math.sqrt(reff) * delta ** 1.5


def hertz_mindlin_kt(reff, delta):
    """LIGGGHTS `model hertz` kt = 8 G* sqrt(R* delta) (= seed 003 Eq 2 with R~ = 2 R*)."""
    return 8.0 * GEFF * math.sqrt(reff * delta)


def burgers_creep(T, t, Km, Kk, Cm, Ck):
    return T / Km + T * t / Cm + T / Kk * (1 - np.exp(-Kk * t / Ck))


def burgers_relaxation_modulus(t, Km, Kk, Cm, Ck):
    """F(t)/u0 for a displacement step u0 (verification-anchors.md)."""
    p1 = Cm / Km + Cm / Kk + Ck / Kk
    p2 = Cm * Ck / (Km * Kk)
    q1, q2 = Cm, Cm * Ck / Kk
    A = math.sqrt(p1 * p1 - 4 * p2)
    r1, r2 = (p1 - A) / (2 * p2), (p1 + A) / (2 * p2)
    return (r1, r2, (q1 - q2 * r1) / A, -(q1 - q2 * r2) / A)


def header(tangential="burgers", rolling="off", extra_model="", ntypes=1, creep=None,
           cm=CM_TEST, ck=CK_TEST, box=0.01, mu=MU, dt=DT, scaling=None):
    """Deck head; extra_model: model keywords appended to pair_style (e.g. tangential_damping off);
    scaling: burgersViscosityScaling (None: no line, the default 0)."""
    roll = "" if rolling == "off" else f"rolling_friction {rolling}"
    return scripted.render("test_contact_header", box=box, ntypes=ntypes, young=YOUNG, nu=NU, mu=mu, cm=cm, ck=ck,
                           jn=JN, eta=ETA, tangential=tangential, roll=roll, extra_model=extra_model, dt=dt,
                           creep=creep, scaling=scaling)


def read_table(path):
    return np.atleast_2d(np.loadtxt(path, comments="#"))


# ---------------------------------------------------------------- creep under constant force
CREEP_DELTA0 = 4.31e-6   # close to the Hertz overlap under N_LOAD, so that stage 1 settles fast


def creep_deck(T_before, T_after, n_before=20000, n_after=100000, every=1000, n_load=N_LOAD, **head):
    return header(**head) + scripted.render("test_contact_creep", z2=2 * RAD - CREEP_DELTA0, diameter=2 * RAD,
                                      density=DENSITY, t_before=T_before, t_after=T_after, n_load=n_load,
                                      every=every, n_before=n_before, n_after=n_after)


def test_creep_constant_force_eq7(run_deck):
    """Force applied after switch-on: u(t) = T/Km + T t/Cm + T/Kk (1 - exp(-Kk t/Ck)) (Eq 7)."""
    T = 0.3
    res = run_deck(creep_deck(0.0, T))
    d = read_table(res.workdir / "creep.txt")
    delta = 2 * RAD - d[0, 2]
    kt = hertz_mindlin_kt(RAD / 2, delta)
    Km = Kk = 2 * kt
    t = (d[:, 0] - 20000) * DT
    u = burgers_creep(T, t, Km, Kk, CM_TEST, CK_TEST)
    err = np.abs(d[:, 1] - u) / u
    print(f"Eq 7 creep: kt = {kt:.6g} N/m, Kelvin time {CK_TEST / Kk:.4g} s, max rel err {err.max():.3g}"
          f" (first sample at {t[0]:.2g} s), at t = {t[-1]:.3g} s: {err[-1]:.3g}")
    assert err.max() < 0.01
    # Eq 8: creep rate late in the run
    rate = np.gradient(d[:, 1], t)
    rate_exact = T / CM_TEST + T / CK_TEST * np.exp(-Kk * t / CK_TEST)
    assert abs(rate[-10] / rate_exact[-10] - 1) < 0.01


@pytest.mark.parametrize("n_load", [1.0, 2.0])
def test_creep_per_normal_force_eq7(run_deck, n_load):
    """burgersViscosityScaling 1: the dashpots are Cm*|Fn| and Ck*|Fn| (viscosities per unit normal
    force), so Eq 7 holds with Cm = Cm_hat*N, Ck = Ck_hat*N; at the same ratio T/N the Maxwell
    creep rate T/(Cm_hat N) is the same at N = 1 and 2 N (the displacement then differs only by
    the elastic and Kelvin parts, which scale with T/kt)."""
    T = 0.3 * n_load
    # Cm_hat = CM_TEST per newton of normal force [s/m]
    res = run_deck(creep_deck(0.0, T, n_load=n_load, scaling=1, cm=CM_TEST, ck=CK_TEST))
    d = read_table(res.workdir / "creep.txt")
    delta = 2 * RAD - d[0, 2]
    kt = hertz_mindlin_kt(RAD / 2, delta)
    fn = hertz_normal_force(RAD / 2, delta)
    assert fn == pytest.approx(n_load, rel=0.01)          # the deck holds the normal load
    Km = Kk = 2 * kt
    t = (d[:, 0] - 20000) * DT
    u = burgers_creep(T, t, Km, Kk, CM_TEST * fn, CK_TEST * fn)
    err = np.abs(d[:, 1] - u) / u
    print(f"per-normal-force creep at N = {n_load} N: Fn = {fn:.6g} N, max rel err {err.max():.3g}")
    assert err.max() < 0.01
    rate = np.gradient(d[:, 1], t)
    assert abs(rate[-10] / (T / (CM_TEST * fn) + T / (CK_TEST * fn) * np.exp(-Kk * t[-10] / (CK_TEST * fn))) - 1) < 0.01


def test_creep_switch_on_keeps_equilibrium(run_deck):
    """Force applied in the Hertz-Mindlin phase, then creep switched on: no jump (Km = Kk = 2 kt keeps
    the equivalent stiffness); the Kelvin element starts in equilibrium, so u - u_switch = T t/Cm."""
    T = 0.3
    res = run_deck(creep_deck(T, T, n_before=40000, n_after=50000))
    before = read_table(res.workdir / "before.txt")
    d = read_table(res.workdir / "creep.txt")
    u_sw = before[-1, 1]
    # HM equilibrium displacement T/kt
    kt = hertz_mindlin_kt(RAD / 2, 2 * RAD - before[-1, 2])
    assert abs(u_sw / (T / kt) - 1) < 0.01
    t = (d[:, 0] - 40000) * DT
    creep = d[:, 1] - u_sw
    expected = T * t / CM_TEST
    rel = np.abs(creep[10:] - expected[10:]) / expected[10:]
    print(f"switch-on: u_switch = {u_sw:.6g} m (T/kt = {T / kt:.6g}); Maxwell creep rel err {rel.max():.3g}")
    assert rel.max() < 0.01
    # the first sample after the switch: displacement continuous (creep only, no elastic jump)
    assert abs(d[0, 1] - u_sw) < 0.01 * T / kt


# ---------------------------------------------------------------- relaxation at fixed displacement
def test_relaxation_closed_form(run_deck):
    """Kinematic ramp u0 = v*t0 (positions fixed, velocity drives the contact), then held."""
    v, n_load, n_hold, every = 1e-3, 100, 200000, 2000
    delta = 4.0e-6
    deck = header(creep=1) + scripted.render("test_contact_relaxation", z2=2 * RAD - delta, diameter=2 * RAD,
                                             density=DENSITY, v=v, n_load=n_load, every=every, n_hold=n_hold)
    res = run_deck(deck)
    d = read_table(res.workdir / "relax.txt")
    kt = hertz_mindlin_kt(RAD / 2, delta)
    Km = Kk = 2 * kt
    r1, r2, c1, c2 = burgers_relaxation_modulus(0, Km, Kk, CM_TEST, CK_TEST)
    t0 = n_load * DT
    t = d[:, 0] * DT
    # response to the ramp: v * int_0^t0 G(t - s) ds, G = c1 e^(-r1 t) + c2 e^(-r2 t)
    F = v * sum(c * np.exp(-r * t) * (np.exp(r * t0) - 1) / r for r, c in ((r1, c1), (r2, c2)))
    err = np.abs(d[1:, 1] - F[1:]) / F[1:]
    print(f"relaxation: F(t) from {d[1, 1]:.6g} to {d[-1, 1]:.6g} N, max rel err {err.max():.3g}")
    assert err.max() < 0.01
    # normal Hertz force unchanged by the tangential model
    assert abs(d[-1, 2] / -hertz_normal_force(RAD / 2, delta) - 1) < 1e-9


# ---------------------------------------------------------------- Coulomb slider
@pytest.mark.parametrize("creep", [0, 1])
def test_sliding_cap(run_deck, creep):
    T = 0.8  # > mu N
    deck = header(creep=creep) + scripted.render("test_contact_sliding", z2=2 * RAD - CREEP_DELTA0, diameter=2 * RAD,
                                                 density=DENSITY, n_load=N_LOAD, t_load=T, n_settle=20000,
                                                 every=20, n_slide=400)
    res = run_deck(deck)
    d = read_table(res.workdir / "slide.txt")[-5:]
    ratios = []
    for step, x2, z2, fx, fy, fz in d:
        n = np.array([x2, 0.0, z2]) / math.hypot(x2, z2)  # from 1 to 2
        f = np.array([fx, fy, fz])                        # contact force on 1
        fn = abs(f @ n)
        ft = np.linalg.norm(f - (f @ n) * n)
        ratios.append(ft / fn)
    print(f"sliding (burgersCreep {creep}): |Ft|/Fn = {ratios}")
    assert np.allclose(ratios, MU, rtol=1e-8)


# ---------------------------------------------------------------- rolling resistance
def test_rolling_stiffness_and_cap(run_deck):
    """Both spheres held; sphere 2 (R2) spins at w about y. M1 = 2 Jn N R2 w t until eta min(R1,R2) N."""
    R1, R2, delta, w, dt = 0.6e-3, 1.0e-3, 3e-6, 10.0, 1e-6
    # no friction and no tangential damping: the only torque is the rolling moment
    deck = header(tangential="history", rolling="iwashita_oda", extra_model="tangential_damping off", mu=0.0,
                  dt=dt) + scripted.render("test_contact_rolling", z2=R1 + R2 - delta, d1=2 * R1, d2=2 * R2,
                                           density=DENSITY, w=w, every=100, n_run=10000)
    res = run_deck(deck)
    d = read_table(res.workdir / "roll.txt")
    reff = R1 * R2 / (R1 + R2)
    N = hertz_normal_force(reff, delta)
    assert abs(-d[-1, 4] / N - 1) < 1e-9            # normal Hertz force unchanged
    t = d[:, 0] * dt
    k_roll = 2 * JN * N * R2                         # Eq 9/10: moment per radian of sphere 2
    cap = ETA * min(R1, R2) * N                      # Eq 12
    elastic = t * w * k_roll < 0.9 * cap
    slope = d[elastic, 1] / (t[elastic] * w)
    print(f"rolling: stiffness {slope[-1]:.9g} N m/rad vs 2 Jn N R2 = {k_roll:.9g}; "
          f"plateau {d[-1, 1]:.9g} vs eta min(R1,R2) N = {cap:.9g}")
    assert np.allclose(slope, k_roll, rtol=1e-6)
    assert abs(d[-1, 1] / cap - 1) < 1e-9
    assert np.allclose(d[:, 2], -d[:, 1], rtol=1e-12, atol=1e-20)   # M2 = -M1
    assert np.all(np.abs(d[:, 3]) < 1e-12 * cap)


@pytest.mark.parametrize("wall_rolling", ["iwashita_oda", "off"])
def test_spinning_sphere_on_wall(run_deck, wall_rolling):
    """A sphere spinning on a wall (no friction) under the capped rolling moment eta R N decelerates
    linearly (verification-anchors.md); `rolling_friction off` in fix wall/gran switches it off.
    (tangential_damping off: with mu = 0, `tangential history` applies its dashpot in the setup pass.)"""
    N, w0 = 0.01, 1000.0
    delta0 = (3 * N / (4 * YEFF * math.sqrt(RAD))) ** (2.0 / 3.0)
    deck = header(tangential="history", mu=0.0) + scripted.render(
        "test_contact_spinning", z=RAD - delta0, diameter=2 * RAD, density=DENSITY, wall_rolling=wall_rolling,
        n_load=N, n_settle=20000, w0=w0, every=1000, n_spin=20000)
    res = run_deck(deck)
    d = read_table(res.workdir / "spin.txt")
    t = (d[:, 0] - 20000) * DT
    if wall_rolling == "off":
        assert np.allclose(d[:, 1], w0, rtol=1e-12)
        return
    inertia = 0.4 * DENSITY * 4.0 / 3.0 * math.pi * RAD ** 3 * RAD ** 2
    alpha = ETA * RAD * N / inertia          # cap eta*min(R1, R_wall)*N = eta*R*N (Eq 12)
    capped = t > 2e-4                        # the moment reaches the cap after ~5e-5 s
    slope = np.polyfit(t[capped], d[capped, 1], 1)[0]
    print(f"spinning sphere on wall: dw/dt = {slope:.6g} vs -eta R N / I = {-alpha:.6g}")
    assert abs(slope / -alpha - 1) < 0.01
    assert np.all(np.abs(d[:, 2]) < 1e-9)    # no friction: no translation from the rolling moment


# ---------------------------------------------------------------- assemblies: ranks, restart, HM identity
def assembly_deck(tangential="burgers", rolling="iwashita_oda", n_hm=20000, n_creep=2000,
                  restart_out=None, restart_in=None):
    dt = 2e-7
    if restart_in:   # the restart file has the box, the atoms and their histories
        head = "\n".join(ln for ln in header(tangential, rolling, ntypes=1, dt=dt).splitlines()
                          if ln.startswith("fix m") or ln.startswith("pair_") or ln.startswith("timestep"))
    else:
        head = header(tangential, rolling, box=0.005, dt=dt)
    return scripted.render("test_contact_assembly", head=head, restart_in=restart_in, restart_out=restart_out,
                           wall_t="burgers" if tangential == "burgers" else "history",
                           burgers=tangential == "burgers", n_hm=n_hm, n_creep=n_creep)


def read_dump(path):
    lines = open(path).read().splitlines()
    i = next(k for k, ln in enumerate(lines) if ln.startswith("ITEM: ATOMS"))
    return np.array([[float(v) for v in ln.split()] for ln in lines[i + 1:]])


def test_assembly_mpi_ranks_agree(run_deck):
    a = run_deck(assembly_deck(), np=1, subdir="np1")
    b = run_deck(assembly_deck(), np=2, subdir="np2")
    da, db = read_dump(a.workdir / "final.dump"), read_dump(b.workdir / "final.dump")
    assert da.shape == db.shape and len(da) > 50
    dx = np.abs(da[:, 1:4] - db[:, 1:4]).max()
    dv = np.abs(da[:, 4:] - db[:, 4:]).max() / max(np.abs(da[:, 4:]).max(), 1e-30)
    print(f"1 vs 2 ranks: {len(da)} spheres, max |dx| = {dx:.3g} m, max rel dv/domega = {dv:.3g}")
    # Round-off differences (summation order on 2 ranks) grow exponentially in a dense assembly, in the
    # Hertz-Mindlin phase too (pristine `tangential history`): measured 2e-17 m after 10000 steps,
    # 1e-15 m after 20000, 1e-13 m after 30000. The bound is that round-off level, far below any
    # model error (a wrong ghost-side history sign gives differences of the order of the overlaps).
    assert dx < 1e-11
    assert dv < 1e-4


def test_restart_continues_history(run_deck):
    a = run_deck(assembly_deck(n_creep=1000, restart_out="mid.restart"), subdir="cont")
    deck_b = assembly_deck(n_creep=1000, restart_in=str(a.workdir / "mid.restart"))
    b = run_deck(deck_b, subdir="restarted")
    da, db = read_dump(a.workdir / "final.dump"), read_dump(b.workdir / "final.dump")
    dx = np.abs(da[:, 1:4] - db[:, 1:4]).max()
    dv = np.abs(da[:, 4:] - db[:, 4:]).max() / max(np.abs(da[:, 4:]).max(), 1e-30)
    print(f"restart: max |dx| = {dx:.3g} m, max rel dv/domega = {dv:.3g}")
    # bit-identical: the Burgers/rolling history and the atoms are all in the restart file
    assert np.array_equal(da, db), (dx, dv)


def test_hertz_mindlin_phase_equals_tangential_history(run_deck):
    """burgersCreep 0: `tangential burgers` is `tangential history` (same operations, same order)."""
    a = run_deck(assembly_deck("burgers", "iwashita_oda", n_hm=20000, n_creep=0).replace(
        "fix creep all property/global burgersCreep scalar 1\n", ""), subdir="burgers")
    b = run_deck(assembly_deck("history", "iwashita_oda", n_hm=20000, n_creep=0), subdir="history")
    da, db = read_dump(a.workdir / "final.dump"), read_dump(b.workdir / "final.dump")
    assert np.array_equal(da, db)


# ---------------------------------------------------------------- error messages
def two_spheres(z2=2 * RAD - 1e-6):
    return scripted.render("test_contact_two_spheres", z2=z2, diameter=2 * RAD, density=DENSITY)


TWO_SPHERES = two_spheres()


@pytest.mark.parametrize("deck, message", [
    (header(cm=-1.0) + TWO_SPHERES, "burgersViscosityMaxwell must be > 0"),
    (header(ck=0.0) + TWO_SPHERES, "burgersViscosityKelvin must be > 0"),
    (header() + "fix f1 all property/global burgersStiffnessFactorKelvin peratomtypepair 1 -2\n"
     + TWO_SPHERES, "burgersStiffnessFactorKelvin must be > 0"),
    (header(rolling="iwashita_oda").replace(f"coefficientRollingJn peratomtypepair 1 {JN}",
                                            "coefficientRollingJn peratomtypepair 1 -0.8") + TWO_SPHERES,
     "coefficientRollingJn (Jn) must be >= 0"),
    (header(rolling="iwashita_oda").replace(f"coefficientRotationalSliding peratomtypepair 1 {ETA}",
                                            "coefficientRotationalSliding peratomtypepair 1 -1") + TWO_SPHERES,
     "coefficientRotationalSliding (eta) must be >= 0"),
    (header().replace("model hertz", "model hooke").replace(
        "pair_coeff", "fix m9 all property/global characteristicVelocity scalar 1.0\npair_coeff") + TWO_SPHERES,
     # refused by the model's own check, or (with patch 0004, non-compiled combinations refused)
     # by pair_style gran naming the combination
     ("requires 'model hertz'", "combination 'model hooke tangential burgers")),
    (header(creep=2) + TWO_SPHERES, "burgersCreep must be 0"),
    (header(creep=1, scaling=0.5) + TWO_SPHERES, "burgersViscosityScaling must be 0"),
    (header(creep=1) + two_spheres(z2=4 * RAD), "before any"),
], ids=["Cm_negative", "Ck_zero", "fk_negative", "Jn_negative", "eta_negative", "normal_hooke",
        "burgersCreep_2", "scaling_half", "creep_without_contacts"])
def test_parameter_errors(run_deck, deck, message):
    with pytest.raises(LiggghtsError) as exc:
        run_deck(deck)
    assert "burgers" in str(exc.value) or "iwashita_oda" in str(exc.value)
    alternatives = message if isinstance(message, tuple) else (message,)
    assert any(m in str(exc.value) for m in alternatives), str(exc.value)
