"""Seed 000 direct shear box at CI scale (templates/direct_shear.in.j2), run on the built binary.

* quick shear: the peak shear stress (largest stress up to 2 % shear strain, to keep the test
  short) grows with the normal stress (two sigma_n);
* the platen servo holds sigma_n within 1 % with an overshoot below 5 % (step 100 -> 200 kPa
  after bonding at 100 kPa, bond_at_sigma_n = false), and a stage change of the shear-stress servo (100 -> 200 kPa) keeps sigma_n
  within 2 % (creep deck with bond_model = parallel: no creep time, the stages are the loading
  phases only).
Chen's method is unit-tested in tests/test_creep_analysis.py (not repeated here).
"""
import numpy as np
import pytest

from tools.direct_shear import quick_record, read_shear_print, run_case

pytestmark = pytest.mark.slow

SIGMA_N = 2.0e5


@pytest.fixture(scope="module")
def quick_pair(tmp_path_factory):
    root = tmp_path_factory.mktemp("quick")
    out = {}
    for s in (2.0e5, 1.0e6):
        rd = run_case("mudstone_quick_shear", "ci", {"sigma_n": s, "shear_strain_max": 0.02},
                      run_root=root, timeout=600, quiet=True)
        out[s] = quick_record(rd)
    return out


@pytest.fixture(scope="module")
def stages(tmp_path_factory):
    root = tmp_path_factory.mktemp("stages")
    rd = run_case("mudstone_shear_creep", "ci", {"bond_model": "parallel", "n_stages": 2, "bond_at_sigma_n": False},
                  run_root=root, timeout=600, quiet=True)
    return read_shear_print(rd)


def test_quick_shear_peak_grows_with_normal_stress(quick_pair):
    lo, hi = (float(np.max(quick_pair[s]["stress"])) for s in (2.0e5, 1.0e6))
    print(f"quick shear peaks: {lo/1e3:.1f} kPa at 0.2 MPa, {hi/1e3:.1f} kPa at 1.0 MPa")
    assert lo > 0.0 and hi > lo * 1.2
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
