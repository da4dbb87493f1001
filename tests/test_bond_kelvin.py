"""Bond creep (Kelvin element in the parallel bond, src_ext/kernels/bond_kelvin_kernel.h) in LIGGGHTS.

One bond under a constant axial force, driven by fix creep/clock: the pair's separation must
follow the closed form of a Kelvin element in series with the bond spring,

    u(t) = P/(k̄n·A) · [1 + φ·(1 − exp(−t/τ))],

at every printed creep time, with the bond's strength untouched (no break, no corrosion: the
force is below the corrosion threshold); the same deck without pbKelvinRatio does not creep.
Decks: tests/test_parallel_bond.py header + templates/scripted/test_clock_single_bond.in.j2.
"""
import math

import pytest

from tools import scripted
from test_parallel_bond import A, GAP, KN, R, SC, header, psc_props, thermo_rows

pytestmark = pytest.mark.slow

DENSITY = 2500.0
MASS = DENSITY * 4 / 3 * math.pi * R**3
GAMMA = 0.5 * 2 * math.sqrt(KN * A * MASS)        # half-critical damping of the axial bond
PHI, TAU = 1.5, 1000.0                             # creep ratio [-], retardation time [s]
LOAD = 0.2                                         # axial tension / (sigma_c A); sigma_a = 0.3 sigma_c
DURATION = 3.0 * TAU
FRACTION = 2e-2                                    # creep increment <= FRACTION tau / (1 + phi)
COLS = "step f_cc[1] f_cc[4] f_cc[6] f_pb[3] v_x2"


def deck(kelvin: bool):
    props = psc_props(0.3 * SC, 1e-9, 4.0)          # PSC needed for the clock; never active here
    if kelvin:
        props += ("\n" f"fix k1 all property/global pbKelvinRatio peratomtypepair 1 {PHI}\n"
                  f"fix k2 all property/global pbKelvinTime peratomtypepair 1 {TAU}\n")
    clock = scripted.render("test_clock_loop", clock_line=(
        "variable x2 equal x[2]\n"
        f"fix cc a2 creep/clock bond pb duration {DURATION} seconds fraction {FRACTION} tol 1e-4 every 10"),
        cols=COLS, chunk=1000)
    F = LOAD * SC * A
    return header(extra_props=props) + scripted.render(
        "test_clock_single_bond", x2=2 * R + GAP, diameter=2 * R, density=DENSITY, creep_fraction=FRACTION,
        gamma=GAMMA, force=F, n_load=4000, clock=clock), F


def closed_form(F, t):
    return F / (KN * A) * (1.0 + PHI * (1.0 - math.exp(-t / TAU)))


def test_single_bond_creeps_as_a_kelvin_element(run_deck):
    d, F = deck(kelvin=True)
    res = run_deck(d, subdir="kelvin")
    rows = thermo_rows(res, len(COLS.split()))
    x0 = 2 * R + GAP
    u_el = F / (KN * A)
    # a row printed while the mechanics re-balances after an increment lags the closed form by at
    # most the creep of one increment: u_el phi (dt_max / tau), dt_max = FRACTION tau / (1 + phi)
    lag = u_el * PHI * FRACTION / (1.0 + PHI)
    checked, worst = 0, 0.0
    for step, ct, nincr, done, nbonds, x2 in rows:
        if ct <= 0.0:
            continue
        worst = max(worst, abs((x2 - x0) - closed_form(F, ct)) / lag)
        checked += 1
    step, ct, nincr, done, nbonds, x2 = rows[-1]
    print(f"Kelvin bond: {checked} rows over {ct:g} s of creep, {nincr:.0f} increments; largest "
          f"|u - u_closed| {worst:.2f} x one increment's creep; u(end) {x2 - x0:.7e} m vs "
          f"{closed_form(F, ct):.7e} m")
    assert done == 1 and ct == pytest.approx(DURATION) and checked >= 10
    assert nbonds == 1                                   # creeps without breaking
    assert worst <= 1.05
    # at the end of the stage the pair is in equilibrium (tol 1e-4): the closed form to 1e-4, and
    # the creep is real: (1 + phi (1 - e^-3)) = 2.43 x the elastic displacement
    assert (x2 - x0) == pytest.approx(closed_form(F, ct), rel=1e-4)
    assert (x2 - x0) / u_el == pytest.approx(1.0 + PHI * (1.0 - math.exp(-3.0)), rel=1e-4)


def test_without_kelvin_the_bond_does_not_creep(run_deck):
    d, F = deck(kelvin=False)
    res = run_deck(d, subdir="elastic")
    step, ct, nincr, done, nbonds, x2 = thermo_rows(res, len(COLS.split()))[-1]
    assert done == 1 and nbonds == 1
    assert (x2 - (2 * R + GAP)) / (F / (KN * A)) == pytest.approx(1.0, rel=1e-3)
