"""SURROGATE simulator family -- for developing and testing the validation loop ONLY.

Nothing here is DEM. It is a cheap closed-form stand-in for a bonded granular specimen whose
deck has the same switches as the real templates, so the loop (calibrate, diagnose, compare)
can be exercised in milliseconds. Results produced with it are labelled "surrogate" in every
report. The mechanisms (each switched on by its deck switch):

* baseline (parallel bonds, Hertz-Mindlin, rigid walls): instantaneous shear strain tau/G, no
  creep, quick-shear peak tau_p = c + tan(phi) sigma_n with tan(phi) = 0.2 + 0.8 mu_p; creep
  failure only if tau >= tau_p.
* ``tangential_model = "burgers"`` (Burgers contact creep, seed 003 Eq 7): a network of
  Burgers contacts, strain(t) = tau/G + tau/G_k (1 - exp(-t/T_k)) + tau t / eta_m with
  Kk = 2 k_c (seed 003 Section 2.2.3), k_c = G L_c, T_k = Ck/Kk, G_k = 2 G f_t, eta_m = Cm/L_c.
* ``rolling_model = "iwashita_oda"`` (rolling resistance, coefficient eta_r): tan(phi) += 1.2 eta_r.
* ``bond_model = "psc"`` (parallel-bond stress corrosion, seed 000 Eq 1): with s = tau/tau_p,
  for s > psc_sigma_a_ratio the bond diameter shrinks, D/D0 = 1 - b1 exp(b2 s) t; bonds carry
  a share f_b of the stiffness, G(t) = G[(1 - f_b) + f_b (D/D0)^2]; failure when the bond stress
  s (D0/D)^2 reaches 1.
* ``bond_model = "ageing"`` (bond ageing, Tran et al., seed 004 Eq 1): strength only,
  sigma_b/sigma_b0 = 1 - b3 t exp(b2 (s - b1)) for s >= b1; failure when it falls to s; no
  strain before failure.
* ``boundary = "flexible"`` (membrane of modulus membrane_E): apparent compliance grows with the
  stress ratio, strain_0 = tau/G (1 + (E_ref/membrane_E) tau/sigma_n).

Replica seeds perturb G, c and the mechanism rates by a few per cent (packing variability).
"""
from __future__ import annotations

import math

import numpy as np

from . import observables as OBS

LABEL = "SURROGATE (closed-form stand-in, not DEM)"
L_C = 1.0e-3          # contact length scale, m (k_c = G L_c)
F_T = 0.3             # share of the stress carried by tangential contact forces
F_B = 0.5             # share of the stiffness carried by the bonds
E_REF = 1.0e7         # membrane reference modulus, Pa
REPLICA_CV = 0.02     # coefficient of variation between replicas

SWITCHES = {"tangential_model": ["mindlin", "burgers"], "rolling_model": ["off", "iwashita_oda"],
            "bond_model": ["parallel", "psc", "ageing"], "boundary": ["rigid", "flexible"]}
PARAMS = {"G", "c", "mu_p", "Ck", "Cm", "eta_r", "psc_beta1", "psc_beta2", "psc_sigma_a_ratio",
          "ageing_beta1", "ageing_beta2", "ageing_beta3", "membrane_E"}
DEFAULTS = {"G": 1e8, "c": 3e5, "mu_p": 0.5, "Ck": 3.8e7, "Cm": 3.8e8, "eta_r": 0.15,
            "psc_beta1": 1e-9, "psc_beta2": 10.0, "psc_sigma_a_ratio": 0.3,
            "ageing_beta1": 0.4, "ageing_beta2": 40.0, "ageing_beta3": 5e-11, "membrane_E": 7.86e6}
BASE_SWITCHES = {"tangential_model": "mindlin", "rolling_model": "off", "bond_model": "parallel",
                 "boundary": "rigid"}


def declarations(template: str = "surrogate"):
    return dict(SWITCHES), set(PARAMS)


def _replica(seed: int):
    rng = np.random.default_rng([12345, int(seed)])
    return {k: float(math.exp(rng.normal(0.0, REPLICA_CV))) for k in ("G", "c", "rate", "T")}


def _tan_phi(sw, p):
    t = 0.2 + 0.8 * p["mu_p"]
    if sw["rolling_model"] == "iwashita_oda":
        t += 1.2 * p["eta_r"]
    return t


def peak(sw, p, sigma_n, rep):
    return p["c"] * rep["c"] + _tan_phi(sw, p) * sigma_n


def _time_grid(t_end, n_log=120, n_lin=60):
    tl = t_end * np.logspace(-4, 0, n_log)
    tg = np.unique(np.concatenate([[0.0], tl, np.linspace(0, t_end, n_lin)]))
    return tg


def creep_record(sw, p, tau, sigma_n, duration, rep):
    """Single-level creep record {t, strain, duration, t_failure} (SI)."""
    G = p["G"] * rep["G"]
    tp = peak(sw, p, sigma_n, rep)
    s = tau / tp
    t_f = math.inf
    if s >= 1.0:
        t_f = 0.0
    if sw["bond_model"] == "psc" and s > p["psc_sigma_a_ratio"] and s < 1.0:
        k = p["psc_beta1"] * rep["rate"] * math.exp(min(p["psc_beta2"] * s, 700.0))
        if k > 0.0:                      # psc_beta1 = 0: the bonded model without corrosion
            t_f = min(t_f, (1.0 - math.sqrt(s)) / k)
    if sw["bond_model"] == "ageing" and s >= p["ageing_beta1"] and s < 1.0:
        k = p["ageing_beta3"] * rep["rate"] * math.exp(min(p["ageing_beta2"] * (s - p["ageing_beta1"]), 700.0))
        if k > 0.0:
            t_f = min(t_f, (1.0 - s) / k)
    t_end = min(duration, t_f) if t_f > 0 else duration * 1e-6
    t = _time_grid(t_end)
    e0 = tau / G
    if sw["boundary"] == "flexible":
        e0 *= 1.0 + (E_REF / p["membrane_E"]) * tau / max(sigma_n, 1.0)
    eps = np.full_like(t, e0)
    if sw["tangential_model"] == "burgers":
        kk = 2.0 * G * L_C
        Tk = p["Ck"] / kk * rep["T"]
        Gk = 2.0 * G * F_T
        eta = p["Cm"] / L_C
        eps = eps + tau / Gk * (1.0 - np.exp(-t / Tk)) + tau * t / eta
    if sw["bond_model"] == "psc" and s > p["psc_sigma_a_ratio"] and s < 1.0:
        k = p["psc_beta1"] * rep["rate"] * math.exp(min(p["psc_beta2"] * s, 700.0))
        d = np.clip(1.0 - k * t, math.sqrt(s), 1.0)
        eps = eps * (1.0 / ((1.0 - F_B) + F_B * d ** 2))
    return {"t": t, "strain": eps, "duration": float(duration), "t_failure": float(t_f)}


def shear_record(sw, p, sigma_n, rep):
    tp = peak(sw, p, sigma_n, rep)
    strain = np.linspace(0, 0.03, 31)
    stress = tp * np.minimum(strain / 0.01, 1.0)
    return {"strain": strain, "stress": stress}


def simulate(case, switches: dict, params: dict, seed: int) -> dict:
    """The surrogate simulator: ``{"<dataset>.<observable>": array over the dataset rows}``."""
    sw = dict(BASE_SWITCHES)
    sw.update(switches)
    p = dict(DEFAULTS)
    p.update(params)
    rep = _replica(seed)
    out = {}
    by_ds = {}
    for o in case.observables:
        by_ds.setdefault(o.dataset, []).append(o.name)
    for ds_id, names in by_ds.items():
        ds = case.datasets[ds_id]
        n = len(ds.data)
        vals = {nm: np.full(n, np.nan) for nm in names}
        for i in range(n):
            cond = {k: float(v[i]) for k, v in ds.conditions.items()}
            if ds.test == "creep_stage":
                rec = creep_record(sw, p, cond["tau"], cond.get("sigma_n", 0.0),
                                   cond.get("duration", 168 * 3600.0), rep)
            else:
                rec = shear_record(sw, p, cond["sigma_n"], rep)
            for nm in names:
                vals[nm][i] = OBS.compute(nm, rec)
        for nm in names:
            out[f"{ds_id}.{nm}"] = vals[nm]
    return out
