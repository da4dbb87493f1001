"""Bonded-particle lab tests on the monolayer specimens of tools.clusters (seeds 002 and 004).

Decks are written as text by the functions below (like tests/servo_decks.py) and run in a run
folder with tools.runner; the geometry always comes from a tools.clusters data file.

Pipeline, seed 002 (biaxial/"triaxial" compression of a bonded rock specimen, PFC2D stand-in):

1. ``rsa_discs`` (RSA at area fraction 0.5) -> ``compaction_deck``: four mesh walls (x, z),
   fix servo/wall/stress to ``sigma0`` with friction 0 and mass scaling -> dump of the packing
   and the wall positions (``compacted.txt``).
2. ``tools.clusters.cluster_packing`` (size 1 = unclustered) on that packing -> data file with
   one atom type per cluster colour (+1 wall type).
3. ``biaxial_deck``: bonds created at the first step between all pairs within ``gap`` (intra:
   same type, inter: different types, ``strength_matrices``), lateral walls servo-controlled at
   the confining stress sigma3 (none for sigma3 = 0: unconfined), then the platens move at a
   constant velocity (strain control) while the lateral servo holds sigma3. ``biax.print``:
   eps_a, eps_lat, sigma1, sigma3, bond counts; ``dump.biax``: positions for the localisation
   measure; ``cracks.txt``: the crack log.

Stresses are force / (length x thickness), thickness = mean sphere diameter (the slab).
Signs: compression positive; eps_a = shortening / H0, eps_lat = widening / W0 (positive
outwards), nu = eps_lat/eps_a over the elastic range (the plane, 2D Poisson ratio).
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

from . import clusters as C
from .decklib import granular_preamble
from .meshgen import axis_plate
from .runner import run_liggghts

N_OUT = 8            # entries per wall of fix servo/wall/stress


# ----------------------------------------------------------------------------- walls
write_plate = axis_plate    # rectangle normal to an axis (tools.meshgen)


def write_walls(folder: Path, box, yhalf, faces=("xlo", "xhi", "zlo", "zhi"), span=1.6):
    xlo, xhi, zlo, zhi = box
    W, H = xhi - xlo, zhi - zlo
    pos = {"xlo": (0, xlo), "xhi": (0, xhi), "zlo": (2, zlo), "zhi": (2, zhi)}
    for f in faces:
        axis, c = pos[f]
        if axis == 0:     # other axes y (u), z (v)
            write_plate(folder / f"{f}.stl", 0, c, yhalf, 0.5 * span * H)
        else:             # x (u), y (v)
            write_plate(folder / f"{f}.stl", 2, c, 0.5 * span * W, yhalf)


AXES = {"xlo": "1 0 0", "xhi": "-1 0 0", "zlo": "0 0 1", "zhi": "0 0 -1"}


# ----------------------------------------------------------------------------- materials
@dataclass
class Material:
    young: float = 23.5e9          # contact Young modulus (Hertz) [Pa]
    poisson: float = 0.25
    friction: float = 0.5          # particle friction (seed 002: 0.5)
    restitution: float = 0.3
    density: float = 2650.0
    pb_modulus: float = 23.5e9     # parallel-bond modulus E_b: kn_bar = E_b / d_mean [Pa/m] * ...
    pb_kratio: float = 0.4         # kbar_s / kbar_n
    pb_lambda: float = 1.0         # bond radius multiplier


def _matrix_line(fid, name, vals):
    n = int(round(math.sqrt(len(vals))))
    return f"fix {fid} all property/global {name} peratomtypepair {n} " + " ".join(f"{v:.10g}" for v in vals)


def bond_block(ntypes_part: int, mat: Material, d_mean: float, intra: dict, inter: dict,
               clustered: bool, allow_weak_intra=False, ageing: dict | None = None,
               wall_type: bool = True) -> str:
    """property/global lines for the parallel bond over ntypes_part particle types + 1 wall type
    (the wall type is never bondable). wall_type False: no wall type (decks without meshes: the
    bond model reads atom->ntypes x atom->ntypes entries, the property registry only up to the
    highest type in use, so an unused wall type would read as 0)."""
    nt = ntypes_part + (1 if wall_type else 0)
    sm = C.strength_matrices(ntypes_part, intra, inter, allow_weak_intra, clustered)

    def full(vals_part, wall_val=0.0):
        out = []
        for a in range(nt):
            for b in range(nt):
                out.append(vals_part[a * ntypes_part + b] if (a < ntypes_part and b < ntypes_part) else wall_val)
        return out
    kn = mat.pb_modulus / d_mean
    ks = mat.pb_kratio * kn
    lines = [
        _matrix_line("p1", "pbRadiusMultiplier", [mat.pb_lambda] * nt * nt),
        _matrix_line("p2", "pbNormalStiffness", [kn] * nt * nt),
        _matrix_line("p3", "pbShearStiffness", [ks] * nt * nt),
        _matrix_line("p4", "pbTensileStrength", full(sm["sigma"])),
        _matrix_line("p5", "pbTensileStrengthSD", full(sm["sigma_sd"])),
        _matrix_line("p6", "pbShearStrength", full(sm["tau"])),
        _matrix_line("p7", "pbShearStrengthSD", full(sm["tau_sd"])),
        _matrix_line("p8", "pbBondable", [1.0 if (a < ntypes_part and b < ntypes_part) else 0.0
                                         for a in range(nt) for b in range(nt)]),
    ]
    if ageing:
        lines += [_matrix_line("p9", "pbDegradation", [2.0] * nt * nt),
                  _matrix_line("p10", "pbBeta1", [ageing["beta1"]] * nt * nt),
                  _matrix_line("p11", "pbBeta2", [ageing["beta2"]] * nt * nt),
                  _matrix_line("p12", "pbBeta3", [ageing["beta3"]] * nt * nt)]
    return "\n".join(lines) + "\n"


def header(ntypes: int, mat: Material, dt: float, skin: float, bonded: bool, data="specimen.data",
           friction=None, wall=True) -> str:
    mu = mat.friction if friction is None else friction
    nt = ntypes
    e = " ".join([f"{mat.young:.10g}"] * nt)
    p = " ".join([f"{mat.poisson:.10g}"] * nt)
    rest = " ".join([f"{mat.restitution:.10g}"] * nt * nt)
    npart = nt - 1 if wall else nt      # the last type is the (frictionless) wall type
    fr = " ".join([(f"{mu:.10g}" if (a < npart and b < npart) else "0.0")
                   for a in range(nt) for b in range(nt)])
    coh = " cohesion parallel/bond" if bonded else ""
    return f"""{granular_preamble()}processors * 1 *
read_data {data}
neighbor {skin:.10g} bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype {e}
fix m2 all property/global poissonsRatio peratomtype {p}
fix m3 all property/global coefficientRestitution peratomtypepair {nt} {rest}
fix m4 all property/global coefficientFriction peratomtypepair {nt} {fr}
""", f"""pair_style gran model hertz tangential history{coh}
pair_coeff * *
timestep {dt:.10g}
fix integr all nve/sphere
"""


def time_step(asm: C.Assembly, mat: Material, density: float, frac=0.1) -> float:
    rmin = float(asm.r.min())
    m = density * 4.0 / 3.0 * math.pi * rmin ** 3
    d_mean = 2.0 * float(asm.r.mean())
    kb = mat.pb_modulus / d_mean * math.pi * (mat.pb_lambda * rmin) ** 2
    G = mat.young / (2 * (1 + mat.poisson))
    tr = math.pi * rmin * math.sqrt(density / G) / (0.1631 * mat.poisson + 0.8766)
    return frac * min(math.sqrt(m / kb), tr)


def _wall_lines(walls, wall_type):
    lines = [f"fix {w} all mesh/surface/stress file {w}.stl type {wall_type}" for w in walls]
    lines.append(f"fix walls all wall/gran model hertz tangential history mesh n_meshes {len(walls)} "
                 f"meshes {' '.join(walls)}")
    return "\n".join(lines) + "\n"


# ----------------------------------------------------------------------------- compaction
def asm_aspect(asm):
    xlo, xhi, zlo, zhi = asm.box
    return (zhi - zlo) / (xhi - xlo)


def compaction_deck(asm: C.Assembly, mat: Material, sigma0: float, steps: int, mass_scale=1e4,
                    vmax=0.5, friction=0.0) -> tuple[str, float]:
    nt = asm.ntypes + 1
    rho = mat.density * mass_scale
    dt = time_step(asm, mat, rho, 0.15)
    t = asm.thickness
    head, pair = header(nt, mat, dt, 0.4 * asm.r.min(), bonded=False, friction=friction)
    walls = ["xlo", "xhi", "zlo", "zhi"]
    idx = {w: N_OUT * k for k, w in enumerate(walls)}
    deck = head + pair + f"set group all density {rho:.10g}\n" + _wall_lines(walls, nt)
    deck += f"""variable Lx equal f_svx[{N_OUT + 5}]-f_svx[5]
variable Lz equal f_svz[{N_OUT + 5}]-f_svz[5]
variable Ax equal v_Lz*{t:.10g}
variable Az equal v_Lx*{t:.10g}
fix svx all servo/wall/stress """ + " ".join(
        f"wall {w} axis {AXES[w]} target {sigma0:.10g} area v_Ax" for w in walls[:2]) + \
        f""" vmax {vmax * asm_aspect(asm) ** -0.5:.10g}
fix svz all servo/wall/stress """ + " ".join(
        f"wall {w} axis {AXES[w]} target {sigma0:.10g} area v_Az" for w in walls[2:]) + \
        f""" vmax {vmax * asm_aspect(asm) ** 0.5:.10g}
variable xlo equal f_svx[5]
variable xhi equal f_svx[{N_OUT + 5}]
variable zlo equal f_svz[5]
variable zhi equal f_svz[{N_OUT + 5}]
variable s1 equal f_svx[1]
variable s3 equal f_svz[1]
variable ymax equal bound(all,ymax)
thermo_style custom step atoms ke v_Lx v_Lz v_s1 v_s3 v_ymax
thermo 1000
run {steps}
print "${{xlo}} ${{xhi}} ${{zlo}} ${{zhi}} ${{s1}} ${{s3}} ${{ymax}}" file compacted.txt screen no
set group all density {mat.density:.10g}
dump d all custom 1 dump.compacted id type x y z radius
dump_modify d format "%d %d %.15g %.15g %.15g %.15g"
run 0
"""
    return deck, dt


def compact(asm, mat, sigma0, workdir, steps=8000, np_=1, **kw):
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    C.write_data(asm, workdir / "specimen.data", mat.density * 1e4, ntypes=asm.ntypes + 1)
    write_walls(workdir, asm.box, 2.0 * asm.r.max())
    deck, dt = compaction_deck(asm, mat, sigma0, steps, **kw)
    res = run_liggghts(deck, workdir, np=np_)
    xlo, xhi, zlo, zhi, s1, s3, ymax = [float(v) for v in (workdir / "compacted.txt").read_text().split()]
    packed = C.from_dump(workdir / "dump.compacted", box=(xlo, xhi, zlo, zhi))
    packed.meta.update(sigma_x=s1, sigma_z=s3, ymax=ymax, compaction_wall_s=res.wall_s)
    return packed


# ----------------------------------------------------------------------------- biaxial test
def biaxial_deck(asm: C.Assembly, mat: Material, sigma3: float, intra: dict, inter: dict, clustered: bool,
                 gap: float, strain_rate: float, eps_max: float, chunk: int, iso_steps: int,
                 seed: int = 4711, dump_every: int | None = None, allow_weak_intra=False,
                 vmax_servo=0.2, dt_frac=0.1) -> tuple[str, float]:
    ntp = asm.ntypes
    nt = ntp + 1
    dt = time_step(asm, mat, mat.density, dt_frac)
    t = asm.thickness
    d_mean = 2 * float(asm.r.mean())
    xlo, xhi, zlo, zhi = asm.box
    W0, H0 = xhi - xlo, zhi - zlo
    walls = ["zlo", "zhi"] + (["xlo", "xhi"] if sigma3 > 0 else [])
    head, pair = header(nt, mat, dt, 0.4 * asm.r.min(), bonded=True)
    deck = head + bond_block(ntp, mat, d_mean, intra, inter, clustered, allow_weak_intra) + pair
    deck += _wall_lines(walls, nt)
    deck += f"fix pb all parallel/bond seed {seed} gap {gap:.10g} file cracks.txt\n"
    v = strain_rate * H0        # total closing velocity of the two platens
    n_chunks = int(math.ceil(eps_max / (strain_rate * dt * chunk)))
    if sigma3 > 0:
        deck += f"""variable sig3 equal {sigma3:.10g}
variable Lzs equal f_sz[{N_OUT + 5}]-f_sz[5]
variable Lxs equal f_sx[{N_OUT + 5}]-f_sx[5]
variable Ax equal v_Lzs*{t:.10g}
variable Az equal v_Lxs*{t:.10g}
fix sx all servo/wall/stress wall xlo axis 1 0 0 target v_sig3 area v_Ax wall xhi axis -1 0 0 target v_sig3 area v_Ax vmax {vmax_servo:.10g}
fix sz all servo/wall/stress wall zlo axis 0 0 1 target v_sig3 area v_Az wall zhi axis 0 0 -1 target v_sig3 area v_Az vmax {vmax_servo:.10g}
thermo_style custom step ke f_sx[1] f_sz[1] f_pb[3] f_pb[6]
thermo 2000
run {iso_steps}
variable W1 equal ${{Lxs}}
variable H1 equal ${{Lzs}}
variable zlo1 equal f_sz[5]
variable zhi1 equal f_sz[{N_OUT + 5}]
variable zlo0 equal ${{zlo1}}
variable zhi0 equal ${{zhi1}}
unfix sz
variable Lx equal f_sx[{N_OUT + 5}]-f_sx[5]
variable s3m equal 0.5*(f_sx[1]+f_sx[{N_OUT + 1}])
"""
    else:
        deck += f"""variable W1 equal {W0:.10g}
variable H1 equal {H0:.10g}
variable zlo0 equal {zlo:.10g}
variable zhi0 equal {zhi:.10g}
variable Lx equal {W0:.10g}
variable s3m equal 0.0
thermo_style custom step ke f_pb[3] f_pb[6]
thermo 2000
run {iso_steps}
"""
    deck += f"""variable vz equal {0.5 * v:.10g}
fix mvlo all move/mesh mesh zlo linear 0 0 ${{vz}}
fix mvhi all move/mesh mesh zhi linear 0 0 -${{vz}}
variable t0 equal time
variable tl0 equal ${{t0}}
variable dz equal {v:.10g}*(time-${{tl0}})
variable epsa equal v_dz/${{H1}}
variable Lzs equal ${{H1}}-v_dz
variable epsl equal (v_Lx-${{W1}})/${{W1}}
variable s1 equal 0.5*(-f_zlo[3]+f_zhi[3])/(v_Lx*{t:.10g})
variable sd equal v_s1-v_s3m
variable st equal step
variable nbt equal f_pb[1]
variable nbs equal f_pb[2]
variable nbi equal f_pb[3]
variable ymax equal bound(all,ymax)
fix out all print {max(chunk // 10, 1)} "${{st}} ${{epsa}} ${{epsl}} ${{s1}} ${{s3m}} ${{nbt}} ${{nbs}} ${{nbi}} ${{ymax}}" file biax.print screen no title "# step eps_a eps_lat sigma1_Pa sigma3_Pa n_tensile n_shear n_intact ymax_m"
dump d all custom {dump_every or chunk} dump.biax id type x z
dump_modify d format "%d %d %.12g %.12g"
thermo_style custom step ke v_epsa v_s1 v_s3m f_pb[1] f_pb[2] f_pb[3]
variable pk equal 0.0
variable c loop {n_chunks}
label loading
run {chunk}
if "${{sd}} > ${{pk}}" then "variable pk equal ${{sd}}"
variable thr equal 0.6*${{pk}}
if "${{sd}} < ${{thr}}" then "jump SELF done"
next c
jump SELF loading
label done
print "biaxial: W1=${{W1}} H1=${{H1}} peak_dev=${{pk}}"
"""
    return deck, dt


def _cluster_of(asm):
    return asm.cluster


def run_biaxial(asm, mat, sigma3, intra, inter, clustered, workdir, gap, strain_rate=2.0,
                eps_max=0.03, chunk=2000, iso_steps=4000, np_=1, allow_weak_intra=False, seed=4711,
                dt_frac=0.1):
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    C.write_data(asm, workdir / "specimen.data", mat.density, ntypes=asm.ntypes + 1)
    write_walls(workdir, asm.box, 2.0 * asm.r.max())
    deck, dt = biaxial_deck(asm, mat, sigma3, intra, inter, clustered, gap, strain_rate, eps_max,
                            chunk, iso_steps, seed=seed, allow_weak_intra=allow_weak_intra,
                            dt_frac=dt_frac)
    res = run_liggghts(deck, workdir, np=np_)
    out = analyse_biaxial(workdir, asm)
    out.update(sigma3=sigma3, dt=dt, wall_s=res.wall_s, clustered=clustered, np=np_)
    (workdir / "result.json").write_text(json.dumps(out, indent=1))
    return out


# ----------------------------------------------------------------------------- analysis
def read_print(path):
    rows = [[float(v) for v in ln.split()] for ln in Path(path).read_text().splitlines()
            if ln.strip() and not ln.startswith("#")]
    return np.array(rows)


def read_frames(path):
    """All frames of `dump custom ... id type x z`: list of (step, array sorted by id)."""
    frames, lines = [], Path(path).read_text().splitlines()
    k = 0
    while k < len(lines):
        if lines[k].startswith("ITEM: TIMESTEP"):
            step = int(lines[k + 1])
            n = int(lines[k + 3])
            cols = lines[k + 8].split()[2:]
            a = np.array([[float(v) for v in ln.split()] for ln in lines[k + 9:k + 9 + n]])
            a = a[np.argsort(a[:, 0])]
            frames.append((step, a, cols))
            k += 9 + n
        else:
            k += 1
    return frames


def elastic_props(eps_a, eps_l, sd):
    """E (secant slope of the deviator between 10 % and 50 % of the peak) and nu
    (eps_lat/eps_a over the same range)."""
    ip = int(np.argmax(sd))
    peak = float(sd[ip])
    sel = (sd[:ip + 1] >= 0.1 * peak) & (sd[:ip + 1] <= 0.5 * peak)
    if sel.sum() < 3:
        sel = np.zeros(ip + 1, bool)
        sel[:max(ip, 2)] = True
    A = np.polyfit(eps_a[:ip + 1][sel], sd[:ip + 1][sel], 1)
    B = np.polyfit(eps_a[:ip + 1][sel], eps_l[:ip + 1][sel], 1)
    return float(A[0]), float(B[0]), peak, float(eps_a[ip]), ip


def displacement_gradient(x0, z0, u, w, radius):
    """Least-squares displacement gradient of each particle over its neighbours within `radius`;
    returns the equivalent shear strain gamma = sqrt((exx-ezz)^2 + (exz+ezx)^2) per particle."""
    P = np.column_stack([x0, z0])
    tree = cKDTree(P)
    gam = np.zeros(len(x0))
    for i, nb in enumerate(tree.query_ball_point(P, radius)):
        if len(nb) < 4:
            continue
        dx = P[nb] - P[i]
        A = np.column_stack([np.ones(len(nb)), dx])
        cu, *_ = np.linalg.lstsq(A, u[nb], rcond=None)
        cw, *_ = np.linalg.lstsq(A, w[nb], rcond=None)
        exx, exz, ezx, ezz = cu[1], cu[2], cw[1], cw[2]
        gam[i] = math.hypot(exx - ezz, exz + ezx)
    return gam


def localization(f0, f1, d_mean, top=0.15):
    """Localisation of the displacement increment between frames f0 and f1 (arrays id type x z).
    Returns share (fraction of sum(gamma) carried by the top 15 % of particles; ~0.15-0.3 for a
    homogeneous field, -> 1 for a thin band), aspect (sqrt of the eigenvalue ratio of the band
    particles' position covariance: a straight band is long and thin), length (extent of the
    band along its axis / specimen width) and the band angle from the horizontal [deg]."""
    a0, a1 = f0[1], f1[1]
    ids = np.intersect1d(a0[:, 0], a1[:, 0])
    a0 = a0[np.isin(a0[:, 0], ids)]
    a1 = a1[np.isin(a1[:, 0], ids)]
    x0, z0 = a0[:, 2], a0[:, 3]
    u, w = a1[:, 2] - x0, a1[:, 3] - z0
    gam = displacement_gradient(x0, z0, u, w, 2.5 * d_mean)
    k = max(int(top * len(gam)), 3)
    idx = np.argsort(gam)[::-1][:k]
    share = float(gam[idx].sum() / max(gam.sum(), 1e-300))
    P = np.column_stack([x0[idx], z0[idx]])
    cov = np.cov(P.T)
    ev, evec = np.linalg.eigh(cov)
    aspect = float(math.sqrt(ev[1] / max(ev[0], 1e-300)))
    axis = evec[:, 1]
    proj = (P - P.mean(0)) @ axis
    W = x0.max() - x0.min()
    length = float((np.percentile(proj, 95) - np.percentile(proj, 5)) / W)
    angle = float(abs(math.degrees(math.atan2(axis[1], axis[0]))))
    angle = 180 - angle if angle > 90 else angle
    return {"share_top15": share, "band_aspect": aspect, "band_length_over_W": length,
            "band_angle_deg": angle, "gamma_mean": float(gam.mean())}


LOCALIZED_SHARE = 0.45      # thresholds of the shear-band decision (see seed002.md)
LOCALIZED_ASPECT = 2.5


def analyse_biaxial(workdir, asm):
    workdir = Path(workdir)
    a = read_print(workdir / "biax.print")
    step, epsa, epsl, s1, s3, nt, ns, ni, ymax = a.T
    sd = s1 - s3
    E, nu, peak, eps_peak, ip = elastic_props(epsa, epsl, sd)
    out = {"E_Pa": E, "nu": nu, "peak_dev_Pa": peak, "sigma1_peak_Pa": float(s1[ip]),
           "eps_a_peak": eps_peak, "sigma3_meas_Pa": float(np.mean(s3[: ip + 1])),
           "n_tensile": int(nt[-1]), "n_shear": int(ns[-1]), "n_intact_end": int(ni[-1]),
           "ymax_m": float(np.abs(ymax).max()), "n_particles": asm.n}
    frames = read_frames(workdir / "dump.biax")
    if len(frames) >= 3:
        d_mean = 2 * float(asm.r.mean())
        # frame at the peak, and the last one (post-peak)
        step_pk = step[ip]
        k_pk = int(np.argmin([abs(f[0] - step_pk) for f in frames]))
        k_pk = min(max(k_pk, 1), len(frames) - 2)
        out["loc_postpeak"] = localization(frames[k_pk], frames[-1], d_mean)
        out["loc_total"] = localization(frames[0], frames[-1], d_mean)
        L = out["loc_postpeak"]
        out["shear_band"] = bool(L["share_top15"] >= LOCALIZED_SHARE and L["band_aspect"] >= LOCALIZED_ASPECT)
    # crack log: intra/inter classification
    cl = asm.cluster
    rec = [ln.split() for ln in (workdir / "cracks.txt").read_text().splitlines()
           if ln.strip() and not ln.startswith("#")]
    intra = [r for r in rec if cl[int(r[6]) - 1] == cl[int(r[7]) - 1]]
    out["n_breaks"] = len(rec)
    out["n_intra_breaks"] = len(intra)
    return out


# ----------------------------------------------------------------------------- seed 002 driver
SEED002 = {   # Table 1 and paragraphs 7-9 (validation/data/sedrock_*.csv)
    "1U-1": {"E_b": 23.5e9, "sigma_inter": 18e6, "cluster": 3},
    "5U-3": {"E_b": 13.5e9, "sigma_inter": 10.45e6, "cluster": 2},
    "5U-4": {"E_b": 23.5e9, "sigma_inter": 10.5e6, "cluster": 3},
    "5U-6": {"E_b": 22.0e9, "sigma_inter": 12.5e6, "cluster": 2},
}
INTRA_STRENGTH = 650e6          # seed 002 paragraph 8
SHEAR_NORMAL_RATIO = 8.0        # seed 002 paragraph 8 (inter-cluster bonds)


def rock_specimen(workdir, n=760, seed=1, sigma0=1e6, steps=60000, mat=None):
    """Compacted monolayer packing for seed 002 (2.54 x 5.08 cm, d 1-1.66 mm, truncated normal
    sizes mean 1.33 mm, SD 0.165 mm); cached in workdir/packed.json."""
    workdir = Path(workdir)
    cache = workdir / "packed.json"
    if cache.exists():
        d = json.loads(cache.read_text())
        return C.Assembly(np.array(d["x"]), np.array(d["z"]), np.array(d["r"]), np.arange(len(d["r"])),
                          np.ones(len(d["r"]), dtype=int), tuple(d["box"]), meta=d["meta"])
    mat = mat or Material()
    a = C.rsa_discs(n, 1e-3, 1.66e-3, 0.0254, 0.0508, seed=seed)
    p = compact(a, mat, sigma0, workdir, steps=steps)
    cache.write_text(json.dumps({"x": p.x.tolist(), "z": p.z.tolist(), "r": p.r.tolist(),
                                 "box": list(p.box), "meta": p.meta}))
    return p


def strengths(sigma_inter, ratio=SHEAR_NORMAL_RATIO, intra=INTRA_STRENGTH, sd_frac=0.0):
    inter = {"sigma": sigma_inter, "sigma_sd": sd_frac * sigma_inter,
             "tau": ratio * sigma_inter, "tau_sd": sd_frac * ratio * sigma_inter}
    intra_d = {"sigma": intra, "sigma_sd": 0.0, "tau": intra, "tau_sd": 0.0}
    return intra_d, inter


def bond_count_deck(asm: C.Assembly, mat: Material, gap: float, intra_only: bool, seed=4711) -> str:
    """Read the data file, create the bonds (intra-cluster pairs only when intra_only: the
    off-diagonal type pairs are made unbondable), run 1 step, print the number created."""
    ntp = asm.ntypes
    nt = ntp
    dt = time_step(asm, mat, mat.density, 0.1)
    intra, inter = strengths(10e6)
    head, pair = header(nt, mat, dt, 0.4 * asm.r.min(), bonded=True, wall=False)
    blk = bond_block(ntp, mat, 2 * float(asm.r.mean()), intra, inter, ntp > 1, wall_type=False)
    if intra_only:
        vals = [1.0 if (a == b and a < ntp) else 0.0 for a in range(nt) for b in range(nt)]
        blk = "\n".join(ln if " pbBondable " not in ln else _matrix_line("p8", "pbBondable", vals)
                        for ln in blk.splitlines()) + "\n"
    return head + blk + pair + f"""fix pb all parallel/bond seed {seed} gap {gap:.10g}
variable nb equal f_pb[6]
run 1
print "bonds_created ${{nb}}"
"""


def count_bonds(asm, mat, gap, intra_only, workdir, np_=1):
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    C.write_data(asm, workdir / "specimen.data", mat.density, ntypes=asm.ntypes)
    res = run_liggghts(bond_count_deck(asm, mat, gap, intra_only), workdir, np=np_)
    for ln in res.log.read_text().splitlines():
        if ln.startswith("bonds_created"):
            return int(float(ln.split()[1]))
    raise RuntimeError(f"no bonds_created line in {res.log}")


def envelope_slope(results):
    """Least-squares slope and intercept of sigma1_peak vs sigma3 (Pa/Pa, Pa)."""
    s3 = np.array([r["sigma3"] for r in results])
    s1 = np.array([r["sigma1_peak_Pa"] for r in results])
    if len(s3) < 2:
        return float("nan"), float("nan")
    k, c = np.polyfit(s3, s1, 1)
    return float(k), float(c)


def seed002_sweep(out_root="runs/seed002", sigma3s=(0.0, 2.5e6, 5e6), cases=None, core="5U-4",
                  np_=1, log=print):
    """Runs the seed-002 CI matrix: clustered (Table 1 cluster size) and unclustered, ratio 8 and
    1, at the confining stresses; writes out_root/summary.json."""
    out_root = Path(out_root)
    p = rock_specimen(out_root / "packing")
    gap = 1e-3 * 2 * float(p.r.mean())
    row = SEED002[core]
    mat = Material(young=row["E_b"], pb_modulus=row["E_b"])
    cases = cases or [("clustered", row["cluster"], 8.0), ("unclustered", 1, 8.0),
                      ("unclustered_r1", 1, 1.0)]
    summary = {"core": core, "packing": p.meta, "box": list(p.box), "n": p.n, "gap": gap, "cases": {}}
    for name, size, ratio in cases:
        asm = C.cluster_packing(p, size, seed=11, gap=gap)
        intra, inter = strengths(row["sigma_inter"], ratio)
        res = []
        for s3 in sigma3s:
            if name.endswith("_r1") and s3 > 0:
                continue
            wd = out_root / f"{name}_s3_{s3 / 1e6:g}MPa"
            r = run_biaxial(asm, mat, s3, intra, inter, size > 1, wd, gap, np_=np_)
            log(f"{name} s3={s3 / 1e6:g} MPa: peak dev {r['peak_dev_Pa'] / 1e6:.3f} MPa, E {r['E_Pa'] / 1e9:.3f} GPa, "
                f"nu {r['nu']:.3f}, band {r.get('shear_band')}, {r['wall_s']:.1f} s")
            res.append(r)
        k, c = envelope_slope(res)
        summary["cases"][name] = {"cluster_size": size, "ratio": ratio, "cluster_meta": asm.meta,
                                  "results": res, "envelope_slope": k, "envelope_intercept_Pa": c}
    (out_root / "summary.json").write_text(json.dumps(summary, indent=1))
    return summary


# ----------------------------------------------------------------------------- seed 004 creep
SEED004 = {   # Table I, section II (validation/data/rockfill_creep_parameters.csv)
    "density": 2230.0, "contact_modulus": 4.0e9, "kratio": 0.4, "friction": 0.3,
    "pb_lambda": 1.0, "pb_modulus": 4.0e9, "pb_kratio": 0.4,
    "sigma": 10e6, "sigma_sd": 3e6, "tau": 10e6, "tau_sd": 3e6,
    "beta1": 0.4, "beta2": 40.0, "beta3": 5e-11, "creep_step_s": 100.0,
    "d_min": 6.82e-3, "d_max": 11.18e-3, "d_mean": 9.18e-3, "porosity": 0.3,
}


def oedometer_creep_deck(asm, sigma_v, sigma_prep=1e5, prep_steps=20000, load_steps=10000,
                         n_increments=100, relax_steps=200, mass_scale=1e4, seed=4711,
                         vmax=0.2) -> tuple[str, float]:
    """Seed 004 1D compression creep: bonds inside the aggregates, isotropic servo compaction to
    sigma_prep (4 walls), lateral + bottom walls then fixed, top platen servo to sigma_v, then
    n_increments creep increments of creep_step_s (bond ageing, Eq 1), each followed by
    relax_steps mechanical steps at constant sigma_v. creep.print: one line per increment."""
    P = SEED004
    mat = Material(young=P["contact_modulus"], poisson=0.25, friction=P["friction"], restitution=0.3,
                   density=P["density"], pb_modulus=P["pb_modulus"], pb_kratio=P["pb_kratio"],
                   pb_lambda=P["pb_lambda"])
    rho = P["density"] * mass_scale
    dt = time_step(asm, mat, rho, 0.1)
    t = asm.thickness
    intra = {"sigma": P["sigma"], "sigma_sd": P["sigma_sd"], "tau": P["tau"], "tau_sd": P["tau_sd"]}
    head, pair = header(2, mat, dt, 0.4 * asm.r.min(), bonded=True)
    deck = head + bond_block(1, mat, 2 * float(asm.r.mean()), intra, intra, False,
                             ageing={k: P[k] for k in ("beta1", "beta2", "beta3")}) + pair
    deck += f"set group all density {rho:.10g}\n" + _wall_lines(["xlo", "xhi", "zlo", "zhi"], 2)
    gap = 1e-3 * 2 * float(asm.r.mean())
    N = relax_steps
    deck += f"""variable cdt equal {P['creep_step_s']:.10g}*v_creep_on*((step%{N})==0)
variable creep_on equal 0
fix pb all parallel/bond seed {seed} gap {gap:.10g} creep_dt v_cdt file cracks.txt
variable Lx equal f_sx[{N_OUT + 5}]-f_sx[5]
variable Lz equal f_sz[{N_OUT + 5}]-f_sz[5]
variable Ax equal v_Lz*{t:.10g}
variable Az equal v_Lx*{t:.10g}
variable sp equal {sigma_prep:.10g}
fix sx all servo/wall/stress wall xlo axis 1 0 0 target v_sp area v_Ax wall xhi axis -1 0 0 target v_sp area v_Ax vmax {vmax:.10g}
fix sz all servo/wall/stress wall zlo axis 0 0 1 target v_sp area v_Az wall zhi axis 0 0 -1 target v_sp area v_Az vmax {vmax:.10g}
variable ymax equal bound(all,ymax)
thermo_style custom step ke v_Lx v_Lz f_sx[1] f_sz[1] f_pb[1] f_pb[2] f_pb[3] f_pb[6] v_ymax
thermo 5000
run {prep_steps}
variable Lx0 equal ${{Lx}}
variable Lz0 equal ${{Lz}}
variable ztop equal f_sz[{N_OUT + 5}]
print "prep Lx ${{Lx0}} Lz ${{Lz0}}" file prep.txt screen no
variable z0 equal ${{ztop}}
thermo_style custom step ke
unfix sx
unfix sz
variable sv equal {sigma_v:.10g}
variable Ax2 equal {0.0}+${{Lx0}}*{t:.10g}
fix st all servo/wall/stress wall zhi axis 0 0 -1 target v_sv area v_Ax2 vmax {vmax:.10g}
variable disp equal ${{z0}}-f_st[5]
variable sig equal f_st[1]
variable ct equal f_pb[4]
variable nb equal f_pb[1]+f_pb[2]
variable ni equal f_pb[3]
thermo_style custom step ke v_disp v_sig f_pb[1] f_pb[2] f_pb[3] f_pb[4] v_ymax
run {load_steps}
variable zc equal f_st[5]
variable zc0 equal ${{zc}}
variable dcreep equal ${{zc0}}-f_st[5]
variable nb0 equal ${{nb}}
print "loaded disp_load ${{disp}} sigma ${{sig}} breaks ${{nb}} intact ${{ni}}" append prep.txt screen no
variable creep_on equal 1
fix out all print {N} "${{ct}} ${{dcreep}} ${{disp}} ${{sig}} ${{nb}} ${{ni}}" file creep.print screen no title "# creep_time_s creep_disp_m total_disp_m sigma_v_Pa breaks intact"
run {n_increments * N}
"""
    return deck, dt


def run_oedometer(asm, sigma_v, workdir, np_=1, **kw):
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    C.write_data(asm, workdir / "specimen.data", SEED004["density"], ntypes=2)
    write_walls(workdir, asm.box, 2.0 * asm.r.max())
    deck, dt = oedometer_creep_deck(asm, sigma_v, **kw)
    res = run_liggghts(deck, workdir, np=np_)
    a = read_print(workdir / "creep.print")
    prep = (workdir / "prep.txt").read_text().split()
    Lx0, Lz0 = float(prep[2]), float(prep[4])
    outline = asm.meta["outline_area_m2"]
    rec = [ln.split() for ln in (workdir / "cracks.txt").read_text().splitlines()
           if ln.strip() and not ln.startswith("#")]
    agg_cracked = len({asm.cluster[int(r[6]) - 1] for r in rec})
    return {"sigma_v": sigma_v, "creep_time_s": a[:, 0].tolist(), "creep_disp_m": a[:, 1].tolist(),
            "sigma_meas_Pa": a[:, 3].tolist(), "breaks": a[:, 4].tolist(),
            "creep_disp_end_m": float(a[-1, 1]), "breaks_total": int(a[-1, 4]),
            "breaks_creep": int(a[-1, 4] - a[0, 4]), "aggregates_cracked": agg_cracked,
            "n_aggregates": asm.meta["n_aggregates"], "porosity_outline_prep": 1 - outline / (Lx0 * Lz0),
            "Lx0_m": Lx0, "Lz0_m": Lz0, "dt": dt, "wall_s": res.wall_s}


def seed004_sweep(out_root="runs/seed004", stresses=(4e5, 6e5, 8e5, 1.0e6, 1.14e6), seeds=(101, 202),
                  shapes=("angular", "rounded"), side=0.06, d_sub=1.6e-3, np_=1, log=print, **kw):
    """CI matrix of seed 004 1D compression creep: per shape and seed one specimen per stress."""
    P = SEED004
    out_root = Path(out_root)
    out_root.mkdir(parents=True, exist_ok=True)
    summary = {"side_m": side, "d_sub_m": d_sub, "runs": []}
    for shape in shapes:
        for sd in seeds:
            asm = C.aggregate_specimen(shape, sd, P["d_min"], P["d_max"], P["d_mean"], d_sub, side=side,
                                       porosity=P["porosity"])
            for s in stresses:
                wd = out_root / f"{shape}_seed{sd}_{s / 1e3:g}kPa"
                r = run_oedometer(asm, s, wd, np_=np_, **kw)
                r.update(shape=shape, seed=sd, n_particles=asm.n)
                log(f"{shape} seed {sd} {s / 1e3:g} kPa: creep disp {r['creep_disp_end_m'] * 1e3:.4f} mm, "
                    f"breaks {r['breaks_creep']} (total {r['breaks_total']}), "
                    f"porosity {r['porosity_outline_prep']:.3f}, {r['wall_s']:.0f} s")
                summary["runs"].append(r)
                (out_root / "summary.json").write_text(json.dumps(summary, indent=1))
    return summary


# ----------------------------------------------------------------------------- calibration
def calibrate002(packing, targets: dict, start: dict, workdir, sigma3=5e6, max_iter=5, tol=0.05,
                 cluster_size=3, np_=1, log=print):
    """Iterate micro-parameters to macro targets (any of E_Pa, nu, ucs_Pa, slope).

    Algorithm (documented in validation/results/seed002.md): each iteration runs an unconfined
    test (UCS, E) and one confined test at sigma3 (nu from the lateral servo walls, envelope
    slope from the two peaks), then updates, in log space, the micro-parameter that controls each
    macro-property nearly proportionally (seed 002 Figure 1 / paragraph 10):
      E_b   <- E_b * (E_t / E)                  (bond + contact modulus, one value)
      sigma <- sigma * (UCS_t / UCS)            (inter-cluster normal strength; shear = ratio x)
      kratio<- kratio * (nu / nu_t)             (bond ks/kn; nu falls as ks/kn rises)
      mu    <- mu * (slope_t - 1)/(slope - 1)   (particle friction, clipped to [0.05, 1.5])
    Converged when every targeted property is within tol (relative). The record (every
    iteration's micro- and macro-parameters) goes to workdir/calibration.json."""
    workdir = Path(workdir)
    gap = 1e-3 * 2 * float(packing.r.mean())
    asm = C.cluster_packing(packing, cluster_size, seed=11, gap=gap)
    p = dict(start)
    record = []
    for it in range(max_iter):
        mat = Material(young=p["E_b"], pb_modulus=p["E_b"], pb_kratio=p["kratio"], friction=p["mu"])
        intra, inter = strengths(p["sigma"], p.get("ratio", SHEAR_NORMAL_RATIO))
        r0 = run_biaxial(asm, mat, 0.0, intra, inter, cluster_size > 1, workdir / f"it{it}_ucs", gap, np_=np_)
        r1 = run_biaxial(asm, mat, sigma3, intra, inter, cluster_size > 1, workdir / f"it{it}_s3", gap, np_=np_)
        macro = {"E_Pa": r0["E_Pa"], "nu": r1["nu"], "ucs_Pa": r0["sigma1_peak_Pa"],
                 "slope": envelope_slope([r0, r1])[0]}
        err = {k: macro[k] / targets[k] - 1 for k in targets}
        record.append({"iteration": it, "micro": dict(p), "macro": macro, "rel_error": err})
        log(f"calibrate it {it}: micro {p} macro {macro} err {err}")
        (workdir / "calibration.json").write_text(json.dumps({"targets": targets, "record": record}, indent=1))
        if all(abs(e) <= tol for e in err.values()):
            break
        if "E_Pa" in targets:
            p["E_b"] *= targets["E_Pa"] / macro["E_Pa"]
        if "ucs_Pa" in targets:
            p["sigma"] *= targets["ucs_Pa"] / macro["ucs_Pa"]
        if "nu" in targets and macro["nu"] > 0:
            p["kratio"] *= macro["nu"] / targets["nu"]
        if "slope" in targets and macro["slope"] > 1:
            p["mu"] = float(np.clip(p["mu"] * (targets["slope"] - 1) / (macro["slope"] - 1), 0.05, 1.5))
    return record
