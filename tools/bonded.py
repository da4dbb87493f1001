"""Bonded-particle lab tests on the monolayer specimens of tools.clusters: the seed 002 decks and
the pieces shared with seed 004 (Material, time_step, the bond count).

Seed 004 (creep of rockfill aggregates): its decks' drivers and reductions are tools.aggregates
(prep_aggregates, run_oedometer, run_direct_shear, ...; the old names tools.bonded.<name> are
served from there), its protocol tools.seeds.seed004_creep and tools.seed004.

Seed 002 (biaxial tests): templates/rock_compaction.in.j2 (specimen preparation) and
templates/clustered_biaxial.in.j2 (the test), rendered by tools.deck into the run folder with the
specimen's geometry (compaction_overrides, biaxial_overrides); the data file always comes from
tools.clusters. CI scale: 760 discs (rock_specimen); paper scale: 1000 discs, ~22 across
(PAPER_SPECIMEN, tools.seeds.seed002_biaxial.paper_packing; the seed 002 protocol: that module).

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
from . import experiment as X
from . import scripted
from .readers import read_frames
from .readers import read_print_array as read_print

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


def bond_count_context(asm: C.Assembly, mat: Material, gap: float, intra_only: bool, seed=4711) -> dict:
    """Context of templates/scripted/bond_count.in.j2: read the data file, create the bonds
    (intra-cluster pairs only when intra_only: the off-diagonal type pairs are made unbondable),
    run 1 step, print the number created. No wall type (the bond model reads ntypes x ntypes entries)."""
    nt = asm.ntypes
    intra, inter = strengths(10e6)
    sm = C.strength_matrices(nt, intra, inter, False, nt > 1)
    kn = mat.pb_modulus / (2 * float(asm.r.mean()))
    bondable = [1.0 if (a == b or not intra_only) else 0.0 for a in range(nt) for b in range(nt)]
    return dict(nt=nt, data="specimen.data", skin=0.4 * asm.r.min(), young=mat.young,
                poisson=mat.poisson, restitution=mat.restitution, friction=mat.friction,
                lam=mat.pb_lambda, kn=kn, ks=mat.pb_kratio * kn, sigma=sm["sigma"],
                sigma_sd=sm["sigma_sd"], tau=sm["tau"], tau_sd=sm["tau_sd"], bondable=bondable,
                dt=time_step(asm, mat, mat.density, 0.1), seed=seed, gap=gap)


def count_bonds(asm, mat, gap, intra_only, workdir, np_=1):
    """Number of bonds LIGGGHTS creates in `asm` (bond_count_context), run by tools.experiment
    in the folder workdir."""
    r = X.run("bond_count", "ci", np=np_, folder=workdir,
              scripted=bond_count_context(asm, mat, gap, intra_only),
              inputs=lambda d: C.write_data(asm, d / "specimen.data", mat.density, ntypes=asm.ntypes))
    log = r.path("log.liggghts")
    for ln in log.read_text().splitlines():
        if ln.startswith("bonds_created"):
            return int(float(ln.split()[1]))
    raise RuntimeError(f"no bonds_created line in {log}")


def envelope_slope(results):
    """Least-squares slope and intercept of sigma1_peak vs sigma3 (Pa/Pa, Pa)."""
    s3 = np.array([r["sigma3"] for r in results])
    s1 = np.array([r["sigma1_peak_Pa"] for r in results])
    if len(s3) < 2:
        return float("nan"), float("nan")
    k, c = np.polyfit(s3, s1, 1)
    return float(k), float(c)


FINE_SPECIMEN = {"n": 4000, "rsa_aspect": 1.7, "seeds": (1,), "compaction_steps": 200000}
# twice the paper's resolution (43 discs across, 5.71 x 11.67 cm, same disc sizes): one packing


PAPER_SPECIMEN = {   # seed 002 paragraph 7: ~1000 particles of 1-1.66 mm, ~22 along the shortest side
    "n": 1000, "rsa_aspect": 1.7, "seeds": (1, 2, 3)}
# 1000 discs of 1-1.66 mm (mean 1.33) cannot fill 2.54 x 5.08 cm: dense, they cover ~1.7e-3 m^2
# (2.85 x 5.88 cm here, 21.5 discs across). Count, sizes and particles across the width follow the
# paper; the box is 12-16 % larger. rsa_aspect 1.7 (measured): the compacted aspect is 2.05-2.06.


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


# the seed protocols moved to tools/seeds/ (old names kept: `tools.bonded.seed002_sweep()` etc.)
_MOVED = {**{n: "seed002_biaxial" for n in ("seed002_sweep", "seed002_fine_check", "seed002_ratio_sweep",
                                            "paper_packing", "seed002_localisation_sweep",
                                            "seed002_calibration", "calibrate002")},
          **{n: "seed004_creep" for n in ("seed004_sweep", "seed004_shear_sweep", "seed004_results",
                                          "trend_table")}}


# the seed 004 aggregate decks' drivers and reductions: tools.aggregates
_MOVED.update({n: "aggregates" for n in (
    "SEED004", "seed004_material", "aggregate_overrides", "write_aggregate_data",
    "creep_curve", "prep_aggregates", "run_oedometer", "write_shear_box_meshes", "run_direct_shear",
    "analyse_creep", "aggregate_of", "mean_curve", "group_runs")})


def __getattr__(name):
    if _MOVED.get(name) == "aggregates":
        import importlib
        return getattr(importlib.import_module(f"{__package__}.aggregates"), name)
    if name in _MOVED:
        import importlib
        return getattr(importlib.import_module(f"{__package__}.seeds.{_MOVED[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
