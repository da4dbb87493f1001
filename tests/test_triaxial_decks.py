"""Seed 003 triaxial decks at CI scale on the built binary (templates/triaxial.in.j2).

One dense CI specimen (specimen_cylinder deck, 2,000 spheres) is prepared per module; then
* the shear deck (sand_triaxial) runs past the peak: no atom lost (thermo_modify lost error), the
  mean lateral stress of the sector mantle stays within 2 % of 400 kPa during shearing, q rises
  to an interior peak and falls after it;
* the creep deck (sand_triaxial_creep) shears to q = 900 kPa and creeps: q stays at the target,
  the axial strain grows at constant q and the creep rate decreases (primary creep).
Measured: 6 min 15 s, twice (these windows and slightly longer ones), while other jobs loaded the
same 2 cores (load average 3.7-5); from the single-rank step time measured here
(~1.6 ms per step at 2,000 spheres) an idle machine needs roughly 1-1.5 min (estimate, not measured).
"""
import numpy as np
import pytest

from tools.triaxial_run import creep_curve, prepare_specimen, read_record, run_triaxial, shear_result

pytestmark = pytest.mark.slow

SIGMA3 = 4.0e5
Q_CREEP = 9.0e5


@pytest.fixture(scope="module")
def specimen(tmp_path_factory):
    root = tmp_path_factory.mktemp("tx_specimen")
    return prepare_specimen("ci", run_root=root, np_=2, timeout=900)


@pytest.fixture(scope="module")
def shear_run(specimen, tmp_path_factory):
    d = tmp_path_factory.mktemp("tx_shear")
    run_triaxial("sand_triaxial", "ci", {"eps_end": 0.06}, specimen_dir=specimen, run_dir=d,
                 np_=2, timeout=900)
    return d


@pytest.fixture(scope="module")
def creep_run(specimen, tmp_path_factory):
    d = tmp_path_factory.mktemp("tx_creep")
    run_triaxial("sand_triaxial_creep", "ci", {"q_creep": Q_CREEP, "n_creep": 8000},
                 specimen_dir=specimen, run_dir=d, np_=2, timeout=900)
    return d


def test_shear_deck_runs_all_atoms_kept(shear_run):
    tab = read_record(shear_run)
    assert tab["eps_a"].max() >= 0.059
    summ = (shear_run / "triaxial.summary").read_text()
    assert "natoms 2000" in summ
    # no particle outside the mantle by more than a small fraction of a diameter (seams closed)
    assert tab["leak_m"].max() < 2e-4


def test_lateral_stress_within_2_percent_during_shearing(shear_run):
    tab = read_record(shear_run)
    sh = tab[tab["creep"] == 0]                          # shearing only (hold: -1)
    err = np.abs(sh["sig3_Pa"] / SIGMA3 - 1.0)
    assert len(sh) > 20
    assert err.max() < 0.02, f"lateral stress off by {100*err.max():.2f} % (mean {100*err.mean():.2f} %)"


def test_q_rises_to_a_peak(shear_run):
    r = shear_result(shear_run)
    c = r.curve
    i = int(np.argmax(c["q"].to_numpy()))
    assert r.q_peak > 1.5 * SIGMA3                      # dense sand: phi_p well above 30 deg
    assert 0.005 < c["eps_a"].iloc[i] < 0.06            # interior peak
    assert c["q"].iloc[-1] < 0.97 * r.q_peak            # softening after it
    assert 30.0 < r.phi_p_deg < 50.0


def test_creep_strain_grows_at_constant_q_with_decreasing_rate(creep_run):
    cc = creep_curve(creep_run, strain="eps_a")
    t, e, q = cc["t"], cc["strain"], cc["q"]
    assert len(t) > 30
    assert abs(np.mean(q) / Q_CREEP - 1.0) < 0.02, f"mean q during creep {np.mean(q):.0f} Pa"
    assert e[-1] > 1e-4 and e[-1] > e[len(e) // 4]    # axial strain grows under constant q
    n = len(t)
    # primary creep: mean rate over the first third above that of the last third
    r_early = (e[n // 3] - e[0]) / (t[n // 3] - t[0])
    r_late = (e[-1] - e[2 * n // 3]) / (t[-1] - t[2 * n // 3])
    assert r_early > 0 and r_late < r_early
