"""The parallel bond's options for issue 16's candidates, in the built binary.

* pbCorrosionStress: PSC driven by the maximum tensile stress σ̄max = −F̄n/Ā + |M̄b|·R̄/Ī (Potyondy
  2007, default 0) or by the axial stress −F̄n/Ā only (1). A bond bent by a held moment M (no
  axial force) corrodes under 0 with the time to failure of dD̄/dt = −β1·exp(β2·σ̄/σ̄c),
  σ̄(D̄) = 32·M/(π·D̄³) (the integral, evaluated here), and does not corrode at all under 1.
* pbStrengthDistribution 1: each bond's tensile strength is the Weibull draw with the deck's mean
  and SD for its tag pair and seed. The draw is recomputed here from the kernel's documented
  recipe (splitmix64 uniform of (min tag, max tag, seed, stream) -> λ·(−ln u)^(1/m), m from the
  coefficient of variation, scipy's gamma function): the strengths at which pulled bonds break must
  equal it, and differ from the normal draw of the same tags.
"""
import math

import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.special import gammaln

from tools import scripted
from tools.runner import LiggghtsError

pytestmark = pytest.mark.slow

R = 1e-3
KN, KS = 1e12, 4e11           # bond stiffness per area [Pa/m]
SC, TC = 1e7, 1e9             # tensile strength [Pa]; shear strength out of reach
GAP = 1e-6
DT = 1e-7
A = math.pi * R**2
I = math.pi * R**4 / 4


def render(**kw):
    base = dict(box=0.01, zbox=0.01, kn=KN, ks=KS, sc=SC, sc_sd=0.0, tc=TC, extra_props=[], dt=DT,
                rad=R, x2=2 * R + GAP, creep_fraction=1e-4, cdt="v_on*f_pb[5]", n_pairs=1, seed=1)
    base.update(kw)
    return scripted.render("test_bond_options", **base)


def cracks(res):
    path = res.workdir / "cracks.txt"
    return [ln.split() for ln in path.read_text().splitlines() if ln and not ln.startswith("#")]


def thermo_last(res, ncols):
    rows = []
    for ln in res.log.read_text().splitlines():
        p = ln.split()
        if len(p) == ncols:
            try:
                rows.append([float(v) for v in p])
            except ValueError:
                pass
    return rows[-1]


# ---------------------------------------------------------------- corrosion stress
BETA1, BETA2, SIGMA_A = 1e-9, 4.0, 0.3 * SC
N_ROT = 1000
THETA = 0.6 * SC / (KN * R)          # relative rotation giving σ̄max = kn·θ·R = 0.6 σ̄c


def psc_lines(mode=None):
    lines = ["fix p8 all property/global pbDegradation peratomtypepair 1 1",
             f"fix p9 all property/global pbCorrosionThreshold peratomtypepair 1 {SIGMA_A}",
             f"fix p10 all property/global pbPscRate peratomtypepair 1 {BETA1}",
             f"fix p11 all property/global pbPscExponent peratomtypepair 1 {BETA2}"]
    if mode is not None:
        lines.append(f"fix p12 all property/global pbCorrosionStress peratomtypepair 1 {mode}")
    return lines


def bending_deck(mode, n_creep, cdt="v_on*f_pb[5]"):
    w = THETA / 2 / (N_ROT * DT)      # each sphere turns by θ/2, in opposite senses
    return render(case="bending", extra_props=psc_lines(mode), period=2 * math.pi / w,
                  n_rot=N_ROT, n_creep=n_creep, cdt=cdt)


@pytest.mark.parametrize("mode", [None, 0], ids=["default", "max"])
def test_bending_corrodes_with_maximum_stress(run_deck, mode):
    res = run_deck(bending_deck(mode, 6000), subdir=f"max{mode}")
    rec = cracks(res)
    assert len(rec) == 1 and int(rec[0][5]) == 1, rec      # one tensile break
    t_fail = float(rec[0][1])
    M = KN * I * THETA
    D0 = 2 * R
    Dc = (32 * M / (math.pi * SC)) ** (1 / 3)
    nq = 20000
    T = sum((D0 - Dc) / nq / (BETA1 * math.exp(BETA2 * 32 * M / (math.pi * (Dc + (q + 0.5) * (D0 - Dc) / nq) ** 3) / SC))
            for q in range(nq))
    print(f"bending PSC: creep time to failure {t_fail:.6g} s, integral {T:.6g} s")
    # 2 %: the explicit PSC step with creep_fraction 1e-4 (as the axial test of test_parallel_bond)
    assert t_fail == pytest.approx(T, rel=0.02)


def test_bending_does_not_corrode_with_axial_stress(run_deck):
    res = run_deck(bending_deck(1, 2000, cdt="v_on*1e6"), subdir="axial")
    step, nt, nb, ct, maxdt = thermo_last(res, 5)
    assert cracks(res) == []
    assert nt == 0 and nb == 1 and ct == pytest.approx(2000 * 1e6)   # 2e9 s of creep: intact
    assert maxdt > 1e300                                            # its corrosion rate is exactly 0


@pytest.mark.parametrize("mode,needle", [
    (2, "pbCorrosionStress must be 0 (maximum tensile stress, bending included) or 1 (axial)"),
    (0.5, "pbCorrosionStress must be 0"),
])
def test_corrosion_stress_out_of_range(run_deck, mode, needle):
    with pytest.raises(LiggghtsError) as exc:
        run_deck(bending_deck(mode, 10))
    assert needle in str(exc.value) and "parallel/bond" in str(exc.value), str(exc.value)


def test_corrosion_stress_without_psc_is_an_error(run_deck):
    deck = render(case="pull", extra_props=["fix p12 all property/global pbCorrosionStress peratomtypepair 1 1"],
                  v_pull=1e-2, n_pull=10)
    with pytest.raises(LiggghtsError) as exc:
        run_deck(deck)
    assert "pbCorrosionStress is given but no type pair has pbDegradation 1" in str(exc.value), str(exc.value)


# ---------------------------------------------------------------- Weibull strengths
MASK = (1 << 64) - 1


def splitmix64(z):
    z = (z + 0x9E3779B97F4A7C15) & MASK
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
    return z ^ (z >> 31)


def bond_uniform(a, b, seed, stream):
    lo, hi = min(a, b), max(a, b)
    h = splitmix64(seed)
    h = splitmix64(h ^ lo)
    h = splitmix64(h ^ ((hi << 1) & MASK))
    h = splitmix64(h ^ stream)
    return ((h >> 11) + 0.5) / 2.0**53


def weibull_strength(mean, sd, a, b, seed, stream=0):
    cv2 = (sd / mean) ** 2
    m = brentq(lambda m: math.expm1(gammaln(1 + 2 / m) - 2 * gammaln(1 + 1 / m)) - cv2, 0.05, 1e3, xtol=1e-14)
    lam = mean / math.exp(gammaln(1 + 1 / m))
    return lam * (-math.log(bond_uniform(a, b, seed, 2 * stream))) ** (1 / m)


def normal_strength(mean, sd, a, b, seed, stream=0):
    u1, u2 = bond_uniform(a, b, seed, 2 * stream), bond_uniform(a, b, seed, 2 * stream + 1)
    return max(0.0, mean + sd * math.sqrt(-2 * math.log(u1)) * math.cos(2 * math.pi * u2))


N_PAIRS = 40
SD = 0.3 * SC
SEED = 4711


@pytest.mark.parametrize("dist", [1, 0], ids=["weibull", "normal"])
def test_bonds_break_at_their_drawn_strength(run_deck, dist):
    v = 1e-2
    n_pull = int(2.2 * SC / (KN * v * DT))          # 2.2 mean strengths: above every draw here
    deck = render(case="pull", n_pairs=N_PAIRS, zbox=N_PAIRS * 4 * R + 0.01, sc_sd=SD, seed=SEED,
                  extra_props=[f"fix p13 all property/global pbStrengthDistribution peratomtypepair 1 {dist}"],
                  v_pull=v, n_pull=n_pull)
    res = run_deck(deck, subdir=f"dist{dist}")
    rec = cracks(res)
    assert len(rec) == N_PAIRS
    draw = weibull_strength if dist == 1 else normal_strength
    other = normal_strength if dist == 1 else weibull_strength
    worst, moved = 0.0, 0
    for r in rec:
        id1, id2, sig, sc = int(r[6]), int(r[7]), float(r[8]), float(r[10])
        expect = draw(SC, SD, id1, id2, SEED)
        assert sc == pytest.approx(expect, rel=1e-6), (id1, id2, sc, expect)   # the log has 8 digits
        worst = max(worst, abs(sig / sc - 1))
        moved += abs(other(SC, SD, id1, id2, SEED) / sc - 1) > 1e-3
        assert int(r[5]) == 1                                     # tensile
    print(f"dist {dist}: {N_PAIRS} bonds broke at their drawn strength (stress/strength - 1 <= {worst:.2e})")
    assert worst < 1e-3          # one step's stress increment kn*v*dt/sigma_c = 1e-4
    assert moved >= N_PAIRS - 1  # the two laws give other strengths for (nearly) every bond
    sc_all = np.array([float(r[10]) for r in rec])
    assert abs(sc_all.mean() / SC - 1) < 0.2 and abs(sc_all.std() / SD - 1) < 0.5   # 40 draws


@pytest.mark.parametrize("value", ["2", "-1"])
def test_strength_distribution_out_of_range(run_deck, value):
    deck = render(case="pull", extra_props=[f"fix p13 all property/global pbStrengthDistribution peratomtypepair 1 {value}"],
                  v_pull=1e-2, n_pull=10)
    with pytest.raises(LiggghtsError) as exc:
        run_deck(deck)
    assert "pbStrengthDistribution must be 0 (normal, truncated at 0) or 1 (Weibull)" in str(exc.value), str(exc.value)
