"""The contact-history layout as `compute pair/gran/local ... id force history` and
`compute wall/gran/local ... id force history` print it (documented in
src_ext/doc/rolling_model_iwashita_oda.md and cohesion_model_parallel_bond.txt).

Measured with dump local: 3 id and 3 force columns, then the history values in model order
cohesion, tangential, rolling. A column past the last one must be refused (the count is exact).
"""
import numpy as np
import pytest

from tools.decklib import granular_preamble
from tools.meshgen import axis_plate

pytestmark = pytest.mark.slow

R = 1e-3
SC, TC = 1e9, 1.5e9
N_ID_FORCE = 6
PROPS = f"""fix m1 all property/global youngsModulus peratomtype 1e8
fix m2 all property/global poissonsRatio peratomtype 0.25
fix m3 all property/global coefficientRestitution peratomtypepair 1 0.5
fix m4 all property/global coefficientFriction peratomtypepair 1 0.5
fix p1 all property/global pbRadiusMultiplier peratomtypepair 1 1.0
fix p2 all property/global pbNormalStiffness peratomtypepair 1 1e12
fix p3 all property/global pbShearStiffness peratomtypepair 1 4e11
fix p4 all property/global pbTensileStrength peratomtypepair 1 {SC}
fix p5 all property/global pbTensileStrengthSD peratomtypepair 1 0
fix p6 all property/global pbShearStrength peratomtypepair 1 {TC}
fix p7 all property/global pbShearStrengthSD peratomtypepair 1 0
fix r1 all property/global coefficientRollingJn peratomtypepair 1 0.8
fix r2 all property/global coefficientRotationalSliding peratomtypepair 1 0.15
fix k1 all property/global kn peratomtypepair 1 1e5
fix k2 all property/global kt peratomtypepair 1 1e5
fix k3 all property/global gamman peratomtypepair 1 0
fix k4 all property/global gammat peratomtypepair 1 0
fix b1 all property/global burgersViscosityMaxwell peratomtypepair 1 1e9
fix b2 all property/global burgersViscosityKelvin peratomtypepair 1 1e8
"""


def head():
    return f"""{granular_preamble()}region box block -0.01 0.01 -0.01 0.01 -0.01 0.01 units box
create_box 1 box
neighbor 0.0002 bin
neigh_modify delay 0 every 1 check no
{PROPS}"""


def pair_deck(model, ncols):
    """Bonded (or touching) pair; sphere 2 moves in x and y, so the bond and the shear load."""
    cols = " ".join(f"c_cl[{i}]" for i in range(1, ncols + 1))
    return head() + f"""pair_style gran model {model}
pair_coeff * *
timestep 1e-7
create_atoms 1 single 0 0 0 units box
create_atoms 1 single {2 * R - 1e-6} 0 0 units box
set atom * diameter {2 * R} density 2500
set atom 1 omegaz 5
group a2 id 2
fix pb all parallel/bond seed 1 gap 1e-5
fix mv a2 move linear 0.01 0.02 0.0
compute cl all pair/gran/local id force history
dump d all local 10 dump.local {cols}
run 10
"""


def wall_deck(tangential, ncols):
    cols = " ".join(f"c_cw[{i}]" for i in range(1, ncols + 1))
    return head() + f"""pair_style gran model hertz tangential history
pair_coeff * *
timestep 1e-7
fix top all mesh/surface file plate.stl type 1
fix w all wall/gran model hertz tangential {tangential} rolling_friction iwashita_oda mesh n_meshes 1 meshes top
create_atoms 1 single 0 0 {0.005 + R - 1e-6} units box
set atom * diameter {2 * R} density 2500
set atom 1 omegax 10 omegaz 3
fix hold all setforce 0 0 0
fix int all nve/sphere
compute cw all wall/gran/local id force history
dump d all local 10 dump.wall {cols}
run 10
"""


def last_row(path):
    lines = path.read_text().splitlines()
    return np.array([float(v) for v in lines[-1].split()])


def check_exact(run_deck, make, nhist, name):
    """Runs with 6 + nhist columns (last row returned) and with one column more (refused)."""
    res = run_deck(make(N_ID_FORCE + nhist), subdir=f"{name}_ok")
    over = run_deck(make(N_ID_FORCE + nhist + 1), subdir=f"{name}_over", check=False)
    assert over.errors and "out-of-range" in over.errors[0], over.errors
    return res


@pytest.mark.parametrize("rolling,nhist", [("", 18), (" rolling_friction iwashita_oda", 22)])
def test_bonded_pair_history(run_deck, rolling, nhist):
    normal = "hertz" if not rolling else "hooke/stiffness"
    model = f"{normal} tangential history cohesion parallel/bond{rolling}"
    res = check_exact(run_deck, lambda n: pair_deck(model, n), nhist, f"pair{nhist}")
    h = last_row(res.workdir / "dump.local")[N_ID_FORCE:]
    assert len(h) == nhist
    # 1-15 bond: state bonded, radius, strengths (current and initial), G, Fn, Fs(3), Mt, Mb(3)
    assert h[0] == 1 and h[1] == pytest.approx(R) and (h[2], h[3], h[4], h[5]) == (SC, TC, SC, TC)
    assert h[7] != 0.0 and np.any(h[8:11] != 0.0)          # bond normal and shear force
    # 16-18 tangential shear displacement (sphere 2 moved along y at the contact)
    assert np.any(h[15:18] != 0.0)
    if nhist == 22:
        assert np.any(h[18:22] != 0.0)                     # rolling moment (sphere 1 spins, not integrated)


@pytest.mark.parametrize("tangential,nhist", [("history", 7), ("burgers", 12)])
def test_wall_history_rolling_after_tangential(run_deck, tmp_path, tangential, nhist):
    def make(n):
        return wall_deck(tangential, n)
    for sub in (f"wall{nhist}_ok", f"wall{nhist}_over"):
        (tmp_path / sub).mkdir(parents=True, exist_ok=True)
        axis_plate(tmp_path / sub / "plate.stl", 2, 0.005, 0.01)
    res = check_exact(run_deck, make, nhist, f"wall{nhist}")
    h = last_row(res.workdir / "dump.wall")[N_ID_FORCE:]
    assert len(h) == nhist
    shear, roll = h[:3], h[nhist - 4:]
    assert np.any(shear != 0.0)
    # spin about x (rolling) and z (twist, along the wall normal): Mx and Mtwist oppose them
    assert roll[0] < 0 and roll[3] < 0 and roll[1] == 0.0
