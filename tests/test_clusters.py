"""Clusters and aggregates (tools.clusters) and the bonded biaxial test (tools.bonded), seed 002/004.

* bad input: errors name the function and the keyword;
* seeded generation: one seed -> one geometry (signature), and the clusters LIGGGHTS bonds are
  those the generator made, on 1 and 2 ranks (intra-cluster bond count = generator's count);
* no intra-cluster bond breaks below its strength (crack log of loaded specimens);
* the envelope slope (sigma1_peak vs sigma3) of a clustered CI specimen exceeds the unclustered one;
* seed 004: the creep clock starts only after the equilibrium criterion of the aggregate templates
  (stress error, unbalanced-force ratio, wall speed), and then, without ageing, nothing creeps;
* the seed 002 template (templates/clustered_biaxial): typed parameters at both scales, bad keys
  and values refused naming the key and the template, the rendered bond matrices put the
  intra-cluster strengths on the type diagonal only, and the deck itself stops on intra-cluster
  strengths below the inter-cluster ones.
Tests that run the binary are marked slow; the rest take milliseconds.
"""
import re

import numpy as np
import pytest

from tools import bonded as B
from tools import clusters as C
from tools.deck import DeckError, ParamSet, params_file, render
from tools.runner import LiggghtsError

S3 = 5e6        # confining stress of the second envelope point [Pa] (first: unconfined)


# ------------------------------------------------------------------ bad input (no binary)
def test_bad_cluster_size():
    a = C.rsa_discs(50, 1e-3, 1.66e-3, 0.01, 0.02, seed=3)
    with pytest.raises(C.ClusterError, match=r"cluster_packing: keyword 'size'"):
        C.cluster_packing(a, 7, seed=1, gap=1e-6)


def test_cluster_cannot_be_built():
    # RSA discs do not touch: no cluster of 3 can be formed at gap 0
    a = C.rsa_discs(50, 1e-3, 1.66e-3, 0.01, 0.02, seed=3, fill=0.1)
    with pytest.raises(C.ClusterError, match=r"cluster_packing: no cluster of keyword 'size' = 3"):
        C.cluster_packing(a, 3, seed=1, gap=0.0)


def test_box_too_small():
    with pytest.raises(C.ClusterError, match=r"rsa_discs: box .* \(keywords 'width'/'height'\)"):
        C.rsa_discs(10, 1e-3, 2e-3, 1.5e-3, 0.02, seed=3)
    with pytest.raises(C.ClusterError, match=r"aggregate_specimen: keyword 'side'"):
        C.aggregate_specimen("rounded", 1, 6.82e-3, 11.18e-3, 9.18e-3, 1.6e-3, side=0.015)
    with pytest.raises(C.ClusterError, match=r"aggregate_specimen: keyword 'd_sub'"):
        C.aggregate_specimen("angular", 1, 6.82e-3, 11.18e-3, 9.18e-3, 4e-3, side=0.06)
    with pytest.raises(C.ClusterError, match=r"aggregate_specimen: could not place .* keyword 'fill'"):
        C.aggregate_specimen("angular", 1, 6.82e-3, 11.18e-3, 9.18e-3, 1.6e-3, n_aggregates=60,
                             porosity=0.02, fill=0.98, max_tries=2000)
    with pytest.raises(C.ClusterError, match=r"keyword 'shape'"):
        C.aggregate_specimen("cubic", 1, 6.82e-3, 11.18e-3, 9.18e-3, 1.6e-3, side=0.06)


def test_overlapping_template():
    r = [1e-3, 1e-3]
    with pytest.raises(C.ClusterError, match=r"overlapping template discs 0 and 1 .*keyword 'centres'"):
        C.check_template([[0, 0], [1.5e-3, 0]], r)
    with pytest.raises(C.ClusterError, match=r"not connected"):
        C.check_template([[0, 0], [3e-3, 0]], r)
    C.check_template([[0, 0], [2e-3, 0]], r)          # touching: fine
    with pytest.raises(C.ClusterError, match=r"templates\[0\]: overlapping"):
        C.aggregate_specimen("rounded", 1, 6.82e-3, 11.18e-3, 9.18e-3, 1.6e-3, side=0.06,
                             templates=[([[0, 0], [1e-3, 0]], [1e-3, 1e-3])])


def test_intra_weaker_than_inter_refused():
    intra, inter = B.strengths(10e6, 8.0, intra=50e6)      # intra 50 MPa < inter shear 80 MPa
    with pytest.raises(C.ClusterError, match=r"strength_matrices: intra-cluster 'tau' .* allow_weak_intra"):
        C.strength_matrices(3, intra, inter)
    m = C.strength_matrices(3, intra, inter, allow_weak_intra=True)
    assert m["tau"][0] == 50e6 and m["tau"][1] == 80e6
    intra, inter = B.strengths(10e6, 8.0)
    m = C.strength_matrices(2, intra, inter)
    assert m["sigma"] == [650e6, 10e6, 10e6, 650e6]


# ------------------------------------------------------------------ reproducibility (Python)
def test_seeded_generation_reproducible():
    a1 = C.rsa_discs(200, 1e-3, 1.66e-3, 0.0254, 0.0508, seed=5)
    a2 = C.rsa_discs(200, 1e-3, 1.66e-3, 0.0254, 0.0508, seed=5)
    a3 = C.rsa_discs(200, 1e-3, 1.66e-3, 0.0254, 0.0508, seed=6)
    assert a1.signature() == a2.signature() != a3.signature()
    for shape in ("rounded", "angular"):
        g1 = C.aggregate_specimen(shape, 9, 6.82e-3, 11.18e-3, 9.18e-3, 1.6e-3, side=0.05)
        g2 = C.aggregate_specimen(shape, 9, 6.82e-3, 11.18e-3, 9.18e-3, 1.6e-3, side=0.05)
        assert g1.signature() == g2.signature()
        intra, inter = g1.intra_pairs(1e-3 * 1.6e-3)
        assert len(intra) > 0 and len(inter) == 0       # aggregates are bonded only inside
        d = g1.meta["diameters_m"]
        assert min(d) >= 6.82e-3 and max(d) <= 11.18e-3


# ------------------------------------------------------------------ with the binary
@pytest.fixture(scope="module")
def packing(tmp_path_factory, liggghts_bin):
    wd = tmp_path_factory.mktemp("packing")
    return B.rock_specimen(wd, steps=50000)


@pytest.mark.slow
def test_compacted_packing_is_a_monolayer_at_its_stress(packing):
    """The compaction keeps the discs in the x-z plane (fix planeforce; without it the paper
    packing buckled to |y| 1.75 mm with the walls stuck at 0.28 / 0.48 MPa) and brings both wall
    pairs near sigma0 = 1 MPa (tolerance 25 %: the deck runs a fixed number of steps and warns
    below 2 %; measured 25 Dec 2026: 0.88 / 1.10 MPa after 50,000 steps, 0.99 / 1.06 after 60,000)."""
    m = packing.meta
    assert m["ymax"] == 0.0
    for k in ("sigma_x", "sigma_z"):
        assert m[k] == pytest.approx(1e6, rel=0.25), (k, m[k])


@pytest.fixture(scope="module")
def biaxial_runs(packing, tmp_path_factory):
    wd = tmp_path_factory.mktemp("biax")
    gap = 1e-3 * 2 * float(packing.r.mean())
    row = B.SEED002["5U-4"]
    mat = B.Material(young=row["E_b"], pb_modulus=row["E_b"])
    intra, inter = B.strengths(row["sigma_inter"], 8.0)
    out = {}
    for name, size in (("clustered", 3), ("unclustered", 1)):
        asm = C.cluster_packing(packing, size, seed=11, gap=gap)
        out[name] = (asm, [B.run_biaxial(asm, mat, s3, intra, inter, size > 1, wd / f"{name}_{s3:g}", gap)
                           for s3 in (0.0, S3)], wd)
    return out


@pytest.mark.slow
def test_clusters_same_on_1_and_2_ranks(packing, tmp_path):
    gap = 1e-3 * 2 * float(packing.r.mean())
    c = C.cluster_packing(packing, 3, seed=11, gap=gap)
    c2 = C.cluster_packing(packing, 3, seed=11, gap=gap)
    assert c.signature() == c2.signature()
    intra, inter = c.intra_pairs(gap)
    mat = B.Material()
    counts = {np_: (B.count_bonds(c, mat, gap, True, tmp_path / f"i{np_}", np_),
                    B.count_bonds(c, mat, gap, False, tmp_path / f"a{np_}", np_)) for np_ in (1, 2)}
    print("generator intra/inter:", len(intra), len(inter), "LIGGGHTS (intra, all):", counts)
    assert counts[1] == counts[2] == (len(intra), len(intra) + len(inter))
    # colouring: no two different clusters within the gap share a type
    same_type = c.types[inter[:, 0]] == c.types[inter[:, 1]]
    assert not same_type.any()


def _cracks(workdir):
    return [[float(v) for v in ln.split()] for ln in (workdir / "cracks.txt").read_text().splitlines()
            if ln.strip() and not ln.startswith("#")]


@pytest.mark.slow
def test_no_intra_cluster_break_below_strength(biaxial_runs):
    asm, runs, wd = biaxial_runs["clustered"]
    n_breaks = 0
    for s3 in (0.0, S3):
        for rec in _cracks(wd / f"clustered_{s3:g}"):
            step, ct, x, y, z, mode, i1, i2, sig, tau, sc, tc = rec
            n_breaks += 1
            same = asm.cluster[int(i1) - 1] == asm.cluster[int(i2) - 1]
            if mode == 1:
                assert sig >= sc * (1 - 1e-9)
            else:
                assert tau >= tc * (1 - 1e-9)
            if same:      # an intra-cluster bond: its strength is 650 MPa and it was reached
                assert sc == pytest.approx(650e6) and tc == pytest.approx(650e6)
                assert max(sig, tau) >= 650e6 * (1 - 1e-9)
            else:
                assert sc == pytest.approx(10.5e6)
    assert n_breaks > 50            # the specimens did fail


@pytest.mark.slow
def test_clustering_steepens_envelope(biaxial_runs):
    k = {}
    for name in ("clustered", "unclustered"):
        asm, runs, wd = biaxial_runs[name]
        k[name], _ = B.envelope_slope(runs)
        print(name, [(r["sigma3"], r["sigma1_peak_Pa"]) for r in runs], "slope", k[name])
    assert k["clustered"] > k["unclustered"]


# ------------------------------------------------------------------ seed 004: equilibrium before creep
EQ_TOL = {"tol_sigma": 0.02, "tol_R": 0.02, "tol_v": 5e-4}     # the template defaults (aggregate_*.params.toml)


@pytest.fixture(scope="module")
def small_aggregates(tmp_path_factory, liggghts_bin):
    """Ten-odd angular aggregates (side 25 mm), compacted to the equilibrium criterion."""
    wd = tmp_path_factory.mktemp("agg")
    asm = B.aggregate_of("angular", 7, side=0.025)
    prep = B.prep_aggregates(asm, wd / "prep")
    return asm, prep, wd


@pytest.mark.slow
def test_creep_starts_in_equilibrium(small_aggregates):
    """The creep clock starts only after the compaction and the 1D loading met the criterion
    (stress error, unbalanced-force ratio, wall speed); with ageing switched off (beta3 = 0) the
    platen then stays put over the creep stage, whereas starting the clock after one loading chunk
    (criterion skipped) lets the platen run on: the 'creep' of the old, invalid runs."""
    asm, prep, wd = small_aggregates
    d = asm.thickness
    assert prep["converged"] == 1 and prep["R"] <= EQ_TOL["tol_R"]
    for k in ("sigma_x", "sigma_z"):
        assert abs(prep[k] / 1e5 - 1) <= EQ_TOL["tol_sigma"]
    sv = 8e5
    ov = {"beta3": 0.0, "creep_duration": 1000.0}
    ok = B.run_oedometer(asm, sv, wd / "eq", wd / "prep", overrides=ov)
    bad = B.run_oedometer(asm, sv, wd / "noeq", wd / "prep", overrides={**ov, "load_max_chunks": 1, "chunk": 200})
    ld = ok["load"]
    print("converged load:", ld, "creep disp", ok["creep_disp_end_m"], "| skipped:", bad["load"],
          "creep disp", bad["creep_disp_end_m"])
    assert ok["equilibrium_ok"] and not bad["equilibrium_ok"]
    assert abs(ld["sigma"] / sv - 1) <= EQ_TOL["tol_sigma"] and ld["R"] <= EQ_TOL["tol_R"]
    assert abs(ld["v"]) <= EQ_TOL["tol_v"]
    assert abs(ok["sigma_meas_Pa"][0] / sv - 1) <= EQ_TOL["tol_sigma"]      # first creep record
    assert ok["creep_time_end_s"] == pytest.approx(1000.0)
    assert abs(ok["creep_disp_end_m"]) < 1e-3 * d           # no ageing: no creep once in equilibrium
    assert bad["creep_disp_end_m"] > 10 * max(abs(ok["creep_disp_end_m"]), 1e-4 * d)


# ------------------------------------------------------------------ seed 002 template
TEMPLATE = "clustered_biaxial"


def _matrix(deck_text, name):
    """Tokens of one peratomtypepair line of a rendered deck, as an n x n list."""
    ln = next(ln for ln in deck_text.splitlines() if f" {name} " in ln and "peratomtypepair" in ln)
    w = ln.split()
    k = w.index("peratomtypepair")
    n = int(w[k + 1])
    vals = w[k + 2:k + 2 + n * n]
    assert len(vals) == n * n
    return [vals[a * n:(a + 1) * n] for a in range(n)]


def test_template_renders_both_scales(tmp_path):
    ps = ParamSet(params_file(TEMPLATE))
    ci, paper = ps.resolve("ci"), ps.resolve("paper")
    # paper scale: the seed's resolution, ~22 discs along the shortest side (seed 002 paragraph 7)
    w_ci = (ci["xhi"] - ci["xlo"]) / ci["d_mean"]
    w_pa = (paper["xhi"] - paper["xlo"]) / paper["d_mean"]
    assert 20 <= w_pa <= 24 and w_pa > w_ci
    for scale in ("ci", "paper"):
        deck = render(TEMPLATE, scale, outdir=tmp_path / scale)
        assert (tmp_path / scale / "unit_plate.stl").exists()
        assert "{{" not in deck.read_text() and "{%" not in deck.read_text()


def test_template_bad_input():
    with pytest.raises(DeckError, match=r"template 'clustered_biaxial.in.j2': unknown key 'sigma_3'"):
        render(TEMPLATE, "ci", {"sigma_3": 1e6})
    with pytest.raises(DeckError, match=r"'sigma3' = -1.0 below its minimum"):
        render(TEMPLATE, "ci", {"sigma3": -1.0})
    with pytest.raises(DeckError, match=r"parameter 'ntypes_part' must be int"):
        render(TEMPLATE, "ci", {"ntypes_part": 2.5})
    with pytest.raises(DeckError, match=r"'stop_fraction' = 1.5 above its maximum"):
        render(TEMPLATE, "ci", {"stop_fraction": 1.5})
    # the Python path refuses weak clusters before rendering
    a = C.rsa_discs(30, 1e-3, 1.66e-3, 0.01, 0.02, seed=3)
    intra, inter = B.strengths(10e6, 8.0, intra=50e6)
    with pytest.raises(C.ClusterError, match=r"strength_matrices: intra-cluster 'tau'"):
        B.biaxial_overrides(a, B.Material(), 0.0, intra, inter, True, 1e-6)


@pytest.mark.parametrize("ntypes", [1, 3, 5])
def test_template_bond_matrices(tmp_path, ntypes):
    """Intra-cluster strengths exactly on the particle-type diagonal (the colouring makes it
    intra-cluster only), inter-cluster off it, the wall type unbondable and frictionless; no
    intra-cluster values at all for an unclustered specimen; lateral walls only when confined."""
    for clustered in (True, False):
        for s3 in (0.0, 5e6):
            ov = {"ntypes_part": ntypes, "clustered": clustered, "sigma3": s3}
            text = render(TEMPLATE, "ci", ov, outdir=tmp_path / f"{clustered}_{s3:g}").read_text()
            n = ntypes + 1
            for name, intra, inter in (("pbTensileStrength", "${sigma_intra}", "${sigma_inter}"),
                                       ("pbShearStrength", "${tau_intra}", "${tau_inter}"),
                                       ("pbShearStrengthSD", "${tau_intra_sd}", "${tau_inter_sd}")):
                m = _matrix(text, name)
                assert len(m) == n
                for a in range(n):
                    for b in range(n):
                        if a == n - 1 or b == n - 1:
                            want = "0.0"
                        elif a == b and clustered:
                            want = intra
                        else:
                            want = inter
                        assert m[a][b] == want, (name, a, b)
            bond = _matrix(text, "pbBondable")
            fric = _matrix(text, "coefficientFriction")
            for a in range(n):
                for b in range(n):
                    wall = a == n - 1 or b == n - 1
                    assert bond[a][b] == ("0" if wall else "1")
                    assert fric[a][b] == ("0.0" if wall else "${friction}")
            lateral = re.findall(r"^fix\s+x(lo|hi) all mesh/surface/stress", text, re.M)
            assert len(lateral) == (2 if s3 > 0 else 0)
            assert ("variable  weak" in text) == clustered


@pytest.mark.slow
def test_template_deck_refuses_weak_clusters(tmp_path, liggghts_bin):
    """The rendered deck, run by hand with -var overrides, stops with an ERROR naming the keyword
    when the intra-cluster strength is below the inter-cluster one (and runs with the override)."""
    a = C.rsa_discs(30, 1e-3, 1.66e-3, 0.01, 0.02, seed=3)
    asm = C.cluster_packing(a, 1, seed=1, gap=1e-6)
    mat = B.Material()
    intra, inter = B.strengths(10e6, 8.0)
    ov = B.biaxial_overrides(asm, mat, 0.0, intra, inter, True, 1e-6, iso_steps=0, eps_max=1e-9, chunk=1)
    deck = render(TEMPLATE, "ci", ov, outdir=tmp_path / "w")
    B.write_biaxial_data(asm, mat, tmp_path / "w")
    from tools.runner import run_liggghts
    with pytest.raises(LiggghtsError, match=r"clustered_biaxial: keyword sigma_intra/tau_intra"):
        run_liggghts(deck, tmp_path / "w", variables={"sigma_intra": 1e6})
    res = run_liggghts(deck, tmp_path / "w", variables={"sigma_intra": 1e6, "allow_weak_intra": 1})
    assert "biaxial: W1=" in res.stdout or "biaxial: W1=" in res.log.read_text()


# ------------------------------------------------------------------ localisation measure (no binary)
def test_straight_band_measure():
    """The straight-band measure finds a 4-particle-wide band at its angle and gives ~ no excess for
    a homogeneous field or for the band's own values on shuffled positions (the null)."""
    rng = np.random.Generator(np.random.PCG64(5))
    d = 1.33e-3
    x, z = rng.uniform(-0.014, 0.014, 1000), rng.uniform(-0.029, 0.029, 1000)
    for deg in (30.0, 60.0):
        a = np.radians(deg)
        dist = np.abs(-np.sin(a) * x + np.cos(a) * z)
        gam = np.where(dist < 2 * d, 1.0, 0.01) * rng.uniform(0.8, 1.2, x.size)
        b = B.straight_band(x, z, gam, d)
        assert b["strip_angle_deg"] == pytest.approx(deg, abs=4.0)
        assert b["strip_excess"] > 0.6 > 3 * b["strip_excess_null"]
    flat = B.straight_band(x, z, rng.uniform(0.9, 1.1, x.size), d)
    assert flat["strip_excess"] < 0.02 and flat["strip_index"] == pytest.approx(1.0, abs=0.1)
