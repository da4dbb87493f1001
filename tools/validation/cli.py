"""``python -m tools validate --scale ci|paper --case path.toml [--case ...]``.

Options: ``--simulator surrogate|dem`` overrides [case].simulator; ``--out DIR`` (default
validation/report); ``--check`` validates the case files only (no simulation).
Exit codes: 0 ok, 2 a schema/data error (message names the file and the field), 3 no simulator.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .. import ROOT
from .schema import SchemaError, load_case


def get_simulator(kind: str):
    if kind == "surrogate":
        from . import surrogate
        return surrogate.simulate, surrogate.LABEL
    try:
        from . import dem            # the DEM adaptor (renders and runs LIGGGHTS decks)
    except ImportError as exc:
        raise RuntimeError("the DEM simulator adaptor tools/validation/dem.py is not wired yet "
                           "(use --simulator surrogate for development)") from exc
    return dem.simulate, getattr(dem, "LABEL", "DEM (LIGGGHTS)")


def main_validate(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tools validate", description=__doc__.splitlines()[0])
    ap.add_argument("--scale", choices=("ci", "paper"), default="ci")
    ap.add_argument("--case", action="append", default=None,
                    help="case TOML (repeatable; default: every validation/cases/*.toml except the worked example)")
    ap.add_argument("--np", type=int, default=1, help="MPI ranks per DEM run")
    ap.add_argument("--simulator", choices=("surrogate", "dem"), default=None)
    ap.add_argument("--out", default=str(ROOT / "validation" / "report"))
    ap.add_argument("--check", action="store_true", help="validate case files only")
    args = ap.parse_args(argv)
    if not args.case:
        args.case = [str(p) for p in sorted((ROOT / "validation" / "cases").glob("*.toml"))
                     if p.name != "example_user_case.toml"]
    import os
    os.environ["GEOMECH_DEM_NP"] = str(args.np)        # read by tools/validation/dem.py
    os.environ["GEOMECH_DEM_SCALE"] = args.scale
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
            sim, label = get_simulator(c.simulator)
        except RuntimeError as exc:
            print(f"validate: ERROR: {c.path}: {exc}", file=sys.stderr)
            return 3
        res = run_case(c, sim, scale=args.scale, label=label)
        print(f"validate: {c.name}: {res['verdict']['statement']}")
        results.append(res)
    idx = write_report(results, args.out)
    print(f"validate: report {idx}")
    return 0


if __name__ == "__main__":
    sys.exit(main_validate())
