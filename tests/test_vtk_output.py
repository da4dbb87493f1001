"""ParaView output: dump custom/vtk (particles) and dump mesh/vtk (walls) through the VTK 9 library."""
from pathlib import Path

import pytest

from tools.decklib import granular_preamble
from tools.meshgen import unit_plate

ROOT = Path(__file__).resolve().parent.parent
pytestmark = pytest.mark.slow
N_PARTICLES = 50


def _built_with_vtk():
    flags = ROOT / "build" / "obj" / ".cxxflags"
    return flags.exists() and "-DLAMMPS_VTK" in flags.read_text()


@pytest.mark.skipif(not _built_with_vtk(), reason="built with WITH_VTK=0")
def test_vtk_dumps_of_particles_and_wall(run_deck, tmp_path):
    (tmp_path / "run").mkdir()
    unit_plate(tmp_path / "run" / "unit_plate.stl")
    deck = granular_preamble() + f"""
region reg block -0.01 0.01 -0.01 0.01 -0.001 0.02 units box
create_box 1 reg
neighbor 0.0005 bin
fix m1 all property/global youngsModulus peratomtype 5e6
fix m2 all property/global poissonsRatio peratomtype 0.3
fix m3 all property/global coefficientRestitution peratomtypepair 1 0.5
fix m4 all property/global coefficientFriction peratomtypepair 1 0.5
pair_style gran model hertz tangential history
pair_coeff * *
timestep 1e-5
fix floor all mesh/surface/stress file unit_plate.stl type 1 scale 0.018
fix wall all wall/gran model hertz tangential history mesh n_meshes 1 meshes floor
fix gravi all gravity 9.81 vector 0 0 -1
fix pts all particletemplate/sphere 15485863 atom_type 1 density constant 2500 radius constant 0.001
fix pdd all particledistribution/discrete 32452843 1 pts 1.0
region ins block -0.007 0.007 -0.007 0.007 0.002 0.018 units box
fix ins all insert/pack seed 32452867 distributiontemplate pdd insert_every once overlapcheck yes all_in yes particles_in_region {N_PARTICLES} region ins
fix integr all nve/sphere
dump dv all custom/vtk 500 parts_*.vtk id type x y z vx vy vz radius
dump dm all mesh/vtk 500 wall_*.vtk stresscomponents
run 1000
"""
    res = run_deck(deck, np=2)
    parts = (res.workdir / "parts_1000.vtk").read_text().splitlines()
    assert parts[0].startswith("# vtk DataFile")
    assert f"POINTS {N_PARTICLES} float" in parts
    wall = (res.workdir / "wall_1000.vtk").read_text().splitlines()
    assert wall[0].startswith("# vtk DataFile")
    # the plate: 2 triangles written with their own 3 vertices each (VTK 5.1: 3 offsets, 6 ids)
    assert "POINTS 6 float" in wall and "POLYGONS 3 6" in wall
