"""Issue 15 bad-input checks of the templates, the controls: the corpus (tests/bad_input/restart_*,
inertia_*) shows that a restart of another deck or scale stops with an ERROR and that a rate above
I = 1e-3 warns; here the same lines, taken from the templates by tests/bad_input/generate.py, must
let a correct input through: the expected writer at the same scale runs to its end (and the log
names it), an untagged restart runs with a WARNING, and the committed rates state I without one."""
from __future__ import annotations

import importlib.util
import re
from pathlib import Path

import pytest

from tools.runner import run_liggghts

HERE = Path(__file__).resolve().parent
_spec = importlib.util.spec_from_file_location("bad_input_generate", HERE / "bad_input" / "generate.py")
G = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(G)


def _run(deck: str, tmp_path: Path):
    (tmp_path / "in.case").write_text(deck)
    res = run_liggghts(tmp_path / "in.case", tmp_path, np=1, timeout=60, check=False)
    warnings = [ln.strip() for ln in res.stdout.splitlines() if ln.strip().startswith("WARNING")]
    return res, warnings


@pytest.mark.parametrize("reader,scale,expect", [("sand_triaxial", "ci", "specimen_cylinder"),
                                                 ("sand_triaxial_creep", "paper", "specimen_cylinder"),
                                                 ("aggregate_direct_shear", "ci", "aggregate_oedometer")])
def test_restart_of_the_expected_writer_runs(reader, scale, expect, tmp_path):
    res, warnings = _run(G.restart_case(expect, scale, reader, scale, expect), tmp_path)
    assert res.returncode == 0 and not res.errors, res.stdout[-2000:]
    assert f"{reader}: restart tagged.restart written by {expect} (scale {scale})" in res.stdout
    assert "Loop time of" in res.stdout                      # the deck went on to its run
    assert not [w for w in warnings if "writer tag" in w]


def test_untagged_restart_runs_with_a_warning(tmp_path):
    res, warnings = _run(G.restart_case(None, "ci", "sand_triaxial", "ci", "specimen_cylinder"), tmp_path)
    assert res.returncode == 0 and not res.errors, res.stdout[-2000:]
    assert any(w.startswith("WARNING: sand_triaxial (scale ci): tagged.restart carries no writer tag") for w in warnings)
    assert "Loop time of" in res.stdout


def _inertia(stdout: str, deck: str) -> float:
    m = re.search(rf"^{deck}: inertia number I=([0-9.eE+-]+)", stdout, re.M)
    assert m, stdout[-2000:]
    return float(m.group(1))


def test_periodic_triaxial_committed_rate_no_warning(tmp_path):
    # CI default inertia_number 1e-3: I is stated, equal to it, and 1e-3 itself does not warn
    res, warnings = _run(G.cut_deck("periodic_triaxial", {}), tmp_path)
    assert res.returncode == 0 and not res.errors
    assert _inertia(res.stdout, "periodic_triaxial") == pytest.approx(1e-3, rel=1e-9)
    assert not [w for w in warnings if "inertia number" in w]


def test_direct_shear_committed_rate_no_warning(tmp_path):
    # mudstone_quick_shear CI: 5 mm/s on L = 0.1 m, d = r_min + r_max = 8.1 mm, rho 2650 x 100, 200 kPa
    res, warnings = _run(G.cut_deck("mudstone_quick_shear", {}), tmp_path)
    assert res.returncode == 0 and not res.errors
    expect = 0.005 / 0.1 * (0.0036 + 0.0045) * (2650.0 * 100.0 / 2e5) ** 0.5
    assert _inertia(res.stdout, "direct_shear") == pytest.approx(expect, rel=1e-9)
    assert expect < 1e-3
    assert not [w for w in warnings if "inertia number" in w]
