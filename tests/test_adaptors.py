"""DEM adaptors of the validation loop: registry (no schema -> dem import), the run context
passed explicitly from the command line (no environment variables, no exit hook)."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from tools import ROOT
from tools.validation.adaptors import common as K


def test_schema_reads_aliases_from_the_registry_without_importing_the_simulator():
    code = ("import sys; from tools.validation import schema; "
            "sw, names = schema.deck_declarations('sand_triaxial', 'dem'); "
            "assert sw['tangential_model'] == ['mindlin', 'burgers'], sw; assert 'Ck' in names; "
            "assert 'tools.validation.dem' not in sys.modules; print('ok')")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 0 and "ok" in out.stdout, out.stderr


class _Case:
    def __init__(self, dem):
        self.raw = {"dem": dem}


def test_context_precedence():
    c = _Case({"scale": "paper", "runs": "runs/private", "jobs": 3})
    assert K.scale(K.Context(scale="ci"), c) == "paper"          # the case's deck scale wins
    assert K.scale(K.Context(scale="paper"), _Case({})) == "paper"
    assert K.scale(K.Context(), _Case({})) == "ci"
    assert K.run_root(K.Context(), c) == ROOT / "runs/private"
    assert K.run_root(K.Context(runs_root=Path("/tmp/cold")), c) == Path("/tmp/cold")
    assert K.jobs(K.Context(), c) == 3 and K.jobs(K.Context(jobs=1), c) == 1
    assert K.run_root(K.Context(), _Case({})) is None and K.jobs(K.Context(), _Case({})) == 1


def test_cli_hands_the_context_to_the_dem_simulator(monkeypatch, tmp_path):
    from tools.validation import cli, dem
    seen = {}

    class Stop(Exception):
        pass

    def simulator(ctx):
        seen["ctx"] = ctx

        def sim(case, switches, params, seed):
            raise Stop
        return sim
    monkeypatch.setattr(dem, "simulator", simulator)
    with pytest.raises(Stop):
        cli.main_validate(["--case", str(ROOT / "validation/cases/sand_triaxial_peak.toml"),
                           "--np", "3", "--jobs", "2", "--runs", str(tmp_path), "--out", str(tmp_path / "rep")])
    ctx = seen["ctx"]
    # no --scale: ctx.scale None, every case runs at its own [dem].scale (tests/test_validate_scale.py)
    assert (ctx.np, ctx.jobs, ctx.scale, ctx.runs_root) == (3, 2, None, tmp_path.resolve())
    assert ctx.out_dir == tmp_path / "rep"


def test_no_environment_variables_exit_hooks_or_argv_scanning_between_modules():
    for f in [ROOT / "tools/validation/dem.py", ROOT / "tools/validation/cli.py",
              *sorted((ROOT / "tools/validation/adaptors").glob("*.py"))]:
        src = f.read_text()
        for bad in ("os.environ", "atexit", "sys.argv", "GEOMECH_DEM_"):
            assert bad not in src, f"{f.name} uses {bad}"


def test_dataset_functions_are_registered_per_deck_family():
    from tools.validation.adaptors import dataset_function, template_aliases
    from tools.validation.adaptors import direct_shear as DSA, triaxial as TRA
    assert dataset_function("direct_shear", "creep_stage") is DSA.creep
    assert dataset_function("triaxial", "creep_stage") is not DSA.creep
    assert template_aliases("sand_triaxial_creep") is TRA.ALIASES
    assert template_aliases("mudstone_quick_shear") is None
    with pytest.raises(ValueError, match="not supported"):
        dataset_function("direct_shear", "triaxial_shear")


def test_each_case_template_is_simulated_by_its_registered_family():
    from tools.validation.adaptors import family_of
    assert family_of("mudstone_shear_creep") == family_of("mudstone_quick_shear") == "direct_shear"
    assert family_of("sand_triaxial") == family_of("sand_triaxial_creep") == "triaxial"
    with pytest.raises(ValueError, match="no adaptor registered for deck template 'periodic_cell'"):
        family_of("periodic_cell")


def test_periodic_triaxial_is_registered_and_maps_the_case_onto_its_deck():
    from pathlib import Path
    from tools.validation import load_case
    from tools.validation.adaptors import family_of
    from tools.validation.adaptors import periodic as P
    root = Path(__file__).resolve().parents[1]
    case = load_case(root / "validation" / "truth" / "cases" / "lammps_beads_A.toml")
    assert family_of("periodic_triaxial") == "periodic"
    ov = P.overrides(case, {"rolling_model": "iwashita_oda"}, {**case.fixed, "eta_r": 0.2}, 2.0e5, 2)
    assert ov["sigma3"] == 2.0e5 and ov["rolling_model"] == "iwashita_oda" and ov["eta_r"] == 0.2
    assert ov["youngs_modulus"] == 1.0e9 and ov["n_particles"] == 1000   # the case's [dem].overrides
    o1 = P.overrides(case, {}, case.fixed, 2.0e5, 1)
    assert (ov["seed"], ov["seed_sizes"]) != (o1["seed"], o1["seed_sizes"])     # replicas differ
    import pytest
    with pytest.raises(KeyError, match="does not declare"):
        P.overrides(case, {}, {"no_such_key": 1.0}, 2.0e5, 1)
