"""Contact stress, fabric, sliding ratio and force chains (tools.analysis.fabric) on hand-built contacts."""
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from tools.analysis.fabric import (SLIDING_TOL, ContactStress, Fabric, ForceChains, SlidingRatio,
                                   chain_clusters, contact_set, fabric_in_plane, fabric_principal,
                                   fabric_tensor, frame_contacts, love_weber_stress,
                                   plane_angles, rose_histogram, sliding_mask, sliding_ratio,
                                   split_forces, stress_invariants, stress_split, strong_mask)
from tools.readers import Box, read_pair_local


def unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


# ---------------------------------------------------------------- fabric tensor

def test_cubic_lattice_fabric_is_isotropic():
    n = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
    phi = fabric_tensor(n)
    np.testing.assert_allclose(phi, np.eye(3) / 3, atol=1e-15)
    p1, p2, p3, _, _ = fabric_principal(phi)
    assert p1 - p3 == pytest.approx(0.0, abs=1e-14)
    a1, a3, dev, _ = fabric_in_plane(phi)
    assert (a1, a3, dev) == pytest.approx((1 / 3, 1 / 3, 0.0), abs=1e-14)


def test_two_vertical_contacts():
    phi = fabric_tensor([[0, 0, 1], [0, 0, -1]])
    expected = np.zeros((3, 3))
    expected[2, 2] = 1.0
    np.testing.assert_allclose(phi, expected, atol=1e-15)
    p1, p2, p3, major, ang = fabric_principal(phi)
    assert (p1, p2, p3) == pytest.approx((1, 0, 0), abs=1e-14)
    np.testing.assert_allclose(major, [0, 0, 1], atol=1e-14)
    assert ang == pytest.approx(0.0, abs=1e-6)
    a1, a3, dev, theta = fabric_in_plane(phi)
    assert dev == pytest.approx(1.0) and theta == pytest.approx(90.0)


def test_in_plane_fabric_eq17_18_tilted():
    # three normals at 30 deg from the horizontal, one at 120 deg, in the x-z plane:
    # phi = 3/4 m m + 1/4 m' m' with m, m' orthogonal -> phi1 = 3/4, phi3 = 1/4, theta = 30
    c, s = np.cos(np.radians(30)), np.sin(np.radians(30))
    n = [[c, 0, s]] * 3 + [[-s, 0, c]]
    a1, a3, dev, theta = fabric_in_plane(fabric_tensor(n))
    assert (a1, a3, dev, theta) == pytest.approx((0.75, 0.25, 0.5, 30.0), abs=1e-12)
    # mirrored: major direction at 150 deg from the horizontal (Eq 17 with atan2, not 60 or -30)
    n = [[-c, 0, s]] * 3 + [[s, 0, c]]
    assert fabric_in_plane(fabric_tensor(n))[3] == pytest.approx(150.0, abs=1e-9)
    _, _, _, _, ang = fabric_principal(fabric_tensor(n))
    assert ang == pytest.approx(60.0, abs=1e-9)           # 3-D angle of the major axis to z


def test_strong_weak_partition_eq16():
    rng = np.random.default_rng(3)
    n = unit(rng.normal(size=(500, 3)))
    N = rng.exponential(1.0, 500)
    strong = strong_mask(N)
    assert np.array_equal(strong, N > N.mean())
    Np = strong.mean()
    phi = fabric_tensor(n)
    np.testing.assert_allclose(phi, (1 - Np) * fabric_tensor(n[~strong]) + Np * fabric_tensor(n[strong]),
                               atol=1e-14)
    assert strong_mask(N, 2.0).sum() == np.sum(N > 2 * N.mean()) < strong.sum()
    assert np.isnan(fabric_tensor(np.zeros((0, 3)))).all()


# ---------------------------------------------------------------- forces and stress

def test_split_forces_signs():
    n = np.array([[0, 0, 1.0]])                    # branch 1 -> 2 upwards
    f = np.array([[2.0, 0, -10.0]])                # on particle 1: pushed down (away from 2), sheared +x
    N, T, fn, ft = split_forces(f, n)
    assert N[0] == pytest.approx(10.0) and T[0] == pytest.approx(2.0)
    np.testing.assert_allclose(fn, [[0, 0, -10]])
    np.testing.assert_allclose(ft, [[2, 0, 0]])


def test_known_force_set_stress_and_split():
    V = 1e-6
    # contact a: vertical, R = 2 mm, N = 10 N, tangential force on particle 1 of 2 N along +x
    # contact b: horizontal along x, R = 1 mm, N = 5 N, no tangential force
    x1 = [[0, 0, 0], [0, 0, 0]]
    x2 = [[0, 0, 2e-3], [1e-3, 0, 0]]
    f = [[2.0, 0, -10.0], [-5.0, 0, 0]]
    cs = contact_set(x1, x2, f)
    s, sn, st = stress_split(cs, V)
    # sigma_ij = (1/V) sum l_i (-f)_j:  zz = 2e-3 * 10 / 1e-6 = 2e4 ... times 10 -> 2e5
    exp_n = np.zeros((3, 3))
    exp_n[2, 2] = 2e-3 * 10 / V                 # 2.0e4 Pa
    exp_n[0, 0] = 1e-3 * 5 / V                  # 5.0e3 Pa
    exp_t = np.zeros((3, 3))
    exp_t[2, 0] = 2e-3 * (-2.0) / V             # l_z (-ft)_x = -4.0e3 Pa
    np.testing.assert_allclose(sn, exp_n, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(st, exp_t, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(s, exp_n + exp_t, rtol=1e-12, atol=1e-9)
    inv, inv_n, inv_t = (stress_invariants(a) for a in (s, sn, st))
    assert inv["p"] == pytest.approx((2e4 + 5e3) / 3)
    assert inv["q"] == pytest.approx(2e4 - 5e3 / 2)            # axial minus mean lateral
    assert inv_n["q"] + inv_t["q"] == pytest.approx(inv["q"])
    assert inv_t["q"] == pytest.approx(0.0, abs=1e-9)
    # principal values of the symmetric part: shear -2e3 between x and z
    ev = np.sort(np.linalg.eigvalsh([[5e3, 0, -2e3], [0, 0, 0], [-2e3, 0, 2e4]]))[::-1]
    assert (inv["sigma1"], inv["sigma2"], inv["sigma3"]) == pytest.approx(tuple(ev))


def test_simple_cubic_lattice_under_pressure_gives_F_over_d2():
    # periodic simple-cubic lattice of spheres of diameter d, every contact pushing with F:
    # sigma = F / d^2 in each direction (compression positive), no shear
    d, F, m = 1e-3, 3.0, 4
    L = m * d
    rows = []
    idx = lambda i, j, k: 1 + (i % m) + m * (j % m) + m * m * (k % m)
    for i in range(m):
        for j in range(m):
            for k in range(m):
                p = np.array([i, j, k]) * d + d / 2
                for e in np.eye(3, dtype=int):
                    q = ((np.array([i, j, k]) + e) % m) * d + d / 2     # wrapped neighbour position
                    rows.append(dict(x1=p[0], y1=p[1], z1=p[2], x2=q[0], y2=q[1], z2=q[2],
                                     id1=idx(i, j, k), id2=idx(*(np.array([i, j, k]) + e)),
                                     fx=-F * e[0], fy=-F * e[1], fz=-F * e[2]))
    e = pd.DataFrame(rows)
    box = Box(np.zeros(3), np.full(3, L), None, ("pp", "pp", "pp"))
    cs = frame_contacts(e, box=box)
    assert len(cs) == 3 * m ** 3
    np.testing.assert_allclose(cs.R, d, rtol=1e-12)          # minimum image across the faces
    s, sn, st = stress_split(cs, L ** 3)
    np.testing.assert_allclose(s, np.eye(3) * F / d ** 2, rtol=1e-12, atol=1e-6)
    np.testing.assert_allclose(st, 0, atol=1e-9)
    # without the periodic flags the wrapped contacts get branch length (m-1) d, pointing the
    # wrong way, so their normal force comes out tensile and they are dropped as inactive
    fixed = Box(np.zeros(3), np.full(3, L), None, ("ff", "ff", "ff"))
    cs_np = frame_contacts(e, box=fixed, active_only=False)
    assert cs_np.R.max() == pytest.approx((m - 1) * d)
    assert len(frame_contacts(e, box=fixed)) == 3 * m ** 3 - 3 * m ** 2


def test_love_weber_transpose_only_changes_antisymmetric_part():
    rng = np.random.default_rng(7)
    l = rng.normal(size=(50, 3))
    f = rng.normal(size=(50, 3))
    s = love_weber_stress(l, f, 2.0)
    sT = -np.einsum("ci,cj->ij", f, l) / 2.0
    np.testing.assert_allclose(s, sT.T)
    a, b = stress_invariants(s), stress_invariants(sT)
    for k in ("p", "q", "sigma1", "sigma3"):
        assert a[k] == pytest.approx(b[k])
    with pytest.raises(ValueError):
        love_weber_stress(l, f, 0.0)


# ---------------------------------------------------------------- sliding

def test_sliding_ratio_example():
    mu = 0.5
    N = np.array([10.0, 10.0, 10.0, 10.0, 0.0])
    T = np.array([5.0, 4.999, 4.9, 0.0, 1.0])       # at the limit, within tol, below, none, inactive
    assert (1 - SLIDING_TOL) * mu * 10 < 4.999
    np.testing.assert_array_equal(sliding_mask(N, T, mu), [True, True, False, False, False])
    assert sliding_ratio(N, T, mu) == pytest.approx(2 / 4)
    assert sliding_ratio(N, T, mu, tol=0.0) == pytest.approx(1 / 4)
    assert sliding_ratio(N, T, mu, tol=0.05) == pytest.approx(3 / 4)
    assert np.isnan(sliding_ratio([0.0], [1.0], mu))


# ---------------------------------------------------------------- rose, chains

def test_rose_histogram_angles():
    c, s = np.cos(np.radians(35)), np.sin(np.radians(35))
    n = np.array([[c, 0, s], [-c, 0, -s], [0, 0, 1], [1, 0, 0], [-1, 0, 0], [0, 1, 0]])
    ang = plane_angles(n)
    np.testing.assert_allclose(ang[:5], [35, 35, 90, 0, 0], atol=1e-12)
    assert np.isnan(ang[5])                                  # along y: no direction in x-z
    h = rose_histogram(n, nbins=18, weights=[1, 3, 5, 7, 9, 100])
    assert h["count"].sum() == 5
    assert h.loc[3, "count"] == 2 and h.loc[9, "count"] == 1 and h.loc[0, "count"] == 2
    assert h.loc[3, "mean_weight"] == pytest.approx(2.0) and h.loc[0, "mean_weight"] == pytest.approx(8.0)
    assert h["fraction"].sum() == pytest.approx(1.0)
    assert list(h.loc[3, ["angle_lo", "angle_hi", "angle_mid"]]) == [30.0, 40.0, 35.0]


def test_chain_clusters():
    assert chain_clusters([1, 2, 5], [2, 3, 6]) == (5, 2, 3)
    assert chain_clusters([], []) == (0, 0, 0)


# ---------------------------------------------------------------- the DumpAnalysis classes on files

def write_atoms(path, frames, box=((0, 0.01), (0, 0.01), (0, 0.01))):
    lines = []
    for step, rows in frames:
        lines += ["ITEM: TIMESTEP", str(step), "ITEM: NUMBER OF ATOMS", str(len(rows)),
                  "ITEM: BOX BOUNDS ff ff ff"] + [f"{lo!r} {hi!r}" for lo, hi in box]
        lines.append("ITEM: ATOMS id type x y z radius")
        lines += [f"{i} 1 {x!r} {y!r} {z!r} {r!r}" for i, x, y, z, r in rows]
    Path(path).write_text("\n".join(lines) + "\n")
    return path


def write_contacts(path, frames, box=((0, 0.01), (0, 0.01), (0, 0.01))):
    """dump local of 'compute pc all pair/gran/local pos id force': rows x1..z2 id1 id2 per fx fy fz."""
    lines = []
    for step, rows in frames:
        lines += ["ITEM: TIMESTEP", str(step), "ITEM: NUMBER OF ENTRIES", str(len(rows)),
                  "ITEM: BOX BOUNDS ff ff ff"] + [f"{lo!r} {hi!r}" for lo, hi in box]
        lines.append("ITEM: ENTRIES " + " ".join(f"c_pc[{k}]" for k in range(1, 13)))
        lines += [" ".join(repr(float(v)) if k not in (6, 7, 8) else str(int(v))
                           for k, v in enumerate(r)) for r in rows]
    Path(path).write_text("\n".join(lines) + "\n")
    return path


@pytest.fixture
def column_files(tmp_path):
    """A vertical column of 3 spheres (r = 1 mm) at x = y = 5 mm plus a horizontal neighbour.

    Frame 0 (step 100): contacts 1-2 (N = 4 N), 2-3 (N = 2 N, T = 1 N along +y), 2-4 (N = 1 N,
    horizontal along +x), and 3-4 with zero force (inactive).
    Frame 1 (step 200): only 1-2 with N = 8 N.
    """
    r = 1e-3
    atoms = [(1, 5e-3, 5e-3, 2e-3, r), (2, 5e-3, 5e-3, 4e-3, r), (3, 5e-3, 5e-3, 6e-3, r),
             (4, 7e-3, 5e-3, 4e-3, r)]
    P = {a[0]: np.array(a[1:4]) for a in atoms}

    def row(i, j, f):
        return [*P[i], *P[j], i, j, 0, *f]

    f0 = [row(1, 2, [0, 0, -4.0]), row(2, 3, [0, 1.0, -2.0]), row(2, 4, [-1.0, 0, 0]),
          row(3, 4, [0, 0, 0])]
    f1 = [row(1, 2, [0, 0, -8.0])]
    ap = write_atoms(tmp_path / "atoms.dump", [(100, atoms), (200, atoms)])
    cp = write_contacts(tmp_path / "pairs.dump", [(100, f0), (200, f1)])
    return ap, cp


KW = ["pos", "id", "force"]


def test_contact_stress_class(column_files):
    ap, cp = column_files
    V = 1e-6
    a = ContactStress(ap, cp, contact_keywords=KW, volume=V).run()
    st = a.results.stress
    assert list(st["timestep"]) == [100, 200]
    assert list(st["n_contacts"]) == [3, 1]                   # zero-force contact dropped
    r0 = st.iloc[0]
    # zz: (2e-3 * 4 + 2e-3 * 2) / 1e-6 = 1.2e4 ; xx: 2e-3 * 1 / 1e-6 = 2e3 ; zy (tangential, on 2
    # the force is -1 N along y) -> l_z (-ft)_y = 2e-3 * (-1) -> symmetric yz = -1e3
    assert r0["szz"] == pytest.approx(1.2e4) and r0["sxx"] == pytest.approx(2e3)
    assert r0["syz"] == pytest.approx(-1e3) and r0["syz_t"] == pytest.approx(-1e3)
    assert r0["syz_n"] == pytest.approx(0.0, abs=1e-9)
    assert r0["q"] == pytest.approx(1.2e4 - 1e3)
    assert r0["q_n"] + r0["q_t"] == pytest.approx(r0["q"])
    assert r0["p"] == pytest.approx(1.4e4 / 3)
    assert st.iloc[1]["szz"] == pytest.approx(1.6e4)
    assert np.isnan(r0["p_wall"])
    # default volume: bounding box of the spheres: x 4..8 mm, y 4..6 mm, z 1..7 mm
    b = ContactStress(ap, cp, contact_keywords=KW).run().results.stress
    assert b["volume"].iloc[0] == pytest.approx(4e-3 * 2e-3 * 6e-3)


def test_fabric_sliding_chains_classes(column_files):
    ap, cp = column_files
    fab = Fabric(ap, cp, contact_keywords=KW).run().results.fabric
    r0 = fab.iloc[0]
    # 3 active contacts, normals z, z, x: phi = diag(1/3, 0, 2/3); mean N = 7/3 -> strong = {4 N}
    assert r0["n_contacts"] == 3 and r0["n_strong"] == 1
    assert r0["strong_fraction"] == pytest.approx(1 / 3) and r0["mean_N"] == pytest.approx(7 / 3)
    assert (r0["phi_xx_all"], r0["phi_yy_all"], r0["phi_zz_all"]) == pytest.approx((1 / 3, 0, 2 / 3))
    assert r0["dev_all"] == pytest.approx(2 / 3) and r0["dev_xz_all"] == pytest.approx(1 / 3)
    assert r0["theta_xz_all_deg"] == pytest.approx(90.0) and r0["angle_vertical_all_deg"] == pytest.approx(0.0)
    assert r0["phi_zz_strong"] == pytest.approx(1.0) and r0["dev_xz_strong"] == pytest.approx(1.0)
    assert (r0["phi_xx_weak"], r0["phi_zz_weak"]) == pytest.approx((0.5, 0.5))
    assert fab.iloc[1]["n_contacts"] == 1 and fab.iloc[1]["n_strong"] == 0   # N = <N>: not strong

    sl = SlidingRatio(ap, cp, mu=0.5, contact_keywords=KW).run().results.sliding
    # contact 2-3: T = 1 = 0.5 * 2 -> sliding; the other two have T = 0
    assert sl.iloc[0]["n_active"] == 3 and sl.iloc[0]["n_sliding"] == 1
    assert sl.iloc[0]["sliding_ratio"] == pytest.approx(1 / 3)
    assert sl.iloc[0]["sliding_ratio_weak"] == pytest.approx(1 / 2)
    assert sl.iloc[0]["sliding_ratio_strong"] == 0.0
    assert SlidingRatio(ap, cp, mu=0.4, contact_keywords=KW).run().results.sliding.iloc[0]["n_sliding"] == 1
    assert SlidingRatio(ap, cp, mu=0.6, contact_keywords=KW).run().results.sliding.iloc[0]["n_sliding"] == 0

    fc = ForceChains(ap, cp, contact_keywords=KW, k=0.5, nbins=4).run()
    ch = fc.results.chains.iloc[0]
    # threshold 0.5 * 7/3 = 7/6: chain contacts 1-2 (4 N) and 2-3 (2 N): one vertical chain of 3
    assert ch["n_chain_contacts"] == 2 and ch["n_chain_particles"] == 3
    assert ch["n_clusters"] == 1 and ch["largest_cluster"] == 3
    assert ch["mean_abs_cos_vertical"] == pytest.approx(1.0)
    rose = fc.results.rose
    r_all = rose[(rose.frame == 0) & (rose.subset == "all")]
    assert list(r_all["count"]) == [1, 0, 2, 0]               # bins 0-45, 45-90, 90-135, 135-180
    r_chain = rose[(rose.frame == 0) & (rose.subset == "chain")]
    assert list(r_chain["count"]) == [0, 0, 2, 0]


def test_positions_from_atom_dump_when_contacts_have_ids_only(column_files, tmp_path):
    ap, cp = column_files
    full = read_pair_local(cp, keywords=KW)
    names = ["a1", "b1", "c1", "a2", "b2", "c2", "id1", "id2", "periodic", "fx", "fy", "fz"]
    ids_only = read_pair_local(cp, names=names)              # position columns not recognized
    s_full = ContactStress(ap, full, volume=1e-6).run().results.stress
    s_ids = ContactStress(ap, ids_only, volume=1e-6).run().results.stress
    np.testing.assert_allclose(s_ids[["sxx", "szz", "syz", "q"]], s_full[["sxx", "szz", "syz", "q"]])
    with pytest.raises(ValueError, match="force"):
        ContactStress(ap, read_pair_local(cp, names=names[:9] + ["g1", "g2", "g3"]), volume=1e-6).run()


def test_plots_from_fabric_results(column_files, tmp_path):
    from tools.plots import plot_fabric_evolution, plot_rose, plot_stress_contributions
    ap, cp = column_files
    fab = Fabric(ap, cp, contact_keywords=KW).run().results.fabric
    sl = SlidingRatio(ap, cp, mu=0.5, contact_keywords=KW).run().results.sliding
    st = ContactStress(ap, cp, contact_keywords=KW, volume=1e-6).run().results.stress
    rose = ForceChains(ap, cp, contact_keywords=KW).run().results.rose
    for p in (plot_fabric_evolution(fab, tmp_path / "fab.png", x="timestep", sliding=sl),
              plot_stress_contributions(st, tmp_path / "st.png", x="timestep"),
              plot_rose(rose, tmp_path / "rose.png", frame=0)):
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 1000


def test_wall_contacts_complete_the_average_stress(column_files):
    # column 1-2-3 (z = 2, 4, 6 mm, r = 1 mm) squeezed between a floor at z = 1 mm and a ceiling at
    # z = 7 mm with F = 4 N through every contact: the exact average stress is F H / V, H = 6 mm;
    # the pair contacts alone give F (H - 2 r) / V
    ap, _ = column_files
    F, V = 4.0, 1e-6
    pairs = pd.DataFrame([dict(timestep=s, x1=5e-3, y1=5e-3, z1=z1, x2=5e-3, y2=5e-3, z2=z1 + 2e-3,
                               id1=i, id2=i + 1, fx=0.0, fy=0.0, fz=-F)
                          for s in (100, 200) for i, z1 in ((1, 2e-3), (2, 4e-3))])
    walls = pd.DataFrame([dict(timestep=s, xc=5e-3, yc=5e-3, zc=zc, x=5e-3, y=5e-3, z=zp, id=i,
                               fx=0.0, fy=0.0, fz=fz)
                          for s in (100, 200)
                          for i, zc, zp, fz in ((1, 1e-3, 2e-3, F), (3, 7e-3, 6e-3, -F))])
    only_pairs = ContactStress(ap, pairs, volume=V).run().results.stress
    assert only_pairs["szz"].iloc[0] == pytest.approx(F * 4e-3 / V)
    full = ContactStress(ap, pairs, volume=V, wall_contacts=walls).run().results.stress
    assert full["szz"].iloc[0] == pytest.approx(F * 6e-3 / V)
    assert full["p_wall"].iloc[0] == pytest.approx(F * 2e-3 / V / 3)
    assert full["q_wall"].iloc[0] == pytest.approx(F * 2e-3 / V)
