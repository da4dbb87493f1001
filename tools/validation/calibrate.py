"""One calibration engine: pluggable optimisers for every calibration of the project.

Each optimiser drives an ``evaluate(x) -> residual`` (a simulation, usually cached runs) and
returns what it found; the caller owns the mapping of ``x`` to deck parameters, the residual
and the log. Registered in :data:`OPTIMISERS`:

* ``least_squares`` -- bounded trust-region least squares (scipy), the validation loop's;
* ``broyden``       -- Newton steps with Broyden's rank-1 Jacobian updates, steps clipped per
  coordinate (log-scaled and linear unknowns), the seed 000 quick-shear calibrations;
* ``secant``        -- the one-dimensional secant on a log-scaled unknown with a step limit,
  the seed 000 stress-corrosion calibrations;
* ``proportional``  -- multiplicative updates of micro-parameters that control one macro
  property each nearly proportionally (damped in log space, clipped), seed 002's;
* ``noise_aware``   -- any update rule driven by the MEAN residual over replicas (packings),
  stopped when the mean is within ``tol_se`` standard errors of zero or of a tolerance band:
  the update never learns one packing's scatter, and it stops where the replicas cannot
  resolve a further step (seed 000's quick shear).

The functions keep the exact sequence of evaluations of the calibrations they replace.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class Result:
    x: np.ndarray | float
    r: np.ndarray | float
    nfev: int
    history: list = field(default_factory=list)      # (x, r) of every evaluation in order
    success: bool = False


# ------------------------------------------------------------------ least squares
def least_squares(resid, x0, bounds=(-np.inf, np.inf), **kw):
    """scipy.optimize.least_squares (trust-region reflective within ``bounds``); its result."""
    from scipy import optimize
    return optimize.least_squares(resid, x0, bounds=bounds, **kw)


# ------------------------------------------------------------------ Broyden
def fd_jacobian(evaluate, x, r, steps: dict, J0=None):
    """Forward-difference columns ``j`` (step h) of the Jacobian at (x, r) for ``steps`` = {j: h},
    in that order; the other columns from ``J0`` (default 0)."""
    n = len(x)
    J = np.array(J0, float) if J0 is not None else np.zeros((len(r), n))
    for j, h in steps.items():
        xp = np.array(x, float)
        xp[j] += h
        J[:, j] = (evaluate(xp) - r) / h
    return J


def broyden_step(evaluate, J, x, r, log_dims, lin_dim, max_log, max_lin, min_lin):
    """One clipped Newton step x -> x - J^-1 r and the Broyden update of J. ``log_dims``:
    indices of log-scaled unknowns (step clipped to +-max_log), ``lin_dim``: the linear unknown
    (step clipped to +-max_lin, value kept >= min_lin). Returns (x, r, J) of the new point, or
    None when J is singular."""
    try:
        dx = -np.linalg.solve(J, r)
    except np.linalg.LinAlgError:
        return None
    ld = list(log_dims)
    dx[ld] = np.clip(dx[ld], -max_log, max_log)
    dx[lin_dim] = np.clip(dx[lin_dim], -max_lin, max_lin)
    xn = x + dx
    xn[lin_dim] = max(xn[lin_dim], min_lin)
    rn = evaluate(xn)
    dxa = xn - x
    return xn, rn, J + np.outer(rn - r - J @ dxa, dxa) / float(dxa @ dxa)


def broyden(evaluate, x, r, J, iters, converged=None, check_start=True, **step):
    """Up to ``iters`` :func:`broyden_step` s from (x, r) with the Jacobian J. ``converged(r)``
    is checked before every step (``check_start`` False: not before the first one); stops
    early on a singular J. ``step``: log_dims, lin_dim, max_log, max_lin, min_lin."""
    n = 0
    for i in range(iters):
        if converged is not None and (i > 0 or check_start) and converged(r):
            break
        s = broyden_step(evaluate, J, x, r, **step)
        if s is None:
            break
        x, r, J = s
        n += 1
    return Result(x, r, n, success=bool(converged is not None and converged(r)))


# ------------------------------------------------------------------ secant
def secant(evaluate, x0, step, iters, max_step, tol=None, require_finite=True) -> Result:
    """Secant iterations on a scalar unknown (usually a logarithm): evaluate x0, then x0 - step
    when the residual is positive (x0 + step otherwise), then up to ``iters`` secant steps, each
    clipped to +-max_step around the last point. Stops when |r| < tol (if given), when two
    residuals are equal or (``require_finite``) when one is not finite."""
    hist = []

    def ev(x):
        r = evaluate(x)
        hist.append((x, r))
        return r

    r0 = ev(x0)
    x1 = x0 + (-1.0 if r0 > 0 else 1.0) * step
    r1 = ev(x1)
    for _ in range(iters):
        if (require_finite and not (np.isfinite(r0) and np.isfinite(r1))) or r1 == r0:
            break
        x2 = float(np.clip(x1 - r1 * (x1 - x0) / (r1 - r0), x1 - max_step, x1 + max_step))
        r2 = ev(x2)
        x0, r0, x1, r1 = x1, r1, x2, r2
        if tol is not None and abs(r1) < tol:
            break
    return Result(x1, r1, len(hist), hist, success=bool(tol is not None and abs(r1) < tol))


# ------------------------------------------------------------------ proportional
def proportional_factor(f: float, damping: float = 1.0, max_factor: float | None = None) -> float:
    """Update factor of a proportional calibration: f**damping, clipped to [1/F, F] when a
    largest factor F is given (damping in log space)."""
    f = f ** damping
    return float(np.clip(f, 1 / max_factor, max_factor)) if max_factor else f


def proportional(p: dict, rules: dict, damping=1.0, max_factor=None, bounds: dict | None = None) -> dict:
    """One proportional update of micro-parameters ``p``: ``rules`` = {name: ratio}, each
    parameter multiplied by proportional_factor(ratio) (ratio = target/measured for a property
    that grows with the parameter), then clipped to ``bounds[name]`` = (lo, hi) if given."""
    q = dict(p)
    for name, ratio in rules.items():
        q[name] = p[name] * proportional_factor(ratio, damping, max_factor)
        if bounds and name in bounds:
            q[name] = float(np.clip(q[name], *bounds[name]))
    return q


# ------------------------------------------------------------------ noise-aware
def replica_mean(evaluate, x, replicas):
    """Mean residual over ``replicas`` (``evaluate(x, replica)`` each) and its standard error
    (sample SD / sqrt(n); NaN for one replica), plus the per-replica residuals."""
    rs = np.array([np.atleast_1d(evaluate(x, k)) for k in replicas], dtype=float)
    n = len(rs)
    se = rs.std(axis=0, ddof=1) / np.sqrt(n) if n >= 2 else np.full(rs.shape[1], np.nan)
    return rs.mean(axis=0), se, rs


def noise_aware(evaluate, x0, update, replicas, iters, tol=0.0, tol_se=2.0) -> Result:
    """Calibration on replica means: x_{k+1} = update(x_k, mean_k, history).

    ``evaluate(x, replica) -> residual vector``; ``update(x, mean, history) -> new x`` (e.g. a
    proportional or secant rule on the mean residual; ``history`` = [(x, mean, se), ...]).
    Stops (success) when every component satisfies |mean| <= tol + tol_se * se: within the
    tolerance band ``tol`` once the replica noise is allowed for; a step taken beyond that
    would follow the scatter of the replicas, not the model. After ``iters`` updates it
    returns the evaluated point of smallest |mean|^2. ``history`` entries:
    (x, mean, se, per-replica residuals)."""
    hist = []
    x = np.atleast_1d(np.asarray(x0, dtype=float))
    for k in range(iters + 1):
        m, se, rs = replica_mean(evaluate, x, replicas)
        hist.append((x.copy(), m, se, rs))
        band = tol + tol_se * np.nan_to_num(se, nan=0.0)
        if np.all(np.abs(m) <= band):
            return Result(x, m, len(hist) * len(replicas), hist, success=True)
        if k == iters:
            break
        x = np.atleast_1d(np.asarray(update(x, m, [(h[0], h[1], h[2]) for h in hist]), dtype=float))
    best = min(hist, key=lambda h: float(np.sum(h[1] ** 2)))
    return Result(best[0], best[1], len(hist) * len(replicas), hist, success=False)


OPTIMISERS = {"least_squares": least_squares, "broyden": broyden, "secant": secant,
              "proportional": proportional, "noise_aware": noise_aware}


def optimiser(name: str):
    try:
        return OPTIMISERS[name]
    except KeyError:
        raise ValueError(f"calibrate: unknown optimiser {name!r} (known: {sorted(OPTIMISERS)})") from None


__all__ = ["Result", "least_squares", "fd_jacobian", "broyden_step", "broyden", "secant",
           "proportional_factor", "proportional", "replica_mean", "noise_aware", "OPTIMISERS",
           "optimiser"]
