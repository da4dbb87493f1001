"""What every DEM adaptor shares: the run context and the case's ``[dem]`` table.

Settings reach the adaptors only through a :class:`Context` (no environment variables): the
command line (tools/validation/cli.py) builds one, ``tools.validation.dem.simulator(ctx)`` binds
it. Precedence: the case's ``[dem].scale`` over ``ctx.scale`` (default ci); ``ctx.runs_root``
and ``ctx.jobs`` over the case's ``[dem].runs`` / ``[dem].jobs`` (a private, e.g. cold, cache for
a timing run), else runs/ and 1.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ... import ROOT
from ... import experiment as X
from ...deck import ParamSet, params_file

# (insertion, size-class) seeds per replica; LIGGGHTS needs primes > 10000 (random.cpp)
SEEDS = [(15485863, 32452843), (15485867, 32452867), (15485917, 32452909),
         (15485927, 32452883), (15485933, 32452919), (15485941, 32452921)]


@dataclass(frozen=True)
class Context:
    """Run settings of one validation command: deck scale, MPI ranks per run, cache root,
    concurrent LIGGGHTS runs, report folder (None: the case's value or the default)."""
    scale: str | None = None
    np: int = 1
    runs_root: Path | None = None
    jobs: int | None = None
    out_dir: Path | None = None
    progress: object | None = None      # tools.experiment.Progress: one line per finished run
    binary: Path | None = None          # LIGGGHTS binary (default build/bin/liggghts); a pinned copy
                                        # keeps a long study on one build while others rebuild


DEFAULT = Context()


def cfg(case) -> dict:
    """The case file's optional ``[dem]`` table (validation/README.md, 'DEM options')."""
    raw = getattr(case, "raw", None) or {}
    return dict(raw.get("dem", {}))


def scale(ctx: Context, case=None) -> str:
    if case is not None and cfg(case).get("scale"):
        return str(cfg(case)["scale"])
    return ctx.scale or "ci"


def run_root(ctx: Context, case):
    r = ctx.runs_root or cfg(case).get("runs")
    if not r:
        return None                       # tools.experiment default: runs/
    p = Path(r)
    return p if p.is_absolute() else ROOT / p


def jobs(ctx: Context, case=None) -> int:
    """LIGGGHTS runs at once (ctx.jobs, else [dem].jobs, else 1)."""
    j = ctx.jobs or (cfg(case).get("jobs") if case is not None else None)
    return max(int(j or 1), 1)


def pmap(ctx, case, fn, items):
    """[fn(x) for x in items], on up to jobs threads (each run waits for a run slot)."""
    return X.pmap(fn, items, jobs(ctx, case))


def run(ctx, case, template, ov, upstream=None, upstream_files=()):
    """tools.experiment.run of ``template`` at the case's scale, ranks, cache root and run slots."""
    return X.run(template, scale(ctx, case), ov, ctx.np, upstream, runs_root=run_root(ctx, case),
                 upstream_files=upstream_files, slots=X.slots(jobs(ctx, case)), timeout=3600,
                 progress=ctx.progress, binary=ctx.binary)


def declared(template) -> set:
    return set(ParamSet(params_file(template)).params)


def seeds(seed) -> tuple:
    return SEEDS[(int(seed) - 1) % len(SEEDS)]


def param_value(ctx, template, name, case):
    return ParamSet(params_file(template)).resolve(scale(ctx, case), {})[name]
