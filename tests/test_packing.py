"""Porosity and coordination number (tools.analysis.packing) against hand computations."""
from math import pi
from pathlib import Path

import numpy as np
import pytest

from tools.analysis import (BoxRegion, CoordinationNumber, CylinderRegion, DumpAnalysis,
                            MeasurementSphere, Porosity, cap_volume, lens_volume, sphere_volume)
from tools.readers import read_pair_local, read_wall_local

DATA = Path(__file__).parent / "data"


def write_dump(path, rows, box=((0, 0.01), (0, 0.01), (0, 0.01)), step=0):
    """One-frame dump custom: rows of (id, x, y, z, radius)."""
    lines = ["ITEM: TIMESTEP", str(step), "ITEM: NUMBER OF ATOMS", str(len(rows)),
             "ITEM: BOX BOUNDS ff ff ff"] + [f"{lo!r} {hi!r}" for lo, hi in box]
    lines.append("ITEM: ATOMS id type x y z radius")
    lines += [f"{i} 1 {x!r} {y!r} {z!r} {r!r}" for i, x, y, z, r in rows]
    Path(path).write_text("\n".join(lines) + "\n")
    return path


# ---------------------------------------------------------------- geometry

def test_cap_and_lens_volumes_by_hand():
    # hemisphere: h = r = 1 -> pi*1*(3-1)/3 = 2 pi / 3
    assert cap_volume(1.0, 1.0) == pytest.approx(2.0943951023931953, rel=1e-14)
    assert cap_volume(1.0, 0.0) == 0.0 and cap_volume(1.0, 5.0) == pytest.approx(4 * pi / 3, rel=1e-14)
    # equal unit spheres, d = 1: pi (2-1)^2 (1 + 2 - 3 + 2 + 6 - 3) / 12 = 5 pi / 12
    assert lens_volume(1.0, 1.0, 1.0) == pytest.approx(1.3089969389957472, rel=1e-14)
    # which equals pi (4r + d)(2r - d)^2 / 12 for equal spheres
    assert lens_volume(1.0, 1.0, 1.0) == pytest.approx(pi * 5 * 1 / 12, rel=1e-14)
    # R = 3, r = 1, d = 3: pi * 1 * (9 + 6 - 3 + 18 + 18 - 27) / 36 = 21 pi / 36 = 7 pi / 12
    assert lens_volume(3.0, 1.0, 3.0) == pytest.approx(7 * pi / 12, rel=1e-14)
    # contained / disjoint / touching
    assert lens_volume(3.0, 1.0, 1.5) == pytest.approx(4 * pi / 3, rel=1e-14)
    assert lens_volume(3.0, 1.0, 4.0) == 0.0 and lens_volume(3.0, 1.0, 4.5) == 0.0
    # continuity at d = R - r (inner tangency): lens -> small sphere
    assert lens_volume(3.0, 1.0, 2.0 + 1e-9) == pytest.approx(4 * pi / 3, rel=1e-7)
    np.testing.assert_allclose(lens_volume(3.0, [1.0, 1.0], [3.0, 10.0]), [7 * pi / 12, 0.0], rtol=1e-14)


def test_lens_against_monte_carlo():
    rng = np.random.default_rng(1)
    R, r, d = 1.0, 0.6, 1.1
    p = rng.uniform(-0.6, 0.6, size=(400000, 3)) + [d, 0, 0]     # cube around the small sphere
    inside = (np.linalg.norm(p - [d, 0, 0], axis=1) <= r) & (np.linalg.norm(p, axis=1) <= R)
    mc = inside.mean() * 1.2 ** 3
    assert lens_volume(R, r, d) == pytest.approx(mc, rel=0.01)


# ---------------------------------------------------------------- porosity

def test_box_porosity_three_spheres(tmp_path):
    # box [0, 10 mm]^3, V = 1e-6 m^3
    # id1: r = 2 mm at the centre, inside:           4/3 pi (2e-3)^3 = 32/3 pi 1e-9
    # id2: r = 1 mm at (2,2,2) mm, inside:           4/3 pi 1e-9
    # id3: r = 1 mm centred on the floor z = 0: half  2/3 pi 1e-9
    # Vs = pi (32/3 + 4/3 + 2/3) 1e-9 = 38/3 pi 1e-9 = 3.9793506945470716e-08 m^3
    # n  = 1 - Vs / V = 0.9602064930545293 ; e = n / (1 - n)
    p = write_dump(tmp_path / "a.dump", [(1, 0.005, 0.005, 0.005, 0.002),
                                         (2, 0.002, 0.002, 0.002, 0.001),
                                         (3, 0.005, 0.005, 0.0, 0.001)])
    res = Porosity(p, region=BoxRegion((0, 0, 0), (0.01, 0.01, 0.01))).run().results.specimen
    row = res.iloc[0]
    assert row.volume == pytest.approx(1e-6, rel=1e-14)
    assert row.solid_volume == pytest.approx(3.9793506945470716e-08, rel=1e-13)
    assert row.porosity == pytest.approx(0.9602064930545293, rel=1e-13)
    assert row.void_ratio == pytest.approx(0.9602064930545293 / (1 - 0.9602064930545293), rel=1e-12)
    assert row.n_inside == 3 and row.n_cut == 1
    # region=None: the dump box of the frame is the same box here
    res2 = Porosity(p).run().results.specimen
    assert res2.porosity.iloc[0] == pytest.approx(0.9602064930545293, rel=1e-13)


def test_box_cap_below_floor(tmp_path):
    # r = 1 mm, centre 0.5 mm above the floor: cap below h = 0.5 mm
    # cap = pi h^2 (3r - h)/3 = pi 2.5e-7 * 2.5e-3 / 3 = pi 6.25e-10 / 3
    # inside = pi (4e-9 - 0.625e-9) / 3 = 1.125e-9 pi = 3.534291735288517e-09 m^3
    p = write_dump(tmp_path / "b.dump", [(1, 0.005, 0.005, 0.0005, 0.001)])
    row = Porosity(p, region=BoxRegion((0, 0, 0), (0.01, 0.01, 0.01))).run().results.specimen.iloc[0]
    assert row.solid_volume == pytest.approx(3.534291735288517e-09, rel=1e-13)
    assert row.porosity == pytest.approx(1 - 3.534291735288517e-09 / 1e-6, rel=1e-14)


def test_cylinder_porosity(tmp_path):
    # cylinder axis z, R = 10 mm, z in [0, 10 mm]: V = pi 1e-4 * 1e-2 = pi 1e-6 m^3
    # id1: r = 1 mm on the axis at mid height: 4/3 pi 1e-9 ; id2: r = 1 mm centred on z = 0: 2/3 pi 1e-9
    # Vs = 2 pi 1e-9 -> n = 1 - 2e-3 = 0.998 exactly
    # id3: centre on the curved wall (rho = R) -> tangent-plane approximation: half, 2/3 pi 1e-9
    #      -> with id3: Vs = 8/3 pi 1e-9, n = 1 - 8/3e-3
    cyl = CylinderRegion(center=(0.0, 0.0), radius=0.01, lo=0.0, hi=0.01, axis="z")
    p = write_dump(tmp_path / "c.dump", [(1, 0.0, 0.0, 0.005, 0.001), (2, 0.003, 0.0, 0.0, 0.001)],
                   box=((-0.01, 0.01), (-0.01, 0.01), (0, 0.01)))
    row = Porosity(p, region=cyl).run().results.specimen.iloc[0]
    assert row.volume == pytest.approx(pi * 1e-6, rel=1e-14)
    assert row.porosity == pytest.approx(0.998, rel=1e-14)
    p3 = write_dump(tmp_path / "c3.dump", [(1, 0.0, 0.0, 0.005, 0.001), (2, 0.003, 0.0, 0.0, 0.001),
                                           (3, 0.0, -0.01, 0.005, 0.001)],
                    box=((-0.01, 0.01), (-0.01, 0.01), (0, 0.01)))
    row = Porosity(p3, region=cyl).run().results.specimen.iloc[0]
    assert row.porosity == pytest.approx(1 - 8 / 3 * 1e-3, rel=1e-14)
    # x-axis cylinder: same numbers with axes permuted
    cylx = CylinderRegion(center=(0.0, 0.0), radius=0.01, lo=0.0, hi=0.01, axis="x")
    px = write_dump(tmp_path / "cx.dump", [(1, 0.005, 0.0, 0.0, 0.001), (2, 0.0, 0.0, 0.003, 0.001)],
                    box=((0, 0.01), (-0.01, 0.01), (-0.01, 0.01)))
    assert Porosity(px, region=cylx).run().results.specimen.porosity.iloc[0] == \
        pytest.approx(0.998, rel=1e-14)


def test_measurement_sphere_cuts_a_particle(tmp_path):
    # measurement sphere centre 0, R = 3 mm, volume 4/3 pi 27e-9 = 36 pi 1e-9
    # id1: r = 1 mm at d = 1 mm: inside, 4/3 pi 1e-9
    # id2: r = 1 mm at d = 3 mm (centre on the surface): lens
    #      pi (R + r - d)^2 (d^2 + 2dr - 3r^2 + 2dR + 6rR - 3R^2) / (12 d)
    #      = pi 1e-6 (9 + 6 - 3 + 18 + 18 - 27) 1e-6 / 0.036 = 7/12 pi 1e-9
    # id3: r = 1 mm at d = 5 mm: outside, 0
    # Vs = (4/3 + 7/12) pi 1e-9 = 23/12 pi 1e-9 -> n = 1 - 23/432 = 409/432 = 0.9467592592592593
    p = write_dump(tmp_path / "s.dump", [(1, 0.001, 0.0, 0.0, 0.001), (2, 0.0, 0.003, 0.0, 0.001),
                                         (3, 0.0, 0.0, -0.005, 0.001)],
                   box=((-0.01, 0.01), (-0.01, 0.01), (-0.01, 0.01)))
    res = Porosity(p, spheres=[((0.0, 0.0, 0.0), 0.003), MeasurementSphere((0.0, 0.0, -0.005), 0.0005)]
                   ).run().results.spheres
    s0 = res[res.sphere == 0].iloc[0]
    assert s0.volume == pytest.approx(36 * pi * 1e-9, rel=1e-14)
    assert s0.solid_volume == pytest.approx(23 / 12 * pi * 1e-9, rel=1e-13)
    assert s0.porosity == pytest.approx(0.9467592592592593, rel=1e-13)
    assert s0.n_inside == 2 and s0.n_cut == 1       # centre on the surface counts as inside
    assert (s0.cx, s0.cy, s0.cz, s0.radius) == (0.0, 0.0, 0.0, 0.003)
    # a measurement sphere inside a particle: solid everywhere
    s1 = res[res.sphere == 1].iloc[0]
    assert s1.porosity == pytest.approx(0.0, abs=1e-15) and s1.n_inside == 1


def test_porosity_frames_and_run_slicing():
    # coord_atoms.dump: 5 spheres r = 1 mm, all inside the box [-10, 30] mm^3 (V = 6.4e-5 m^3), 2 frames
    # n = 1 - 5 * 4/3 pi 1e-9 / 6.4e-5
    n = 1 - 5 * 4 / 3 * pi * 1e-9 / 6.4e-5
    pa = Porosity(DATA / "coord_atoms.dump", dt=1e-6)
    assert isinstance(pa, DumpAnalysis)
    spec = pa.run().results.specimen
    assert spec.timestep.tolist() == [100, 200] and spec.frame.tolist() == [0, 1]
    assert spec.time.tolist() == [pytest.approx(1e-4, rel=1e-14), pytest.approx(2e-4, rel=1e-14)]
    np.testing.assert_allclose(spec.porosity, n, rtol=1e-14)
    assert list(pa.frames) == [0, 1] and pa.n_frames == 2
    one = Porosity(DATA / "coord_atoms.dump").run(start=1, stop=2, step=1)
    assert one.results.specimen.timestep.tolist() == [200]
    assert len(one.results.spheres) == 0 and "porosity" in one.results.spheres.columns


def test_porosity_needs_radius(tmp_path):
    p = tmp_path / "nor.dump"
    p.write_text("ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS ff ff ff\n"
                 "0 1\n0 1\n0 1\nITEM: ATOMS id type x y z\n1 1 0.5 0.5 0.5\n")
    with pytest.raises(ValueError, match="nor.dump: the dump has no 'radius'"):
        Porosity(p).run()
    # constant radius 0.1 m: n = 1 - 4/3 pi 1e-3
    assert Porosity(p, radius=0.1).run().results.specimen.porosity.iloc[0] == \
        pytest.approx(1 - 4 / 3 * pi * 1e-3, rel=1e-14)


# ---------------------------------------------------------------- coordination

def pairs():
    return read_pair_local(DATA / "coord_pairs.dump", keywords=["id", "delta"])


def test_coordination_whole_specimen_and_rattlers():
    # step 100 contacts 1-2, 2-3, 2-4, 3-4 (+ the duplicate row 2-1) among 5 particles
    # c = [1, 3, 2, 2, 0] -> Z = 8/5 = 1.6 ; rattlers: id1 (1 contact), id5 (0) -> 2
    # Thornton: Z_mech = (2C - N1)/(N - N0 - N1) = (8 - 1)/(5 - 1 - 1) = 7/3
    # step 200: contact 1-2 only: c = [1, 1, 0, 0, 0] -> Z = 2/5 = 0.4, all rattlers, Z_mech NaN
    cn = CoordinationNumber(DATA / "coord_atoms.dump", pairs()).run()
    s = cn.results.specimen
    assert s.timestep.tolist() == [100, 200]
    assert s.n_particles.tolist() == [5, 5]
    assert s.n_contacts.tolist() == [4, 1] and s.n_duplicate_rows.tolist() == [1, 0]
    assert s.Z.tolist() == [pytest.approx(1.6, rel=1e-15), pytest.approx(0.4, rel=1e-15)]
    assert s.n_rattlers.tolist() == [2, 5]
    assert s.Z_mech.iloc[0] == pytest.approx(7 / 3, rel=1e-15) and np.isnan(s.Z_mech.iloc[1])
    assert s.n_wall_contacts.isna().all() and cn.results.wall_contacts_included is False
    # iterative: drop ids 1 and 5 -> 2-3, 2-4, 3-4 remain -> every remaining particle has 2
    it = CoordinationNumber(DATA / "coord_atoms.dump", pairs(), rattlers="iterative").run(stop=1)
    assert it.results.specimen.Z_mech.tolist() == [2.0] and it.results.specimen.n_rattlers.tolist() == [2]


def test_coordination_in_measurement_sphere_and_region():
    # sphere centre (3, 0.5, 0) mm, R = 1.5 mm: contains the centres of ids 2 (c=3) and 3 (c=2)
    # Z = (3 + 2)/2 = 2.5 ; no rattler ; Z_mech = 2.5
    cn = CoordinationNumber(DATA / "coord_atoms.dump", pairs(),
                            spheres=[((0.003, 0.0005, 0.0), 0.0015)]).run(stop=1)
    sp = cn.results.spheres.iloc[0]
    assert sp.n_particles == 2 and sp.Z == 2.5 and sp.n_rattlers == 0 and sp.Z_mech == 2.5
    # region x in [1, 5] mm: ids 2, 3, 4 (c = 3, 2, 2) -> Z = 7/3; contacts touching the set: 4
    reg = BoxRegion((0.001, -0.005, -0.005), (0.005, 0.005, 0.005))
    s = CoordinationNumber(DATA / "coord_atoms.dump", pairs(), region=reg).run(stop=1).results.specimen
    assert s.n_particles.tolist() == [3] and s.Z.iloc[0] == pytest.approx(7 / 3, rel=1e-15)
    assert s.n_contacts.tolist() == [4]


def test_coordination_wall_contacts_declared():
    walls = read_wall_local(DATA / "coord_walls.dump", keywords=["id"])
    # excluded (default): Z as without walls, but their number is reported
    s = CoordinationNumber(DATA / "coord_atoms.dump", pairs(), wall_contacts=walls).run().results.specimen
    assert s.n_wall_contacts.tolist() == [2.0, 0.0] and s.Z.iloc[0] == pytest.approx(1.6, rel=1e-15)
    # included: ids 1 and 5 gain one contact: c = [2, 3, 2, 2, 1] -> Z = 10/5 = 2
    # rattler: id5 only -> Z_mech = (2 + 3 + 2 + 2)/4 = 2.25
    cn = CoordinationNumber(DATA / "coord_atoms.dump", pairs(), wall_contacts=walls,
                            include_wall_contacts=True).run(stop=1)
    s = cn.results.specimen
    assert s.Z.tolist() == [2.0] and s.n_rattlers.tolist() == [1] and s.Z_mech.tolist() == [2.25]
    assert cn.results.wall_contacts_included is True
    with pytest.raises(ValueError, match="needs wall_contacts"):
        CoordinationNumber(DATA / "coord_atoms.dump", pairs(), include_wall_contacts=True)


def test_coordination_errors(tmp_path):
    raw = read_pair_local(DATA / "coord_pairs.dump")          # no keywords: no id1/id2 names
    with pytest.raises(ValueError, match="no id1/id2"):
        CoordinationNumber(DATA / "coord_atoms.dump", raw).run()
    # atom frame at a step without contact frame
    p = write_dump(tmp_path / "x.dump", [(1, 0, 0, 0, 0.001), (2, 0.002, 0, 0, 0.001)], step=150)
    with pytest.raises(ValueError, match="no frame at timestep 150"):
        CoordinationNumber(p, pairs()).run()
    # contact ids not in the atom dump
    p = write_dump(tmp_path / "y.dump", [(1, 0, 0, 0, 0.001), (2, 0.002, 0, 0, 0.001)], step=100)
    with pytest.raises(ValueError, match=r"contact ids \[3, 4\] are not in the atom dump"):
        CoordinationNumber(p, pairs()).run()


def test_coordination_require_overlap(tmp_path):
    txt = (DATA / "coord_pairs.dump").read_text().replace("4 3 0 1e-07", "4 3 0 -1e-07")
    (tmp_path / "p.dump").write_text(txt)
    # 3-4 not touching: c = [1, 3, 1, 1, 0] -> Z = 6/5 ; rattlers 1, 3, 4, 5 -> Z_mech = 3
    d = read_pair_local(tmp_path / "p.dump", keywords=["id", "delta"])
    s = CoordinationNumber(DATA / "coord_atoms.dump", d, require_overlap=True).run(stop=1).results.specimen
    assert s.Z.iloc[0] == pytest.approx(1.2, rel=1e-15) and s.Z_mech.tolist() == [3.0]
