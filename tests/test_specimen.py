"""Specimen preparation deck at CI scale, run on the built binary, checked with tools/.

Physical checks (issue 2): consolidation stress within 2 % of the target on every wall, no lost
atoms, mean coordination number above 4, porosity plausible for the preparation friction; the
stress carried by the particle contacts (Love-Weber, with the wall boundary layer) equals the
stress the walls measure (average-stress theorem, an independent computation).
"""
import json

import numpy as np
import pytest

from tools.specimen import run_specimen

pytestmark = pytest.mark.slow

# plausible porosity of a polydisperse (d_max/d_min = 3.2) frictional sphere packing prepared
# with friction 0.1 (dense side): random close packing of such mixtures is ~0.33-0.36, random
# loose packing ~0.44-0.46; the box value includes the wall layer, so allow 0.33-0.45
POROSITY_RANGE = (0.33, 0.45)
# contacts + boundary layer vs walls: measured -0.6 .. -0.9 % (box and cylinder, the boundary layer
# from the mean radius of the touching particles); without the boundary layer -8.6 % (box)
TOL_CONTACT_STRESS = 0.03


@pytest.fixture(scope="module", params=["box", "cylinder"])
def specimen(request, tmp_path_factory):
    root = tmp_path_factory.mktemp(f"specimen_{request.param}")
    run_dir, res = run_specimen(request.param, "ci", 2, run_root=root, timeout=900)
    return request.param, run_dir, res


def test_consolidation_stress_on_every_wall(specimen):
    geom, run_dir, res = specimen
    expected = 6 if geom == "box" else 3            # cylinder: two platens + the lateral mantle
    assert len(res["wall_rel_error"]) == expected
    for wall, err in res["wall_rel_error"].items():
        assert abs(err) < 0.02, f"{geom} wall {wall}: stress error {100*err:.2f} %"


def test_no_lost_atoms(specimen):
    geom, run_dir, res = specimen
    assert res["n_particles"] == 2000
    from tools.readers import read_atom_dump
    frame = read_atom_dump(run_dir / "dump.specimen")[-1]
    assert len(frame.atoms) == 2000
    assert frame.atoms["id"].nunique() == 2000


def test_coordination_and_porosity(specimen):
    geom, run_dir, res = specimen
    assert res["coordination_Z"] > 4.0
    assert res["coordination_Z_mech"] > res["coordination_Z"]
    lo, hi = POROSITY_RANGE
    assert lo < res["porosity_region"] < hi
    # measurement spheres see the interior: denser than the specimen with its wall layer
    for m in res["measurement_spheres"]:
        assert 0.25 < m["porosity"] < hi


def test_report_written(specimen):
    geom, run_dir, res = specimen
    assert json.loads((run_dir / "report.json").read_text())["geometry"] == geom
    assert (run_dir / "report.md").read_text().startswith("# Specimen report")
    assert (run_dir / "consolidation.png").stat().st_size > 1000
    assert (run_dir / "specimen.restart").stat().st_size > 1000


def contact_and_wall_stress(run_dir):
    """Per axis: (Love-Weber stress of the particle-particle contacts + boundary layer, the wall
    stress), compression positive.

    Average-stress theorem for a static assembly between walls (no gravity in the deck):
    V sigma = sum_pp l (x) (-f) + sum_pw (x_c - x_p) (x) f_w = sum_walls sigma_w A_w n n (the
    walls' traction). The particle-wall term is r_p N per contact along the wall normal; it is
    taken as r_w sigma_w A_w n n with r_w the mean radius of the particles touching wall w
    (centre closer to the wall than its radius), since the dump has no wall-contact forces."""
    from tools.analysis.fabric import love_weber_stress
    from tools.readers import read_atom_dump, read_pair_local, read_summary
    from tools.specimen import CONTACT_KEYWORDS
    summ = read_summary(run_dir / "specimen.summary")
    atoms = read_atom_dump(run_dir / "dump.specimen")[-1].atoms
    e = read_pair_local(run_dir / "contacts.specimen", keywords=CONTACT_KEYWORDS)[-1].entries
    x1 = e[["x1", "y1", "z1"]].to_numpy()
    x2 = e[["x2", "y2", "z2"]].to_numpy()
    f = e[["fx", "fy", "fz"]].to_numpy()
    xyz = atoms[["x", "y", "z"]].to_numpy()
    r = atoms["radius"].to_numpy()
    b = np.asarray(summ["bounds_m"], dtype=float)
    stress = dict(zip(summ["walls"], np.atleast_1d(summ["wall_stress_Pa"])))
    out = {}
    if summ["geometry"] == "box":
        L = b[1::2] - b[0::2]
        V = float(np.prod(L))
        sig = love_weber_stress(x2 - x1, f, V)
        for i, ax in enumerate("xyz"):
            A = V / L[i]
            corr, walls = 0.0, []
            for side, pos in (("lo", b[2 * i]), ("hi", b[2 * i + 1])):
                touch = np.abs(xyz[:, i] - pos) < r
                corr += r[touch].mean() * stress[ax + side] * A / V
                walls.append(stress[ax + side])
            out[ax] = (sig[i, i] + corr, float(np.mean(walls)))
    else:
        R = 0.5 * float(summ["size_m"][0])
        H = b[5] - b[4]
        V = np.pi * R**2 * H
        sig = love_weber_stress(x2 - x1, f, V)
        corr_z = sum(r[np.abs(xyz[:, 2] - pos) < r].mean() * stress[w] * np.pi * R**2 / V
                     for w, pos in (("zlo", b[4]), ("zhi", b[5])))
        out["z"] = (sig[2, 2] + corr_z, 0.5 * (stress["zlo"] + stress["zhi"]))
        rho = np.hypot(xyz[:, 0], xyz[:, 1])
        r_lat = r[R - rho < r].mean()
        # mantle: the integral of n_x n_x over the lateral surface is pi R H (the same for y)
        corr_r = r_lat * stress["lateral"] * np.pi * R * H / V
        out["r"] = (0.5 * (sig[0, 0] + sig[1, 1]) + corr_r, stress["lateral"])
    return out


def test_contact_stress_equals_wall_stress(specimen):
    """The stress the particles carry (Love-Weber over the final contact list, an independent
    computation from the pair forces) equals the stress the walls measure, axis by axis."""
    geom, run_dir, res = specimen
    out = contact_and_wall_stress(run_dir)
    for ax, (inner, wall) in out.items():
        print(f"{geom} {ax}: contacts {inner/1e3:.1f} kPa, walls {wall/1e3:.1f} kPa "
              f"({100*(inner/wall-1):+.2f} %)")
    for ax, (inner, wall) in out.items():
        assert inner == pytest.approx(wall, rel=TOL_CONTACT_STRESS), (geom, ax)
