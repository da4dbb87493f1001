"""Binary tests of the optional rolling dashpot of rolling_friction iwashita_oda (rollingDamping on).

Two equal spheres (radius R, mass m, I = 0.4 m R^2) pressed together along z with their centres
held (fix setforce 0 0 0 and zero velocities), rocking in the gear mode w1 = -w2 about y: the
contact point does not slide (no tangential force), the rolling displacement is u = R (theta1 -
theta2) and the rolling moment M = -k_r u - c du/dt, k_r = 2 Jn N, acts on sphere 1 (-M on 2). Then
J u'' = -k_r u - c u' with J = 1/(R/I + R/I) = I/(2R): natural frequency w0 = sqrt(k_r/J) and, with
c = 2 beta sqrt(k_r J), damping ratio beta (src_ext/kernels/rolling_kernel.h). Measured: the
logarithmic decrement of successive peaks of w1(t) gives zeta = delta/sqrt(4 pi^2 + delta^2), and
the peak spacing the damped period 2 pi / (w0 sqrt(1 - beta^2)). Without the dashpot the same
rocking rings undamped at 2 pi / w0 (the documented behaviour below the cap).
"""
import math

import numpy as np
import pytest

from tools import scripted

pytestmark = pytest.mark.slow

YOUNG, NU, DENSITY = 7.2e9, 0.2, 2650.0
JN, ETA = 0.8, 0.15           # seed 003 Table 1
R = 1e-3
DELTA = 2e-6                  # overlap [m]
W0_SPIN = 10.0                # initial rocking rate [rad/s]; the moment stays far below the cap
DT = 1e-7
STEPS = 30000


def hertz_force(reff, delta):
    yeff = YOUNG / (2 * (1 - NU ** 2))
    return 4.0 / 3.0 * yeff * math.sqrt(reff) * delta ** 1.5


def deck(damping: str, beta: float | None) -> str:
    return scripted.render("test_rolling_dashpot", young=YOUNG, nu=NU, jn=JN, eta=ETA, beta=beta, damping=damping,
                           dt=DT, r=R, delta=DELTA, density=DENSITY, w0=W0_SPIN, steps=STEPS)


def closed_form():
    m = DENSITY * 4.0 / 3.0 * math.pi * R ** 3
    inertia = 0.4 * m * R ** 2
    N = hertz_force(R / 2, DELTA)
    kr = 2 * JN * N
    J = inertia / (2 * R)
    w0 = math.sqrt(kr / J)
    return w0, N


def peaks(t, x):
    """Positive maxima, refined by a parabola through the three samples around each."""
    out = []
    for k in range(1, len(x) - 1):
        if x[k] > 0 and x[k] > x[k - 1] and x[k] >= x[k + 1]:
            a, b, c = x[k - 1], x[k], x[k + 1]
            den = a - 2 * b + c
            off = 0.5 * (a - c) / den if den != 0 else 0.0
            out.append((t[k] + off * (t[1] - t[0]), b - 0.25 * (a - c) * off))
    return np.array(out)


def run_rock(run_deck, damping, beta, subdir):
    res = run_deck(deck(damping, beta), subdir=subdir)
    d = np.loadtxt(res.workdir / "rock.txt")
    return d[:, 0] * DT, d[:, 1], d[:, 2], d[:, 3]


@pytest.mark.parametrize("beta", [0.05, 0.2])
def test_rocking_decay_matches_damping_ratio(run_deck, beta):
    w0, N = closed_form()
    t, w1, w2, wx = run_rock(run_deck, "on", beta, f"b{beta}")
    assert np.allclose(w1, -w2, rtol=1e-12, atol=1e-12 * W0_SPIN)   # the gear mode is kept
    assert np.all(np.abs(wx) < 1e-9 * W0_SPIN)
    pk = peaks(t, w1)
    assert len(pk) >= 4
    delta = math.log(pk[0, 1] / pk[2, 1]) / 2.0
    zeta = delta / math.sqrt(4 * math.pi ** 2 + delta ** 2)
    period = (pk[-1, 0] - pk[0, 0]) / (len(pk) - 1)
    td = 2 * math.pi / (w0 * math.sqrt(1 - beta ** 2))
    print(f"rolling dashpot beta {beta}: zeta from log decrement {zeta:.5f}; period {period:.6g} s vs "
          f"closed form {td:.6g} s ({len(pk)} peaks, N = {N:.4g} N)")
    # tolerance: T / dt ~ 4200 steps per period, the explicit step shifts zeta by ~0.1 %
    assert zeta == pytest.approx(beta, rel=0.01)
    assert period == pytest.approx(td, rel=0.005)


def test_undamped_below_cap_and_default_is_off(run_deck):
    """No dashpot (the default, and rollingDamping on with beta = 0): the rocking rings undamped at
    2 pi / w0; the three runs are identical bit for bit."""
    w0, _ = closed_form()
    t, w1, _, _ = run_rock(run_deck, "default", None, "default")
    _, w1_off, _, _ = run_rock(run_deck, "off", None, "off")
    _, w1_b0, _, _ = run_rock(run_deck, "on", 0.0, "beta0")
    assert np.array_equal(w1, w1_off) and np.array_equal(w1, w1_b0)
    pk = peaks(t, w1)
    assert len(pk) >= 4
    assert pk[-1, 1] / pk[0, 1] == pytest.approx(1.0, abs=2e-3)
    period = (pk[-1, 0] - pk[0, 0]) / (len(pk) - 1)
    assert period == pytest.approx(2 * math.pi / w0, rel=0.005)
