"""Specimen preparation deck at CI scale, run on the built binary, checked with tools/.

Physical checks (issue 2): consolidation stress within 2 % of the target on every wall, no lost
atoms, mean coordination number above 4, porosity plausible for the preparation friction.
"""
import json

import pytest

from tools.specimen import run_specimen

pytestmark = pytest.mark.slow

# plausible porosity of a polydisperse (d_max/d_min = 3.2) frictional sphere packing prepared
# with friction 0.1 (dense side): random close packing of such mixtures is ~0.33-0.36, random
# loose packing ~0.44-0.46; the box value includes the wall layer, so allow 0.33-0.45
POROSITY_RANGE = (0.33, 0.45)


@pytest.fixture(scope="module", params=["box", "cylinder"])
def specimen(request, tmp_path_factory):
    root = tmp_path_factory.mktemp(f"specimen_{request.param}")
    run_dir, res = run_specimen(request.param, "ci", 2, run_root=root, timeout=900)
    return request.param, run_dir, res


def test_consolidation_stress_on_every_wall(specimen):
    geom, run_dir, res = specimen
    assert res["sigma_target_Pa"] == pytest.approx(4.0e5)
    expected = 6 if geom == "box" else 3            # cylinder: two platens + the lateral mantle
    assert len(res["wall_rel_error"]) == expected
    for wall, err in res["wall_rel_error"].items():
        assert abs(err) < 0.02, f"{geom} wall {wall}: stress error {100*err:.2f} %"


def test_no_lost_atoms(specimen):
    geom, run_dir, res = specimen
    assert res["n_particles"] == 2000
    from tools.readers import read_atom_dump
    frame = read_atom_dump(run_dir / "dump.specimen")[-1]
    assert len(frame.atoms) == 2000
    assert frame.atoms["id"].nunique() == 2000


def test_coordination_and_porosity(specimen):
    geom, run_dir, res = specimen
    assert res["coordination_Z"] > 4.0
    assert res["coordination_Z_mech"] > res["coordination_Z"]
    lo, hi = POROSITY_RANGE
    assert lo < res["porosity_region"] < hi
    # measurement spheres see the interior: denser than the specimen with its wall layer
    for m in res["measurement_spheres"]:
        assert 0.25 < m["porosity"] < hi


def test_report_written(specimen):
    geom, run_dir, res = specimen
    assert json.loads((run_dir / "report.json").read_text())["geometry"] == geom
    assert (run_dir / "report.md").read_text().startswith("# Specimen report")
    assert (run_dir / "consolidation.png").stat().st_size > 1000
    assert (run_dir / "specimen.restart").stat().st_size > 1000
