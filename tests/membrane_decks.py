"""Decks for the fix membrane/flexible tests (tests/test_membrane.py) and its benchmark.

All SI. Empty-membrane decks hold one small sphere at the centre (LIGGGHTS needs an atom type in
use); it never touches the membrane.
"""
from __future__ import annotations

import math
import re
from pathlib import Path

from tools.decklib import granular_preamble
from tools.meshgen import cylinder_quarter, unit_plate

# seed 001 Table 1 membrane (the fix defaults)
E_M = 7.86e6
NU_M = 0.47
T_M = 5.0e-3

HEADER = granular_preamble() + """processors      * * *
region          domain block -{box} {box} -{box} {box} -{box} {box} units box
create_box      2 domain
neighbor        {skin} bin
neigh_modify    delay 0
fix  m1 all property/global youngsModulus peratomtype {Ep} {Ep}
fix  m2 all property/global poissonsRatio peratomtype 0.25 0.25
fix  m3 all property/global coefficientRestitution peratomtypepair 2 0.3 0.3 0.3 0.3
fix  m4 all property/global coefficientFriction peratomtypepair 2 {mu} 0.0 0.0 0.0
pair_style gran model hertz tangential history
pair_coeff * *
timestep        {dt}
"""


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
    lines = []
    for k, i in OUT.items():
        lines.append(f"variable  o_{k} equal f_mem[{i}]")
    lines.append(f'print     "{tag} ' + " ".join(f"{k} ${{o_{k}}}" for k in OUT) + '"')
    return "\n".join(lines) + "\n"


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
    deck = head
    if not restart_in:
        deck += "create_atoms 1 single 0 0 0 units box\nset atom 1 diameter 0.002 density 2500\n"
    deck += f"fix  zlo all mesh/surface file unit_plate.stl type 2 scale {4*R} move 0 0 {-H/2}\n"
    deck += f"fix  zhi all mesh/surface file unit_plate.stl type 2 scale {4*R} move 0 0 {H/2}\n"
    deck += extra
    opts = f"radius {R} nseg {nseg} nz {nz} platens zlo zhi ends {ends}"
    if pressure is not None:
        opts += f" pressure {pressure}"
    if density is not None:
        opts += f" density {density}"
    if fix_opts:
        opts += " " + fix_opts
    deck += f"fix  mem all membrane/flexible {opts}\n"
    deck += "thermo_style custom step f_mem[1] f_mem[6] f_mem[11] f_mem[18]\nthermo 1000\n"
    if move_steps:
        deck += f"fix  mvt all move/mesh mesh zhi linear 0 0 {top_velocity}\nrun {move_steps}\nunfix mvt\n"
    if restart_out:
        deck += f"run {steps}\nwrite_restart {restart_out}\n" + print_results("RESULT_SAVE")
    deck += f"run {steps}\n" + print_results()
    return deck


def specimen_deck(n_particles=500, R=0.007, nseg=24, nz=14, sigma3=2.0e4, thickness=5.0e-4,
                  shear_steps=4000, strain=0.2, dump=True):
    """~500 spheres prepared in a rigid mantle (insertion at reduced radius + radius expansion),
    mantle replaced by the membrane, confining pressure ramp with a stress servo on the top
    platen, then compression to `strain` at constant platen velocity."""
    hz = 0.0115
    deck = HEADER.format(box=0.02, skin=4e-4, Ep=5e7, mu=0.3, dt=4e-6)
    deck += f"""variable  hz equal {hz}
fix  zlo all mesh/surface/stress file unit_plate.stl type 2 scale 0.035 move 0 0 -${{hz}}
fix  zhi all mesh/surface/stress file unit_plate.stl type 2 scale 0.035 move 0 0 ${{hz}}
fix  q0 all mesh/surface file cylinder_quarter.stl type 2 scale {R}
fix  q1 all mesh/surface file cylinder_quarter.stl type 2 scale {R} rotate axis 0 0 1 angle 90
fix  q2 all mesh/surface file cylinder_quarter.stl type 2 scale {R} rotate axis 0 0 1 angle 180
fix  q3 all mesh/surface file cylinder_quarter.stl type 2 scale {R} rotate axis 0 0 1 angle 270
fix  walls all wall/gran model hertz tangential history mesh n_meshes 6 meshes zlo zhi q0 q1 q2 q3
fix  pts all particletemplate/sphere 15485863 atom_type 1 density constant 2500 radius constant 0.00062
fix  pdd all particledistribution/discrete 32452843 1 pts 1.0
region    inreg cylinder z 0 0 {R - 0.0007} -0.0108 0.0108 units box
fix  ins all insert/pack seed 49979687 distributiontemplate pdd insert_every once overlapcheck yes all_in yes particles_in_region {n_particles} region inreg ntry_mc 100000
fix  integr all nve/sphere
run  1
unfix ins
variable  k loop 4
label     expand
variable  g equal (0.62+0.38*${{k}}/4)/(0.62+0.38*(${{k}}-1)/4)
variable  dnew atom 2.0*r*v_g
set       group all diameter v_dnew
set       group all density 2500
run       400
next      k
jump      SELF expand
unfix walls
unfix q0
unfix q1
unfix q2
unfix q3
fix  walls all wall/gran model hertz tangential history mesh n_meshes 2 meshes zlo zhi
variable  p equal {sigma3}*((step<2600)*(step-1601)/1000.0+(step>=2600))
fix  mem all membrane/flexible radius {R} nseg {nseg} nz {nz} platens zlo zhi pressure v_p thickness {thickness}
variable  A equal PI*{R}^2
variable  sz equal f_zhi[3]/v_A
variable  vz0 equal 0.0
variable  vtop equal 0.3*(2.0/PI)*atan(3.0*(v_sz/{sigma3}-1.0))
fix  mvt all move/mesh mesh zhi linear/variable v_vz0 v_vz0 v_vtop
thermo_style custom step atoms f_mem[1] f_mem[2] f_mem[6] f_mem[8] f_mem[9] f_mem[12] f_mem[14] f_mem[15] v_sz
thermo_modify lost ignore norm no
thermo    500
run       2000
""" + print_results("RESULT_CONSOLIDATED") + f"""variable  H0 equal f_mem[6]
variable  H0c equal ${{H0}}
unfix     mvt
variable  vsh equal -{strain}*${{H0c}}/({shear_steps}*dt)
fix  mvt all move/mesh mesh zhi linear 0 0 ${{vsh}}
fix  esc all ave/time 1 1 1 f_mem[15] mode scalar ave running
variable  escmean equal f_esc
variable  natoms equal count(all)
run       {shear_steps}
variable  eps equal 1.0-f_mem[6]/${{H0c}}
variable  ztop equal -${{hz}}+f_mem[6]
variable  zbot equal -${{hz}}
""" + print_results() + 'print "RESULT eps_axial ${eps} outside_mean ${escmean} natoms ${natoms} ztop ${ztop} zbot ${zbot}"\n'
    if dump:
        deck += "dump d all custom 1 dump.final id x y z radius\nrun 0\n"
    return deck


def read_dump(path: Path):
    """rows (id, x, y, z, radius) of the last snapshot of a dump custom file"""
    lines = Path(path).read_text().splitlines()
    start = max(i for i, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))
    return [tuple(float(v) for v in l.split()) for l in lines[start + 1:] if l.strip()]


def polygon_perimeter(R, n):
    return 2.0 * n * R * math.sin(math.pi / n)
