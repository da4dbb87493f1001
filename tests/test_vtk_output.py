"""ParaView output: dump custom/vtk (particles) and dump mesh/vtk (walls) through the VTK 9 library."""
from pathlib import Path

import pytest

from tools import scripted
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
    deck = scripted.render("test_vtk_output", n_particles=N_PARTICLES)
    res = run_deck(deck, np=2)
    parts = (res.workdir / "parts_1000.vtk").read_text().splitlines()
    assert parts[0].startswith("# vtk DataFile")
    assert f"POINTS {N_PARTICLES} float" in parts
    wall = (res.workdir / "wall_1000.vtk").read_text().splitlines()
    assert wall[0].startswith("# vtk DataFile")
    # the plate: 2 triangles written with their own 3 vertices each (VTK 5.1: 3 offsets, 6 ids)
    assert "POINTS 6 float" in wall and "POLYGONS 3 6" in wall
