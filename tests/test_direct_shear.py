"""Seed 000 direct shear box at CI scale (templates/direct_shear.in.j2), run on the built binary.

* quick shear: the shear stress mobilised at 2 % shear strain (the largest stress of a record
  kept short; the peak comes later) at two sigma_n and the slope between them lie within the
  replica scatter of three packings;
* the platen servo holds sigma_n within 1 % with an overshoot below 5 % (step 100 -> 200 kPa
  after bonding at 100 kPa, bond_at_sigma_n = false), and a stage change of the shear-stress servo (100 -> 200 kPa) keeps sigma_n
  within 2 % (creep deck with bond_model = parallel: no creep time, the stages are the loading
  phases only).
Every run pins the FIRST model (Hertz contacts, E = G = 0.1 GPa, c = 0.333 MPa, mu_p 0.5, no
rolling resistance, PSC 1e-9 / 10 / 0.3): the replica intervals and the 2 % limit below were
measured on it (validation/results/seed000.md, Tests); the templates' defaults are the
calibrated model R' since 997209c (slope 0.904 at 2 % strain, outside these intervals).
Chen's method is unit-tested in tests/test_creep_analysis.py (not repeated here).
"""
import numpy as np
import pytest

from tools.direct_shear import quick_record, read_shear_print, run_case

pytestmark = pytest.mark.slow

SIGMA_N = 2.0e5
# the first model = the templates' defaults before 997209c (the deck's variable lines with these
# overrides are those of the parent commit's defaults, byte for byte)
FIRST_MODEL = {"contact_law": "hertz", "rolling_model": "off", "G": 1.0e8, "c": 3.33e5,
               "mu_p": 0.5, "rolling_eta": 0.15, "psc_beta1": 1.0e-9, "psc_beta2": 10.0,
               "psc_sigma_a_ratio": 0.3}


@pytest.fixture(scope="module")
def quick_pair(tmp_path_factory):
    root = tmp_path_factory.mktemp("quick")
    out = {}
    for s in (2.0e5, 1.0e6):
        rd = run_case("mudstone_quick_shear", "ci",
                      {**FIRST_MODEL, "sigma_n": s, "shear_strain_max": 0.02},
                      run_root=root, timeout=600, quiet=True)
        out[s] = quick_record(rd)
    return out


@pytest.fixture(scope="module")
def stages(tmp_path_factory):
    root = tmp_path_factory.mktemp("stages")
    rd = run_case("mudstone_shear_creep", "ci",
                  {**FIRST_MODEL, "bond_model": "parallel", "n_stages": 2, "bond_at_sigma_n": False},
                  run_root=root, timeout=600, quiet=True)
    return read_shear_print(rd)


# Replica scatter of the same CI deck (first model, 2 % shear strain), measured 18 Dec 2026 with three packings
# (seed, seed_sizes) = default, (104729, 1299709), (15485867, 32452867): tau at 0.2 / 1.0 MPa
# (kPa) 243.5 / 418.7, 235.9 / 429.0, 234.3 / 426.7. In every run the largest stress is at the
# end of the record (2 % is before the peak): these are mobilised stresses, not strengths.
REPLICA_TAU_LO = (243.5e3, 235.9e3, 234.3e3)
REPLICA_TAU_HI = (418.7e3, 429.0e3, 426.7e3)
T_975_DF2 = 4.303           # Student t, 97.5 %, 2 degrees of freedom (3 replicas)


def _prediction_interval(values):
    """95 % prediction interval of one more replica: mean +- t sd sqrt(1 + 1/n)."""
    v = np.asarray(values, dtype=float)
    half = T_975_DF2 * v.std(ddof=1) * np.sqrt(1.0 + 1.0 / len(v))
    return v.mean() - half, v.mean() + half


def test_quick_shear_peak_grows_with_normal_stress(quick_pair):
    """The mobilised shear stress at 0.2 and 1.0 MPa and the slope d tau / d sigma_n between them
    lie in the 95 % prediction intervals of the replica scatter (three packings): slope
    0.234 +- 0.063, tau 238 +- 24 kPa and 425 +- 27 kPa. A lost normal-stress dependence (slope
    0) or a doubled friction fails."""
    lo, hi = (float(np.max(quick_pair[s]["stress"])) for s in (2.0e5, 1.0e6))
    slope = (hi - lo) / (1.0e6 - 2.0e5)
    slopes = [(h - l) / (1.0e6 - 2.0e5) for l, h in zip(REPLICA_TAU_LO, REPLICA_TAU_HI)]
    print(f"quick shear at 2 %: {lo/1e3:.1f} kPa at 0.2 MPa, {hi/1e3:.1f} kPa at 1.0 MPa, "
          f"slope {slope:.4f} (replicas {', '.join(f'{x:.4f}' for x in slopes)})")
    for value, replicas, what in ((slope, slopes, "slope"), (lo, REPLICA_TAU_LO, "tau at 0.2 MPa"),
                                  (hi, REPLICA_TAU_HI, "tau at 1.0 MPa")):
        a, b = _prediction_interval(replicas)
        assert a < value < b, f"{what} {value:.4g} outside the replica interval [{a:.4g}, {b:.4g}]"
    # the normal stress is held during shear
    for s, rec in quick_pair.items():
        assert np.all(np.abs(rec["sigma_n"] / s - 1.0) < 0.05)


def test_platen_servo_holds_sigma_n(stages):
    hold = stages["phase"] == 0
    sig = stages["sigma_n_Pa"][hold]
    overshoot = sig.max() / SIGMA_N - 1.0
    tail = sig[int(0.7 * len(sig)):]
    err = np.max(np.abs(tail / SIGMA_N - 1.0))
    print(f"platen servo: overshoot {100*overshoot:.2f} %, hold error {100*err:.3f} %")
    assert overshoot < 0.05
    assert err < 0.01


def test_shear_stage_change_keeps_normal_stress(stages):
    st2 = stages["stage"] == 2
    assert st2.sum() > 5
    sig = stages["sigma_n_Pa"][st2]
    err = np.max(np.abs(sig / SIGMA_N - 1.0))
    tau = stages["tau_Pa"][st2]
    print(f"stage 2: sigma_n max error {100*err:.2f} %, tau at end {tau[-1]/1e3:.1f} kPa")
    assert err < 0.02
    assert abs(tau[-1] / 2.0e5 - 1.0) < 0.05
