"""Bonded-particle lab tests on the monolayer specimens of tools.clusters (seeds 002 and 004).

Seed 004 (creep of rockfill aggregates): Jinja2 templates templates/aggregate_oedometer.in.j2
(compaction, 1D loading, creep clock) and templates/aggregate_direct_shear.in.j2, rendered by
tools.deck into the run folder with the specimen's geometry (aggregate_overrides); the data file
(and the shear-box plates) come from tools.clusters / write_shear_box_meshes. Both decks hold an
equilibrium criterion (stress error, unbalanced-force ratio, wall speed) before fix creep/clock
starts. Drivers: prep_aggregates, run_oedometer, run_direct_shear, seed004_sweep,
seed004_shear_sweep, seed004_results.

Seed 002 (biaxial tests): templates/rock_compaction.in.j2 (specimen preparation) and
templates/clustered_biaxial.in.j2 (the test), rendered by tools.deck into the run folder with the
specimen's geometry (compaction_overrides, biaxial_overrides); the data file always comes from
tools.clusters. CI scale: 760 discs (rock_specimen); paper scale: 1000 discs, ~22 across
(PAPER_SPECIMEN, paper_packing).

Pipeline, seed 002 (biaxial/"triaxial" compression of a bonded rock specimen, PFC2D stand-in):

1. ``rsa_discs`` (RSA at area fraction 0.5) -> ``compact`` (rock_compaction): four mesh walls
   (x, z), fix servo/wall/stress to ``sigma0`` with friction 0 and mass scaling -> dump of the
   packing and the wall positions (``compacted.txt``).
2. ``tools.clusters.cluster_packing`` (size 1 = unclustered) on that packing -> data file with
   one atom type per cluster colour (+1 wall type).
3. ``run_biaxial`` (clustered_biaxial): bonds created at the first step between all pairs within
   ``gap`` (intra: same type, inter: different types, ``strength_matrices``), lateral walls
   servo-controlled at the confining stress sigma3 (none for sigma3 = 0: unconfined), then the
   platens move at a constant velocity (strain control) while the lateral servo holds sigma3.
   ``biax.print``: eps_a, eps_lat, sigma1, sigma3, bond counts; ``dump.biax``: positions for the
   localisation measure; ``cracks.txt``: the crack log.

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
from . import experiment as X
from .readers import read_cracks, read_frames, read_kv_lines
from .readers import read_print_array as read_print
from .runner import run_liggghts

N_OUT = 8            # entries per wall of fix servo/wall/stress
PLATE_SPAN = 1.6     # seed 002 wall plate side / specimen size (lateral plates 1.6 H, platens 1.6 W)
PLATE_YBOX = 0.55    # data-file y half-width / largest plate side: the square plates' triangles stay inside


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


# ----------------------------------------------------------------------------- compaction
def compaction_overrides(asm: C.Assembly, mat: Material, sigma0: float, steps: int, mass_scale=1e4,
                         vmax=0.5, friction=0.0) -> dict:
    """Parameters of templates/rock_compaction for one RSA assembly (one particle type)."""
    if asm.ntypes != 1:
        raise C.ClusterError(f"compaction_overrides: keyword 'asm' must have one particle type "
                             f"(an RSA assembly before clustering), got {asm.ntypes}")
    xlo, xhi, zlo, zhi = asm.box
    return {"xlo": float(xlo), "xhi": float(xhi), "zlo": float(zlo), "zhi": float(zhi),
            "thickness": float(asm.thickness),
            "dt": time_step(asm, mat, mat.density * mass_scale, 0.15), "skin": 0.4 * float(asm.r.min()),
            "contact_modulus": mat.young, "poisson": mat.poisson, "restitution": mat.restitution,
            "friction_prep": float(friction), "density": mat.density, "mass_scale": float(mass_scale),
            "sigma0": float(sigma0), "vmax": float(vmax), "steps": int(steps)}


def compaction_deck(asm: C.Assembly, mat: Material, sigma0: float, steps: int, mass_scale=1e4,
                    vmax=0.5, friction=0.0, outdir=None, scale="ci") -> tuple[Path, float]:
    """Render templates/rock_compaction into outdir; returns (deck path, time step)."""
    from .deck import render
    ov = compaction_overrides(asm, mat, sigma0, steps, mass_scale, vmax, friction)
    return render("rock_compaction", scale, ov, outdir=outdir), ov["dt"]


def compact(asm, mat, sigma0, workdir, steps=8000, np_=1, **kw):
    """Servo compaction of an RSA assembly (templates/rock_compaction, run by tools.experiment
    in workdir) -> the packed Assembly (walls' box, reached wall stresses and the wall time in meta)."""
    workdir = Path(workdir)
    xlo, xhi, zlo, zhi = asm.box
    scale = kw.pop("scale", "ci")
    ov = compaction_overrides(asm, mat, sigma0, steps, **kw)
    r = X.run("rock_compaction", scale, ov, np_, folder=workdir, inputs=lambda d: C.write_data(
        asm, d / "specimen.data", mat.density, ntypes=asm.ntypes + 1,
        ybox=PLATE_YBOX * PLATE_SPAN * max(xhi - xlo, zhi - zlo)))
    xlo, xhi, zlo, zhi, s1, s3, ymax = [float(v) for v in (workdir / "compacted.txt").read_text().split()]
    packed = C.from_dump(workdir / "dump.compacted", box=(xlo, xhi, zlo, zhi))
    packed.meta.update(sigma_x=s1, sigma_z=s3, ymax=ymax, compaction_wall_s=_wall(r))
    return packed


def _wall(r) -> float:
    """Wall time of a run (the logged one when it was served from the cache)."""
    return float(r.wall_s or r.log.get("wall_s", 0.0))


# ----------------------------------------------------------------------------- biaxial test


def biaxial_overrides(asm: C.Assembly, mat: Material, sigma3: float, intra: dict, inter: dict,
                      clustered: bool, gap: float, strain_rate: float = 2.0, eps_max: float = 0.03,
                      chunk: int = 2000, iso_steps: int = 4000, seed: int = 4711,
                      dump_every: int | None = None, allow_weak_intra=False, vmax_servo=0.2,
                      dt_frac=0.1) -> dict:
    """Parameters of templates/clustered_biaxial for one tools.clusters specimen: geometry (wall
    box, slab thickness, plate sizes), time step (time_step), bond strengths (intra/inter dicts
    of strengths(); checked by strength_matrices: intra below inter is refused unless
    allow_weak_intra) and the loading. Values in SI units."""
    C.strength_matrices(asm.ntypes, intra, inter, allow_weak_intra, clustered)   # bad input -> ClusterError
    xlo, xhi, zlo, zhi = asm.box
    return {
        "ntypes_part": int(asm.ntypes), "clustered": bool(clustered),
        "allow_weak_intra": bool(allow_weak_intra), "sigma3": float(sigma3),
        "xlo": float(xlo), "xhi": float(xhi), "zlo": float(zlo), "zhi": float(zhi),
        "thickness": float(asm.thickness), "d_mean": 2.0 * float(asm.r.mean()),
        "dt": time_step(asm, mat, mat.density, dt_frac), "gap": float(gap),
        "skin": 0.4 * float(asm.r.min()),
        "plate_lat": PLATE_SPAN * float(zhi - zlo), "plate_platen": PLATE_SPAN * float(xhi - xlo),
        "contact_modulus": mat.young, "poisson": mat.poisson, "friction": mat.friction,
        "restitution": mat.restitution, "pb_modulus": mat.pb_modulus, "pb_kratio": mat.pb_kratio,
        "pb_lambda": mat.pb_lambda,
        "sigma_intra": float(intra["sigma"]), "sigma_intra_sd": float(intra["sigma_sd"]),
        "tau_intra": float(intra["tau"]), "tau_intra_sd": float(intra["tau_sd"]),
        "sigma_inter": float(inter["sigma"]), "sigma_inter_sd": float(inter["sigma_sd"]),
        "tau_inter": float(inter["tau"]), "tau_inter_sd": float(inter["tau_sd"]),
        "seed_bonds": int(seed), "vmax_servo": float(vmax_servo), "iso_steps": int(iso_steps),
        "strain_rate": float(strain_rate), "eps_max": float(eps_max), "chunk": int(chunk),
        "print_every": max(int(chunk) // 10, 1), "dump_every": int(dump_every or chunk),
    }


def biaxial_deck(asm: C.Assembly, mat: Material, sigma3: float, intra: dict, inter: dict, clustered: bool,
                 gap: float, strain_rate: float, eps_max: float, chunk: int, iso_steps: int,
                 seed: int = 4711, dump_every: int | None = None, allow_weak_intra=False,
                 vmax_servo=0.2, dt_frac=0.1, outdir=None, scale="ci") -> tuple[Path, float]:
    """Render templates/clustered_biaxial (tools.deck.render) with biaxial_overrides into outdir
    (with its unit_plate.stl); returns (deck path, time step)."""
    from .deck import render
    ov = biaxial_overrides(asm, mat, sigma3, intra, inter, clustered, gap, strain_rate, eps_max, chunk,
                           iso_steps, seed, dump_every, allow_weak_intra, vmax_servo, dt_frac)
    return render("clustered_biaxial", scale, ov, outdir=outdir), ov["dt"]


def write_biaxial_data(asm: C.Assembly, mat: Material, workdir):
    """specimen.data of templates/clustered_biaxial: particle types = cluster colours, + 1 wall
    type; the y box holds the square wall plates (PLATE_YBOX x the largest plate side)."""
    xlo, xhi, zlo, zhi = asm.box
    yb = PLATE_YBOX * PLATE_SPAN * max(xhi - xlo, zhi - zlo)
    return C.write_data(asm, Path(workdir) / "specimen.data", mat.density, ntypes=asm.ntypes + 1, ybox=yb)


def _cluster_of(asm):
    return asm.cluster


def run_biaxial(asm, mat, sigma3, intra, inter, clustered, workdir, gap, strain_rate=2.0,
                eps_max=0.03, chunk=2000, iso_steps=4000, np_=1, allow_weak_intra=False, seed=4711,
                dt_frac=0.1, dump_every=None, scale="ci"):
    """One biaxial test (templates/clustered_biaxial, run by tools.experiment in workdir);
    returns analyse_biaxial's record (+ sigma3, dt, wall_s), also written to workdir/result.json."""
    workdir = Path(workdir)
    ov = biaxial_overrides(asm, mat, sigma3, intra, inter, clustered, gap, strain_rate, eps_max, chunk,
                           iso_steps, seed, dump_every, allow_weak_intra, dt_frac=dt_frac)
    r = X.run("clustered_biaxial", scale, ov, np_, folder=workdir,
              inputs=lambda d: write_biaxial_data(asm, mat, d))
    out = analyse_biaxial(workdir, asm)
    out.update(sigma3=sigma3, dt=ov["dt"], wall_s=_wall(r), clustered=clustered, np=np_)
    (workdir / "result.json").write_text(json.dumps(out, indent=1))
    return out


# ----------------------------------------------------------------------------- analysis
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
    out = {"share_top15": share, "band_aspect": aspect, "band_length_over_W": length,
           "band_angle_deg": angle, "gamma_mean": float(gam.mean())}
    out.update(straight_band(x0, z0, gam, d_mean))
    out.update({f"{k}_inclined": v for k, v in straight_band(x0, z0, gam, d_mean, angles=INCLINED_ANGLES).items()})
    return out


STOP_FRACTION = 0.6         # clustered_biaxial.params.toml stop_fraction (the deck's stop criterion)
LOCALIZED_SHARE = 0.45      # thresholds of the shear-band decision (see seed002.md)
LOCALIZED_ASPECT = 2.5
PLANE_ANGLE_DEG = (20.0, 75.0)  # an inclined shear plane (from the horizontal); a band steeper than
                                # 75 deg is axial splitting (parallel to sigma1), not a shear fault


BAND_WIDTH_D = 4.0      # seed 002 Figure 2: the localised zone is ~4 particles wide
BAND_ANGLES = np.arange(0.0, 180.0, 2.0)   # trial band directions [deg from the x axis]
INCLINED_ANGLES = BAND_ANGLES[((BAND_ANGLES >= PLANE_ANGLE_DEG[0]) & (BAND_ANGLES <= PLANE_ANGLE_DEG[1]))
                              | ((BAND_ANGLES >= 180 - PLANE_ANGLE_DEG[1]) & (BAND_ANGLES <= 180 - PLANE_ANGLE_DEG[0]))]
# inclined shear planes only (PLANE_ANGLE_DEG): excludes strips along the platens (end zones) and
# axial splitting


NULL_DRAWS = 5          # shuffles of the reference (no-band) excess
NULL_SEED = 2002


def straight_band(x, z, gam, d_mean, width_d=BAND_WIDTH_D, angles=BAND_ANGLES, null_draws=NULL_DRAWS):
    """Best straight band of width width_d x d_mean through the field gam (per particle at x, z):
    over the trial directions and positions (the strip slides along its normal), the strip with
    the largest excess = (its part of sum(gamma)) - (its part of the particles). Returns
    strip_excess (0 for a homogeneous field, -> 1 - strip_area for a thin through-going band),
    strip_share (the strip's part of sum(gamma)), strip_area (its part of the particles: what a
    homogeneous field would put in it), strip_index = strip_share / strip_area,
    strip_angle_deg (band direction from the horizontal, 0-90) and strip_excess_null (mean
    excess of the same gamma values on randomly shuffled positions: what no band gives for this
    field's spread of values)."""
    P = np.column_stack([x, z]) - [x.mean(), z.mean()]
    w = width_d * d_mean
    tot = max(float(gam.sum()), 1e-300)
    n = len(gam)
    best = (-2.0, 0.0, 0.0, 0.0)
    for a in np.radians(angles):
        nrm = np.array([-math.sin(a), math.cos(a)])
        q = P @ nrm
        o = np.argsort(q)
        qs, gs = q[o], np.r_[0.0, np.cumsum(gam[o])]
        hi = np.searchsorted(qs, qs + w, side="right")       # strip [q_i, q_i + w]
        idx = np.arange(n)
        excess = (gs[hi] - gs[idx]) / tot - (hi - idx) / n
        k = int(np.argmax(excess))
        if excess[k] > best[0]:
            best = (float(excess[k]), float((gs[hi[k]] - gs[k]) / tot), float((hi[k] - k) / n),
                    float(math.degrees(a)))
    exc, share, area, ang = best
    ang = ang if ang <= 90 else 180 - ang
    out = {"strip_excess": exc, "strip_share": share, "strip_area": area,
           "strip_index": share / max(area, 1e-300), "strip_angle_deg": ang}
    if null_draws:      # the same gamma values on shuffled positions: the excess of no band
        rng = np.random.Generator(np.random.PCG64(NULL_SEED))
        out["strip_excess_null"] = float(np.mean([
            straight_band(x, z, rng.permutation(gam), d_mean, width_d, angles, 0)["strip_excess"]
            for _ in range(null_draws)]))
    return out


def analyse_biaxial(workdir, asm):
    workdir = Path(workdir)
    a = read_print(workdir / "biax.print")
    step, epsa, epsl, s1, s3, nt, ns, ni, ymax = a.T
    sd = s1 - s3
    E, nu, peak, eps_peak, ip = elastic_props(epsa, epsl, sd)
    out = {"E_Pa": E, "nu": nu, "peak_dev_Pa": peak, "sigma1_peak_Pa": float(s1[ip]),
           "eps_a_peak": eps_peak, "sigma3_meas_Pa": float(np.mean(s3[: ip + 1])),
           "n_tensile": int(nt[-1]), "n_shear": int(ns[-1]), "n_intact_end": int(ni[-1]),
           "ymax_m": float(np.abs(ymax).max()), "n_particles": asm.n,
           # the deck stops at STOP_FRACTION x peak; a run that reached eps_max without softening
           # (ductile, hardening) has no post-peak branch: its 'peak' is the value at eps_max
           "softened": bool(sd[-1] < STOP_FRACTION * peak * (1 + 1e-6))}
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


def rock_specimen(workdir, n=760, seed=1, sigma0=1e6, steps=60000, mat=None, rsa_aspect=2.0):
    """Compacted monolayer packing for seed 002 (d 1-1.66 mm, truncated normal sizes mean
    1.33 mm, SD 0.165 mm; RSA box of aspect rsa_aspect, 2.54 cm wide before the fill scaling);
    cached in workdir/packed.json. The x walls jam earlier than the z walls, so rsa_aspect 2
    ends at aspect ~2.5 (760 discs: 2.25 x 5.65 cm); PAPER_SPECIMEN uses a lower rsa_aspect."""
    workdir = Path(workdir)
    cache = workdir / "packed.json"
    if cache.exists():
        d = json.loads(cache.read_text())
        return C.Assembly(np.array(d["x"]), np.array(d["z"]), np.array(d["r"]), np.arange(len(d["r"])),
                          np.ones(len(d["r"]), dtype=int), tuple(d["box"]), meta=d["meta"])
    mat = mat or Material()
    a = C.rsa_discs(n, 1e-3, 1.66e-3, 0.0254, 0.0254 * rsa_aspect, seed=seed)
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


FINE_SPECIMEN = {"n": 4000, "rsa_aspect": 1.7, "seeds": (1,), "compaction_steps": 200000}
# twice the paper's resolution (43 discs across, 5.71 x 11.67 cm, same disc sizes): one packing


def seed002_fine_check(out_root="runs/seed002_fine", out_json="validation/results/seed002_localisation_fine.json",
                       log=print):
    """Resolution check of seed002_localisation_sweep: FINE_SPECIMEN, ratios 1 and 8, 5 MPa and
    unconfined (~13 min of one loaded core: compaction 310 s, biaxial runs 50-200 s)."""
    F = FINE_SPECIMEN
    pk = lambda s: rock_specimen(Path(out_root) / f"packing_s{s}", n=F["n"], seed=s,  # noqa: E731
                                 rsa_aspect=F["rsa_aspect"], steps=F["compaction_steps"])
    return seed002_localisation_sweep(out_root=out_root, ratios=(1.0, 8.0), sigma3s=(5e6, 0.0), seeds=F["seeds"],
                                      packing=pk, out_json=out_json, log=log, specimen=F,
                                      what="seed 002 paragraph 11 at twice the paper's resolution "
                                           "(tools.bonded.seed002_fine_check)")


def seed002_ratio_sweep(out_root="runs/seed002_ratio", ratios=(1.0, 2.0, 4.0, 8.0), sigma3s=(0.0, 5e6),
                        core="5U-4", packing_dir="runs/seed002/packing", np_=1, log=print):
    """Seed 002 paragraph 11: failure mode vs the inter-cluster shear/normal bond-strength ratio.
    Clustered specimen (Table 1 cluster size of `core`), the same packing and micro-parameters,
    only tau_c/sigma_c of the inter-cluster bonds changes. Per run the localisation measure of
    the post-peak displacement increment (localization) and the break modes; summary.json."""
    out_root = Path(out_root)
    p = rock_specimen(packing_dir)
    gap = 1e-3 * 2 * float(p.r.mean())
    row = SEED002[core]
    mat = Material(young=row["E_b"], pb_modulus=row["E_b"])
    asm = C.cluster_packing(p, row["cluster"], seed=11, gap=gap)
    summary = {"core": core, "n": p.n, "cluster_size": row["cluster"], "runs": []}
    for ratio in ratios:
        intra, inter = strengths(row["sigma_inter"], ratio)
        for s3 in sigma3s:
            wd = out_root / f"ratio{ratio:g}_s3_{s3 / 1e6:g}MPa"
            if (wd / "result.json").exists():
                r = json.loads((wd / "result.json").read_text())
            else:
                r = run_biaxial(asm, mat, s3, intra, inter, True, wd, gap, np_=np_)
            r["ratio"] = ratio
            L = r.get("loc_postpeak", {})
            r["shear_plane"] = bool(r.get("shear_band") and PLANE_ANGLE_DEG[0] <= L["band_angle_deg"] <= PLANE_ANGLE_DEG[1])
            log(f"ratio {ratio:g} s3 {s3 / 1e6:g} MPa: peak {r['sigma1_peak_Pa'] / 1e6:.2f} MPa, breaks t/s "
                f"{r['n_tensile']}/{r['n_shear']}, share {L.get('share_top15', float('nan')):.2f}, aspect "
                f"{L.get('band_aspect', float('nan')):.2f}, angle {L.get('band_angle_deg', float('nan')):.0f}, "
                f"band {r.get('shear_band')}, {r['wall_s']:.0f} s")
            summary["runs"].append(r)
            out_root.mkdir(parents=True, exist_ok=True)
            (out_root / "summary.json").write_text(json.dumps(summary, indent=1))
    return summary


PAPER_SPECIMEN = {   # seed 002 paragraph 7: ~1000 particles of 1-1.66 mm, ~22 along the shortest side
    "n": 1000, "rsa_aspect": 1.7, "seeds": (1, 2, 3)}
# 1000 discs of 1-1.66 mm (mean 1.33) cannot fill 2.54 x 5.08 cm: dense, they cover ~1.7e-3 m^2
# (2.85 x 5.88 cm here, 21.5 discs across). Count, sizes and particles across the width follow the
# paper; the box is 12-16 % larger. rsa_aspect 1.7 (measured): the compacted aspect is 2.05-2.06.


def paper_packing(seed, root="runs/seed002_paper"):
    """Paper-resolution packing of seed 002 (PAPER_SPECIMEN), cached in root/packing_s<seed>."""
    return rock_specimen(Path(root) / f"packing_s{seed}", n=PAPER_SPECIMEN["n"], seed=seed,
                         rsa_aspect=PAPER_SPECIMEN["rsa_aspect"])


def seed002_localisation_sweep(out_root="runs/seed002_paper", ratios=(1.0, 2.0, 4.0, 8.0),
                               sigma3s=(5e6, 0.0), seeds=PAPER_SPECIMEN["seeds"], core="5U-4", np_=1,
                               log=print, reanalyse=False, packing=None, out_json=None, what=None,
                               specimen=None):
    """Seed 002 paragraph 11 at the paper's resolution: per packing seed (paper_packing) and
    shear/normal ratio of the inter-cluster bonds, one biaxial test per confining stress; the
    localisation measure of the post-peak increment (localization). Finished runs
    (result.json) are reused. Writes out_root/localisation.json with the per-ratio mean and SD
    over the packings."""
    out_root = Path(out_root)
    row = SEED002[core]
    mat = Material(young=row["E_b"], pb_modulus=row["E_b"])
    runs = []
    for s3 in sigma3s:
        for seed in seeds:
            p = packing(seed) if packing else paper_packing(seed, out_root)
            gap = 1e-3 * 2 * float(p.r.mean())
            asm = C.cluster_packing(p, row["cluster"], seed=11, gap=gap)
            for ratio in ratios:
                intra, inter = strengths(row["sigma_inter"], ratio)
                wd = out_root / f"s{seed}_ratio{ratio:g}_s3_{s3 / 1e6:g}MPa"
                if (wd / "result.json").exists():
                    r = json.loads((wd / "result.json").read_text())
                    if reanalyse:       # the measures of the current code on the stored run
                        r.update(analyse_biaxial(wd, asm))
                        (wd / "result.json").write_text(json.dumps(r, indent=1))
                else:
                    r = run_biaxial(asm, mat, s3, intra, inter, True, wd, gap, np_=np_)
                L = r.get("loc_postpeak", {})
                r.update(ratio=ratio, packing_seed=seed, box=list(p.box), n=p.n,
                         shear_plane=bool(r.get("shear_band") and
                                          PLANE_ANGLE_DEG[0] <= L.get("band_angle_deg", 0) <= PLANE_ANGLE_DEG[1]))
                log(f"seed {seed} ratio {ratio:g} s3 {s3 / 1e6:g} MPa: peak {r['sigma1_peak_Pa'] / 1e6:.2f} MPa, "
                    f"breaks t/s {r['n_tensile']}/{r['n_shear']}, share {L.get('share_top15', float('nan')):.3f}, "
                    f"strip excess {L.get('strip_excess', float('nan')):.3f} (null "
                    f"{L.get('strip_excess_null', float('nan')):.3f}) at {L.get('strip_angle_deg', float('nan')):.0f} deg, "
                    f"aspect {L.get('band_aspect', float('nan')):.2f}, angle {L.get('band_angle_deg', float('nan')):.0f}, "
                    f"plane {r['shear_plane']}, {r['wall_s']:.0f} s")
                runs.append(r)
    table = []
    loc_keys = ("share_top15", "band_aspect", "band_angle_deg", "strip_excess", "strip_excess_null",
                "strip_angle_deg", "strip_excess_inclined", "strip_excess_null_inclined",
                "strip_angle_deg_inclined")
    for s3 in sigma3s:
        for ratio in ratios:
            rs = [r for r in runs if r["sigma3"] == s3 and r["ratio"] == ratio]
            soft = [r for r in rs if r.get("softened", True)]     # post-peak branch exists

            def ms(rr, f):
                v = np.array([f(r) for r in rr], float)
                if len(v) == 0:
                    return [float("nan"), float("nan")]
                return [float(v.mean()), float(v.std(ddof=1)) if len(v) > 1 else 0.0]
            row = {"sigma3_Pa": s3, "ratio": ratio, "n_packings": len(rs), "n_softened": len(soft),
                   "sigma1_peak_Pa": ms(rs, lambda r: r["sigma1_peak_Pa"]),
                   "sigma1_peak_softened_Pa": ms(soft, lambda r: r["sigma1_peak_Pa"]),
                   "shear_break_fraction": ms(rs, lambda r: r["n_shear"] / max(r["n_tensile"] + r["n_shear"], 1)),
                   "n_shear_plane": int(sum(r["shear_plane"] for r in soft))}
            for k in loc_keys:
                row[k] = ms(soft, lambda r, k=k: r["loc_postpeak"].get(k, float("nan")))
            table.append(row)
    out = {"what": what or "seed 002 paragraph 11 at the paper's resolution (tools.bonded.seed002_localisation_sweep)",
           "specimen": specimen or PAPER_SPECIMEN, "core": core, "measured": "12 Dec 2026, 1 MPI rank, load average 5-7", "units": {"sigma1_peak_Pa": "Pa", "band_angle_deg": "deg"},
           "summary": table, "runs": [_slim002(r) for r in runs]}
    out_root.mkdir(parents=True, exist_ok=True)
    (Path(out_json) if out_json else out_root / "localisation.json").write_text(json.dumps(out, indent=1))
    return out


def _slim002(r):
    keep = ("packing_seed", "ratio", "sigma3", "n", "box", "sigma1_peak_Pa", "E_Pa", "nu", "eps_a_peak",
            "n_tensile", "n_shear", "n_intra_breaks", "loc_postpeak", "loc_total", "shear_band",
            "shear_plane", "softened", "wall_s", "dt")
    return {k: r[k] for k in keep if k in r}


def seed002_calibration(out_root="runs/seed002_calib", packing_dir="runs/seed002/packing",
                        reference="runs/seed002/summary.json", start=None, max_iter=5, tol=0.05,
                        out_json="validation/results/seed002_calibration.json", log=print,
                        damping=1.0, max_factor=None):
    """Recovery calibration: the targets are the macro-properties measured with the Table 1 5U-4
    micro-parameters on this packing (reference summary: clustered E and UCS unconfined, nu and
    the envelope slope from the 0 / 5 MPa pair); calibrate002 starts from perturbed
    micro-parameters and must find micro-parameters that reproduce them. Seed 002 prints no E or
    nu per core, and its UCS (137-220 MPa) is out of reach of this 3D-bond/slab mapping (see
    seed002.md), so a recovery test is what can be checked here. Writes out_json."""
    ref = json.loads(Path(reference).read_text())["cases"]["clustered"]["results"]
    r0 = next(r for r in ref if r["sigma3"] == 0.0)
    r5 = next(r for r in ref if r["sigma3"] == 5e6)
    targets = {"E_Pa": r0["E_Pa"], "nu": r5["nu"], "ucs_Pa": r0["sigma1_peak_Pa"],
               "slope": envelope_slope([r0, r5])[0]}
    truth = {"E_b": SEED002["5U-4"]["E_b"], "sigma": SEED002["5U-4"]["sigma_inter"], "kratio": 0.4, "mu": 0.5}
    start = start or {"E_b": 35e9, "sigma": 7.0e6, "kratio": 0.6, "mu": 0.3}
    p = rock_specimen(packing_dir)
    rec = calibrate002(p, targets, start, Path(out_root), sigma3=5e6, max_iter=max_iter, tol=tol, log=log,
                       damping=damping, max_factor=max_factor)
    out = {"what": "seed 002 calibration (recovery test), tools.bonded.calibrate002", "targets": targets,
           "target_source": f"{reference} (Table 1 5U-4 micro-parameters, clustered, same packing)",
           "truth_micro": truth, "start_micro": start, "tol": tol, "max_iter": max_iter,
           "damping": damping, "max_factor": max_factor,
           "converged": bool(all(abs(e) <= tol for e in rec[-1]["rel_error"].values())),
           "record": rec, "units": {"E_Pa": "Pa", "ucs_Pa": "Pa", "E_b": "Pa", "sigma": "Pa",
                                     "nu": "-", "slope": "-", "kratio": "-", "mu": "-"}}
    Path(out_json).write_text(json.dumps(out, indent=1))
    return out


# ----------------------------------------------------------------------------- seed 004 creep
SEED004 = {   # Table I, section II (validation/data/rockfill_creep_parameters.csv)
    "density": 2230.0, "contact_modulus": 4.0e9, "kratio": 0.4, "friction": 0.3,
    "pb_lambda": 1.0, "pb_modulus": 4.0e9, "pb_kratio": 0.4,
    "sigma": 10e6, "sigma_sd": 3e6, "tau": 10e6, "tau_sd": 3e6,
    "beta1": 0.4, "beta2": 40.0, "beta3": 5e-11, "creep_step_s": 100.0,
    "d_min": 6.82e-3, "d_max": 11.18e-3, "d_mean": 9.18e-3, "porosity": 0.3,
}


def seed004_material(mass_scale=1e4):
    P = SEED004
    return Material(young=P["contact_modulus"], poisson=0.25, friction=P["friction"], restitution=0.3,
                    density=P["density"], pb_modulus=P["pb_modulus"], pb_kratio=P["pb_kratio"],
                    pb_lambda=P["pb_lambda"])


def aggregate_overrides(asm, mass_scale=1e4, dt_frac=0.1) -> dict:
    """Geometry-dependent parameters of the seed-004 templates (aggregate_*.params.toml) for one
    tools.clusters aggregate specimen: wall box, slab thickness, time step, gap, skin."""
    mat = seed004_material()
    d_mean = 2.0 * float(asm.r.mean())
    xlo, xhi, zlo, zhi = asm.box
    return {"box_half": 0.5 * max(xhi - xlo, zhi - zlo), "thickness": asm.thickness, "d_mean": d_mean,
            "dt": time_step(asm, mat, SEED004["density"] * mass_scale, dt_frac), "gap": 1e-3 * d_mean,
            "skin": 0.4 * float(asm.r.min()), "mass_scale": mass_scale}


def write_aggregate_data(asm, workdir, box_half):
    """specimen.data with a domain that holds the wall plates (3.2 box_half wide, centred)."""
    L = 2.0 * box_half
    return C.write_data(asm, Path(workdir) / "specimen.data", SEED004["density"], ntypes=2,
                        ybox=1.7 * box_half, margin=0.7 * 2 * box_half / L)


def creep_curve(a):
    """creep.print rows -> (creep_time, creep_disp, ...) keeping the last row of each creep time
    (the state after the mechanical cycling of that increment)."""
    t = a[:, 1]
    keep = np.r_[t[1:] != t[:-1], True]
    return a[keep]


def prep_aggregates(asm, workdir, template="aggregate_oedometer", np_=1, scale="ci", overrides=None,
                    timeout=3000) -> dict:
    """Compaction of an aggregate specimen (stage=prep of the template): four servo walls to
    sigma_prep until the equilibrium criterion holds; writes workdir/prep.restart. Run by
    tools.experiment in workdir (cached by the run key: deck, data file, ranks, binary).
    Returns prep.txt's 'prep' record (also written to workdir/prep.json)."""
    workdir = Path(workdir)
    ov = aggregate_overrides(asm)
    ov.update(overrides or {})
    ov["stage"] = "prep"
    r = X.run(template, scale, ov, np_, folder=workdir, timeout=timeout,
              inputs=lambda d: write_aggregate_data(asm, d, ov["box_half"]))
    prep = read_kv_lines(workdir / "prep.txt")["prep"]
    prep["wall_s"] = _wall(r)
    prep["porosity_discs"] = 1.0 - float(np.sum(np.pi * asm.r ** 2)) / (prep["Lx"] * prep["Lz"])
    (workdir / "prep.json").write_text(json.dumps(prep, indent=1))
    return prep


def run_oedometer(asm, sigma_v, workdir, prep_dir, np_=1, scale="ci", overrides=None, timeout=3000):
    """Seed 004 1D compression creep (templates/aggregate_oedometer, stage=test) on the compacted
    specimen of prep_dir (prep_aggregates: the upstream run); returns the curves and the
    equilibrium record."""
    workdir, prep_dir = Path(workdir), Path(prep_dir)
    prep = json.loads((prep_dir / "prep.json").read_text())
    ov = aggregate_overrides(asm)
    ov.update(overrides or {})
    ov.update(sigma_v=sigma_v, stage="test", prep_Lx=prep["Lx"], prep_ztop=prep["ztop"])
    r = X.run("aggregate_oedometer", scale, ov, np_, prep_dir, upstream_files=("prep.restart",),
              folder=workdir, timeout=timeout)
    out = analyse_creep(workdir, asm, _wall(r), ov, kind="oedometer")
    out["prep"] = prep
    out["equilibrium_ok"] = bool(prep.get("converged") == 1 and out["load"].get("converged") == 1)
    out["porosity_discs_prep"] = prep["porosity_discs"]
    (workdir / "result.json").write_text(json.dumps(out, indent=1))
    (workdir / "prep.restart").unlink(missing_ok=True)
    return out


def write_shear_box_meshes(folder, prep, box_half, side_margin=0.5, lip_length=0.5):
    """Plates of templates/aggregate_direct_shear, centred at the origin (the deck moves them):
    shear_plate (top/bottom, normal z, 2 L wide), shear_side_lo / shear_side_up (normal x, from
    mid-height down / up with an overhang side_margin L), shear_lip (normal z, lip_length L)."""
    folder = Path(folder)
    L, zlo, ztop = prep["Lx"], prep["zlo"], prep["ztop"]
    zm = 0.5 * (zlo + ztop)
    yh = box_half
    axis_plate(folder / "shear_plate.stl", 2, 0.0, L, yh)
    axis_plate(folder / "shear_side_lo.stl", 0, 0.0, yh, 0.5 * (zm - zlo) + 0.5 * side_margin * L)
    axis_plate(folder / "shear_side_up.stl", 0, 0.0, yh, 0.5 * (ztop - zm) + 0.5 * side_margin * L)
    axis_plate(folder / "shear_lip.stl", 2, 0.0, 0.5 * lip_length * L, yh)


def run_direct_shear(asm, tau, workdir, prep_dir, np_=1, scale="ci", overrides=None, timeout=3000):
    """Seed 004 direct-shear creep (templates/aggregate_direct_shear) at sigma_n (default 1.14 MPa)
    and shear stress tau on the compacted specimen of prep_dir (prep_aggregates: the upstream run)."""
    workdir, prep_dir = Path(workdir), Path(prep_dir)
    prep = json.loads((prep_dir / "prep.json").read_text())
    ov = aggregate_overrides(asm)
    ov.update(overrides or {})
    ov.update(tau_target=tau, prep_xlo=prep["xlo"], prep_Lx=prep["Lx"], prep_zlo=prep["zlo"],
              prep_ztop=prep["ztop"])
    r = X.run("aggregate_direct_shear", scale, ov, np_, prep_dir, upstream_files=("prep.restart",),
              folder=workdir, timeout=timeout, inputs=lambda d: write_shear_box_meshes(
                  d, prep, ov["box_half"], ov.get("side_margin", 0.5), ov.get("lip_length", 0.5)))
    out = analyse_creep(workdir, asm, _wall(r), ov, kind="shear")
    out["prep"] = prep
    out["load"] = out.pop("normal", None) or read_kv_lines(workdir / "prep.txt").get("normal")
    out["shear"] = read_kv_lines(workdir / "prep.txt").get("shear")
    out["equilibrium_ok"] = bool(prep.get("converged") == 1 and out["load"].get("converged") == 1
                                 and out["shear"].get("converged") == 1)
    out["failed"] = bool(out["creep"] and out["creep"].get("failed") == 1)
    (workdir / "result.json").write_text(json.dumps(out, indent=1))
    (workdir / "prep.restart").unlink(missing_ok=True)
    return out


def analyse_creep(workdir, asm, wall_s, ov, kind):
    workdir = Path(workdir)
    kv = read_kv_lines(workdir / "prep.txt")
    a = creep_curve(read_print(workdir / "creep.print"))
    if a[0, 1] > 0:         # the clock took its first increment before the first print: origin
        z = a[0].copy()
        z[1] = 0.0
        z[2] = 0.0
        if kind == "shear":
            z[11] = 0.0
        a = np.vstack([z, a])
    cr = read_cracks(workdir)
    ct0 = None
    out = {"kind": kind, "prep": kv.get("prep"), "load": kv.get("load"), "creep": kv.get("creep"),
           "equilibrium_ok": bool(kv.get("prep", {}).get("converged") == 1 and kv.get("load", {}).get("converged") == 1),
           "creep_time_s": a[:, 1].tolist(), "creep_disp_m": a[:, 2].tolist(),
           "sigma_meas_Pa": a[:, 4].tolist(), "breaks": (a[:, 5] + a[:, 6]).tolist(),
           "creep_disp_end_m": float(a[-1, 2]), "creep_time_end_s": float(a[-1, 1]),
           "n_aggregates": asm.meta["n_aggregates"], "n_particles": asm.n, "wall_s": wall_s,
           "dt": ov["dt"], "params": ov}
    if kind == "shear":
        out["creep_shear_disp_m"] = a[:, 11].tolist()
        out["creep_shear_disp_end_m"] = float(a[-1, 11])
        out["tau_meas_Pa"] = a[:, 13].tolist()
    load = kv.get("load", {})
    ncreep = cr[cr[:, 1] > 0] if len(cr) else cr
    out["breaks_before_creep"] = int(len(cr) - len(ncreep))
    out["breaks_creep"] = int(len(ncreep))
    out["aggregates_cracked_creep"] = len({int(asm.cluster[int(r[6]) - 1]) for r in ncreep})
    return out


def aggregate_of(shape, seed, side=0.06, d_sub=1.6e-3):
    P = SEED004
    return C.aggregate_specimen(shape, seed, P["d_min"], P["d_max"], P["d_mean"], d_sub, side=side,
                                porosity=P["porosity"])


def seed004_sweep(out_root="runs/seed004", stresses=(4e5, 6e5, 8e5, 1.0e6, 1.14e6), seeds=(101, 202, 303),
                  shapes=("angular", "rounded"), side=0.06, d_sub=1.6e-3, np_=1, log=print, overrides=None,
                  prep_root=None):
    """CI matrix of seed 004 1D compression creep: per shape and seed one compaction (the seed
    also seeds the bond strengths), then one creep test per stress from its restart. Finished
    runs (result.json) are reused; summary.json collects them. overrides apply to the tests (not
    to the compaction, which prep_root's folders may share between sweeps)."""
    out_root = Path(out_root)
    out_root.mkdir(parents=True, exist_ok=True)
    summary = {"side_m": side, "d_sub_m": d_sub, "runs": []}
    for shape in shapes:
        for sd in seeds:
            asm = aggregate_of(shape, sd, side, d_sub)
            ov = {"seed_bonds": sd, **(overrides or {})}
            prep_dir = Path(prep_root or out_root) / f"{shape}_seed{sd}_prep"
            prep = prep_aggregates(asm, prep_dir, overrides={"seed_bonds": sd}, np_=np_)
            log(f"{shape} seed {sd}: prep converged {prep['converged']:.0f} in {prep['chunks']:.0f} chunks, "
                f"porosity {prep['porosity_discs']:.3f}, R {prep['R']:.2e}")
            for s in stresses:
                wd = out_root / f"{shape}_seed{sd}_{s / 1e3:g}kPa"
                if (wd / "result.json").exists():
                    r = json.loads((wd / "result.json").read_text())
                else:
                    r = run_oedometer(asm, s, wd, prep_dir, np_=np_, overrides=ov)
                    r.update(shape=shape, seed=sd)
                    (wd / "result.json").write_text(json.dumps(r, indent=1))
                log(f"{shape} seed {sd} {s / 1e3:g} kPa: creep disp {r['creep_disp_end_m'] * 1e3:.4f} mm, "
                    f"breaks in creep {r['breaks_creep']} (loading {r['breaks_before_creep']}), "
                    f"equilibrium {r['equilibrium_ok']}, {r['wall_s']:.0f} s")
                summary["runs"].append(r)
                (out_root / "summary.json").write_text(json.dumps(summary, indent=1))
    return summary


def seed004_shear_sweep(out_root="runs/seed004_shear", taus=(2e5, 3e5, 4e5, 5e5, 6e5), seeds=(101, 202, 303),
                        shapes=("angular", "rounded"), side=0.06, d_sub=1.6e-3, np_=1, log=print,
                        overrides=None, prep_root="runs/seed004"):
    """CI matrix of seed 004 direct-shear creep (sigma_n 1.14 MPa): per shape and seed the
    compacted specimen of prep_root (shared with the 1D sweep), one test per shear stress."""
    out_root = Path(out_root)
    out_root.mkdir(parents=True, exist_ok=True)
    summary = {"side_m": side, "d_sub_m": d_sub, "runs": []}
    for shape in shapes:
        for sd in seeds:
            asm = aggregate_of(shape, sd, side, d_sub)
            prep_dir = Path(prep_root) / f"{shape}_seed{sd}_prep"
            prep_aggregates(asm, prep_dir, overrides={"seed_bonds": sd}, np_=np_)
            ov = {"seed_bonds": sd, **(overrides or {})}
            for tau in taus:
                wd = out_root / f"{shape}_seed{sd}_tau{tau / 1e3:g}kPa"
                if (wd / "result.json").exists():
                    r = json.loads((wd / "result.json").read_text())
                else:
                    r = run_direct_shear(asm, tau, wd, prep_dir, np_=np_, overrides=ov)
                    r.update(shape=shape, seed=sd, tau=tau)
                    (wd / "result.json").write_text(json.dumps(r, indent=1))
                log(f"{shape} seed {sd} tau {tau / 1e3:g} kPa: creep shear {r['creep_shear_disp_end_m'] * 1e3:.4f} mm, "
                    f"normal {r['creep_disp_end_m'] * 1e3:.4f} mm, breaks in creep {r['breaks_creep']} "
                    f"(loading {r['breaks_before_creep']}), equilibrium {r['equilibrium_ok']}, failed {r['failed']}, "
                    f"{r['wall_s']:.0f} s")
                summary["runs"].append(r)
                (out_root / "summary.json").write_text(json.dumps(summary, indent=1))
    return summary


# ----------------------------------------------------------------------------- calibration
def calibrate002(packing, targets: dict, start: dict, workdir, sigma3=5e6, max_iter=5, tol=0.05,
                 cluster_size=3, np_=1, log=print, damping=1.0, max_factor=None):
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
    iteration's micro- and macro-parameters) goes to workdir/calibration.json.
    damping d (0 < d <= 1) and max_factor F damp each update in log space: the factor f of a
    micro-parameter becomes clip(f**d, 1/F, F) (d = 1, F = None: the plain proportional update,
    which overshoots when E and UCS are coupled, e.g. when a weak start fails before its
    elastic range: measured in validation/results/seed002_calibration.md)."""
    from .validation import calibrate as CAL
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
        def fac(f):                # the engine's proportional update (damped in log space, clipped)
            return CAL.proportional_factor(f, damping, max_factor)
        if "E_Pa" in targets:
            p["E_b"] *= fac(targets["E_Pa"] / macro["E_Pa"])
        if "ucs_Pa" in targets:
            p["sigma"] *= fac(targets["ucs_Pa"] / macro["ucs_Pa"])
        if "nu" in targets and macro["nu"] > 0:
            p["kratio"] *= fac(macro["nu"] / targets["nu"])
        if "slope" in targets and macro["slope"] > 1:
            p["mu"] = float(np.clip(p["mu"] * fac((targets["slope"] - 1) / (macro["slope"] - 1)), 0.05, 1.5))
    return record


# ----------------------------------------------------------------------------- seed 004 report
def mean_curve(runs, key_t="creep_time_s", key_d="creep_disp_m", t_end=1e4, dt=100.0):
    """Mean (and SD) of creep curves on a common creep-time grid (linear interpolation; a
    curve that ended early, e.g. by creep rupture, holds its last value)."""
    grid = np.arange(0.0, t_end + 0.5 * dt, dt)
    Y = []
    for r in runs:
        t, d = np.asarray(r[key_t]), np.asarray(r[key_d])
        Y.append(np.interp(grid, t, d, left=d[0] if len(d) else 0.0, right=d[-1] if len(d) else 0.0))
    Y = np.array(Y)
    return grid, Y.mean(0), Y.std(0, ddof=1) if len(Y) > 1 else np.zeros_like(grid)


def group_runs(runs, key):
    out = {}
    for r in runs:
        out.setdefault((r["shape"], r[key]), []).append(r)
    return out


def trend_table(runs, key):
    """Per (shape, level): n, mean and SD of the end creep displacement and of the creep breaks."""
    rows = []
    for (shape, lv), g in sorted(group_runs(runs, key).items(), key=lambda kv: (kv[0][1], kv[0][0])):
        d = np.array([r["creep_disp_end_m"] for r in g])
        b = np.array([r["breaks_creep"] for r in g])
        row = {"shape": shape, key: lv, "n": len(g), "disp_mean_m": float(d.mean()),
               "disp_sd_m": float(d.std(ddof=1)) if len(d) > 1 else 0.0,
               "breaks_mean": float(b.mean()), "equilibrium_all": all(r["equilibrium_ok"] for r in g)}
        if "creep_shear_disp_end_m" in g[0]:
            s = np.array([r["creep_shear_disp_end_m"] for r in g])
            row.update(shear_disp_mean_m=float(s.mean()), shear_disp_sd_m=float(s.std(ddof=1)) if len(s) > 1 else 0.0,
                       failed=int(sum(r.get("failed", False) for r in g)))
        rows.append(row)
    return rows


def _slim(r):
    """A run record without the long per-increment lists (for the results JSON)."""
    drop = {"creep_time_s", "creep_disp_m", "sigma_meas_Pa", "breaks", "creep_shear_disp_m", "tau_meas_Pa", "params"}
    return {k: v for k, v in r.items() if k not in drop}


def seed004_results(oed="runs/seed004/summary.json", shear="runs/seed004_shear/summary.json",
                    out="validation/results", tag="seed004", crack_level=None, note=""):
    """Figures and the numbers JSON of the seed-004 CI matrices (1D compression, direct shear):
    mean displacement-time curves, end displacement and creep breaks vs load, crack maps, and
    the trend checks of seed 004 (1D: angular > rounded; shear: rounded > angular)."""
    from .plots.seed004 import plot_crack_map, plot_creep_curves, plot_end_vs_level
    out = Path(out)
    res = {"provenance": "measured here, tools.bonded.seed004_sweep / seed004_shear_sweep (CI scale, "
                         "monolayer 60 mm specimens, 1 MPI rank), LIGGGHTS 3.8.0 + src_ext",
           "units": {"disp": "m", "stress": "Pa", "time": "s"}, "note": note}
    figs = []
    for key, path, lvl, xl in (("sigma_v", oed, "sigma_v", "sigma_v (kPa)"), ("tau", shear, "tau", "tau (kPa)")):
        if not Path(path).exists():
            continue
        runs = json.loads(Path(path).read_text())["runs"]
        for r in runs:
            r.setdefault("sigma_v", r.get("params", {}).get("sigma_v"))
            if r["creep_time_s"][0] > 0:          # records written before analyse_creep added the origin
                for k in ("creep_time_s", "creep_disp_m", "creep_shear_disp_m"):
                    if k in r:
                        r[k] = [0.0] + r[k]
                for k in ("sigma_meas_Pa", "breaks", "tau_meas_Pa"):
                    if k in r:
                        r[k] = r[k][:1] + r[k]
        excluded = [{"shape": r["shape"], "seed": r["seed"], key: r[key], "prep": r["prep"].get("converged"),
                     "load": r["load"].get("converged"), "shear": (r.get("shear") or {}).get("converged")}
                    for r in runs if not r["equilibrium_ok"]]
        all_runs = runs
        runs = [r for r in runs if r["equilibrium_ok"]]      # means and figures: equilibrium runs only
        if key == "tau":
            figs.append(plot_creep_curves(runs, out / f"{tag}_shear_curves.png", "tau", "tau",
                                          ykey="creep_shear_disp_m", ylabel="shear creep displacement (mm)"))
            figs.append(plot_creep_curves(runs, out / f"{tag}_shear_normal_curves.png", "tau", "tau",
                                          ykey="creep_disp_m", ylabel="normal creep displacement (mm, + = compression)"))
            figs.append(plot_end_vs_level(runs, out / f"{tag}_shear_end.png", "tau", xl,
                                          ykeys=(("creep_shear_disp_end_m", "shear creep displacement at 10,000 s (mm)"),
                                                 ("creep_disp_end_m", "normal creep displacement at 10,000 s (mm)"))))
        else:
            figs.append(plot_creep_curves(runs, out / f"{tag}_1d_curves.png", "sigma_v", "sigma_v"))
            figs.append(plot_end_vs_level(runs, out / f"{tag}_1d_end.png", "sigma_v", xl))
        table = trend_table(runs, key)
        ykey = "shear_disp_mean_m" if key == "tau" else "disp_mean_m"
        levels = sorted({row[key] for row in table})
        cmp = []
        for lv in levels:
            a = next((row for row in table if row[key] == lv and row["shape"] == "angular"), None)
            b = next((row for row in table if row[key] == lv and row["shape"] == "rounded"), None)
            if a and b:
                cmp.append({key: lv, "angular": a[ykey], "rounded": b[ykey],
                            "angular_breaks": a["breaks_mean"], "rounded_breaks": b["breaks_mean"]})
        res[key] = {"table": table, "angular_vs_rounded": cmp, "runs": [_slim(r) for r in all_runs],
                    "excluded_not_in_equilibrium": excluded}
        # crack maps: the first seed of each shape at the chosen level (default: the highest)
        lv = crack_level.get(key) if crack_level else levels[-1]
        dirs, titles = [], []
        for shape in ("angular", "rounded"):
            g = [r for r in runs if r["shape"] == shape and r[key] == lv]
            if g:
                root = Path(path).parent
                name = (f"{shape}_seed{g[0]['seed']}_{lv / 1e3:g}kPa" if key == "sigma_v"
                        else f"{shape}_seed{g[0]['seed']}_tau{lv / 1e3:g}kPa")
                dirs.append(root / name)
                titles.append(f"{shape}, seed {g[0]['seed']}, {key} = {lv / 1e3:g} kPa: breaks loading/creep "
                              f"{g[0]['breaks_before_creep']}/{g[0]['breaks_creep']}")
        if dirs:
            figs.append(plot_crack_map(dirs, titles, out / f"{tag}_{'1d' if key == 'sigma_v' else 'shear'}_cracks.png"))
    res["figures"] = [str(f) for f in figs]
    (out / f"{tag}_creep.json").write_text(json.dumps(res, indent=1))
    return res


# ----------------------------------------------------------------------------- seed 002 figure
def postpeak_gamma(workdir, d_mean):
    """(x0, z0, gamma) of the post-peak displacement increment of a biaxial run folder (the
    frames analyse_biaxial uses: the one nearest the peak and the last)."""
    workdir = Path(workdir)
    a = read_print(workdir / "biax.print")
    sd = a[:, 3] - a[:, 4]
    step_pk = a[int(np.argmax(sd)), 0]
    frames = read_frames(workdir / "dump.biax")
    k = int(np.argmin([abs(f[0] - step_pk) for f in frames]))
    k = min(max(k, 1), len(frames) - 2)
    f0, f1 = frames[k][1], frames[-1][1]
    ids = np.intersect1d(f0[:, 0], f1[:, 0])
    f0, f1 = f0[np.isin(f0[:, 0], ids)], f1[np.isin(f1[:, 0], ids)]
    x0, z0 = f0[:, 2], f0[:, 3]
    return x0, z0, displacement_gradient(x0, z0, f1[:, 2] - x0, f1[:, 3] - z0, 2.5 * d_mean)


