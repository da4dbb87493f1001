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

KN, D0, S3 = 1.0e5, 1.0e-3, 1.0e5
NCELL = 4


def a_iso(sig, kn=KN, d=D0):
    return (-kn + math.sqrt(kn * kn + 4.0 * sig * kn * d)) / (2.0 * sig)


def read_print(path):
    lines = path.read_text().splitlines()
    cols = lines[0].lstrip("# ").split()
    data = np.array([[float(x) for x in ln.split()] for ln in lines[1:] if ln.strip()])
    return {c: data[:, i] for i, c in enumerate(cols)}


def _num(x):
    try:
        return float(x)
    except ValueError:
        return x


def read_summary(path):
    out = {}
    for ln in path.read_text().splitlines():
        k, *v = ln.split()
        out[k] = [_num(x) for x in v]
    return out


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
    assert err.mean() < 0.01 and err.max() < 0.02
    assert t["inertia_number"].max() <= 1.0e-3 * 1.001
    # a frictional packing: q rises to a peak of the order of sigma3 and the cell dilates
    qmax = t["q_Pa"].max()
    assert 0.5e5 < qmax < 3e5
    assert t["eps_v"][-1] < 0.0
