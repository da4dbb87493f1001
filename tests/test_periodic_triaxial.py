"""Ideal-boundary triaxial element test (templates/periodic_triaxial): the periodic cell's stress
servo against a closed form, and the rendered deck's outputs.

Closed form (simple-cubic lattice of equal spheres, diameter d, linear normal springs kn, spacings
a_x, a_y, a_z < d): each sphere has one contact per axis and half-direction, force kn (d - a_i)
along axis i, branch vector a_i, volume per sphere a_x a_y a_z, so the contact stress is

    sigma_ii = (1/V) sum_c f_i l_i = kn (d - a_i) a_i / (a_x a_y a_z) = kn (d - a_i) / (a_j a_k).

Isotropic consolidation to sigma*: kn (d - a) = sigma* a^2, a* = (-kn + sqrt(kn^2 + 4 sigma* kn d)) / (2 sigma*).
Triaxial (z compressed to a_z, x and y held at sigma3): kn (d - a_x) = sigma3 a_x a_z, so
a_x = kn d / (kn + sigma3 a_z) and sigma_zz = kn (d - a_z) / a_x^2.
"""
import math

import numpy as np
import pytest

from tools import deck as D
from tools import readers as R

KN, D0, S3 = 1.0e5, 1.0e-3, 1.0e5
NCELL = 4


def a_iso(sig, kn=KN, d=D0):
    return (-kn + math.sqrt(kn * kn + 4.0 * sig * kn * d)) / (2.0 * sig)


def read_print(path):
    t = R.read_print(path)
    return {c: t[c].to_numpy(float) for c in t.columns}


def read_summary(path):
    """scalars as one-element lists, so that s[k][0] and np.array(s[k]) both work"""
    return {k: (v if isinstance(v, list) else [v]) for k, v in R.read_summary(path).items()}


@pytest.fixture(scope="module")
def lattice_run(tmp_path_factory, liggghts_bin):
    from tools.runner import run_liggghts
    tmp = tmp_path_factory.mktemp("ptx_lattice")
    deck = D.render("periodic_triaxial", "ci", overrides=dict(
        packing="sc_lattice", contact_law="linear", d_min=D0, d_max=D0, kn=KN, kt=0.8 * KN,
        sigma3=S3, inertia_number=1e-4, eps_end=0.002, servo_chunk=500, hold_steps=500,
        solid_fraction_target=0.52, solid_fraction_tol=0.05, density_steps=1, friction_prep=0.4,
        print_every=20, sample_every=10), outdir=tmp / "deck")
    run_liggghts(deck, tmp / "run", np=1, timeout=300, check=True, binary=liggghts_bin)
    return tmp / "run"


def test_servo_reaches_the_isotropic_lattice_closed_form(lattice_run):
    s = read_summary(lattice_run / "periodic_triaxial.summary")
    assert s["natoms"][0] == NCELL ** 3
    assert s["converged"][0] == 1
    a = np.array(s["consolidated_box_m"]) / NCELL
    sig = np.array(s["consolidated_stress_Pa"])
    # the measured (virial) stress is the lattice stress of the measured spacings ...
    ana = [KN * (D0 - a[i]) / (a[(i + 1) % 3] * a[(i + 2) % 3]) for i in range(3)]
    assert sig == pytest.approx(ana, rel=1e-6)
    # ... and the servo found the spacing of the target stress (overlap d - a to 0.1 %)
    a_star = a_iso(S3)
    assert (D0 - a) == pytest.approx([D0 - a_star] * 3, rel=1e-3)
    assert sig == pytest.approx([S3] * 3, rel=1e-3)


def test_servo_holds_sigma3_while_z_is_compressed(lattice_run):
    t = read_print(lattice_run / "periodic_triaxial.print")
    ax, ay, az = t["Lx_m"][-1] / NCELL, t["Ly_m"][-1] / NCELL, t["Lz_m"][-1] / NCELL
    assert t["eps_a"][-1] == pytest.approx(0.002, rel=0.05)
    # lateral stress held at sigma3; the lateral spacing follows a_x = kn d/(kn + sigma3 a_z)
    assert t["sxx_Pa"][-1] == pytest.approx(S3, rel=2e-3)
    assert t["syy_Pa"][-1] == pytest.approx(S3, rel=2e-3)
    ax_ana = KN * D0 / (KN + S3 * az)
    assert (D0 - ax) == pytest.approx(D0 - ax_ana, rel=5e-3)
    assert ay == pytest.approx(ax, rel=1e-9)
    # axial stress: the lattice stress of the measured spacings (several times sigma3 here)
    szz_ana = KN * (D0 - az) / (ax * ay)
    assert t["szz_Pa"][-1] == pytest.approx(szz_ana, rel=1e-6)
    assert t["szz_Pa"][-1] > 2.5 * S3
    # and the deviator column is sigma1 - sigma3 of the interval means
    assert t["q_Pa"] == pytest.approx(t["sigma1_Pa"] - t["sigma3_Pa"], rel=1e-9)


def test_random_cell_ci_deck(tmp_path, liggghts_bin):
    """The CI deck: 400 polydisperse spheres consolidated to sigma3 and sheared to eps_a 0.05."""
    from tools.runner import run_liggghts
    deck = D.render("periodic_triaxial", "ci", outdir=tmp_path / "deck")
    run_liggghts(deck, tmp_path / "run", np=1, timeout=600, check=True, binary=liggghts_bin)
    s = read_summary(tmp_path / "run" / "periodic_triaxial.summary")
    t = read_print(tmp_path / "run" / "periodic_triaxial.print")
    assert s["natoms"][0] == 400 and s["converged"][0] == 1
    assert 0.55 < s["solid_fraction"][0] < 0.68
    assert s["consolidated_stress_Pa"] == pytest.approx([1e5] * 3, rel=0.01)
    assert t["eps_a"][-1] == pytest.approx(0.05, rel=0.05)
    err = np.abs(t["sigma3_Pa"] / 1e5 - 1.0)
    assert err.mean() < 0.005 and err.max() < 0.01      # servo_gain 300: ~0.2 % (proportional lag)
    assert t["inertia_number"].max() <= 1.0e-3 * 1.001
    # a frictional packing: q rises to a peak of the order of sigma3 and the cell dilates
    qmax = t["q_Pa"].max()
    assert 0.5e5 < qmax < 3e5
    assert t["eps_v"][-1] < 0.0


# ---- the external truth (validation/truth): curves load as a user case, the answer stays hidden

TRUTH = D.TEMPLATES.parent / "validation" / "truth"


def _study_tags():
    return sorted(p.stem.split("_")[-1] for p in (TRUTH / "study").glob("triaxial_truth_S*.csv"))


@pytest.mark.parametrize("tag", ["A", "B"] + _study_tags())
def test_truth_files_hide_the_answer(tag):
    """Neither the CSV nor its sidecar names the hidden term or carries its parameters."""
    import importlib.util
    spec = importlib.util.spec_from_file_location("mtt", TRUTH / "make_triaxial_truth.py")
    mtt = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mtt)
    sets = list(mtt.TRUTH.values()) + list(mtt.study_truth().values())
    hidden = [float(v) for t in sets for k in ("rolling", "creep") if t.get(k) for v in t[k].values() if v]
    assert hidden, "the generator lost its hidden set"

    def numbers(x):
        if isinstance(x, dict):
            for v in x.values():
                yield from numbers(v)
        elif isinstance(x, list):
            for v in x:
                yield from numbers(v)
        elif isinstance(x, (int, float)) and not isinstance(x, bool):
            yield float(x)
    base = TRUTH / "study" if tag.startswith("S") else TRUTH
    for f in (base / f"triaxial_truth_{tag}.csv", base / f"triaxial_truth_{tag}.meta.json",
              base / f"creep_truth_{tag}.csv", base / f"creep_truth_{tag}.meta.json",
              base / "cases" / f"lammps_beads_{tag}.toml"):
        text = f.read_text()
        # a case's comments and candidate lines name the candidates (the same in every case:
        # tests/test_hidden_study.py checks that the cases differ only in their names)
        body = text if f.suffix != ".toml" else "\n".join(
            ln for ln in text.splitlines() if not ln.startswith(("candidates", "switches", "#")))
        assert "rolling" not in body.lower() and "sds" not in body.lower(), f
        for word in ("singh", "mitchell", "eps_t", "burgers", "maxwell", "kelvin"):
            assert word not in body.lower(), (f, word)
        if f.suffix == ".json":
            import json
            m = json.loads(text)
            assert "make_triaxial_truth.py" in m["description"]
            assert "2025.7.22" in m["description"] or f.name.startswith("creep_truth_")
            for name in ("k_roll", "mu_roll", "gamma_roll"):
                assert name not in text
            assert not [v for v in numbers(m) if any(v == pytest.approx(h, rel=1e-9) for h in hidden)], f


@pytest.mark.parametrize("tag", ["A", "B"])
def test_truth_case_loads_and_reduces_three_curves(tag):
    from tools.validation import load_case
    case = load_case(TRUTH / "cases" / f"lammps_beads_{tag}.toml")
    ds = case.datasets["tx"]
    assert case.deck_template == "periodic_triaxial" and case.simulator == "dem"
    assert sorted(ds.data.raw["sigma3_kPa"].tolist()) == [100, 200, 400]
    phi_p = np.degrees(ds.data.si("phi_peak"))
    phi_cs = np.degrees(ds.data.si("phi_cs"))
    # frictional spheres: peak above critical state, both in the range of DEM sphere packings
    assert np.all(phi_p > phi_cs) and np.all((phi_cs > 10) & (phi_p < 45))
    # the bead properties the case hands to the deck are those of the sidecar
    import json
    meta = json.loads((TRUTH / f"triaxial_truth_{tag}.meta.json").read_text())
    b = meta["beads"]
    assert case.fixed["youngs_modulus"] == b["youngs_modulus"]["value"]
    assert case.fixed["friction"] == b["friction"]["value"]
    assert case.fixed["d_min"] == b["d_min"]["value"] and case.fixed["d_max"] == b["d_max"]["value"]
    for k, p in meta["packing"].items():
        assert p["consolidated"] and p["inertia_number_max"] <= 1.0e-3 * 1.01
        assert p["sigma3_err_max"] < 0.02


def test_unreachable_density_is_flagged(tmp_path, liggghts_bin):
    """A solid fraction the preparation cannot reach: the friction is halved density_steps times
    at held sigma3, then the summary says density_ok 0 and the log warns (the run still ends)."""
    from tools.runner import run_liggghts
    deck = D.render("periodic_triaxial", "ci", overrides=dict(
        solid_fraction_target=0.72, solid_fraction_tol=0.005, density_steps=2, eps_end=0.002),
        outdir=tmp_path / "deck")
    run_liggghts(deck, tmp_path / "run", np=1, timeout=600, check=True, binary=liggghts_bin)
    s = read_summary(tmp_path / "run" / "periodic_triaxial.summary")
    assert s["density_ok"][0] == 0 and s["converged"][0] == 1
    assert s["friction_prep_final"][0] == pytest.approx(0.05 / 4)
    assert s["solid_fraction"][0] < 0.72 - 0.005
    log = (tmp_path / "run" / "log.liggghts").read_text()
    assert "WARNING solid fraction" in log and "outside 0.72" in log


def test_study_sets_are_distinct_packings():
    """Every study set is its own packing per sigma3 (identical controls would count as one)."""
    import pandas as pd
    tags = _study_tags()
    if not tags:
        pytest.skip("no study sets generated (make_triaxial_truth.py --study)")
    seeds = {}
    for t in tags:
        df = pd.read_csv(TRUTH / "study" / f"triaxial_truth_{t}.csv")
        for s3, g in df.groupby("sigma3_kPa"):
            seeds.setdefault(s3, []).append(g["seed"].iloc[0])
    for s3, ss in seeds.items():
        assert len(set(ss)) == len(ss), (s3, ss)
