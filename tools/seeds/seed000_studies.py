"""Seed 000, second turn (issue 16): the studies of tools.seeds.seed000_candidates -- which
one-parameter changes of the calibrated model R' each study runs, and why.

A study is a dict name -> (overrides of templates/mudstone_shear_creep, reason); the runner
applies each on the same packings and writes one table per study. ``causes``: the candidate
causes of issue 16 item 1; ``sensitivity``: each PSC parameter halved and doubled (item 4);
``axial_beta1``: axial-stress corrosion with beta1 re-scaled; ``clock_sigma_a`` and
``clock_rate_law``: the corrosion threshold and rate law on the converged creep clock;
``bond_creep``: a Kelvin element in the parallel bond, with and without corrosion.
"""
from __future__ import annotations

import math

TEMPLATE = "mudstone_shear_creep"

# one controlled change each, on R' (the template defaults); the reason is the issue's wording
CANDIDATES = {
    "baseline": ({}, "R' as calibrated (PFC linear + parallel bond + PSC on sigma_max + rolling)"),
    "corrosion_axial": ({"psc_corrosion_stress": "axial"},
                        "PSC driven by the axial bond stress only (bending breaks, does not corrode)"),
    "strength_weibull": ({"bond_strength_distribution": "weibull", "bond_sd_ratio": 0.3},
                         "bond strengths Weibull, SD 0.3 x mean (a weak tail of thresholds)"),
    "strength_normal": ({"bond_sd_ratio": 0.3},
                        "bond strengths normal, SD 0.3 x mean (the Weibull candidate's control)"),
    "quasi_static_clock": ({"cc_tol": 1.0e-3, "cc_max_steps": 600, "max_steps_stage": 150000},
                           "creep clock equilibrium tolerance 1e-2 -> 1e-3 (a cascade a quasi-static "
                           "process would not produce); step cap 12,000 -> 150,000 per stage so that "
                           "the stages reach their 168 h (at 12,000 they stop at 19 h)"),
    "damping_high": ({"restitution": 0.1},
                     "contact damping: restitution 0.2 -> 0.1 (damping ratio 0.46 -> 0.59; LIGGGHTS "
                     "requires e > 0.05)"),
    "contact_creep_burgers": ({"tangential_model": "burgers"},
                              "Burgers contact creep with the bonds, in creep time (Km = ks, Kk = 2 ks, "
                              "Kelvin time 40 h, Maxwell time 1e6 h)"),
}
# the specimen-scale candidate: the paper's particle sizes (r 2.0-2.5 mm, ~13,400 spheres) with
# every other deck value at its CI value (mass scaling and the creep clock's settings differ
# between the scales too; they are held at CI's, so that the one change is the particle size)
SCALE_CANDIDATES = {
    "specimen_scale": ({}, "paper-scale particles (r 2.0-2.5 mm, ~13,400 spheres), CI mass scaling and creep clock"),
    "specimen_scale_axial": ({"psc_corrosion_stress": "axial"},
                             "paper-scale particles and PSC on the axial stress (the best CI candidate)"),
}
SIZE_KEYS = ("r_min", "r_max")
# candidates run with the paper's particle sizes and every other value at CI's (scale_overrides)
PAPER_PARTICLE_CANDIDATES = set(SCALE_CANDIDATES) | {"bond_creep_3_no_corrosion_paper_particles"}


def scale_overrides() -> dict:
    """Overrides that make the paper scale differ from CI in the particle sizes only."""
    from ..deck import ParamSet, params_file
    ps = ParamSet(params_file(TEMPLATE))
    ci, paper = ps.resolve("ci", {}), ps.resolve("paper", {})
    return {k: ci[k] for k in ci if ci[k] != paper.get(k) and k not in SIZE_KEYS}


# sensitivity of the creep response to the PSC parameters (the paper's conclusion 2): each halved
# and doubled on R' (the calibrated values: seed000_calibration.json), everything else unchanged
def _sensitivity() -> dict:
    from .seed000_direct_shear import read_calibration
    p = read_calibration()["params"]
    out = {"baseline": ({}, "R' as calibrated")}
    for k, label in (("psc_sigma_a_ratio", "sigma_a / sigma_c"), ("psc_beta1", "beta1"), ("psc_beta2", "beta2")):
        for f, tag in ((0.5, "half"), (2.0, "double")):
            out[f"{k}_{tag}"] = ({k: float(f"{f * float(p[k]):.6g}")},
                                 f"{label} x {f:g} ({float(p[k]):g} -> {f * float(p[k]):g})")
    return out


# the best-holding cause (corrosion on the axial stress) creeps far less than the lab at the same
# beta1: its rate coefficient re-scaled (the one parameter the change re-opens), on the 100 kPa stage
def _axial_beta1() -> dict:
    from .seed000_direct_shear import read_calibration
    b1 = float(read_calibration()["params"]["psc_beta1"])
    out = {"baseline": ({}, "R' as calibrated"),
           "corrosion_axial": ({"psc_corrosion_stress": "axial"}, f"axial PSC, beta1 {b1:g} (R')")}
    for f in (3.0, 10.0, 30.0):
        out[f"corrosion_axial_beta1_x{f:g}"] = ({"psc_corrosion_stress": "axial", "psc_beta1": float(f"{f * b1:.6g}")},
                                                f"axial PSC, beta1 x {f:g} ({f * b1:g} 1/s)")
    return out


# the corrosion threshold on the converged clock (the quasi_static_clock candidate's settings):
# sigma_a sets the creep amount (the sensitivity study), the clock changed the 200 kPa stage
def _clock_sigma_a() -> dict:
    from .seed000_direct_shear import read_calibration
    sa = float(read_calibration()["params"]["psc_sigma_a_ratio"])
    clock = dict(CANDIDATES["quasi_static_clock"][0])
    out = {"quasi_static_clock": (clock, "R' on the converged clock (tol 1e-3)")}
    for f, tag in ((0.5, "half"), (2.0, "double")):
        out[f"quasi_static_clock_sigma_a_{tag}"] = ({**clock, "psc_sigma_a_ratio": float(f"{f * sa:.6g}")},
                                                   f"converged clock, sigma_a / sigma_c x {f:g} ({f * sa:g})")
    return out


# the rate law on the converged clock: the 300 kPa failure time does not move with sigma_a (above),
# so it is set by how fast the most loaded bonds corrode, beta1 exp(beta2 sigma / sigma_c); beta1
# scaled down, and beta2 lowered with beta1 raised so that the rate at sigma / sigma_c = 0.2 (a
# lightly loaded bond) is unchanged while a bond near its strength corrodes e^(0.8 dbeta2) slower
RATE_REF = 0.2


def _clock_rate_law() -> dict:
    from .seed000_direct_shear import read_calibration
    p = read_calibration()["params"]
    b1, b2 = float(p["psc_beta1"]), float(p["psc_beta2"])
    clock = dict(CANDIDATES["quasi_static_clock"][0])
    out = {"quasi_static_clock": (clock, "R' on the converged clock (tol 1e-3)"),
           "quasi_static_clock_beta1_x0.1": ({**clock, "psc_beta1": float(f"{0.1 * b1:.6g}")},
                                             f"converged clock, beta1 x 0.1 ({0.1 * b1:g})")}
    for nb2 in (7.5, 5.0):
        nb1 = float(f"{b1 * math.exp((b2 - nb2) * RATE_REF):.6g}")
        out[f"quasi_static_clock_beta2_{nb2:g}"] = (
            {**clock, "psc_beta2": nb2, "psc_beta1": nb1},
            f"converged clock, beta2 {b2:g} -> {nb2:g}, beta1 {b1:g} -> {nb1:g} (same rate at sigma/sigma_c {RATE_REF:g})")
    return out


# bond creep (a Kelvin element in the parallel bond, src_ext/kernels/bond_kelvin_kernel.h) on the
# converged clock: creep that does not consume the bonds ("Where the bonds go", seed000.md), with
# R''s corrosion, with corrosion on the axial stress (which spares most bonds), and alone
KELVIN_TIME_H = 40.0          # the lab's deceleration time at 100 kPa (mudstone_creep_stages.csv)


def _bond_creep() -> dict:
    clock = dict(CANDIDATES["quasi_static_clock"][0])
    out = {"quasi_static_clock": (clock, "R' on the converged clock (tol 1e-3)")}
    for phi in (1.0, 3.0):
        kel = {**clock, "bond_kelvin_ratio": phi, "bond_kelvin_time_h": KELVIN_TIME_H}
        out[f"bond_creep_{phi:g}"] = (kel, f"bond Kelvin creep phi {phi:g}, tau {KELVIN_TIME_H:g} h, R' corrosion")
        out[f"bond_creep_{phi:g}_axial"] = ({**kel, "psc_corrosion_stress": "axial"},
                                          f"bond Kelvin creep phi {phi:g}, tau {KELVIN_TIME_H:g} h, corrosion on the axial stress")
    for phi in (3.0, 10.0, 30.0):
        out[f"bond_creep_{phi:g}_no_corrosion"] = (
            {**clock, "bond_kelvin_ratio": phi, "bond_kelvin_time_h": KELVIN_TIME_H, "psc_beta1": 0.0},
            f"bond Kelvin creep phi {phi:g}, tau {KELVIN_TIME_H:g} h, no corrosion")
    # the best candidate at the paper's particle sizes (issue 16 item 1: baseline and best at paper scale)
    out["bond_creep_3_no_corrosion_paper_particles"] = (
        dict(out["bond_creep_3_no_corrosion"][0]),
        f"bond Kelvin creep phi 3, tau {KELVIN_TIME_H:g} h, no corrosion, paper particles (r 2.0-2.5 mm)")
    # the contacts' side of the sustained load: Burgers tangential creep with the bond creep
    out["bond_creep_3_no_corrosion_burgers"] = (
        {**out["bond_creep_3_no_corrosion"][0], "tangential_model": "burgers"},
        f"bond Kelvin creep phi 3, tau {KELVIN_TIME_H:g} h, no corrosion, Burgers contact creep")
    return out


# the paper deck's creep clock (seed000.md, "Paper scale: the creep clock cannot complete a stage"):
# as committed it advanced 41.5 s of creep in 29,400 steps of the 100 kPa stage. Two differences
# from the CI decks can make its increments small: the mass scaling (paper 10, CI 100) and the
# clock's settings (paper tol 1e-3 / 2000 steps / 600 s cap, CI 1e-2 / 60 / 3600 s), and its mode
# (paper adaptive: dt = min(cap, the bonds' safe increment); CI fixed). Each changed alone on the
# paper deck (run with --scale paper), the 100 kPa stage only, 10,000 creep steps
PAPER_CLOCK_STEPS = 10000
CI_CLOCK = {"creep_cap": 3600.0, "cc_tol": 1.0e-2, "cc_max_steps": 60}


def _paper_clock() -> dict:
    one = {"n_stages": 1, "max_steps_stage": PAPER_CLOCK_STEPS}
    return {"paper_deck": (dict(one), f"the paper deck as committed, 100 kPa stage, {PAPER_CLOCK_STEPS:,} creep steps"),
            "paper_deck_mass_scale_100": ({**one, "mass_scale": 100.0}, "the paper deck with the CI mass scaling (100)"),
            "paper_deck_ci_clock": ({**one, **CI_CLOCK},
                                    "the paper deck with the CI clock settings (3600 s cap, tol 1e-2, 60 steps per increment), still adaptive"),
            "paper_deck_fixed_clock": ({**one, "creep_clock": "fixed"},
                                       "the paper deck with fixed 600 s increments (creep_clock fixed, as CI): the bonds' safe increment no longer binds")}


STUDIES = {"causes": lambda: {**CANDIDATES, **SCALE_CANDIDATES}, "clock_sigma_a": _clock_sigma_a,
           "clock_rate_law": _clock_rate_law, "bond_creep": _bond_creep, "paper_clock": _paper_clock, "sensitivity": _sensitivity, "axial_beta1": _axial_beta1}
TITLES = {"causes": "Seed 000 candidate causes, one controlled change each (issue 16, item 1)",
          "sensitivity": "Seed 000 creep sensitivity to the PSC parameters sigma_a, beta1, beta2 (issue 16, item 4)",
          "axial_beta1": "Seed 000: axial-stress corrosion with its rate coefficient beta1 re-scaled (issue 16, items 1-2)",
          "clock_sigma_a": "Seed 000: the corrosion threshold sigma_a on the converged creep clock (issue 16, items 1-2)",
          "clock_rate_law": "Seed 000: the corrosion rate law (beta1, beta2) on the converged creep clock (issue 16, items 1-2)",
          "bond_creep": "Seed 000: bond creep (Kelvin element in the parallel bond) on the converged creep clock (issue 16, items 1-2)",
          "paper_clock": "Seed 000: why the paper deck's creep clock takes small increments (mass scaling or clock settings; issue 15 item 5, issue 16)"}
