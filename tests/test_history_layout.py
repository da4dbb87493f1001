"""The contact-history layout as `compute pair/gran/local ... id force history` and
`compute wall/gran/local ... id force history` print it (documented in
src_ext/doc/rolling_model_iwashita_oda.md and cohesion_model_parallel_bond.txt).

Measured with dump local: 3 id and 3 force columns, then the history values in model order
cohesion, tangential, rolling. A column past the last one must be refused (the count is exact).
"""
import numpy as np
import pytest

from tools import scripted
from tools.meshgen import axis_plate

pytestmark = pytest.mark.slow

R = 1e-3
SC, TC = 1e9, 1.5e9
N_ID_FORCE = 6
def pair_deck(model, ncols):
    """Bonded (or touching) pair; sphere 2 moves in x and y, so the bond and the shear load."""
    return scripted.render("test_history_layout", kind="pair", sc=SC, tc=TC, r=R, model=model, tangential=None,
                           ncols=ncols)


def wall_deck(tangential, ncols):
    return scripted.render("test_history_layout", kind="wall", sc=SC, tc=TC, r=R, model=None, tangential=tangential,
                           ncols=ncols)


def last_row(path):
    lines = path.read_text().splitlines()
    return np.array([float(v) for v in lines[-1].split()])


def check_exact(run_deck, make, nhist, name):
    """Runs with 6 + nhist columns (last row returned) and with one column more (refused)."""
    res = run_deck(make(N_ID_FORCE + nhist), subdir=f"{name}_ok")
    over = run_deck(make(N_ID_FORCE + nhist + 1), subdir=f"{name}_over", check=False)
    assert over.errors and "out-of-range" in over.errors[0], over.errors
    return res


@pytest.mark.parametrize("rolling,nhist", [("", 22), (" rolling_friction iwashita_oda", 26)])
def test_bonded_pair_history(run_deck, rolling, nhist):
    normal = "hertz" if not rolling else "hooke/stiffness"
    model = f"{normal} tangential history cohesion parallel/bond{rolling}"
    res = check_exact(run_deck, lambda n: pair_deck(model, n), nhist, f"pair{nhist}")
    h = last_row(res.workdir / "dump.local")[N_ID_FORCE:]
    assert len(h) == nhist
    # 1-15 bond: state bonded, radius, strengths (current and initial), G, Fn, Fs(3), Mt, Mb(3)
    assert h[0] == 1 and h[1] == pytest.approx(R) and (h[2], h[3], h[4], h[5]) == (SC, TC, SC, TC)
    assert h[7] != 0.0 and np.any(h[8:11] != 0.0)          # bond normal and shear force
    # 16-19 the Kelvin element's state: zero without bond creep
    assert np.all(h[15:19] == 0.0)
    # 20-22 tangential shear displacement (sphere 2 moved along y at the contact)
    assert np.any(h[19:22] != 0.0)
    if nhist == 26:
        assert np.any(h[22:26] != 0.0)                     # rolling moment (sphere 1 spins, not integrated)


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
