"""The calibration engine (tools.validation.calibrate) on closed-form problems."""
import math

import numpy as np
import pytest

from tools.validation import calibrate as CAL


def test_broyden_solves_a_coupled_nonlinear_system_with_clipped_steps():
    # unknowns x = (ln a, b); residual zero at a = 3, b = 0.4
    def f(x):
        a, b = math.exp(x[0]), x[1]
        return np.array([a * (1 + b) - 4.2, b + 0.1 * math.log(a) - 0.4 - 0.1 * math.log(3.0)])
    x0 = np.array([0.0, 0.0])
    r0 = f(x0)
    J = CAL.fd_jacobian(f, x0, r0, {0: 0.1, 1: 0.1})
    res = CAL.broyden(f, x0, r0, J, 30, converged=lambda r: bool(np.all(np.abs(r) < 1e-10)),
                      log_dims=(0,), lin_dim=1, max_log=1.0, max_lin=0.3, min_lin=0.0)
    assert res.success and math.exp(res.x[0]) == pytest.approx(3.0, rel=1e-8)
    assert res.x[1] == pytest.approx(0.4, abs=1e-8)


def test_broyden_step_clips_and_keeps_the_lower_bound():
    J = np.eye(2)
    seen = []
    x, r, _ = CAL.broyden_step(lambda x: (seen.append(x.copy()), np.zeros(2))[1], J, np.zeros(2),
                               np.array([5.0, 5.0]), log_dims=(0,), lin_dim=1, max_log=1.0,
                               max_lin=0.3, min_lin=-0.1)
    assert x[0] == -1.0 and x[1] == -0.1 and len(seen) == 1


def test_secant_finds_a_log_root_and_stops_at_the_tolerance():
    f = lambda lb: 0.3 * (lb - math.log(2e-6))          # ln(sim/meas) linear in ln beta
    res = CAL.secant(f, math.log(1e-8), math.log(10.0), 5, 2 * math.log(10.0), tol=1e-9)
    assert res.success and math.exp(res.x) == pytest.approx(2e-6, rel=1e-9)
    assert res.nfev == len(res.history) == 3                # linear: exact after one secant step
    # the first step goes down when the residual is positive
    res = CAL.secant(f, math.log(1e-3), math.log(10.0), 0, 1.0)
    assert res.history[1][0] == pytest.approx(math.log(1e-4))


def test_secant_stops_on_non_finite_residuals_unless_told_not_to():
    calls = []
    f = lambda x: (calls.append(x), float("nan"))[1]
    CAL.secant(f, 0.0, 1.0, 5, 2.0)
    assert len(calls) == 2


def test_proportional_update_damped_and_clipped():
    assert CAL.proportional_factor(4.0) == 4.0
    assert CAL.proportional_factor(4.0, damping=0.5) == pytest.approx(2.0)
    assert CAL.proportional_factor(100.0, max_factor=3.0) == 3.0
    q = CAL.proportional({"E": 1e9, "mu": 0.5}, {"E": 2.0, "mu": 10.0}, bounds={"mu": (0.05, 1.5)})
    assert q == {"E": 2e9, "mu": 1.5}


def test_least_squares_is_bounded_and_the_registry_names_every_optimiser():
    res = CAL.least_squares(lambda u: np.array([u[0] - 2.0]), np.array([0.5]), bounds=(0.0, 1.0))
    assert res.x[0] == pytest.approx(1.0)
    assert set(CAL.OPTIMISERS) == {"least_squares", "broyden", "secant", "proportional",
                                  "noise_aware"}
    with pytest.raises(ValueError, match="unknown optimiser"):
        CAL.optimiser("nelder")


def test_noise_aware_calibration_does_not_chase_one_replicas_scatter():
    """y(x, k) = 2 x + e_k with fixed replica offsets e_k (SD 0.1): target y = 1, root x = 0.5
    of the replica mean. A plain secant on one replica converges to that replica's root
    (0.5 - e_k/2, off by up to 0.07); the noise-aware engine on the mean of 4 replicas lands
    within its stop band (2 standard errors of the mean, i.e. 2 x 0.05 in y) of the mean root,
    and its stopping point is judged on the mean, so it stops as soon as the band is reached."""
    offs = [0.12, -0.08, 0.03, -0.11]
    e_mean = float(np.mean(offs))

    def ev(x, k):
        return np.array([2.0 * x[0] + offs[k] - 1.0])

    def newton(x, m, hist):           # the model's slope (2) known: one Newton step
        return x - m / 2.0
    res = CAL.noise_aware(ev, [0.0], newton, replicas=range(4), iters=5, tol=0.0, tol_se=2.0)
    assert res.success
    assert res.x[0] == pytest.approx(0.5 - e_mean / 2.0, abs=1e-12)   # the mean's root exactly
    assert len(res.history) == 2                                        # one step, then stop
    x0, m0, se0, rs0 = res.history[0]
    assert se0[0] == pytest.approx(np.std(offs, ddof=1) / 2.0)
    assert rs0.shape == (4, 1)


def test_noise_aware_stops_inside_the_noise_band_and_reports_failure_otherwise():
    offs = [0.3, -0.3]                 # SE of the mean 0.3: a residual of 0.5 is inside 2 SE

    def ev(x, k):
        return np.array([x[0] + offs[k] - 1.0])
    calls = []
    res = CAL.noise_aware(ev, [0.5], lambda x, m, h: (calls.append(1), x - m)[1], replicas=(0, 1),
                          iters=3, tol_se=2.0)
    assert res.success and not calls and res.x[0] == 0.5        # noise cannot resolve the step
    res = CAL.noise_aware(ev, [0.5], lambda x, m, h: x + 0.0 * m, replicas=(0, 1), iters=2,
                          tol_se=0.0, tol=0.01)
    assert not res.success and len(res.history) == 3 and res.nfev == 6
    assert CAL.optimiser("noise_aware") is CAL.noise_aware
