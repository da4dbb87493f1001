"""Tiny decks for fix servo/wall/stress (tests/test_servo.py and the doc-page comparison).

All SI. A box specimen of ~500 Hertz spheres (r = 1.0/1.2 mm), compressed by mesh plates
(fix mesh/surface/stress) that are larger than the specimen so that the faces never open a gap.
"""
from __future__ import annotations

from pathlib import Path

from tools.decklib import granular_preamble
from tools.meshgen import axis_plate

# specimen and material (named so the decks carry no bare numbers)
HALF_START = 0.013          # initial half size of the box (m)
PLATE_HALF = 0.017          # half width of each square plate (m), > HALF_START
DOMAIN_HALF = 0.022         # simulation box half size (m)
N_PARTICLES = 500
R_SMALL, R_LARGE = 0.0010, 0.0012
DENSITY = 2500.0
YOUNG = 5.0e7
POISSON = 0.3
RESTITUTION = 0.5
FRICTION = 0.3
DT = 2.0e-6
SKIN = 0.0005
VMAX = 0.2                  # servo velocity cap (m/s); vmax*dt = 0.4 um << skin/2
PRINT_EVERY = 50

# the six faces: name, inward axis, the plane coordinate index and sign
FACES = [("xlo", (1, 0, 0)), ("xhi", (-1, 0, 0)), ("ylo", (0, 1, 0)),
         ("yhi", (0, -1, 0)), ("zlo", (0, 0, 1)), ("zhi", (0, 0, -1))]
N_OUT = 8  # entries per wall of the fix's global vector


def write_plate(path: Path, axis: int, coord: float, half: float):
    """Square plate (two triangles) normal to coordinate `axis` at `coord`, side 2*half."""
    axis_plate(path, axis, coord, half)


def write_box_plates(folder: Path, half: float = HALF_START, faces=FACES):
    folder.mkdir(parents=True, exist_ok=True)
    for name, n in faces:
        axis = [abs(c) for c in n].index(1)
        sign = -1.0 if n[axis] > 0 else 1.0     # inward +x -> plate at -half
        write_plate(folder / f"{name}.stl", axis, sign * half, PLATE_HALF)


def header(dom=((-DOMAIN_HALF, DOMAIN_HALF),) * 3) -> str:
    (x0, x1), (y0, y1), (z0, z1) = dom
    return f"""{granular_preamble(hard_particles=False)}region dom block {x0} {x1} {y0} {y1} {z0} {z1} units box
create_box 1 dom
neighbor {SKIN} bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype {YOUNG}
fix m2 all property/global poissonsRatio peratomtype {POISSON}
fix m3 all property/global coefficientRestitution peratomtypepair 1 {RESTITUTION}
fix m4 all property/global coefficientFriction peratomtypepair 1 {FRICTION}
pair_style gran model hertz tangential history
pair_coeff * *
timestep {DT}
fix integr all nve/sphere
"""


def insert_block(half_x: float, half_y: float, half_z: float, z0: float = 0.0, n=N_PARTICLES) -> str:
    return f"""region ins block -{half_x} {half_x} -{half_y} {half_y} {z0 - half_z} {z0 + half_z} units box
fix pts1 all particletemplate/sphere 15485863 atom_type 1 density constant {DENSITY} radius constant {R_SMALL}
fix pts2 all particletemplate/sphere 15485867 atom_type 1 density constant {DENSITY} radius constant {R_LARGE}
fix pdd all particledistribution/discrete 32452843 2 pts1 0.5 pts2 0.5
fix ins all insert/pack seed 49979687 distributiontemplate pdd insert_every once overlapcheck yes all_in yes particles_in_region {n} region ins
"""


def mesh_block(faces=FACES) -> str:
    lines = [f"fix {name} all mesh/surface/stress file {name}.stl type 1" for name, _ in faces]
    ids = " ".join(name for name, _ in faces)
    lines.append(f"fix walls all wall/gran model hertz tangential history mesh n_meshes {len(faces)} meshes {ids}")
    return "\n".join(lines) + "\n"


def wall_index(iw: int, k: int) -> int:
    """1-based f_ID[] index of entry k (0 sigma, 1 target, 2 v, 3 Nc, 4 pos, 5 kn, 6 area, 7 cn)."""
    return N_OUT * iw + k + 1


def box_servo_deck(target: str = "v_sig", alpha: float = 0.5, extra: str = "",
                   stages=((1.0e5, 14000),)) -> str:
    """Six servo walls compress a box of N_PARTICLES isotropically; stages = ((sigma, steps), ...)."""
    pos = {name: f"f_sv[{wall_index(i, 4)}]" for i, (name, _) in enumerate(FACES)}
    walls = []
    area_of = {"x": "v_Ax", "y": "v_Ay", "z": "v_Az"}
    for i, (name, n) in enumerate(FACES):
        walls.append(f"wall {name} axis {n[0]} {n[1]} {n[2]} target {target} area {area_of[name[0]]}")
    deck = header() + insert_block(HALF_START - R_LARGE, HALF_START - R_LARGE, HALF_START - R_LARGE)
    deck += mesh_block()
    deck += f"""variable sig equal {stages[0][0]}
variable Lx equal {pos['xhi']}-{pos['xlo']}
variable Ly equal {pos['yhi']}-{pos['ylo']}
variable Lz equal {pos['zhi']}-{pos['zlo']}
variable Ax equal v_Ly*v_Lz
variable Ay equal v_Lx*v_Lz
variable Az equal v_Lx*v_Ly
fix sv all servo/wall/stress {' '.join(walls)} vmax {VMAX} alpha {alpha} {extra}
"""
    cols = []
    for i in range(len(FACES)):
        cols += [f"f_sv[{wall_index(i, k)}]" for k in range(N_OUT)]
    deck += "variable tm equal time\n"
    for j, c in enumerate(cols):
        deck += f"variable c{j} equal {c}\n"
    deck += ("fix out all print " + str(PRINT_EVERY) + ' "${tm} ' +
             " ".join(f"${{c{j}}}" for j in range(len(cols))) + '" file servo.txt screen no title none\n')
    deck += "thermo 1000\nthermo_style custom step atoms ke f_sv[1] f_sv[3] f_sv[4]\n"
    for k, (sig, steps) in enumerate(stages):
        if k > 0:
            deck += f"variable sig equal {sig}\n"
        deck += f"run {steps}\n"
    return deck


# ---- one platen on a bed (oedometer: primitive side walls and bottom, top mesh platen) ----
OED_HALF = 0.009            # half width of the square cell (m)
OED_HEIGHT = 0.034          # height of the insertion region = cell height (m)
OED_AREA = (2 * OED_HALF) ** 2
SETTLE_GRAVITY = 50.0       # pluviation gravity (m/s^2), raised so the bed settles in ~0.03 s
SETTLE_STEPS = 15000
PLATEN_GAP = 0.001          # platen placed this far above the highest particle (m)
PID_KP = 5.0                # LIGGGHTS doc example gain of mesh/surface/stress/servo


def platen_bed_deck(servo: str, target: float, steps: int, n=N_PARTICLES, stages=None,
                    settle_steps: int = SETTLE_STEPS, gap: float = PLATEN_GAP, kp: float = PID_KP,
                    alpha: float = 0.5, extra: str = "") -> str:
    """A bed pluviated under gravity, then a top platen placed `gap` above it is servo-controlled.

    servo: 'own' (fix servo/wall/stress) or 'pid' (LIGGGHTS fix mesh/surface/stress/servo with a
    force target sigma*A). stages = ((sigma, steps), ...) change the target (own servo only)."""
    margin = 2 * R_LARGE
    deck = header(((-OED_HALF - margin, OED_HALF + margin), (-OED_HALF - margin, OED_HALF + margin),
                   (-margin, OED_HEIGHT + 2 * margin)))
    deck += f"""fix side all wall/gran model hertz tangential history primitive type 1 xplane -{OED_HALF}
fix side2 all wall/gran model hertz tangential history primitive type 1 xplane {OED_HALF}
fix side3 all wall/gran model hertz tangential history primitive type 1 yplane -{OED_HALF}
fix side4 all wall/gran model hertz tangential history primitive type 1 yplane {OED_HALF}
fix bottom all wall/gran model hertz tangential history primitive type 1 zplane 0.0
"""
    hz = 0.5 * OED_HEIGHT - R_LARGE
    deck += insert_block(OED_HALF - R_LARGE, OED_HALF - R_LARGE, hz, z0=R_LARGE + hz, n=n)
    deck += f"""fix grav all gravity {SETTLE_GRAVITY} vector 0.0 0.0 -1.0
compute zmax all reduce max z
thermo_style custom step atoms ke c_zmax
thermo 1000
run {settle_steps}
variable ztop equal c_zmax+{R_LARGE + gap}
variable z0 equal ${{ztop}}
"""
    if servo == "own":
        deck += "fix top all mesh/surface/stress file top.stl type 1 move 0. 0. ${z0}\n"
        deck += "fix wtop all wall/gran model hertz tangential history mesh n_meshes 1 meshes top\n"
        deck += f"variable sig equal {target}\n"
        deck += (f"fix sv all servo/wall/stress wall top axis 0 0 -1 target v_sig area {OED_AREA} "
                 f"vmax {VMAX} alpha {alpha} {extra}\n")
        deck += ("variable tm equal time\nvariable s equal f_sv[1]\nvariable v equal f_sv[3]\n"
                 "variable nc equal f_sv[4]\nvariable z equal f_sv[5]\n")
    else:
        force = target * OED_AREA
        deck += (f"fix top all mesh/surface/stress/servo file top.stl type 1 move 0. 0. ${{z0}} com 0. 0. ${{z0}} "
                 f"ctrlPV force axis 0. 0. 1. target_val -{force} vel_max {VMAX} kp {kp}\n")
        deck += "fix wtop all wall/gran model hertz tangential history mesh n_meshes 1 meshes top\n"
        deck += ("variable tm equal time\nvariable s equal f_top[3]/" + f"{OED_AREA}\n"
                 "variable v equal 0\nvariable nc equal 0\nvariable z equal f_top[12]\n")
    deck += (f'fix out all print {PRINT_EVERY} "${{tm}} ${{s}} ${{v}} ${{nc}} ${{z}}" '
             "file servo.txt screen no title none\n")
    deck += "thermo_style custom step atoms ke v_s v_z\n"
    if stages:
        for k, (sig, st) in enumerate(stages):
            if k > 0:
                if servo == "own":
                    deck += f"variable sig equal {sig}\n"
                else:
                    deck += f"fix_modify top servo/target_val -{sig * OED_AREA}\n"
            deck += f"run {st}\n"
    else:
        deck += f"run {steps}\n"
    return deck


def write_platen(folder: Path):
    """top platen at z = 0 (the deck moves it above the settled bed)."""
    folder.mkdir(parents=True, exist_ok=True)
    write_plate(folder / "top.stl", 2, 0.0, OED_HALF + R_LARGE)


def read_series(path: Path):
    rows = []
    for ln in Path(path).read_text().splitlines():
        parts = ln.split()
        if not parts:
            continue
        rows.append([float(x) for x in parts])
    return rows


def settle_metrics(t, s, target, band=0.01, t_from=0.0):
    """settling time (first time after which |s/target-1| stays < band), overshoot, final error.

    Overshoot is max(s)/target - 1 over samples with t >= t_from (clipped at 0); the final error is
    the largest |s/target-1| over the last 20 % of the samples."""
    idx = [i for i, ti in enumerate(t) if ti >= t_from]
    ts = None
    for i in reversed(idx):
        if abs(s[i] / target - 1.0) >= band:
            ts = t[i + 1] if i + 1 < len(t) else None
            break
    else:
        ts = t[idx[0]] if idx else None
    overshoot = max(0.0, max(s[i] for i in idx) / target - 1.0) if idx else float("nan")
    tail = idx[int(0.8 * len(idx)):]
    final_err = max(abs(s[i] / target - 1.0) for i in tail) if tail else float("nan")
    return ts, overshoot, final_err


def restart_deck(target: float, steps: int) -> str:
    """Continue the platen_bed_deck('own', ...) state from servo.restart with a new target."""
    h = header().splitlines()
    keep = [ln for ln in h if not ln.startswith(("atom_style", "atom_modify", "boundary", "region dom",
                                                 "create_box", "units"))]
    deck = "atom_style granular\natom_modify map array\nboundary f f f\nunits si\nread_restart servo.restart\n"
    deck += "\n".join(keep) + "\n"
    deck += f"""fix side all wall/gran model hertz tangential history primitive type 1 xplane -{OED_HALF}
fix side2 all wall/gran model hertz tangential history primitive type 1 xplane {OED_HALF}
fix side3 all wall/gran model hertz tangential history primitive type 1 yplane -{OED_HALF}
fix side4 all wall/gran model hertz tangential history primitive type 1 yplane {OED_HALF}
fix bottom all wall/gran model hertz tangential history primitive type 1 zplane 0.0
fix grav all gravity {SETTLE_GRAVITY} vector 0.0 0.0 -1.0
fix top all mesh/surface/stress file top.stl type 1
fix wtop all wall/gran model hertz tangential history mesh n_meshes 1 meshes top
variable sig equal {target}
fix sv all servo/wall/stress wall top axis 0 0 -1 target v_sig area {OED_AREA} vmax {VMAX}
variable tm equal time
variable s equal f_sv[1]
variable v equal f_sv[3]
variable nc equal f_sv[4]
variable z equal f_sv[5]
fix out all print {PRINT_EVERY} "${{tm}} ${{s}} ${{v}} ${{nc}} ${{z}}" file servo_b.txt screen no title none
thermo_style custom step atoms ke v_s v_z
thermo 1000
run {steps}
"""
    return deck
