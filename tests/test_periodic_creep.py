"""Creep stage of the ideal-boundary triaxial cell (templates/periodic_triaxial, mode = creep).

The cell is sheared at the deck's rate until q >= q_creep, the servo then holds sigma1 = sigma3 +
q_creep on z (x, y at sigma3) and the stage runs n_creep steps mapped onto creep_duration by the
creep clock (Burgers dashpots divided by creep_time_factor = creep_duration / (n_creep dt)).

What must hold, and why:

* the held stresses: q within 1 % of q_creep and sigma3 within 1 % over the stage (the servo's
  proportional lag at the tiny creep rates is far below that; a drift would be creep of the
  loading, not of the material);
* the time axis: t = 0 at the held load, the last reading within one print interval of
  creep_duration (readings every print_every steps);
* Hertz-Mindlin contacts (no time scale in the law): a quasi-static packing under held stress does
  not move; the strain the stage adds is round-off and servo noise, below 1e-6 (measured 3e-8 at
  1,000 beads), far below the 1e-5 reading resolution of the creep data the loop compares;
* Burgers contacts: the stage adds strain, and more with a softer Maxwell dashpot. Over a stage
  much longer than the Kelvin time the strain is the Kelvin part (independent of Cm) plus the
  Maxwell flow (proportional to 1/Cm at the same forces), so halving Cm multiplies the strain by
  a factor in (1, 2]; the assembly's rearrangement can add to it, hence the upper margin 2.5.
  Measured (400 beads, 10 h at q 120 kPa, sigma3 100 kPa): mindlin 8.8e-8; Burgers Cm 2e9 / 1e9
  N s/m 7.20e-4 / 1.46e-3 (ratio 2.03); q and sigma3 within 0.1 % / 0.03 %.
"""
import numpy as np
import pytest

from tools import deck as D
from tools import readers as R
from tools.validation.adaptors import common as K

Q, S3, T = 1.2e5, 1.0e5, 36000.0
BASE = dict(mode="creep", sigma3=S3, q_creep=Q, creep_duration=T, n_creep=3000, creep_settle=500,
            eps_end=0.05)


def _run(tmp, name, liggghts_bin, **ov):
    from tools.runner import run_liggghts
    seed, sizes = K.seeds(1)
    deck = D.render("periodic_triaxial", "ci", overrides={**BASE, "seed": seed, "seed_sizes": sizes, **ov},
                    outdir=tmp / name / "deck")
    run_liggghts(deck, tmp / name / "run", np=1, timeout=600, check=True, binary=liggghts_bin)
    c = R.read_print(tmp / name / "run" / "periodic_creep.print")
    s = R.read_summary(tmp / name / "run" / "periodic_triaxial.summary")
    return {k: c[k].to_numpy(float) for k in c.columns}, s


@pytest.fixture(scope="module")
def stages(tmp_path_factory, liggghts_bin):
    tmp = tmp_path_factory.mktemp("pcreep")
    return {"mindlin": _run(tmp, "mindlin", liggghts_bin),
            "b1": _run(tmp, "b1", liggghts_bin, tangential_model="burgers", Cm=2.0e9),
            "b2": _run(tmp, "b2", liggghts_bin, tangential_model="burgers", Cm=1.0e9)}


@pytest.mark.parametrize("which", ["mindlin", "b1", "b2"])
def test_stage_holds_its_stresses_over_its_duration(stages, which):
    c, s = stages[which]
    assert s["q_reached"] == 1 and s["mode"] == "creep"
    assert c["t_s"][0] == 0.0
    dt_print = T / 3000 * 100            # print_every = 100 steps at CI scale
    assert abs(c["t_s"][-1] - T) <= dt_print * 1.001
    assert np.all(np.diff(c["t_s"]) > 0)
    assert np.abs(c["q_Pa"][1:] / Q - 1.0).max() < 0.01
    assert np.abs(c["sigma3_Pa"][1:] / S3 - 1.0).max() < 0.01


def test_rate_independent_contacts_do_not_creep(stages):
    c, _ = stages["mindlin"]
    assert abs(c["eps_a"][-1] - c["eps_a"][0]) < 1e-6


def test_burgers_creep_grows_with_a_softer_maxwell_dashpot(stages):
    e1 = stages["b1"][0]["eps_a"][-1] - stages["b1"][0]["eps_a"][0]     # Cm 2e9
    e2 = stages["b2"][0]["eps_a"][-1] - stages["b2"][0]["eps_a"][0]     # Cm 1e9
    assert e1 > 1e-4                                                    # 10x the reading resolution
    assert 1.0 < e2 / e1 <= 2.5
    # the stage starts from the same loaded state (dashpots off until the clock starts)
    assert stages["b1"][0]["eps_a"][0] == pytest.approx(stages["mindlin"][0]["eps_a"][0], rel=1e-9)
    # and the strain grows monotonically (no instability under the held stress)
    assert np.all(np.diff(stages["b2"][0]["eps_a"]) > -1e-7)


def test_viscosity_scaling_without_burgers_contacts_is_refused(tmp_path):
    with pytest.raises(D.DeckError, match="burgers_viscosity = 'per_normal_force' needs tangential_model"):
        D.render("periodic_triaxial", "ci", overrides={**BASE, "burgers_viscosity": "per_normal_force"},
                 outdir=tmp_path)


def test_dashpots_per_normal_force_creep_alike_at_every_confining_stress(tmp_path, liggghts_bin):
    """burgers_viscosity = per_normal_force: at the same q/sigma3 the contact force ratios are the
    same, so the creep a stage adds is nearly the same at 100 and 400 kPa, where constant dashpots
    creep about in proportion to sigma3. Measured (400 beads, q 0.7 sigma3, 10 h): per unit normal
    force (Cm_fn 1e10 s/m) 6.3e-4 / 7.5e-4 at 100 / 400 kPa; constant (Cm 1e9 N s/m) 6.7e-4 /
    2.87e-3. Bounds: within a factor 1.5 for the scaled dashpots (the packings' fabric differs
    between the stresses), above 3 for the constant ones (proportional would be 4)."""
    out = {}
    for visc, cm in (("per_normal_force", {"Cm_fn": 1e10}), ("constant", {"Cm": 1e9})):
        for s3 in (1e5, 4e5):
            c, _ = _run(tmp_path, f"{visc}_{s3:g}", liggghts_bin, sigma3=s3, q_creep=0.7 * s3,
                        tangential_model="burgers", burgers_viscosity=visc, **cm)
            out[visc, s3] = c["eps_a"][-1] - c["eps_a"][0]
    r_fn = out["per_normal_force", 4e5] / out["per_normal_force", 1e5]
    r_c = out["constant", 4e5] / out["constant", 1e5]
    assert 1 / 1.5 < r_fn < 1.5, out
    assert r_c > 3.0, out
