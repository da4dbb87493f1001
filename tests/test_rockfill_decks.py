"""Seed 001 rockfill triaxial deck at CI scale with the flexible membrane (templates/rockfill_triaxial.in.j2).

One run (Dr 0.90, sigma3 900 kPa: the fastest corner, ~650 spheres, about 1.5 min on one core):
* the axial strain reaches 20 % with every inserted particle kept (thermo_modify lost error) and
  no particle centre outside the membrane at any print (f_mem[15] = 0) nor beyond its largest node radius;
* confining-pressure balance: the particle-membrane contact forces carry the follower-pressure
  load, sum|F_contact| / (p x area) stays within [0.95, 1.15] during loading (the excess is the
  membrane's own hoop tension); the two platens carry the same mean axial stress (equilibrium);
* the dense specimen (Dr 0.90) softens: an interior peak of q and a post-peak drop well above
  the classifier's threshold, as seed 001 reports for Dr 0.90 (Figure 8, 600 kPa).
"""
import numpy as np
import pytest

from tools import rockfill

pytestmark = pytest.mark.slow

DR, SIGMA3 = "0.90", 9.0e5


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    root = tmp_path_factory.mktemp("rockfill")
    return rockfill.run_case(DR, SIGMA3, "flexible", "ci", np_=1, root=root,
                             overrides={"dump_strain": 0.0}, timeout=600)


def test_reaches_20_percent_without_escape(run):
    s = rockfill.read_summary(run)
    assert s["eps_a_end"] >= 0.20
    assert s["outside_max"] == 0
    rec = rockfill.read_record(run)
    assert (rec["n_outside"] == 0).all()
    assert rec["leak_m"].max() <= 0.0 + 1e-3       # no particle surface beyond the largest node radius (+1 mm)
    n_inserted = s["natoms"]
    assert n_inserted > 500


def test_confining_pressure_balance(run):
    b = rockfill.loading(run)
    b = b[b["eps_a"] > 0.01]
    # (sig3_Pa is the prescribed membrane pressure, an input: not a check)
    assert b["pressure_balance"].min() > 0.95
    assert b["pressure_balance"].max() < 1.15
    # vertical equilibrium: the bottom and top platens, measured independently, carry the same
    # mean stress. Measured (Dr 0.90, 900 kPa, 67 prints): mean szlo / mean szhi - 1 = +0.27 %;
    # the per-print difference scatters by 8.5 % of sigma1 (stiff linear contacts), so the mean
    # of 67 prints has a standard error of ~1 %: bound 3 %.
    lo, hi = b["szlo_Pa"].mean(), b["szhi_Pa"].mean()
    print(f"platens: bottom {lo/1e6:.4g} MPa, top {hi/1e6:.4g} MPa ({100*(lo/hi-1):+.2f} %)")
    assert abs(lo / hi - 1.0) < 0.03
    assert lo > 1.5 * SIGMA3                         # loaded: sigma1 well above sigma3


def test_dense_specimen_softens(run):
    """Dr 0.90 is the dense corner: seed 001 (Figure 8) reports softening for Dr 0.90 at 600 kPa
    (peak ~5 %, critical state ~18 %). Measured here at 900 kPa: peak at eps_a = 3.4 %, drop
    (q_peak - q_cs)/q_peak = 0.32, phi_p 28.7 deg, phi_cs 22.7 deg. The bounds: drop > 0.15 (half
    the measured drop, three times the classifier's threshold 0.05, so a borderline curve
    fails); peak between 1 % and 10 % (an interior peak, not the end of the record); phi_p at
    least 3 degrees above phi_cs (the measured gap is 6 degrees)."""
    res = rockfill.shear_result(run)
    print(f"behaviour {res.behaviour}, drop {res.drop:.3f}, q_peak {res.q_peak/1e6:.4g} MPa, "
          f"phi_p {res.phi_p_deg:.2f}, phi_cs {res.phi_cs_deg:.2f}")
    assert res.behaviour == "softening" and res.peak_is_interior
    assert res.drop > 0.15
    c = res.curve
    eps_peak = float(c["eps_a"].to_numpy()[np.argmax(c["q"].to_numpy())])
    assert 0.01 < eps_peak < 0.10
    assert res.phi_p_deg > res.phi_cs_deg + 3.0
    assert res.q_peak > 0.5 * SIGMA3                 # a frictional specimen, not a fluid
    assert res.states.loc["C", "found"]
