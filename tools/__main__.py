"""Command line: python -m tools <command> ...

  deck render NAME [--scale ci|paper] [--set key=value ...] [--out DIR]
  deck render-all
  run specimen [--geometry box|cylinder] [--scale ci|paper] [--np N] [--set key=value ...]
  analyse specimen RUN_DIR
  validate [--scale ci|paper] [--np N] [--case path.toml]
  bench
"""
from __future__ import annotations

import argparse
import json
import sys


def _kv(items):
    out = {}
    for it in items or []:
        if "=" not in it:
            raise SystemExit(f"--set expects key=value, got {it!r}")
        k, v = it.split("=", 1)
        out[k] = v
    return out


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ["validate"]:
        from .validation.cli import main_validate
        return main_validate(argv[1:])
    if argv[:1] == ["bench"]:
        from .bench import main_bench
        return main_bench(argv[1:])
    p = argparse.ArgumentParser(prog="python -m tools", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="cmd", required=True)
    d = sub.add_parser("deck")
    dsub = d.add_subparsers(dest="dcmd", required=True)
    r = dsub.add_parser("render")
    r.add_argument("name")
    r.add_argument("--scale", default="ci", choices=["ci", "paper"])
    r.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    r.add_argument("--out", default=None)
    dsub.add_parser("render-all")
    rn = sub.add_parser("run")
    rn.add_argument("what", choices=["specimen"])
    rn.add_argument("--geometry", default="box", choices=["box", "cylinder"])
    rn.add_argument("--scale", default="ci", choices=["ci", "paper"])
    rn.add_argument("--np", type=int, default=1)
    rn.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    an = sub.add_parser("analyse")
    an.add_argument("what", choices=["specimen"])
    an.add_argument("run_dir")
    a = p.parse_args(argv)
    from .deck import DeckError
    try:
        if a.cmd == "deck" and a.dcmd == "render":
            from .deck import render
            print(render(a.name, a.scale, _kv(a.set), outdir=a.out))
        elif a.cmd == "deck":
            from .deck import render_all
            for path in render_all():
                print(path)
        elif a.cmd == "run":
            from .specimen import run_specimen
            run_dir, res = run_specimen(a.geometry, a.scale, a.np, _kv(a.set))
            print((run_dir / "report.md").read_text())
            print(f"outputs in {run_dir}")
        elif a.cmd == "analyse":
            from .specimen import analyse
            print(json.dumps(analyse(a.run_dir), indent=2))
    except DeckError as exc:
        print(f"ERROR: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
