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
    assert set(CAL.OPTIMISERS) == {"least_squares", "broyden", "secant", "proportional"}
    with pytest.raises(ValueError, match="unknown optimiser"):
        CAL.optimiser("nelder")
