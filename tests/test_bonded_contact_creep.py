"""A parallel bond in parallel with a Burgers contact (issue 16: contact creep acting together
with the bonds; `model hooke/stiffness tangential burgers cohesion parallel/bond`).

Closed form. Sphere 2 moves without rotating against a held sphere 1, so the relative tangential
displacement u is common to the bond's shear spring Kb = k̄s·Ā and the Burgers element (Maxwell
spring Km = fm·kt and dashpot Cm in series with the Kelvin pair Kk = fk·kt ∥ Ck). Under a
constant tangential force T applied at the creep switch-on (F_B = 0 before), quasi-statically

    T + (N/d)·u = Kb·u + F_B + g·du/dt,   F_B = Km·(u − c − k),
    Cm·dc/dt = F_B,   Ck·dk/dt = F_B − Kk·k

with g = γt·m_eff the contact's tangential dashpot (hooke/stiffness: m_eff = m1·m2/(m1 + m2))
and (N/d)·u the tangential part of the normal load N carried along the normal that tilts by u/d
(d the centre distance; 0.5 % of Kb here, and the deck shows it: without it the arrest is missed
by 0.5 %):
a linear system x' = A·x + b in x = (u, c, k), x(0) = 0, solved here by eigen-decomposition
(numpy), not by the code under test. u jumps to ≈ T/(Km + Kb) (within g/(Km + Kb) = a few µs)
and is arrested at T/(Kb − N/d), where the bond carries the whole load and the Burgers element
none (an unbonded Burgers contact creeps without bound at T/Cm).
"""
import math

import numpy as np
import pytest

from tools import scripted

pytestmark = pytest.mark.slow

RAD, DENSITY = 1e-3, 2500.0
MASS = 4.0 / 3.0 * math.pi * RAD**3 * DENSITY
KT, KN = 1.0e5, 2.5e5            # contact stiffnesses [N/m] (PFC linear contact)
AREA = math.pi * RAD**2          # bond cross-section, pbRadiusMultiplier 1
PBKS = 1.0e5 / AREA              # bond shear stiffness per area -> Kb = 1e5 N/m
PBKN = 2.5 * PBKS
KM = KK = 2.0 * KT               # default stiffness factors fm = fk = 2
CK = KK * 2e-3                   # Kelvin time 2 ms
CM = 250.0                       # Maxwell viscosity [N s/m]: slowest relaxation time ~4 ms
T_LOAD, N_LOAD = 0.1, 1.0        # [N]
DT = 1e-7
N_BEFORE = 20_000
N_AFTER = 300_000                # 30 ms: > 4 times the slowest relaxation time (5.7 ms)
EVERY = 500


M_EFF = MASS / 2                 # hooke/stiffness damps with m1 m2/(m1 + m2), sphere 1 held or not
# damping ratio 0.5 of sphere 2 (mass m) on contact + bond springs: g = gamma*m_eff = sqrt(k m)
GAMMAT = 2.0 * math.sqrt((KT + PBKS * AREA) / MASS)
GAMMAN = 2.0 * math.sqrt((KN + PBKN * AREA) / MASS)


def params(rolling=False):
    return dict(box=0.01, mu=0.5, kn=KN, kt=KT, gamman=GAMMAN, gammat=GAMMAT,
                cm=CM, ck=CK, pbkn=PBKN, pbks=PBKS, rolling=rolling, dt=DT, rad=RAD,
                density=DENSITY, z2=2 * RAD - 2e-6, n_load=N_LOAD, t_load=T_LOAD,
                n_before=N_BEFORE, n_after=N_AFTER, every=EVERY, creep_dt=0.0, clock=False)


def deck(**kw):
    return scripted.render("test_bonded_contact_creep", **kw)


def closed_form_u(t, d, T=T_LOAD, N=N_LOAD, Kb=PBKS * AREA, Km=KM, Kk=KK, Cm=CM, Ck=CK,
                  g=GAMMAT * M_EFF):
    """u(t) of the linear system above and its relaxation times (s)."""
    kg = Kb - N / d
    A = np.array([[-(kg + Km) / g, Km / g, Km / g],
                  [Km / Cm, -Km / Cm, -Km / Cm],
                  [Km / Ck, -Km / Ck, -(Km + Kk) / Ck]])
    b = np.array([T / g, 0.0, 0.0])
    x_inf = -np.linalg.solve(A, b)
    w, V = np.linalg.eig(A)
    coef = np.linalg.solve(V, -x_inf)                 # x(0) = 0
    x = x_inf[:, None] + ((V * coef) @ np.exp(np.outer(w, t))).real
    return x[0], np.sort(-1.0 / w.real)


@pytest.mark.parametrize("rolling", [False, True], ids=["no_rolling", "iwashita_oda"])
def test_bond_arrests_burgers_creep(run_deck, rolling):
    res = run_deck(deck(**params(rolling)), subdir="rolling" if rolling else "plain")
    # thermo: step, tensile breaks, shear breaks, intact bonds, (f_pb[4]) at the end of each stage
    rows = [ln.split() for ln in res.log.read_text().splitlines()
            if ln.split()[:1] in ([str(N_BEFORE)], [str(N_BEFORE + N_AFTER)])]
    assert len(rows) >= 2 and all(r[1:4] == ["0", "0", "1"] for r in rows[-2:]), rows
    d = np.atleast_2d(np.loadtxt(res.workdir / "creep.txt"))
    t = (d[:, 0] - N_BEFORE) * DT           # T is applied from step N_BEFORE on
    before = np.atleast_2d(np.loadtxt(res.workdir / "before.txt"))
    u = d[:, 1] - before[-1, 1]
    dist = before[-1, 2]                    # centre distance (sphere 1 at the origin)
    kg = PBKS * AREA - N_LOAD / dist
    u_model, taus = closed_form_u(t, dist)
    u0, u_inf = T_LOAD / (KM + kg), T_LOAD / kg
    # the elastic jump and the arrest are the closed form's; the curve is compared after the
    # inertial transient (period 2 pi sqrt(m/(kt+Kb)) = 45 us, damped at zeta 0.5: gone by 0.5 ms)
    late = t > 5e-4
    err = np.max(np.abs(u[late] - u_model[late])) / (u_inf - u0)
    print(f"relaxation times {taus} s; u0 {u0:.4e} u_inf {u_inf:.4e} m; "
          f"u(end) {u[-1]:.6e} model {u_model[-1]:.6e}; max err / creep span {err:.2e}")
    # 1e-3 of the creep span (measured 1.8e-5): the Burgers integrator is exact for constant force
    # (kernel tests); what is left is the inertial ringing after 0.5 ms and the output's 6 digits
    assert err < 1e-3
    assert max(taus) < 0.25 * t[-1], "the run must reach the arrested state"
    assert u[-1] == pytest.approx(u_inf, rel=0.01)     # 30 ms = 5.3 slowest times: within 0.5 %
    # an unbonded Burgers contact would have crept T*t/Cm beyond its Kelvin strain by now
    assert u[-1] < 0.2 * T_LOAD * t[-1] / CM + T_LOAD / KM + T_LOAD / KK
    # the bond took the load: the normal equilibrium was not disturbed
    assert abs(d[-1, 2] - before[-1, 2]) < 0.01 * u_inf


def test_creep_time_of_the_bond_fix_moves_the_dashpots(run_deck):
    """With fix parallel/bond creep_dt s per step, the dashpots move over dt + s per step: a deck
    with viscosities (1 + S) x larger and s = S dt follows the same path step for step as the
    deck without creep time (dashpot coefficients (dt + S dt)/((1 + S) C) = dt/C: equal to
    round-off). Without the coupling the slow deck would creep (1 + S) = 1001 times slower."""
    S = 1000.0
    plain = params()
    plain.update(n_after=60_000)
    slow = dict(plain, cm=CM * (1 + S), ck=CK * (1 + S), creep_dt=S * DT)
    a = run_deck(deck(**plain), subdir="plain")
    b = run_deck(deck(**slow), subdir="creep_time")
    ua, ub = (np.atleast_2d(np.loadtxt(r.workdir / "creep.txt"))[:, 1] for r in (a, b))
    span = np.ptp(ua)
    print(f"max |u_creep_time - u_plain| = {np.max(np.abs(ua - ub)):.3e} m of a creep span {span:.3e} m")
    assert len(ua) == len(ub) and span > 0.3 * T_LOAD / (PBKS * AREA)
    # 1e-6 of the span: the two coefficient products differ in the last bits only; the print
    # keeps 6 digits (relative 1e-6 of u ~ 1e-6 m)
    assert np.max(np.abs(ua - ub)) < 1e-6 * span + 1e-12


Q = 1.0e7                      # viscosities x Q: the Kelvin time 2 ms -> 5.6 h, slowest 16 h


def test_creep_clock_stage_follows_the_quasi_static_closed_form(run_deck):
    """fix creep/clock on the bonded Burgers contact with physical viscosities: u against the
    creep time follows the quasi-static closed form (g -> 0: no inertia or dashpot in creep time)
    to the arrest; the increments are bounded by the contact's creep_fraction/(Km/Cm + Km/Ck)."""
    frac = 1e-3
    p = params()
    p.update(cm=CM * Q, ck=CK * Q, clock=True, duration=3.0e5, fraction=frac, tol=1e-4, every=200)
    res = run_deck(deck(**p), subdir="clock", timeout=900)
    d = np.atleast_2d(np.loadtxt(res.workdir / "creep.txt"))
    before = np.atleast_2d(np.loadtxt(res.workdir / "before.txt"))
    # from the third increment on: before it the mechanical response to the step in T (at creep
    # time 0, and its ringing into the first increment: +0.7 % of the span at 7.7 s) is not
    # creep; the increments are equal here (the contact's bound f/(Km/Cm + Km/Ck) = 7.7 s)
    inc = np.min(np.diff(np.unique(d[:, 4])))
    d = d[d[:, 4] > 2.5 * inc]
    tc, u = d[:, 4], d[:, 1] - before[-1, 1]
    dist = before[-1, 2]
    u_model, taus = closed_form_u(tc, dist, Cm=CM * Q, Ck=CK * Q, g=1e-6 * GAMMAT * M_EFF)
    kg = PBKS * AREA - N_LOAD / dist
    u0, u_inf = T_LOAD / (KM + kg), T_LOAD / kg
    err = np.max(np.abs(u - u_model)) / (u_inf - u0)
    print(f"creep clock: creep time {tc[-1]:.4g} s (slowest relaxation {taus[-1]:.4g} s), "
          f"u(end) {u[-1]:.6e} model {u_model[-1]:.6e}, max err / creep span {err:.2e}")
    f_bound = frac / (KM / (CM * Q) + KM / (CK * Q))
    print(f"increment {inc:.4g} s, contact bound {f_bound:.4g} s")
    assert inc == pytest.approx(f_bound, rel=1e-6)
    assert tc[-1] == pytest.approx(3.0e5, rel=1e-6)
    assert tc[-1] > 4 * taus[-1]
    # first order in the increment: each one moves the force by <= frac, the path lags by 1-2
    # frac of the span (measured 1.8e-3 at frac 1e-3); 3 frac, for the equilibrium tolerance too
    assert err < 3 * frac
    assert u[-1] == pytest.approx(u_inf, rel=0.01)
