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
from .schema import SchemaError, at_scale, load_case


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


def in_default_list(path: Path) -> bool:
    """A shipped case is in the default list unless its [case] says ``in_default_list = false``
    (a long study, run by naming it: make validate CASE=...). An unreadable file stays in the
    list, so that its error is reported."""
    import tomllib
    try:
        return tomllib.loads(Path(path).read_text()).get("case", {}).get("in_default_list", True) is not False
    except (OSError, ValueError):
        return True


def main_validate(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tools validate", description=__doc__.splitlines()[0])
    ap.add_argument("--scale", choices=("ci", "paper"), default=None,
                    help="deck scale of every case (a case at another scale than its [dem].scale needs a "
                         "[dem.<scale>] table); default: each case's [dem].scale, replicas as at ci")
    ap.add_argument("--case", action="append", default=None,
                    help="case TOML (repeatable; default: every validation/cases/*.toml except the worked "
                         "example and the cases with [case].in_default_list = false)")
    ap.add_argument("--np", type=int, default=1, help="MPI ranks per DEM run")
    ap.add_argument("--jobs", type=int, default=None, help="concurrent DEM runs (default: [dem].jobs, else 1)")
    ap.add_argument("--runs", default=None, help="DEM run cache root (default: [dem].runs, else runs/)")
    ap.add_argument("--binary", default=None,
                    help="LIGGGHTS binary (default build/bin/liggghts; its build id keys the run cache)")
    ap.add_argument("--simulator", choices=("surrogate", "dem"), default=None)
    ap.add_argument("--out", default=None,
                    help="report folder (default: validation/report for the shipped cases; "
                         "<case folder>/report/<case name> for a case of your own)")
    ap.add_argument("--check", action="store_true", help="validate case files only")
    args = ap.parse_args(argv)
    if not args.case:
        args.case = [str(p) for p in sorted((ROOT / "validation" / "cases").glob("*.toml"))
                     if p.name != "example_user_case.toml" and in_default_list(p)]
    shipped = (ROOT / "validation" / "cases").resolve()
    own = [Path(c).resolve() for c in args.case if Path(c).resolve().parent != shipped]
    if args.out is None:     # a user's case writes only into its own folder, never the project's
        args.out = str(own[0].parent / "report" / own[0].stem) if own else str(ROOT / "validation" / "report")
    from .adaptors.common import Context
    from ..experiment import Progress
    ctx = Context(scale=args.scale, np=args.np, runs_root=Path(args.runs).resolve() if args.runs else None,
                  jobs=args.jobs, out_dir=Path(args.out),
                  binary=Path(args.binary).resolve() if args.binary else None,
                  progress=Progress("validate", jobs=args.jobs or 1))
    cases = []
    for c in args.case:
        try:
            cases.append(at_scale(load_case(Path(c), simulator=args.simulator), args.scale))
        except SchemaError as exc:
            print(f"validate: ERROR: {exc}", file=sys.stderr)
            return 2
    rep_scale = args.scale or "ci"       # replicas: [case].replicas at paper, <= [loop].ci_replicas at ci
    if args.check:
        from .loop import design
        for c in cases:
            print(f"validate: {c.path}: ok ({len(c.observables)} observables, "
                  f"{len(c.candidates)} candidates, simulator {c.simulator})")
            if c.simulator == "dem":
                from . import dem as _dem
                print(f"validate:   {_dem.label(c)}; at most {_dem.planned_runs(c, rep_scale)} DEM runs")
            d = design(c)
            print(f"validate:   compared on {d['compare_on']} ({d['n']} points); a cause is named at "
                  f"dBIC < -{d['bic_threshold']:g} and a gain >= {100 * d['min_gain']:.0f} %"
                  + (" of the cross-validated (by condition) RMS z" if d["gain_on"] == "cross_validation" else ""))
            for n, r in d["candidates"].items():
                print(f"validate:   {n} (k = {r['k']}): reachable only if the baseline misses by "
                      f"chi2 > {r['required_chi2']:.3g} (RMS z > {r['required_rms_z']:.3g} per point)")
        return 0
    from .loop import run_case
    from .report import write_report
    results = []
    import dataclasses
    for c in cases:
        cctx = ctx
        if args.runs is None and c.path.resolve() in own:
            # its own run cache: [dem].runs relative to the case file, else runs/ next to it
            r = Path(c.raw.get("dem", {}).get("runs", "runs"))
            cctx = dataclasses.replace(ctx, runs_root=r if r.is_absolute() else c.path.resolve().parent / r)
        try:
            sim, label = get_simulator(c.simulator, cctx)
        except RuntimeError as exc:
            print(f"validate: ERROR: {c.path}: {exc}", file=sys.stderr)
            return 3
        if c.simulator == "dem":
            from . import dem as _dem
            label = _dem.label(c)
            # progress lines count against the runs this case may ask for (an upper bound)
            prog, most = cctx.progress, _dem.planned_runs(c, rep_scale)
            prog.expected = (prog.expected or 0) + most
            prog.bound = True
            if args.jobs is None:
                prog.jobs = max(int(c.raw.get("dem", {}).get("jobs", 1)), 1)
            print(f"validate: {c.name}: at most {most} DEM runs (cache hits included)", flush=True)
        # --scale sets the replica count (ci: at most [loop].ci_replicas); the decks run at the
        # case's [dem].scale (at_scale: --scale's, with the case's [dem.<scale>] table), which the
        # label states
        res = run_case(c, sim, scale=rep_scale, label=label)
        print(f"validate: {c.name}: {res['verdict']['statement']}")
        results.append(res)
    idx = write_report(results, args.out)
    print(f"validate: report {idx}")
    if any(c.simulator == "dem" for c in cases):
        # results flow out: this command writes what its DEM runs made, next to its report
        from . import dem
        dem.write_calls(Path(args.out) / "dem_calls.jsonl")
        from .adaptors import periodic
        if periodic.FLAGS:        # runs whose specimen or rate is not what the case asked for
            import json
            (Path(args.out) / "run_flags.json").write_text(json.dumps(periodic.FLAGS, indent=1))
            print(f"validate: {len(periodic.FLAGS)} flagged run(s): {Path(args.out) / 'run_flags.json'}")
        dem.write_predictions(Path(args.out) / "results.json")
    return 0


if __name__ == "__main__":
    sys.exit(main_validate())
