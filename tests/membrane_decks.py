"""Decks for the fix membrane/flexible tests (tests/test_membrane.py) and its benchmark.

All SI. Empty-membrane decks hold one small sphere at the centre (LIGGGHTS needs an atom type in
use); it never touches the membrane.
"""
from __future__ import annotations

import math
import re
from pathlib import Path

from tools import scripted
from tools.meshgen import cylinder_quarter, unit_plate

# seed 001 Table 1 membrane (the fix defaults)
E_M = 7.86e6
NU_M = 0.47
T_M = 5.0e-3

# a str.format pattern: HEADER.format(box=..., skin=..., Ep=..., mu=..., dt=...)
HEADER = scripted.render("membrane_header", box="{box}", skin="{skin}", Ep="{Ep}", mu="{mu}", dt="{dt}")


def write_assets(folder: Path):
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    unit_plate(folder / "unit_plate.stl")
    cylinder_quarter(folder / "cylinder_quarter.stl")


def results(stdout: str) -> dict:
    """key/value pairs of every 'RESULT k1 v1 k2 v2 ...' line (the last value of a key wins)."""
    out = {}
    for line in stdout.splitlines():
        if line.startswith("RESULT"):
            tok = line.split()[1:]
            for k, v in zip(tok[0::2], tok[1::2]):
                out[k] = float(v)
    return out


# membrane outputs printed by the decks (1-based f_mem[i], see the doc page)
OUT = {"volume": 1, "volstrain": 2, "area": 3, "pforce": 4, "pressure": 5, "height": 6, "radius_eq": 7,
       "rmax": 8, "rmin": 9, "fz_bottom": 10, "fz_top": 11, "ncontact": 12, "fcontact": 13,
       "overlap_max": 14, "outside": 15, "pforce_nodes": 16, "energy": 17, "hoop_mid": 18}


def print_results(tag="RESULT") -> str:
    return scripted.render("membrane_results", out=OUT, tag=tag)


def empty_membrane_deck(R=0.01, H=0.05, nseg=32, nz=8, ends="free", pressure=None, steps=8000,
                        dt=1.0e-6, top_velocity=0.0, move_steps=0, extra="", restart_out=None,
                        restart_in=None, density=None, fix_opts=""):
    """Membrane between two flat platens at -H/2 and +H/2; optional internal/external pressure
    (value or 'v_name' with the variable in extra) and a top-platen motion for move_steps."""
    box = 3.0 * max(R, H)
    head = HEADER.format(box=box, skin=R / 10, Ep=1e8, mu=0.0, dt=dt)
    if restart_in:
        # the restart holds the box, atoms, atom_style, units and newton; the fixes are redefined
        keep = [l for l in head.splitlines() if not l.split()[0] in
                ("atom_style", "boundary", "processors", "region", "create_box",
                 "units")]
        head = f"atom_modify map array\nhard_particles yes\nread_restart {restart_in}\n" + \
            "\n".join(l for l in keep if not l.startswith(("atom_modify", "hard_particles"))) + "\n"
    opts = f"radius {R} nseg {nseg} nz {nz} platens zlo zhi ends {ends}"
    if pressure is not None:
        opts += f" pressure {pressure}"
    if density is not None:
        opts += f" density {density}"
    if fix_opts:
        opts += " " + fix_opts
    return head + scripted.render("membrane_empty", restart_in=restart_in, R=R, H=H, extra=extra, opts=opts,
                                  move_steps=move_steps, top_velocity=top_velocity, restart_out=restart_out,
                                  steps=steps, results_save=print_results("RESULT_SAVE"), results=print_results())


def specimen_deck(n_particles=500, R=0.007, nseg=24, nz=14, sigma3=2.0e4, thickness=5.0e-4,
                  shear_steps=4000, strain=0.2, dump=True):
    """~500 spheres prepared in a rigid mantle (insertion at reduced radius + radius expansion),
    mantle replaced by the membrane, confining pressure ramp with a stress servo on the top
    platen, then compression to `strain` at constant platen velocity."""
    hz = 0.0115
    return HEADER.format(box=0.02, skin=4e-4, Ep=5e7, mu=0.3, dt=4e-6) + scripted.render(
        "membrane_specimen", hz=hz, R=R, n_particles=n_particles, nseg=nseg, nz=nz, sigma3=sigma3,
        thickness=thickness, strain=strain, shear_steps=shear_steps,
        results_consolidated=print_results("RESULT_CONSOLIDATED"), results=print_results(), dump=dump)


def read_dump(path: Path):
    """rows (id, x, y, z, radius) of the last snapshot of a dump custom file"""
    lines = Path(path).read_text().splitlines()
    start = max(i for i, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))
    return [tuple(float(v) for v in l.split()) for l in lines[start + 1:] if l.strip()]


def polygon_perimeter(R, n):
    return 2.0 * n * R * math.sin(math.pi / n)


# ---- membrane-wrapped elastic specimen: frictionless FCC lattice of linear springs ----
# (tests/test_membrane.py::test_fcc_block_volumetric_response_under_pressure)
# A square FCC block with (100) side faces inside a membrane of 4 segments per ring (a square
# prism whose flat faces rest on the block faces) and one element row: every membrane triangle
# lies on a complete lattice plane of sphere tips. (A cylinder cut of the lattice inside a
# 12-segment membrane was tried first: the membrane nodes drape into the staircase of the cut
# and dV/V came out 3.9x the lattice's, see validation/results/seed001.md.)
FCC_D = 0.010            # sphere diameter = nearest-neighbour distance of the lattice (m)
FCC_NH = 6               # block half width in units of a/2 (sites i = -FCC_NH .. FCC_NH)
FCC_LAYERS = 15          # (001) layers, spacing a/2 = d/sqrt(2)
FCC_KN = 1.0e5           # linear contact stiffness, particle-particle and particle-platen (N/m)
FCC_RHO = 2500.0         # particle density (kg/m^3)
FCC_ZETA = 0.7           # viscous damping ratio at a particle pair (settles the lattice quickly)
FCC_DT = 1.0e-5          # s (0.09 sqrt(m/kn))
FCC_MEM_GAP = 0.0005     # membrane faces start this far outside the sphere tips (m)
FCC_MEM_E, FCC_MEM_NU, FCC_MEM_T = 1.0e6, 0.45, 1.0e-3
FCC_MEM_RHO = 1.0e5      # membrane density: mass scaling of the nodes (static test), see FCC_MEM_KN
FCC_MEM_KN = 100.0 * FCC_KN   # membrane contact stiffness: penetration << lattice compression
FCC_WALL_VMAX = 0.05     # servo velocity cap of the rigid side walls (m/s); vmax dt << skin/2
# lateral shift of the lattice off the membrane axis (none): the symmetric block has sites exactly
# on the radial rays through the membrane's vertical and diagonal edges, which the fix's inside
# test must count as one crossing (it counted two before hits at one point were merged: "28
# particles outside" at the first run)
FCC_SHIFT = (0.0, 0.0)


def fcc_block_sites(d=FCC_D, nh=FCC_NH, layers=FCC_LAYERS):
    """FCC sites (lattice constant a = sqrt(2) d) of the block |x'|, |y'| <= nh a/2 (cubic frame,
    site (i, j, k) a/2 with i + j + k even), layers k = -(layers-1)/2 .. (layers-1)/2, rotated by
    45 deg about z so that the (100) side faces face the membrane's flat faces (nodes at angles
    0, 90, 180, 270 deg). Returns the sites, the half height of the centres and the half width X
    of the centres (face-normal distance of the outer sites from the axis)."""
    a = math.sqrt(2.0) * d
    h = a / 2.0
    kmax = (layers - 1) // 2
    c = math.sqrt(0.5)
    pts = []
    for k in range(-kmax, kmax + 1):
        for i in range(-nh, nh + 1):
            for j in range(-nh, nh + 1):
                if (i + j + k) % 2 == 0:
                    xp, yp = i * h, j * h
                    pts.append((c * (xp - yp), c * (xp + yp), k * h))
    return pts, kmax * h, nh * h


def fcc_plane_strain_response(dp, d=FCC_D, kn=FCC_KN, layers=FCC_LAYERS):
    """Lateral strain eps (centre positions) and axial strain eps_z of a frictionless FCC lattice
    of linear springs (nearest neighbours, stiffness kn, bond length d) between two fixed platens
    under a lateral pressure increment dp.

    Central-force FCC (cubic axes along x, y, z): C11 = sqrt(2) kn/d, C12 = C44 = kn/(sqrt(2) d)
    (lattice constant a = sqrt(2) d). An in-plane isotropic stress is isotropic for any orientation
    of the cubic axes about z. Affine strain is exact in the bulk (Bravais lattice) and on a (100)
    face under a uniform normal load of sigma d^2 per surface site (the load of the 4 missing
    bonds). Platens fixed; the (001) end layers (one site per d^2) press on them through
    sphere-wall springs kn: sigma_zz = -kappa eps_z with kappa = kn L/(2 d^2), L the distance of
    the outer layer centres. Solving
        (C11 + C12) eps + C12 eps_z = -dp,    2 C12 eps + C11 eps_z = -kappa eps_z
    gives eps = -dp / (C11 + C12 - 2 C12^2/(C11 + kappa)), eps_z = -2 C12 eps/(C11 + kappa)."""
    c11 = math.sqrt(2.0) * kn / d
    c12 = kn / (math.sqrt(2.0) * d)
    L = (layers - 1) * d / math.sqrt(2.0)
    kappa = kn * L / (2.0 * d * d)
    eps = -dp / (c11 + c12 - 2.0 * c12 * c12 / (c11 + kappa))
    return eps, -2.0 * c12 * eps / (c11 + kappa)


FCC_WALL_ANGLES = (45.0, 135.0, 225.0, 315.0)   # outward normals of the block faces (deg)


def write_fcc_wall_plates(folder: Path):
    """one plate normal to x at x = 0 (the decks rotate and move it onto each block face)"""
    from tools.meshgen import axis_plate
    axis_plate(Path(folder) / "side_plate.stl", 0, 0.0, 0.06, 0.07)


def fcc_membrane_deck(p0=2.0e4, p1=1.0e5, n_ramp=2000, n_hold=3000, wrinkling="yes", boundary="membrane"):
    """The FCC block between two fixed frictionless platens, pressed laterally by p0 (seating),
    then by p1, through
      boundary = "membrane": a 4-segment membrane with one element row (ends free; slack in hoop
                 compression with the wrinkling model), follower pressure p;
      boundary = "walls":    four rigid flat frictionless servo walls (fix servo/wall/stress) on
                 the faces, target p over the face area (wall separation x height), contact
                 stiffness FCC_MEM_KN as the membrane's: the same load on the same faces, an
                 independent measurement of the block's lateral response.
    Prints RESULT_P0 and RESULT at the end of each hold (membrane outputs, or the wall
    separations sa, sb of the walls)."""
    pts, zmax, X = fcc_block_sites()
    r = 0.5 * FCC_D
    rm = (X + r + FCC_MEM_GAP) * math.sqrt(2.0)     # square of side 2 (X + r + gap)
    m = FCC_RHO * math.pi / 6.0 * FCC_D ** 3
    gn = 2.0 * FCC_ZETA * math.sqrt(2.0 * FCC_KN / m)
    zp = zmax + r                       # platens touch the end layers
    box = 1.5 * rm
    boxz = 1.5 * zp
    n1 = n_ramp + n_hold
    # types: 1 spheres, 2 platens, 3 rigid side walls (contact stiffness of the membrane)
    kn3 = [FCC_KN] * 9
    for i, j in ((0, 2), (2, 0)):
        kn3[3 * i + j] = FCC_MEM_KN
    sx, sy = FCC_SHIFT
    ctx = dict(box=box, boxz=boxz, skin=0.1 * FCC_D, kn3=kn3, gn=gn, dt=FCC_DT,
               sites=[(x + sx, y + sy, z) for x, y, z in pts], diameter=FCC_D, density=FCC_RHO,
               scale=2 * box, zp=zp, p0=p0, p1=p1, n_ramp=n_ramp, n1=n1, boundary=boundary,
               natoms=len(pts), half_width=X, rm=rm, mem_kn=FCC_MEM_KN)
    if boundary == "membrane":
        ctx.update(mem_e=FCC_MEM_E, mem_nu=FCC_MEM_NU, mem_t=FCC_MEM_T, mem_rho=FCC_MEM_RHO,
                   wrinkling=wrinkling, results_p0=print_results("RESULT_P0").rstrip(),
                   results=print_results().rstrip())
    else:
        s0 = X + r + FCC_MEM_GAP
        walls = []
        for k, ang in enumerate(FCC_WALL_ANGLES):
            c, sn = math.cos(math.radians(ang)), math.sin(math.radians(ang))
            # outward normal at ang: the wall sits at s0 along it and is pushed along -normal
            walls.append(dict(id=f"w{k}", angle=ang, mx=s0 * c, my=s0 * sn, ax=-c, ay=-sn,
                              area="v_Aa" if k % 2 == 0 else "v_Ab"))
        ctx.update(walls=walls, wall_vmax=FCC_WALL_VMAX)
    return scripted.render("membrane_fcc", **ctx)


def fcc_predicted_area_strain(dp, d=FCC_D):
    """Analytic relative change of the lateral cross-section (= dV/V between fixed platens) of the
    FCC block under a lateral pressure increment dp applied over the faces of a box that encloses
    the sphere tips (side s = 2 (X + r), height H = 2 (z_max + r)):
      * each face carries dp s H on its N_f sites (sites with x' = X), i.e. the lattice stress is
        sigma = dp s H / (N_f d^2) (d^2 = area per site of a (100) plane);
      * lattice strain eps(sigma) of fcc_plane_strain_response (bulk constants, platen springs);
      * the faces move by eps X (centres; the radius r does not scale), plus the change of the
        face-contact penetration dF/kn_m, dF = dp s H / N_f per site;
      dA/A = 2 (eps X - dF/kn_m) / (X + r)   (compression negative)."""
    pts, zmax, X = fcc_block_sites(d=d)
    r = 0.5 * d
    c = math.sqrt(0.5)
    n_face = sum(1 for x, y, _ in pts if abs(c * (x + y) - X) < 1e-9)
    s, H = 2.0 * (X + r), 2.0 * (zmax + r)
    sigma = dp * s * H / (n_face * d * d)
    eps, _ = fcc_plane_strain_response(sigma, d=d)
    dF = dp * s * H / n_face
    return 2.0 * (eps * X - dF / FCC_MEM_KN) / (X + r), n_face
