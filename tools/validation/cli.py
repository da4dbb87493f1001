"""``python -m tools validate --scale ci|paper --case path.toml [--case ...]``.

Options: ``--simulator surrogate|dem`` overrides [case].simulator; ``--out DIR`` (default
validation/report); ``--check`` validates the case files only (no simulation); ``--np N`` MPI
ranks per DEM run; ``--jobs N`` and ``--runs DIR`` override the cases' ``[dem].jobs`` / ``[dem].runs``
(concurrent LIGGGHTS runs, run cache root). The DEM settings reach the adaptors as one context
object (tools.validation.adaptors.common.Context), nothing else.
Exit codes: 0 ok, 2 a schema/data error (message names the file and the field), 3 no simulator.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .. import ROOT
from .schema import SchemaError, load_case


def get_simulator(kind: str, ctx=None):
    """(simulate, label) of a simulator kind; the DEM one with the run settings ``ctx``."""
    if kind == "surrogate":
        from . import surrogate
        return surrogate.simulate, surrogate.LABEL
    try:
        from . import dem            # the DEM simulator (adaptors/ render and run LIGGGHTS decks)
    except ImportError as exc:
        raise RuntimeError("the DEM simulator tools/validation/dem.py cannot be imported "
                           f"({exc}; use --simulator surrogate for development)") from exc
    from .adaptors.common import Context
    return dem.simulator(ctx or Context()), getattr(dem, "LABEL", "DEM (LIGGGHTS)")


def main_validate(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tools validate", description=__doc__.splitlines()[0])
    ap.add_argument("--scale", choices=("ci", "paper"), default="ci")
    ap.add_argument("--case", action="append", default=None,
                    help="case TOML (repeatable; default: every validation/cases/*.toml except the worked example)")
    ap.add_argument("--np", type=int, default=1, help="MPI ranks per DEM run")
    ap.add_argument("--jobs", type=int, default=None, help="concurrent DEM runs (default: [dem].jobs, else 1)")
    ap.add_argument("--runs", default=None, help="DEM run cache root (default: [dem].runs, else runs/)")
    ap.add_argument("--simulator", choices=("surrogate", "dem"), default=None)
    ap.add_argument("--out", default=str(ROOT / "validation" / "report"))
    ap.add_argument("--check", action="store_true", help="validate case files only")
    args = ap.parse_args(argv)
    if not args.case:
        args.case = [str(p) for p in sorted((ROOT / "validation" / "cases").glob("*.toml"))
                     if p.name != "example_user_case.toml"]
    from .adaptors.common import Context
    ctx = Context(scale=args.scale, np=args.np, runs_root=Path(args.runs).resolve() if args.runs else None,
                  jobs=args.jobs, out_dir=Path(args.out))
    cases = []
    for c in args.case:
        try:
            cases.append(load_case(Path(c), simulator=args.simulator))
        except SchemaError as exc:
            print(f"validate: ERROR: {exc}", file=sys.stderr)
            return 2
    if args.check:
        for c in cases:
            print(f"validate: {c.path}: ok ({len(c.observables)} observables, "
                  f"{len(c.candidates)} candidates, simulator {c.simulator})")
        return 0
    from .loop import run_case
    from .report import write_report
    results = []
    for c in cases:
        try:
            sim, label = get_simulator(c.simulator, ctx)
        except RuntimeError as exc:
            print(f"validate: ERROR: {c.path}: {exc}", file=sys.stderr)
            return 3
        res = run_case(c, sim, scale=args.scale, label=label)
        print(f"validate: {c.name}: {res['verdict']['statement']}")
        results.append(res)
    idx = write_report(results, args.out)
    print(f"validate: report {idx}")
    if any(c.simulator == "dem" for c in cases):
        # results flow out: this command writes what its DEM runs made, next to its report
        from . import dem
        dem.write_calls(Path(args.out) / "dem_calls.jsonl")
        dem.write_predictions(Path(args.out) / "results.json")
    return 0


if __name__ == "__main__":
    sys.exit(main_validate())
