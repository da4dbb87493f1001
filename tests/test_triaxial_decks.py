"""Seed 003 triaxial decks at CI scale on the built binary (templates/triaxial.in.j2).

One dense specimen (specimen_cylinder deck) is prepared per session; then
* the shear deck (sand_triaxial) runs past the peak: no atom lost (thermo_modify lost error), the
  mean lateral stress of the sector mantle stays within 2 % of 400 kPa during shearing, q rises
  to an interior peak and falls after it;
* the creep deck (sand_triaxial_creep) shears to q = 900 kPa and creeps: q stays at the target,
  the axial strain grows at constant q and the creep rate decreases (primary creep).

Test-only savings (what the decks assert is scale- and rate-independent here):
* TEST_SPECIMEN: 1,000 spheres instead of the CI 2,000 in the same 24.5 x 49 mm container (the
  deck scales the diameters to fill it, ~9 instead of ~11 across): half the cost per step; steps
  per strain do not change (they scale with d50/r_min, the same size ratio);
* TEST_RATE: inertia number 4e-3 instead of 2e-3: half the shearing steps (the campaign's rate
  check, seed003.md: the 2,000-sphere curve at 4e-3 has the same peak, 39.5 vs 39.4 deg at
  eps_a 4.7 %, q(6 %) = 0.93 q_peak, sigma3 error 0.76 %);
* the specimen is a session fixture under the session's base temp folder (cached by deck hash by
  tools.triaxial_run.prepare_specimen), the two triaxial runs are module fixtures.
Work (particle-steps, independent of the machine load): before 2,000 x (25,001 specimen +
20,750 shear + 15,825 creep steps) = 123 M; now 1,000 x (36,001 + 12,250 + 13,800) = 62 M, i.e.
half (the 1,000-sphere specimen needs 24 consolidation chunks instead of 13 to meet its 1 %
servo tolerance). Measured wall time: before 6 min 15 s at load average 3.7-5; now 23 min 28 s
at load average 7.3-10.9 (12 Dec 15:15-15:39, four other DEM jobs and a build on the 2 cores;
pytest CPU 541 s incl. MPI spin) -- absolute times on this shared machine are not comparable.
The margins measured in that run: phi_p 39.0 deg, peak at eps_a 4.4 %, q(6.1 %) = 0.87 q_peak,
sigma3 error 0.57 %, leak 0.086 mm.
"""
import numpy as np
import pytest

from tools.triaxial_run import creep_curve, prepare_specimen, read_record, run_triaxial, shear_result

pytestmark = pytest.mark.slow

SIGMA3 = 4.0e5
Q_CREEP = 9.0e5
TEST_SPECIMEN = {"n_particles": 1000}
TEST_RATE = {"inertia_number": 4.0e-3}


@pytest.fixture(scope="session")
def specimen(tmp_path_factory):
    # one folder per session (not per module): prepare_specimen reuses a restart of the same deck
    root = tmp_path_factory.getbasetemp() / "specimen_cache"
    return prepare_specimen("ci", TEST_SPECIMEN, run_root=root, np_=2, timeout=900)


@pytest.fixture(scope="module")
def shear_run(specimen, tmp_path_factory):
    d = tmp_path_factory.mktemp("tx_shear")
    rd, _ = run_triaxial("sand_triaxial", "ci", {"eps_end": 0.06, **TEST_RATE}, specimen_dir=specimen,
                         run_root=d, np_=2, timeout=900)
    return rd


@pytest.fixture(scope="module")
def creep_run(specimen, tmp_path_factory):
    d = tmp_path_factory.mktemp("tx_creep")
    rd, _ = run_triaxial("sand_triaxial_creep", "ci", {"q_creep": Q_CREEP, "n_creep": 8000, **TEST_RATE},
                         specimen_dir=specimen, run_root=d, np_=2, timeout=900)
    return rd


def test_shear_deck_runs_all_atoms_kept(shear_run):
    tab = read_record(shear_run)
    assert tab["eps_a"].max() >= 0.059
    summ = (shear_run / "triaxial.summary").read_text()
    assert f"natoms {TEST_SPECIMEN['n_particles']}" in summ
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
