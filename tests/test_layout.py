"""Layout rules of tools/ (issue 18): computations never import plots at module level; deck
templates run only through the run layer (tools.experiment), with the exceptions listed."""
from __future__ import annotations

import ast
from pathlib import Path

from tools import ROOT

TOOLS = ROOT / "tools"


def _modules(exclude=()):
    for p in sorted(TOOLS.rglob("*.py")):
        rel = p.relative_to(TOOLS).as_posix()
        if not rel.startswith(exclude):
            yield rel, ast.parse(p.read_text())


def test_no_module_level_plot_or_matplotlib_import_outside_tools_plots():
    bad = []
    for rel, tree in _modules(exclude=("plots/",)):
        for n in tree.body:
            if isinstance(n, ast.Import):
                mods = [a.name for a in n.names]
            elif isinstance(n, ast.ImportFrom):
                mods = [("." * n.level) + (n.module or "")] + [a.name for a in n.names]
            else:
                continue
            if any("matplotlib" in m or m.split(".")[-1] == "plots" or ".plots" in m for m in mods):
                bad.append(f"{rel}:{n.lineno}")
    assert not bad, f"module-level plot imports: {bad}"


def test_matplotlib_is_used_only_under_tools_plots_and_the_report_writer():
    users = sorted(rel for rel, tree in _modules(exclude=("plots/",))
                   if any(isinstance(x, (ast.Import, ast.ImportFrom)) and "matplotlib" in
                          ((getattr(x, "module", None) or "") + " ".join(a.name for a in x.names))
                          for x in ast.walk(tree)))
    assert set(users) <= {"validation/report.py"}, users


# run_liggghts outside the run layer: benchmarks only (they time every run, a cache would be wrong)
RUN_LIGGGHTS_OUTSIDE_RUN_LAYER = {"bench.py", "bench_contact.py"}


def test_decks_are_run_through_the_run_layer():
    users = {rel for rel, tree in _modules(exclude=("experiment/", "runner.py"))
             if any(isinstance(x, ast.ImportFrom) and any(a.name == "run_liggghts" for a in x.names)
                    for x in ast.walk(tree))}
    assert users <= RUN_LIGGGHTS_OUTSIDE_RUN_LAYER, sorted(users - RUN_LIGGGHTS_OUTSIDE_RUN_LAYER)
