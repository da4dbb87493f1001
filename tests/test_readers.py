"""Readers of tools.readers on small hand-written files in tests/data (and one real run, slow)."""
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from tools import scripted

from tools.readers import (AtomDump, ReaderError, pair_local_columns, read_atom_dump,
                           read_pair_local, read_print, read_thermo, read_wall_local,
                           scan_dump_headers, universe)

DATA = Path(__file__).parent / "data"


# ---------------------------------------------------------------- dump custom

def test_atom_dump_frames_sorted_by_id_and_exact():
    d = read_atom_dump(DATA / "atoms_two_frames.dump", dt=1e-5)
    assert d.engine == "mdanalysis" and d.mdanalysis_problem is None
    assert len(d) == 2 and list(d.timesteps) == [0, 1000]
    fr = d[0]
    assert fr.timestep == 0 and fr.time == 0.0
    np.testing.assert_array_equal(fr.box.lo, [-0.01, -0.005, 0.001])
    np.testing.assert_array_equal(fr.box.hi, [0.02, 0.015, 0.031])
    assert fr.box.boundary == ("ff", "ff", "fm") and fr.box.tilt is None
    a = fr.atoms
    assert list(a.columns) == ["id", "type", "x", "y", "z", "vx", "vy", "vz", "radius"]
    assert list(a["id"]) == [1, 2, 3] and a["id"].dtype == np.int64
    assert list(a["type"]) == [1, 1, 2]
    # values exactly as written (float64, not shifted by the box lower corner)
    assert a["x"].tolist() == [-0.0075, 0.019, 0.0123456789]
    assert a["y"].tolist() == [0.0100000001, 0.014, -0.001]
    assert a["vz"].tolist() == [0.0, 2.5e-07, 0.0]
    assert a["radius"].tolist() == [0.002, 0.001, 0.0015]
    f1 = d[1]
    assert f1.timestep == 1000 and f1.time == pytest.approx(1000 * 1e-5, rel=1e-15)
    assert f1.box.hi[2] == 0.041
    assert f1.atoms["z"].tolist() == [0.0025, 0.02, 0.002]
    assert d[-1].timestep == 1000


def test_atom_dump_pandas_engine_identical_to_mdanalysis():
    a = read_atom_dump(DATA / "atoms_two_frames.dump")
    b = read_atom_dump(DATA / "atoms_two_frames.dump", engine="pandas")
    assert b.engine == "pandas"
    for fa, fb in zip(a, b):
        pd.testing.assert_frame_equal(fa.atoms, fb.atoms, check_exact=True)
        np.testing.assert_array_equal(fa.box.lo, fb.box.lo)


def test_atom_dump_long_table_boxes_and_column_subset():
    d = read_atom_dump(DATA / "atoms_two_frames.dump", columns=["radius"])
    t = d.to_dataframe()
    assert list(t.columns) == ["timestep", "id", "radius", "x", "y", "z"]
    assert t["timestep"].tolist() == [0, 0, 0, 1000, 1000, 1000]
    assert t["id"].tolist() == [1, 2, 3, 1, 2, 3]
    b = d.boxes
    assert b.loc[1000, "zhi"] == 0.041 and b.loc[0, "xlo"] == -0.01
    with pytest.raises(ValueError, match="atoms_two_frames.dump.*'mass'"):
        read_atom_dump(DATA / "atoms_two_frames.dump", columns=["mass"])


def test_scaled_coordinates_unscaled_with_box_lower_corner():
    s = read_atom_dump(DATA / "atoms_scaled.dump")[0].atoms
    u = read_atom_dump(DATA / "atoms_two_frames.dump")[0].atoms
    # x = xlo + xs (xhi - xlo): hand values in the data file's comment
    np.testing.assert_allclose(s[["x", "y", "z"]].to_numpy(), u[["x", "y", "z"]].to_numpy(),
                               rtol=0, atol=1e-15)
    assert list(s["id"]) == [1, 2, 3]


def test_mdanalysis_universe_conventions():
    """What universe() users get from MDAnalysis 2.8 (documented in tools.readers)."""
    u = universe(DATA / "atoms_two_frames.dump")
    assert u.atoms.n_atoms == 3 and list(u.atoms.ids) == [1, 2, 3]
    ts = u.trajectory[0]
    lo = np.array([-0.01, -0.005, 0.001])
    x = np.array([[-0.0075, 0.0100000001, 0.003], [0.019, 0.014, 0.03], [0.0123456789, -0.001, 0.0025]])
    # positions: float32 and shifted by the box lower corner
    assert ts.positions.dtype == np.float32
    np.testing.assert_allclose(ts.positions, x - lo, rtol=0, atol=1e-8)
    # additional columns: float64, unshifted, id-sorted
    np.testing.assert_array_equal(ts.data["x"], x[:, 0])
    np.testing.assert_array_equal(ts.data["radius"], [0.002, 0.001, 0.0015])
    # scaled: MDAnalysis 2.8 subtracts xlo after unscaling, i.e. xs*L - xlo (= x - 2 xlo)
    us = universe(DATA / "atoms_scaled.dump")
    np.testing.assert_allclose(us.trajectory[0].positions, x - 2 * lo, rtol=0, atol=1e-8)


def test_changing_atom_count_falls_back_to_pandas():
    d = read_atom_dump(DATA / "atoms_inserted.dump")
    assert d.engine == "pandas" and "changes" in d.mdanalysis_problem
    assert [len(fr.atoms) for fr in d] == [2, 3]
    assert d[1].atoms["id"].tolist() == [1, 2, 3]
    assert d[1].atoms["z"].tolist() == [0.05, 0.15, 0.9]
    with pytest.raises(ValueError, match="MDAnalysis cannot"):
        read_atom_dump(DATA / "atoms_inserted.dump", engine="mdanalysis")
    with pytest.raises(ValueError, match="atom count changes"):
        universe(DATA / "atoms_inserted.dump")


def test_atom_dump_errors_name_the_file(tmp_path):
    with pytest.raises(ValueError, match="nope.dump: file not found"):
        read_atom_dump(tmp_path / "nope.dump")
    with pytest.raises(ValueError, match="atoms_truncated.dump.*truncated: 2 of 3"):
        read_atom_dump(DATA / "atoms_truncated.dump")
    bad = tmp_path / "bad.dump"
    bad.write_text("hello\n")
    with pytest.raises(ValueError, match="bad.dump: line 1: expected 'ITEM: TIMESTEP'"):
        read_atom_dump(bad)
    empty = tmp_path / "empty.dump"
    empty.write_text("")
    with pytest.raises(ReaderError, match="empty.dump: no dump frames"):
        read_atom_dump(empty)
    # a pair dump is not an atom dump
    with pytest.raises(ValueError, match="NUMBER OF ENTRIES"):
        read_atom_dump(DATA / "pairs_hist.dump")
    # a number that is not a number
    txt = (DATA / "atoms_inserted.dump").read_text().replace("0.3 0.3 0.9", "0.3 abc 0.9")
    (tmp_path / "nan.dump").write_text(txt)
    with pytest.raises(ValueError, match="nan.dump: frame at timestep 500"):
        list(read_atom_dump(tmp_path / "nan.dump"))


# ---------------------------------------------------------------- dump local

def test_pair_local_column_layout():
    # default set (no keyword in the deck): pos vel id force torque history(3) contactArea
    cols = pair_local_columns(None)
    assert len(cols) == 6 + 6 + 3 + 3 + 3 + 3 + 1
    assert cols[12:15] == ["id1", "id2", "periodic"] and cols[-4:] == ["h1", "h2", "h3", "contact_area"]
    # order follows the source, not the deck
    assert pair_local_columns(["delta", "id", "force_normal"]) == \
        ["id1", "id2", "periodic", "fnx", "fny", "fnz", "delta"]
    # heatFlux is written last, after contactPoint
    assert pair_local_columns(["heatFlux", "contactPoint"]) == ["cpx", "cpy", "cpz", "heat_flux"]
    assert pair_local_columns(["pos", "id", "delta"], wall=True) == \
        ["xc", "yc", "zc", "x", "y", "z", "mesh_id", "tri_id", "id", "delta"]
    with pytest.raises(ValueError, match="unknown"):
        pair_local_columns(["forces"])


def test_read_pair_local_named_columns_and_history_inferred():
    d = read_pair_local(DATA / "pairs_hist.dump", keywords=["history", "delta", "pos", "force", "id"])
    assert d.columns == ["x1", "y1", "z1", "x2", "y2", "z2", "id1", "id2", "periodic",
                         "fx", "fy", "fz", "h1", "h2", "h3", "delta"]
    assert list(d.timesteps) == [2000, 3000]
    e = d.at(2000)
    assert e["id1"].tolist() == [4, 2] and e["id2"].tolist() == [7, 4]
    assert e["id1"].dtype == np.int64 and e["periodic"].tolist() == [0, 1]
    assert e["fz"].tolist() == [3.5, -0.75]
    assert e["h2"].tolist() == [-2e-06, 0.0]
    assert e["delta"].tolist() == [1e-05, 1e-05]
    assert e["z2"].tolist() == [0.0069, 0.00599]
    e3 = d[1].entries
    assert len(e3) == 0 and list(e3.columns) == d.columns
    assert len(d.to_dataframe()) == 2
    with pytest.raises(ValueError, match="pairs_hist.dump: no frame at timestep 2500"):
        d.at(2500)


def test_read_pair_local_raw_header_names_and_subset(tmp_path):
    raw = read_pair_local(DATA / "pairs_hist.dump")
    assert raw.columns[0] == "c_cpgl[1]" and raw.columns[-1] == "c_cpgl[16]"
    # only columns 7, 8 and 16 dumped, plus a column of another compute
    txt = ("ITEM: TIMESTEP\n5\nITEM: NUMBER OF ENTRIES\n1\nITEM: BOX BOUNDS pp pp ff\n0 1\n0 1\n0 1\n"
           "ITEM: ENTRIES c_cpgl[7] c_cpgl[8] c_cpgl[16] c_dist \n11 12 3e-06 0.004 \n")
    (tmp_path / "sub.dump").write_text(txt)
    d = read_pair_local(tmp_path / "sub.dump", keywords=["pos", "id", "force", "history", "delta"],
                        n_history=3, compute_id="cpgl")
    assert d.columns == ["id1", "id2", "delta", "c_dist"]
    assert d[0].entries["delta"].tolist() == [3e-06] and d[0].box.boundary == ("pp", "pp", "ff")
    with pytest.raises(ValueError, match="2 names given for 4 columns"):
        read_pair_local(tmp_path / "sub.dump", names=["a", "b"])


def test_read_wall_local_names():
    d = read_wall_local(DATA / "coord_walls.dump", keywords=["id"])
    assert d.columns == ["mesh_id", "tri_id", "id"]
    assert d.at(100)["id"].tolist() == [1, 5] and d.at(100)["tri_id"].tolist() == [12, 3]


# ---------------------------------------------------------------- thermo

def test_read_thermo_runs_warnings_and_killed_run():
    runs = read_thermo(DATA / "log_two_runs.liggghts")
    assert len(runs) == 3
    r0, r1, r2 = runs
    assert list(r0.columns) == ["Step", "Atoms", "KinEng"]
    assert r0["Step"].tolist() == [0, 100, 200] and r0["Step"].dtype == np.int64
    assert r0["KinEng"].tolist() == [0.0, 1.2102403e-05, 9.5161891e-06]
    assert r0.attrs["complete"] and r0.attrs["loop_time"] == 0.0102408
    assert r0.attrs["skipped"][0].startswith("WARNING: Particle insertion")
    assert list(r1.columns) == ["Step", "Atoms", "KinEng", "c_p[1]", "v_sxx"]
    assert r1["c_p[1]"].tolist() == [-2500.0, -2600.0] and r1["v_sxx"].tolist() == [1e5, 1.5e5]
    assert len(r1.attrs["skipped"]) == 1
    assert r2["Step"].tolist() == [300, 350] and not r2.attrs["complete"]
    assert r2.attrs["loop_time"] is None
    cat = read_thermo(DATA / "log_two_runs.liggghts", concat=True)
    assert cat["run"].tolist() == [0, 0, 0, 1, 1, 2, 2]
    assert list(cat.columns) == ["run", "Step", "Atoms", "KinEng", "c_p[1]", "v_sxx"]
    assert cat["v_sxx"].isna().tolist() == [True] * 3 + [False] * 4


def test_read_thermo_errors(tmp_path):
    with pytest.raises(ValueError, match="log.none: file not found"):
        read_thermo(tmp_path / "log.none")
    p = tmp_path / "log.empty"
    p.write_text("LIGGGHTS (Version PUBLIC 3.8.0)\nERROR: Unknown command\n")
    with pytest.raises(ValueError, match="log.empty: no thermo block"):
        read_thermo(p)


# ---------------------------------------------------------------- fix print

def test_read_print_header_and_values():
    df = read_print(DATA / "print_stress.txt")
    assert list(df.columns) == ["step", "time", "p", "q"]
    assert df["q"].tolist() == [0.0, 250.5, 501.0]
    assert df["p"].tolist() == [-100000.0, -100500.0, -101000.0]


def test_read_print_default_title_needs_names(tmp_path):
    with pytest.raises(ValueError, match="print_default_title.txt.*pass names="):
        read_print(DATA / "print_default_title.txt")
    df = read_print(DATA / "print_default_title.txt", names=["step", "a", "b"])
    assert df.iloc[0].tolist() == [0.0, 1.5, 2.5]
    bad = tmp_path / "bad.txt"
    bad.write_text("# a b\n1 2\n3\n")
    with pytest.raises(ValueError, match="bad.txt: line 3: 1 values, expected 2"):
        read_print(bad)
    appended = tmp_path / "app.txt"
    appended.write_text("# a b\n1 2\n# a b\n3 4\n")
    assert read_print(appended)["b"].tolist() == [2.0, 4.0]


# ---------------------------------------------------------------- real LIGGGHTS output

SETTLE_DECK = scripted.render("test_readers_settle")

FLOOR_STL = """solid floor
 facet normal 0 0 1
  outer loop
   vertex -0.0039 -0.0039 0
   vertex 0.0039 -0.0039 0
   vertex 0.0039 0.0039 0
  endloop
 endfacet
 facet normal 0 0 1
  outer loop
   vertex -0.0039 -0.0039 0
   vertex 0.0039 0.0039 0
   vertex -0.0039 0.0039 0
  endloop
 endfacet
endsolid floor
"""


@pytest.mark.slow
def test_real_liggghts_dumps(run_deck, tmp_path):
    """Four spheres (r = 2 mm) squeezed between walls 7.8 mm apart settle as a 2x2 square
    on a mesh floor: every sphere touches its two neighbours (overlap ~0.08 mm), none the
    diagonal one, so there are 4 particle-particle contacts and Z = 2; each sphere touches
    the mesh floor once (the side walls are primitive walls: not in wall/gran/local)."""
    (tmp_path / "run").mkdir()
    (tmp_path / "run" / "floor.stl").write_text(FLOOR_STL)
    res = run_deck(SETTLE_DECK)
    d = read_atom_dump(res.workdir / "atoms.dump", dt=1e-6)
    assert d.engine == "mdanalysis"
    assert list(d.timesteps) == [0, 10000, 20000, 30000, 40000, 50000]
    last = d[-1]
    a = last.atoms
    assert a["id"].tolist() == [1, 2, 3, 4]
    np.testing.assert_array_equal(a["radius"], 0.002)
    np.testing.assert_array_equal(last.box.lo, [-0.0039, -0.0039, 0.0])
    # the x-y positions hardly move; the layer rests on the floor (z < r: small overlap)
    np.testing.assert_allclose(np.abs(a[["x", "y"]].to_numpy()), 0.00195, atol=5e-5)
    assert np.all((a["z"] < 0.002) & (a["z"] > 0.0019))
    pairs = read_pair_local(res.workdir / "pairs.dump", keywords=["id", "force", "history", "delta"])
    assert pairs.columns == ["id1", "id2", "periodic", "fx", "fy", "fz", "h1", "h2", "h3", "delta"]
    e = pairs.at(50000)
    got = sorted(tuple(sorted(p)) for p in e[["id1", "id2"]].to_numpy().tolist())
    assert got == [(1, 2), (1, 3), (2, 4), (3, 4)]
    # overlap = 2r - distance, as the compute writes it
    xyz = a.set_index("id")[["x", "y", "z"]]
    for _, row in e.iterrows():
        dist = np.linalg.norm(xyz.loc[row.id1].to_numpy() - xyz.loc[row.id2].to_numpy())
        assert row.delta == pytest.approx(0.004 - dist, rel=1e-4)
    runs = read_thermo(res.log)
    assert runs[-1]["Step"].tolist()[-1] == 50000 and runs[-1].attrs["complete"]
    from tools.analysis import CoordinationNumber
    cn = CoordinationNumber(d, pairs).run(start=-1)
    assert cn.results.specimen["Z"].tolist() == [2.0]
    assert cn.results.specimen["n_contacts"].tolist() == [4]
    walls = read_wall_local(res.workdir / "walls.dump", keywords=["id", "delta"])
    w = walls.at(50000)
    assert sorted(w["id"].tolist()) == [1, 2, 3, 4] and set(w["mesh_id"]) == {0}
    # wall overlap = radius - distance to the floor = r - z
    z = a.set_index("id").loc[w["id"], "z"].to_numpy()
    np.testing.assert_allclose(w["delta"].to_numpy(), 0.002 - z, rtol=1e-4)
    # with the floor contacts: c_i = 2 + 1 -> Z = 3
    cw = CoordinationNumber(d, pairs, wall_contacts=walls, include_wall_contacts=True).run(start=-1)
    assert cw.results.specimen["Z"].tolist() == [3.0]
    assert cw.results.specimen["n_wall_contacts"].tolist() == [4.0]


# ---------------------------------------------------------------- summaries, cracks, VTK, frames

def test_read_summary_scalars_lists_and_text(tmp_path):
    from tools.readers import read_summary
    p = tmp_path / "x.summary"
    p.write_text("natoms 2000\ngeometry box\nbounds_m 0 1 0 2 0 3.5\nwalls xlo xhi\nlonely\n")
    s = read_summary(p)
    assert s["natoms"] == 2000.0 and s["geometry"] == "box" and s["walls"] == ["xlo", "xhi"]
    assert s["bounds_m"] == [0.0, 1.0, 0.0, 2.0, 0.0, 3.5] and "lonely" not in s
    assert read_summary(tmp_path / "none.summary", missing_ok=True) == {}
    with pytest.raises(ReaderError):
        read_summary(tmp_path / "none.summary")


def test_read_kv_lines_by_phase(tmp_path):
    from tools.readers import read_kv_lines
    p = tmp_path / "prep.txt"
    p.write_text("prep Lx 0.06 converged 1 mode servo\nnormal sigma 1.14e6\n")
    kv = read_kv_lines(p)
    assert kv["prep"] == {"Lx": 0.06, "converged": 1.0, "mode": "servo"} and kv["normal"]["sigma"] == 1.14e6


def test_read_cracks_twelve_columns_and_empty(tmp_path):
    from tools.readers import read_cracks
    assert read_cracks(tmp_path).shape == (0, 12)
    (tmp_path / "cracks.txt").write_text("# step t x y z mode i j s t sc tc\n"
                                         + "10 0.5 1 2 3 1 4 5 1e6 2e6 3e6 4e6\n" * 2)
    c = read_cracks(tmp_path)
    assert c.shape == (2, 12) and c[0, 0] == 10 and c[1, 11] == 4e6


def test_read_print_default_names_only_when_untitled(tmp_path):
    p = tmp_path / "shear.print"
    p.write_text("1 2 3\n4 5 6\n")
    assert list(read_print(p, default_names=["a", "b", "c"]).columns) == ["a", "b", "c"]
    p.write_text("# u v w\n1 2 3\n")
    assert list(read_print(p, default_names=["a", "b", "c"]).columns) == ["u", "v", "w"]
    with pytest.raises(ReaderError):
        read_print(p.with_name("bad"), default_names=["a"])


def test_read_membrane_vtk_points_over_several_lines(tmp_path):
    from tools.readers import read_membrane_vtk
    p = tmp_path / "membrane_1200.vtk"
    p.write_text("# vtk DataFile Version 3.0\nmembrane step 1200\nASCII\nDATASET POLYDATA\n"
                 "POINTS 3 double\n0 1 2 3 4 5\n6 7 8\nPOLYGONS 0 0\n")
    step, pts = read_membrane_vtk(p)
    assert step == 1200 and pts.shape == (3, 3) and pts[2, 2] == 8.0
    p.write_text("# vtk\nno step\nASCII\nPOINTS 2 double\n0 1 2\n")
    with pytest.raises(ReaderError, match="only 3 coordinates"):
        read_membrane_vtk(p)


def test_read_frames_is_read_atom_dump_as_arrays_sorted_by_id():
    from tools.readers import read_frames
    fr = read_frames(DATA / "atoms_two_frames.dump")
    d = read_atom_dump(DATA / "atoms_two_frames.dump")
    assert [f[0] for f in fr] == list(d.timesteps)
    for (step, a, cols), f in zip(fr, d):
        assert cols == list(d.headers[0].columns) and np.all(np.diff(a[:, cols.index("id")]) > 0)
        np.testing.assert_array_equal(a[:, cols.index("x")], f.atoms["x"].to_numpy())
