"""Seed 001 rockfill triaxial deck at CI scale with the flexible membrane (templates/rockfill_triaxial.in.j2).

One run (Dr 0.90, sigma3 900 kPa: the fastest corner, ~650 spheres, about 1.5 min on one core):
* the axial strain reaches 20 % with every inserted particle kept (thermo_modify lost error) and
  no particle centre outside the membrane at any print (f_mem[15] = 0) nor beyond its largest node radius;
* confining-pressure balance: the particle-membrane contact forces carry the follower-pressure
  load, sum|F_contact| / (p x area) stays within [0.95, 1.15] during loading (the excess is the
  membrane's own hoop tension), and the pressure is sigma3;
* q has an interior peak or a hardening plateau, and tools.analysis.triaxial classifies it.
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
    assert np.allclose(b["sig3_Pa"], SIGMA3, rtol=1e-9)
    assert b["pressure_balance"].min() > 0.95
    assert b["pressure_balance"].max() < 1.15


def test_peak_or_plateau_classified(run):
    res = rockfill.shear_result(run)
    assert res.behaviour in ("softening", "hardening")
    c = res.curve
    q = c["q"].to_numpy()
    assert res.q_peak > 0.5 * SIGMA3                 # a frictional specimen, not a fluid
    if res.behaviour == "softening":
        assert res.peak_is_interior and res.drop > 0
    else:
        # hardening plateau: the last quarter stays within 20 % of the maximum
        tail = q[c["eps_a"] > 0.75 * c["eps_a"].max()]
        assert tail.min() > 0.8 * q.max()
    assert res.states.loc["C", "found"]
