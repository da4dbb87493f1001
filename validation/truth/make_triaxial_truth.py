#!/usr/bin/env python3
"""External-truth drained triaxial curves of a periodic bead cell, made with another DEM code.

Run with the LAMMPS PyPI wheel (2025.7.22, GRANULAR + EXTRA-FIX) in its own venv, never the
project's (requirements.txt does not list it):

    python3 -m venv build/lammps-venv
    build/lammps-venv/bin/pip install lammps==2025.7.22 numpy
    build/lammps-venv/bin/python validation/truth/make_triaxial_truth.py            # all sets
    build/lammps-venv/bin/python validation/truth/make_triaxial_truth.py --quick    # smoke test

What it does, per truth set and per sigma3 (100, 200, 400 kPa), each with its own packing:

1. gas: N spheres, diameters uniform in [d_min, d_max] (by number), placed at random without
   overlap (``create_atoms random ... overlap``) in a cubic periodic box at solid fraction 0.10;
2. isotropic consolidation to sigma3 by the box servo ``fix deform/pressure`` (x, y, z
   ``pressure sigma3 gain``, ``normalize/pressure yes``, ``max/rate``: the box strain rate of each
   axis is  -gain (sigma3 - P_ii)/max(|sigma3|, |P_ii|), capped), with the preparation friction
   mu_prep (the density knob), until every |P_ii/sigma3 - 1| < tol and the kinetic energy is
   small; then the test friction mu and a hold under the servo;
3. drained triaxial: z at a constant engineering strain rate (``erate``, compression) chosen from
   the inertia number I = rate d50 sqrt(rho/sigma3) = I_target; x and y by the same servo at
   sigma3; to eps_a = eps_end. Positions are remapped affinely with the box (``remap x``).

Stress: LAMMPS's ``compute pressure NULL virial`` (pair granular tallies the contact virial),
P_ii = (1/V) sum_c f_i l_i, compression positive. Strains: eps_a = 1 - Lz/Lz0, eps_v = 1 - V/V0
(contraction positive), both engineering, from the box at the start of shearing.

Contact law (all sets): pair granular hertz/material E e nu, damping coeff_restitution,
tangential mindlin (k_t from E, nu), Coulomb friction mu. The sets differ in a hidden part of the
contact law; which set is which, and its parameters, are kept HERE only (TRUTH below), never in
the CSV or sidecar, so that the validation loop cannot read the answer.

Outputs (validation/truth/): triaxial_truth_<set>.csv (one curve per sigma3; columns
eps_a_pct, q_kPa, vol_strain_pct, sigma3_kPa = the nominal confining stress (condition),
sigma3_meas_kPa, p_kPa, inertia_number_1, seed, source, kind), its .meta.json sidecar (units,
provenance, bead properties, packing numbers), and make_triaxial_truth.log (one line per run).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import re
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
LAMMPS_VERSION_EXPECTED = 20250722

# ---- the user's beads (what a user hands over with the curves) ----
BEADS = dict(
    youngs_modulus_Pa=1.0e9,       # E
    poisson_1=0.3,                 # nu
    friction_1=0.4,                # mu (particle-particle Coulomb friction)
    restitution_1=0.5,             # e (normal coefficient of restitution)
    density_kg_m3=1150.0,          # rho
    d_min_m=0.8e-3,                # diameters uniform by number in [d_min, d_max]
    d_max_m=1.2e-3,
)

# ---- the hidden part of the contact law, per truth set (kept in this script only) ----
# set "A": no resistance to rolling at all (the no-effect control);
# set "B": spring-dashpot-slider rolling resistance of LAMMPS ('sds'), a different formulation
#          from the project's iwashita_oda: k_roll [N/m], gamma_roll [N s/m], mu_roll [1].
TRUTH = {
    "A": dict(rolling=None, creep=None),
    "B": dict(rolling=dict(k_roll=2.0e4, gamma_roll=0.0, mu_roll=0.15), creep=None),
}

# ---- hidden-effect study (issue 14 item 5): random draws, answer recomputed, never written ----
# n_effect draws of the sds term from ranges that do not end at the loop's calibration bounds and
# n_control sets without it, shuffled under neutral names S01..; study_truth() recomputes the
# answer from the seed, so a scorer imports this script after the loop has named its causes.
STUDY = dict(n_effect=5, n_control=5, seed=20261218,
             k_roll=(5.0e3, 5.0e4),      # N/m, log-uniform
             mu_roll=(0.05, 0.30))       # 1, uniform
# second effect (25 Dec): time-dependent strain under held stress from an empirical creep law
# (Singh & Mitchell 1968): strain rate A exp(alpha D) (t1/t)^m at deviator level D = q/q_peak, i.e.
# creep strain eps_T (t/T)^(1-m) over a stage of length T (eps_T = A exp(alpha D) t1^m T^(1-m)/(1-m)),
# added to the curves of a LAMMPS cell whose contact law has no time dependence. Five more sets
# S11..S15 (after the ten of 18 Dec, which stay as they were) draw (eps_T, m); every set, the
# earlier ten included, carries one creep stage per sigma3 at q = 0.7 sigma3 (CREEP), with
# no creep where the law is absent (a rate-independent contact law holds a quasi-static stress).
STUDY_CREEP = dict(n_effect=5, seed=20261225,
                   eps_T=(3.0e-4, 3.0e-3),   # creep strain at the end of the stage, log-uniform
                   m=(0.6, 0.9))             # Singh-Mitchell exponent, uniform
CREEP = dict(q_over_sigma3=0.7,     # deviator of the creep stage / sigma3, the same for every set
                                    # (about half the peak of a set without rolling resistance, 1.37
                                    # sigma3 at phi_p 24 deg; a fixed programme, as a lab would run one)
             duration_h=10.0,       # stage length T
             t_first_h=1.0 / 60.0,  # first reading after the held load is reached
             n_points=30,           # readings, log-spaced in t (plus t = 0)
             noise_abs=1.0e-5)      # strain resolution of the readings (Gaussian, sd)


def study_truth():
    """{name: truth dict} of the study sets (deterministic in the seeds of STUDY and STUDY_CREEP)."""
    rng = np.random.default_rng(STUDY["seed"])
    sets = []
    for _ in range(STUDY["n_effect"]):
        lo, hi = STUDY["k_roll"]
        k = float(10 ** rng.uniform(math.log10(lo), math.log10(hi)))
        mu = float(rng.uniform(*STUDY["mu_roll"]))
        sets.append(dict(rolling=dict(k_roll=round(k, 1), gamma_roll=0.0, mu_roll=round(mu, 4)), creep=None))
    sets += [dict(rolling=None, creep=None) for _ in range(STUDY["n_control"])]
    order = rng.permutation(len(sets))
    out = {f"S{i + 1:02d}": sets[j] for i, j in enumerate(order)}
    rc = np.random.default_rng(STUDY_CREEP["seed"])
    for i in range(STUDY_CREEP["n_effect"]):
        lo, hi = STUDY_CREEP["eps_T"]
        eT = float(10 ** rc.uniform(math.log10(lo), math.log10(hi)))
        m = float(rc.uniform(*STUDY_CREEP["m"]))
        out[f"S{len(sets) + i + 1:02d}"] = dict(rolling=None, creep=dict(eps_T=round(eT, 7), m=round(m, 4)))
    return out


def truth_of(name):
    if name in TRUTH:
        return TRUTH[name]
    st = study_truth()
    if name in st:
        return st[name]
    raise KeyError(f"make_triaxial_truth: unknown truth set {name!r} (known: {', '.join(list(TRUTH) + list(st))})")


def packing_seed(set_name, sigma3_kpa):
    """Sets A and B share the packing seeds (they differ only in the hidden term); every study
    set has its own, so that no two study sets are copies of each other."""
    base = SEEDS.get(sigma3_kpa, 12345)
    if set_name.startswith("S") and set_name[1:].isdigit():
        return base + 7919 * int(set_name[1:])
    return base


def write_case(set_name, outdir, n):
    """A user case for a truth set, made from cases/lammps_beads_A.toml (name and file swapped)."""
    src = (HERE / "cases" / "lammps_beads_A.toml").read_text()
    rel = os.path.relpath(Path(outdir) / f"triaxial_truth_{set_name}.csv", Path(outdir) / "cases")
    text = (src.replace("lammps_beads_A", f"lammps_beads_{set_name}")
               .replace("set A)", f"set {set_name})")
               .replace('"../triaxial_truth_A.csv"', f'"{rel}"')
               .replace('"../creep_truth_A.csv"', f'"{rel.replace("triaxial_truth_", "creep_truth_")}"')
               .replace('runs = "../../../build/truth_runs"',
                        f'runs = "{os.path.relpath(HERE.parents[1] / "build" / "truth_runs", Path(outdir) / "cases")}"'))
    text = re.sub(r"n_particles = \d+", f"n_particles = {n}", text)
    text = re.sub(r"# n_particles: the data are .*?\n(?=overrides)", "", text, flags=re.S)  # A's own note
    (Path(outdir) / "cases").mkdir(parents=True, exist_ok=True)
    (Path(outdir) / "cases" / f"lammps_beads_{set_name}.toml").write_text(text)


PREP = dict(
    mu_prep=0.05,            # friction during consolidation (density knob: low -> dense)
    phi_gas=0.10,            # solid fraction of the gas the cell starts from
    gain=100.0,              # servo gain: strain rate per unit relative stress error = gain x shear rate
    tol=0.01,                # consolidation tolerance on every |P_ii/sigma3 - 1|
    kin_tol=1e-5,            # ... and kinetic energy / (sigma3 V) below this
    dt_fraction=0.2,         # time step / Rayleigh time of the smallest bead
)
SHEAR = dict(I_target=1.0e-3, eps_end=0.25, n_points=250)
SIGMA3_KPA = (100.0, 200.0, 400.0)
SEEDS = {100.0: 48271, 200.0: 69621, 400.0: 16807}


def rayleigh_dt(b):
    G = b["youngs_modulus_Pa"] / (2.0 * (1.0 + b["poisson_1"]))
    r = 0.5 * b["d_min_m"]
    return math.pi * r * math.sqrt(b["density_kg_m3"] / G) / (0.1631 * b["poisson_1"] + 0.8766)


def run_one(set_name, sigma3_kpa, n, seed, logdir, quick=False, progress=print):
    from lammps import lammps
    b = BEADS
    truth = truth_of(set_name)
    s3 = sigma3_kpa * 1e3
    d50 = 0.5 * (b["d_min_m"] + b["d_max_m"])
    d3 = (b["d_max_m"] ** 4 - b["d_min_m"] ** 4) / (4.0 * (b["d_max_m"] - b["d_min_m"]))
    vs = n * math.pi / 6.0 * d3
    L0 = (vs / PREP["phi_gas"]) ** (1.0 / 3.0)
    dt = PREP["dt_fraction"] * rayleigh_dt(b)
    # shear rate from the inertia number at sigma3; the servo's rate cap and gain scale with it
    rate = SHEAR["I_target"] / (d50 * math.sqrt(b["density_kg_m3"] / s3))
    eps_end = 0.05 if quick else SHEAR["eps_end"]
    log = str(Path(logdir) / f"log.truth_{set_name}_{int(sigma3_kpa)}")
    lmp = lammps(cmdargs=["-log", log, "-screen", "none", "-nocite"])
    if lmp.version() != LAMMPS_VERSION_EXPECTED:
        print(f"make_triaxial_truth: WARNING LAMMPS {lmp.version()} (expected {LAMMPS_VERSION_EXPECTED})")
    cmd = lmp.command

    def contact(mu):
        roll = ""
        if truth["rolling"]:
            r = truth["rolling"]
            roll = f" rolling sds {r['k_roll']} {r['gamma_roll']} {r['mu_roll']}"
        cmd(f"pair_coeff * * hertz/material {b['youngs_modulus_Pa']} {b['restitution_1']} {b['poisson_1']} "
            f"tangential mindlin NULL 1.0 {mu} damping coeff_restitution{roll}")

    cmd("units si")
    cmd("atom_style sphere")
    cmd("boundary p p p")
    cmd("comm_modify vel yes")
    cmd(f"region cell block 0 {L0} 0 {L0} 0 {L0} units box")
    cmd("create_box 1 cell")
    cmd(f"create_atoms 1 random {n} {seed} NULL overlap {b['d_max_m'] * 1.01} maxtry 2000")
    cmd(f"variable dd atom {b['d_min_m']}+({b['d_max_m']}-{b['d_min_m']})*random(0,1,{seed + 2})")
    cmd("set group all diameter v_dd")
    cmd(f"set group all density {b['density_kg_m3']}")
    cmd(f"neighbor {0.2 * b['d_min_m']} bin")
    cmd("neigh_modify delay 0")
    cmd("pair_style granular")
    contact(PREP["mu_prep"])
    cmd("fix integ all nve/sphere")
    cmd(f"timestep {dt}")
    cmd("compute ps all pressure NULL virial")
    cmd("compute ke all ke")
    cmd("compute rke all erotate/sphere")
    cmd("variable vsol atom 4.0/3.0*PI*radius^3")
    cmd("compute vsum all reduce sum v_vsol")
    cmd(f"thermo {2000}")
    cmd("thermo_style custom step atoms ke c_ps[1] c_ps[2] c_ps[3] vol")
    natoms = lmp.get_natoms()
    if natoms != n:
        raise RuntimeError(f"create_atoms placed {natoms} of {n} beads")

    def state():
        cmd("run 0 pre yes post no")
        p = [lmp.extract_compute("ps", 0, 1)[i] for i in range(3)]
        ke = lmp.extract_compute("ke", 0, 0) + lmp.extract_compute("rke", 0, 0)
        V = lmp.get_thermo("vol")
        return p, ke, V, lmp.get_thermo("lx"), lmp.get_thermo("ly"), lmp.get_thermo("lz")

    t0 = time.time()
    # ---- consolidation: isotropic servo, rate cap = 50x the shear rate while the gas collapses
    cap_prep = 50.0 * rate
    gain_prep = PREP["gain"] * rate
    cmd(f"fix srv all deform/pressure 1 x pressure {s3} {gain_prep} y pressure {s3} {gain_prep} "
        f"z pressure {s3} {gain_prep} normalize/pressure yes max/rate {cap_prep} remap x")
    chunk = 2000
    ok = 0
    nchunks = 0
    vs_now = None
    max_chunks = 20 if quick else 200
    while nchunks < max_chunks:
        cmd(f"run {chunk} pre no post no")
        nchunks += 1
        p, ke, V, *_ = state()
        err = max(abs(pi / s3 - 1.0) for pi in p)
        # kinetic energy against the elastic energy scale sigma3 V (quasi-static packing)
        kin = ke / (s3 * V)
        ok = ok + 1 if (err < PREP["tol"] and kin < PREP["kin_tol"]) else 0
        if ok >= 2:
            break
    consolidated = ok >= 2
    progress(f"    consolidation: {nchunks} chunks, max |P/sigma3-1| {err:.4f}, E_kin/(sigma3 V) {kin:.2e}")
    # ---- test friction, slower servo, hold
    contact(b["friction_1"])
    cmd("unfix srv")
    cmd(f"fix srv all deform/pressure 1 x pressure {s3} {PREP['gain'] * rate} y pressure {s3} "
        f"{PREP['gain'] * rate} z pressure {s3} {PREP['gain'] * rate} normalize/pressure yes "
        f"max/rate {5.0 * rate} remap x")
    cmd(f"run {4 * chunk} pre yes post no")
    p, ke, V0, lx0, ly0, lz0 = state()
    lmp.command("run 0 pre yes post no")
    vsolid = lmp.extract_compute("vsum", 0, 0)
    phi0 = vsolid / V0
    t_prep = time.time() - t0
    progress(f"  set {set_name} sigma3 {sigma3_kpa:.0f} kPa: consolidated={int(consolidated)} "
             f"after {nchunks} chunks, phi = {phi0:.4f}, P = {[round(x / 1e3, 2) for x in p]} kPa, "
             f"{t_prep:.0f} s")
    # ---- drained triaxial: z at -rate (engineering, from the box at the start), x, y servo
    cmd("unfix srv")
    g = PREP["gain"] * rate
    cmd(f"fix srv all deform/pressure 1 x pressure {s3} {g} y pressure {s3} {g} "
        f"z erate {-rate} normalize/pressure yes max/rate {5.0 * rate} remap x")
    npts = 20 if quick else SHEAR["n_points"]
    sub = max(1, int(math.ceil(eps_end / (rate * dt))) // (10 * npts))
    every = 10 * sub
    steps_total = npts * every
    b0 = lmp.extract_global("ntimestep")
    rows = []
    # first point: the consolidated state
    rows.append(dict(ea=0.0, ev=0.0, s1=p[2], s3x=p[0], s3y=p[1]))
    done = 0
    s3_err = []
    # running accumulators of the servo error between output points (every 'sub' steps)
    cmd(f"thermo {sub}")
    while done < steps_total:
        acc = []
        for _ in range(every // sub):
            # thermo every sub steps: the virial is tallied; the first run sets the new fix up;
            # start/stop: fix deform's erate spans the whole shearing, not each piece
            cmd(f"run {sub} start {b0} stop {b0 + steps_total} pre {'yes' if done == 0 else 'no'} post no")
            done += sub
            acc.append([lmp.extract_compute("ps", 0, 1)[i] for i in range(3)])
        acc = np.array(acc)
        V = lmp.get_thermo("vol")
        lz = lmp.get_thermo("lz")
        pm = acc.mean(axis=0)
        rows.append(dict(ea=1.0 - lz / lz0, ev=1.0 - V / V0, s1=pm[2], s3x=pm[0], s3y=pm[1]))
        s3_err.extend(list(np.abs(0.5 * (acc[:, 0] + acc[:, 1]) / s3 - 1.0)))
    lmp.close()
    wall = time.time() - t0
    out = []
    for r in rows:
        s3m = 0.5 * (r["s3x"] + r["s3y"])
        pmean = (r["s1"] + 2.0 * s3m) / 3.0
        I = rate * d50 * math.sqrt(b["density_kg_m3"] / max(pmean, 1.0))
        out.append(dict(eps_a_pct=100.0 * r["ea"], q_kPa=(r["s1"] - s3m) / 1e3,
                        vol_strain_pct=100.0 * r["ev"], sigma3_kPa=sigma3_kpa,
                        sigma3_meas_kPa=s3m / 1e3, p_kPa=pmean / 1e3, inertia_number_1=I))
    info = dict(sigma3_kPa=sigma3_kpa, n_beads=n, seed=seed, consolidated=bool(consolidated),
                solid_fraction=round(phi0, 5), box_m=[lx0, ly0, lz0], timestep_s=dt,
                strain_rate_1_s=rate, steps_shear=done, steps_per_point=every,
                sigma3_err_mean=float(np.mean(s3_err)), sigma3_err_max=float(np.max(s3_err)),
                inertia_number_max=max(o["inertia_number_1"] for o in out),
                wall_time_s=round(wall, 1), prep_time_s=round(t_prep, 1))
    return out, info


def phi_values(rows):
    """phi_p from the peak of q/(q + 2 s3) and phi_cs from the mean over the last 10 % of eps_a."""
    ea = np.array([r["eps_a_pct"] for r in rows])
    q = np.array([r["q_kPa"] for r in rows])
    s3 = np.array([r["sigma3_meas_kPa"] for r in rows])
    s = q / (q + 2.0 * s3)
    php = math.degrees(math.asin(np.max(s)))
    tail = ea >= ea[-1] - 0.1 * (ea[-1] - ea[0])
    phcs = math.degrees(math.asin(np.mean(s[tail])))
    return php, phcs


def write_set(set_name, curves, infos, outdir):
    import csv
    path = Path(outdir) / f"triaxial_truth_{set_name}.csv"
    cols = ["sigma3_kPa", "eps_a_pct", "q_kPa", "vol_strain_pct", "sigma3_meas_kPa", "p_kPa",
            "inertia_number_1", "seed", "source", "kind"]
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        for s3, rows in curves.items():
            for r in rows:
                w.writerow([f"{r['sigma3_kPa']:.6g}", f"{r['eps_a_pct']:.6g}", f"{r['q_kPa']:.6g}",
                            f"{r['vol_strain_pct']:.6g}", f"{r['sigma3_meas_kPa']:.6g}",
                            f"{r['p_kPa']:.6g}", f"{r['inertia_number_1']:.4g}",
                            f"lammps-2025.7.22 packing seed {infos[s3]['seed']}",
                            "validation/truth/make_triaxial_truth.py", "published simulation"])
    b = BEADS
    meta = {
        "title": f"Drained triaxial curves of a periodic bead cell (truth set {set_name})",
        "seed_files": [],
        "format": "table",
        "description": ("generated by validation/truth/make_triaxial_truth.py, LAMMPS 2025.7.22 wheel "
                        "(pair granular: hertz/material, damping coeff_restitution, tangential "
                        "mindlin); periodic cubic cell, stress-controlled box (fix deform/pressure on "
                        "x, y at sigma3; z at constant engineering strain rate); stresses from the "
                        "contact virial; each sigma3 its own packing consolidated isotropically to "
                        "that sigma3. One curve per sigma3_kPa. The first point of each curve is the "
                        "consolidated state (eps_a 0, q from the isotropic servo)."),
        "generator": "validation/truth/make_triaxial_truth.py",
        "software": "LAMMPS 2025.7.22 (PyPI wheel 'lammps'), packages GRANULAR, EXTRA-FIX",
        "beads": {
            "youngs_modulus": {"value": b["youngs_modulus_Pa"], "unit": "Pa"},
            "poisson_ratio": {"value": b["poisson_1"], "unit": "1"},
            "friction": {"value": b["friction_1"], "unit": "1"},
            "restitution": {"value": b["restitution_1"], "unit": "1"},
            "density": {"value": b["density_kg_m3"], "unit": "kg/m3"},
            "d_min": {"value": b["d_min_m"], "unit": "m"},
            "d_max": {"value": b["d_max_m"], "unit": "m"},
            "size_distribution": "diameters uniform by number in [d_min, d_max]",
        },
        "packing": {str(int(k)): v for k, v in infos.items()},
        "columns": {
            "sigma3_kPa": {"unit": "kPa", "description": "nominal confining stress (servo target; the condition of a curve)"},
            "eps_a_pct": {"unit": "pct", "description": "axial strain 1 - Lz/Lz0 (compression positive)"},
            "q_kPa": {"unit": "kPa", "signed": True, "description": "deviator stress sigma_zz - (sigma_xx + sigma_yy)/2 from the contact virial (signed: ~0 at the consolidated state)"},
            "vol_strain_pct": {"unit": "pct", "description": "volumetric strain 1 - V/V0, contraction positive"},
            "sigma3_meas_kPa": {"unit": "kPa", "description": "measured lateral stress (sigma_xx + sigma_yy)/2, mean over the output interval"},
            "p_kPa": {"unit": "kPa", "description": "mean stress (sigma1 + 2 sigma3)/3"},
            "inertia_number_1": {"unit": "1", "description": "inertia number rate d50 sqrt(rho/p)"},
        },
        "provenance_columns": ["seed", "source", "kind"],
    }
    Path(str(path)[:-4] + ".meta.json").write_text(json.dumps(meta, indent=2) + "\n")
    return path


def creep_rows(set_name, shear_csv):
    """One creep curve per sigma3 of a set: the stage holds q = q_over_sigma3 x sigma3 for
    duration_h; strain = the creep strain of the stage (from the held load), with the reading
    noise; no creep without the hidden law. The law's eps_T is its strain at the stage's deviator
    level D = q/q_peak of the set's own curve (0.5-0.55 for the sets without rolling resistance,
    the only ones with the law), so the law's D-dependence is not needed."""
    import csv
    truth = truth_of(set_name)
    with open(shear_csv) as fh:
        tab = list(csv.DictReader(fh))
    c = CREEP
    T = c["duration_h"]
    t = np.concatenate([[0.0], np.logspace(math.log10(c["t_first_h"]), math.log10(T), c["n_points"])])
    digits = int(re.sub(r"\D", "", set_name) or 0) + (1000 if set_name in TRUTH else 0)
    rng = np.random.default_rng([STUDY_CREEP["seed"], digits])
    rows = []
    for s3 in sorted({float(r["sigma3_kPa"]) for r in tab}):
        q = float(round(c["q_over_sigma3"] * s3))
        law = truth.get("creep")
        eps = np.zeros_like(t) if not law else law["eps_T"] * (t / T) ** (1.0 - law["m"])
        eps = eps + np.concatenate([[0.0], rng.normal(0.0, c["noise_abs"], len(t) - 1)])
        rows += [dict(sigma3_kPa=s3, q_kPa=q, t_h=ti, creep_strain_pct=100.0 * ei,
                      seed=f"creep_rows reading noise seed [{STUDY_CREEP['seed']}, {digits}]")
                 for ti, ei in zip(t, eps)]
    return rows


def write_creep(set_name, outdir):
    """creep_truth_<set>.csv + sidecar from the set's triaxial_truth_<set>.csv (numpy only)."""
    import csv
    shear = Path(outdir) / f"triaxial_truth_{set_name}.csv"
    rows = creep_rows(set_name, shear)
    path = Path(outdir) / f"creep_truth_{set_name}.csv"
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["sigma3_kPa", "q_kPa", "t_h", "creep_strain_pct", "seed", "source", "kind"])
        for r in rows:
            w.writerow([f"{r['sigma3_kPa']:.6g}", f"{r['q_kPa']:.6g}", f"{r['t_h']:.6g}",
                        f"{r['creep_strain_pct']:.6g}", r["seed"], "validation/truth/make_triaxial_truth.py",
                        "published simulation"])
    meta = {
        "title": f"Creep stages of the periodic bead cell, one per sigma3 (truth set {set_name})",
        "seed_files": [],
        "format": "table",
        "description": ("generated by validation/truth/make_triaxial_truth.py (creep_rows): for each "
                        "sigma3 of triaxial_truth_" + set_name + ".csv a creep stage at the deviator "
                        f"q = {CREEP['q_over_sigma3']} x sigma3 (q_kPa), held for "
                        f"{CREEP['duration_h']:g} h; creep_strain_pct = axial strain added in the "
                        "stage, from the moment the held load is reached (t = 0), readings log-spaced "
                        "in time, with Gaussian reading noise of sd "
                        f"{100 * CREEP['noise_abs']:g} % strain. One curve per (sigma3_kPa, q_kPa)."),
        "generator": "validation/truth/make_triaxial_truth.py",
        "columns": {
            "sigma3_kPa": {"unit": "kPa", "description": "confining stress of the stage (the shearing curve's condition)"},
            "q_kPa": {"unit": "kPa", "description": "deviator held in the stage"},
            "t_h": {"unit": "h", "description": "time from the held load"},
            "creep_strain_pct": {"unit": "pct", "signed": True, "description": "axial strain added in the stage (compression positive)"},
        },
        "provenance_columns": ["seed", "source", "kind"],
    }
    Path(str(path)[:-4] + ".meta.json").write_text(json.dumps(meta, indent=2) + "\n")
    return path


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sets", default="A,B", help="truth sets to make (default A,B)")
    ap.add_argument("--sigma3", default=",".join(str(s) for s in SIGMA3_KPA), help="kPa, comma separated")
    ap.add_argument("-n", type=int, default=3000, help="beads per cell (default 3000)")
    ap.add_argument("--quick", action="store_true", help="smoke test: 300 beads, eps_end 0.02, output to /tmp")
    ap.add_argument("--out", default=None, help="output folder (default validation/truth, --quick: /tmp)")
    ap.add_argument("--study", action="store_true", help="the hidden-effect study sets S01.. (STUDY), "
                    "each with its user case, to validation/truth/study (or --out)")
    ap.add_argument("--creep-only", action="store_true", help="write only the creep curves (creep_rows) "
                    "of sets whose shearing curves exist, and their cases; numpy only, no LAMMPS")
    a = ap.parse_args(argv)
    n = 300 if a.quick and a.n == 3000 else a.n
    if a.study:
        a.sets = ",".join(study_truth()) if a.sets == "A,B" else a.sets
    outdir = Path(a.out) if a.out else (Path("/tmp/truth_quick") if a.quick else
                                        (HERE / "study" if a.study else HERE))
    outdir.mkdir(parents=True, exist_ok=True)
    # LAMMPS logs outside the tree the loop and git see (build/ is ignored)
    logdir = HERE.parent.parent / "build" / "truth_logs" / outdir.name
    logdir.mkdir(parents=True, exist_ok=True)
    s3s = [float(s) for s in a.sigma3.split(",")]
    logf = open(outdir / "make_triaxial_truth.log", "a")

    def progress(msg):
        print(msg, flush=True)
        logf.write(msg + "\n")
        logf.flush()
    if a.creep_only:
        for set_name in a.sets.split(","):
            progress(f"creep curves of set {set_name}: {write_creep(set_name, outdir)}")
            if a.study:
                write_case(set_name, outdir, n)
        logf.close()
        return 0
    runs = [(s, x) for s in a.sets.split(",") for x in s3s]
    t_all = time.time()
    done = 0
    for set_name in a.sets.split(","):
        curves, infos = {}, {}
        for s3 in s3s:
            t0 = time.time()
            rows, info = run_one(set_name, s3, n, packing_seed(set_name, s3), logdir, a.quick, progress)
            curves[s3], infos[s3] = rows, info
            done += 1
            php, phcs = phi_values(rows)
            info["phi_peak_deg"], info["phi_cs_deg"] = round(php, 2), round(phcs, 2)
            el = time.time() - t_all
            progress(f"[{done}/{len(runs)}] set {set_name} sigma3 {s3:.0f} kPa: n {n} phi0 "
                     f"{info['solid_fraction']:.4f} converged {int(info['consolidated'])} sigma3 err "
                     f"mean {100 * info['sigma3_err_mean']:.2f} % max {100 * info['sigma3_err_max']:.2f} % "
                     f"I_max {info['inertia_number_max']:.2e} phi_p {php:.2f} deg phi_cs {phcs:.2f} deg "
                     f"wall {time.time() - t0:.0f} s (elapsed {el:.0f} s, remaining ~"
                     f"{el / done * (len(runs) - done):.0f} s)")
            # write after every sigma3 so that a long run leaves usable partial output
            write_set(set_name, curves, infos, outdir)
        write_creep(set_name, outdir)
        if a.study:
            write_case(set_name, outdir, n)
    logf.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
