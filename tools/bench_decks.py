"""Real-deck benchmark (issue 15 item 1): what one step of each deck template costs, and where.

For every deck template (``templates/*.params.toml``) at CI scale (``--scale paper`` for the paper
decks; do not time those on a shared machine), the deck is rendered by :func:`tools.deck.render`
and its upstream run (a restart it reads) is taken from :mod:`tools.experiment` (cached). The
deck text is cut at the first line of its main loading phase (``MARKERS``: the loop label of the
shearing / consolidation) -- everything before it runs as in the real deck, so the loading phase
is set up exactly as there -- and ``run N`` (N = ``STEPS``) is appended in its place; LIGGGHTS'
timing breakdown of that last run gives the whole step and Pair / Neigh / Comm / Output / Other.
``Other`` (the fixes: mesh walls, servo, integration, variables evaluated by fixes) is split by a
``perf record`` of the same process attached when the bench run starts (symbol classes in
``CLASSES``); without perf the split is left empty.

Rows (validation/results/bench.md through tools.bench's writer): µs per particle-step of the whole
step, pair, wall/mesh contacts (fix wall/gran and its mesh neighbour lists / contact history),
other fixes (servo, integration, move/mesh, stress modules), variables/output (Variable::*,
strcmp/strtod/printf of the formula scans, fix print, thermo), the contact-law-only cost of the
same law from the contact bench (``contact_models`` in bench.json, hertz + burgers +
iwashita_oda), the ratio whole / (pair + wall) (issue 15 goal: <= 2 at CI scale, <= 1.5 at paper
scale), the particle count and the deck's steps to the end of its experiment (from the finished
run's log when one is cached, else '-').
"""
from __future__ import annotations

import json
import os
import re
import shutil
import signal
import subprocess
import time
from pathlib import Path

from . import LIGGGHTS_BIN
from .runner import mpi_env

STEPS = {"ci": 1000, "paper": 1000}
# decks whose 1000 steps last under a second (perf would attach too late) or are not their loading:
# rock_compaction's one run starts from the gas (the walls touch the discs late), so its whole
# compaction is the bench leg
CASE_STEPS = {"rock_compaction": 60000, "aggregate_oedometer": 5000, "aggregate_direct_shear": 5000}
START_FLAG = "bench_start.flag"          # written by the cut deck ('shell touch') when the bench run starts
QUICK_STEPS = 100

# case -> (loading-phase marker: the deck is cut before its first line matching it,
#          upstream case or None, files copied from the upstream run)
MARKERS = {
    "sand_triaxial": (r"^label\s+shear\b", "specimen_cylinder", ("specimen.restart",)),
    "sand_triaxial_creep": (r"^label\s+shear\b", "specimen_cylinder", ("specimen.restart",)),
    "specimen_cylinder": (r"^label\s+consolidate\b", None, ()),
    "specimen_box": (r"^label\s+consolidate\b", None, ()),
    "rockfill_triaxial": (r"^label\s+shear\b", None, ()),
    "mudstone_quick_shear": (r"^label\s+qchunk\b", None, ()),
    "mudstone_shear_creep": (r"^label\s+chunk\b", None, ()),        # first creep stage
    "periodic_triaxial": (r"^run\s+\$\{nshear\}", None, ()),           # the drained shear (one run)
}
# templates whose decks need inputs written by their Python drivers (data files, meshes, an
# upstream restart): DRIVERS[case](workdir) -> (overrides, inputs(folder) or None, files to copy);
# the CI specimens are those of the drivers (tools.bonded / tools.aggregates / tools.clusters) as
# the robustness tests build them
DRIVER_MARKERS = {
    "rock_compaction": r"^run\s+\$\{steps\}",                      # the servo compaction (one run)
    "clustered_biaxial": r"^label\s+loading\b",
    "aggregate_oedometer": r"^label\s+load\b",                       # stage=test: the 1D loading
    "aggregate_direct_shear": r"^label\s+shear\b",                   # the shear loading
}
NEEDS_DRIVER: dict = {}


def _drv_rock_compaction(work: Path):
    from . import bonded as B, clusters as C
    mat = B.Material()
    a = C.rsa_discs(760, 1e-3, 1.66e-3, 0.0254, 0.0254 * 2.0, seed=1)
    ov = B.compaction_overrides(a, mat, 1e6, 60000)
    xlo, xhi, zlo, zhi = a.box
    ybox = B.PLATE_YBOX * B.PLATE_SPAN * max(xhi - xlo, zhi - zlo)
    return ov, (lambda d: C.write_data(a, d / "specimen.data", mat.density, ntypes=2, ybox=ybox)), []


def _drv_clustered_biaxial(work: Path):
    from . import bonded as B, clusters as C
    packing = B.rock_specimen(work / "_packing", steps=50000)
    gap = 1e-3 * 2 * float(packing.r.mean())
    row = B.SEED002["5U-4"]
    mat = B.Material(young=row["E_b"], pb_modulus=row["E_b"])
    intra, inter = B.strengths(row["sigma_inter"], 8.0)
    asm = C.cluster_packing(packing, 3, seed=11, gap=gap)
    ov = B.biaxial_overrides(asm, mat, 5e6, intra, inter, True, gap, strain_rate=2.0, eps_max=0.03)
    return ov, (lambda d: B.write_biaxial_data(asm, mat, d)), []


def _aggregates(work: Path):
    from . import bonded as B
    asm = B.aggregate_of("angular", 7)
    prep_dir = work / "_aggregates_prep"
    return B, asm, prep_dir, B.prep_aggregates(asm, prep_dir)


def _drv_aggregate_oedometer(work: Path):
    B, asm, prep_dir, prep = _aggregates(work)
    ov = B.aggregate_overrides(asm)
    ov.update(stage="test", prep_Lx=prep["Lx"], prep_ztop=prep["ztop"])
    return ov, None, [prep_dir / "prep.restart"]


def _drv_aggregate_direct_shear(work: Path):
    B, asm, prep_dir, prep = _aggregates(work)
    ov = B.aggregate_overrides(asm)
    ov.update(prep_xlo=prep["xlo"], prep_Lx=prep["Lx"], prep_zlo=prep["zlo"], prep_ztop=prep["ztop"])
    return ov, (lambda d: B.write_shear_box_meshes(d, prep, ov["box_half"])), [prep_dir / "prep.restart"]


DRIVERS = {"rock_compaction": _drv_rock_compaction, "clustered_biaxial": _drv_clustered_biaxial,
           "aggregate_oedometer": _drv_aggregate_oedometer, "aggregate_direct_shear": _drv_aggregate_direct_shear}

# perf symbol classes, first match wins (order matters: wall before the generic Fix class)
CLASSES = [
    # the flexible membrane (seed 001) is the specimen's lateral boundary: its sphere contacts and
    # shell forces count as wall
    ("wall", re.compile(r"FixWallGran|TriMesh|MultiNodeMesh|SurfaceMesh|FixNeighlistMesh|FixMembraneFlexible|"
                        r"FixContactHistoryMesh|MeshModule(?!Stress)|FixMeshSurface|"
                        r"resolveTriSphere|resolveEdge|resolveCorner")),
    ("pair", re.compile(r"Pair|ContactModels|geomech::(rolling|burgers)|Granular<")),
    ("neigh", re.compile(r"Neigh|NPair|NBin|half_from|granular_bin")),
    ("variables_output", re.compile(r"Variable::|strcmp|strtod|printf|strlen|vfprintf|Input::|"
                                    r"FixPrint|Thermo|Output|atof|__mpn_|round_and_return|"
                                    r"str_to_mpn|hack_digit|strchr|memcpy")),
    ("fixes", re.compile(r"Fix|Mesh|Servo|servo")),
]

_LOOP = re.compile(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")
_PART = {k: re.compile(rf"^{k}\s+time \(%\) = ([0-9.eE+-]+) \(([0-9.eE+-]+)\)", re.M)
         for k in ("Pair", "Neigh", "Comm", "Outpt", "Other")}
_NLOCAL = re.compile(r"^Nlocal:\s+([0-9.eE+-]+) ave\s+([0-9.eE+-]+) max\s+([0-9.eE+-]+) min", re.M)
_GRID = re.compile(r"(\d+) by (\d+) by (\d+) MPI processor grid")


def cut_deck(text: str, marker: str, steps: int) -> str:
    """The deck up to (not including) the first line matching ``marker``, then ``run steps``."""
    lines = text.splitlines()
    rx = re.compile(marker)
    for i, ln in enumerate(lines):
        if rx.search(ln):
            return "\n".join(lines[:i] + [f"shell touch {START_FLAG}", f"run {int(steps)}", ""])
    raise ValueError(f"marker {marker!r} not found in the deck")


def parse_breakdown(log: str) -> dict:
    """The last run's timing breakdown: loop time, steps, atoms and the parts (s)."""
    tail = log[log.rfind("Loop time of"):]
    m = _LOOP.search(tail)
    if not m:
        raise ValueError("no 'Loop time' in the log")
    out = {"loop_s": float(m.group(1)), "procs": int(m.group(2)), "steps": int(m.group(3)),
           "atoms": int(m.group(4))}
    for k, rx in _PART.items():
        mm = rx.search(tail)
        out[k.lower()] = float(mm.group(1)) if mm else 0.0
    mm = _NLOCAL.search(tail)
    if mm:                                   # particles per rank at the end of the run
        out["nlocal"] = {"ave": float(mm.group(1)), "max": float(mm.group(2)), "min": float(mm.group(3))}
    grids = _GRID.findall(log)
    if grids:
        out["grid"] = "x".join(grids[-1])
    return out


def classify(samples: dict) -> dict:
    """perf self-samples per symbol -> shares per class (sum 1)."""
    tot = sum(samples.values()) or 1
    share = {c: 0.0 for c, _ in CLASSES}
    share["rest"] = 0.0
    for sym, n in samples.items():
        for c, rx in CLASSES:
            if rx.search(sym):
                share[c] += n / tot
                break
        else:
            share["rest"] += n / tot
    return share


def perf_symbols(data: Path) -> dict:
    p = subprocess.run(["perf", "report", "-i", str(data), "--no-children", "--sort", "symbol",
                        "--stdio", "-g", "none", "--percent-limit", "0"],
                       capture_output=True, text=True, errors="replace")
    out = {}
    for ln in p.stdout.splitlines():
        m = re.match(r"\s*([0-9.]+)%\s+\[[.k]\]\s+(.*?)\s*$", ln)
        if m:
            out[m.group(2)] = out.get(m.group(2), 0.0) + float(m.group(1))
    return out


def run_bench_deck(deck_text: str, folder: Path, files=(), binary=None, timeout=3600,
                   use_perf=True, np: int = 1) -> dict:
    """Run a cut deck on ``np`` ranks in ``folder`` (1: the binary alone, as tools.runner does);
    on 1 rank perf is attached when the deck writes START_FLAG (never on more: one process only)."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "in.bench").write_text(deck_text)
    for f in files:
        shutil.copy(f, folder / Path(f).name)
    binary = str(Path(binary or LIGGGHTS_BIN).resolve())
    cmd = ([] if np == 1 else ["mpirun", "-np", str(int(np))]) + [
        binary, "-in", "in.bench", "-log", "log.bench", "-echo", "none"]
    proc = subprocess.Popen(cmd, cwd=folder, env=mpi_env(), stdout=open(folder / "screen.txt", "w"),
                            stderr=subprocess.STDOUT)
    perf = None
    have_perf = use_perf and np == 1 and shutil.which("perf") is not None
    t0 = time.time()
    while proc.poll() is None:
        if time.time() - t0 > timeout:
            proc.kill()
            raise RuntimeError(f"bench deck timed out after {timeout} s in {folder}")
        if have_perf and perf is None:
            try:
                if (folder / START_FLAG).exists():
                    perf = subprocess.Popen(["perf", "record", "-F", "499", "-p", str(proc.pid),
                                             "-o", str(folder / "perf.data")],
                                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            except OSError:
                pass
        time.sleep(0.2)
    if perf is not None:
        try:
            perf.send_signal(signal.SIGINT)
            perf.wait(timeout=60)
        except Exception:
            perf.kill()
    log = (folder / "log.bench").read_text(errors="replace")
    if proc.returncode != 0 or "ERROR" in log:
        err = next((ln for ln in log.splitlines() if "ERROR" in ln), f"exit {proc.returncode}")
        raise RuntimeError(f"bench deck failed in {folder}: {err}")
    res = parse_breakdown(log)
    res["perf"] = {}
    if perf is not None and (folder / "perf.data").exists():
        res["perf"] = perf_symbols(folder / "perf.data")
    return res


def split(res: dict) -> dict:
    """µs per particle-step: whole, pair, wall, other fixes, variables/output, neigh+comm, rest.
    Pair, Neigh, Comm and Output are LIGGGHTS' own; Other is split with the perf shares."""
    ps = res["steps"] * res["atoms"]
    us = lambda s: 1e6 * s / ps
    out = {"whole": us(res["loop_s"]), "pair": us(res["pair"]), "neigh_comm": us(res["neigh"] + res["comm"]),
           "output": us(res["outpt"]), "other": us(res["other"])}
    sh = classify(res["perf"]) if res.get("perf") else None
    if sh:
        # perf shares of the whole step; Pair is LIGGGHTS' own, the wall gets what is left of
        # Other after the other fixes, the variable/output work and the unclassified rest (so the
        # contact-model samples under fix wall/gran count as wall, not as pair)
        out["fixes"] = out["whole"] * sh["fixes"]
        var_other = out["whole"] * sh["variables_output"]
        out["variables_output"] = out["output"] + var_other
        out["rest"] = out["whole"] * sh["rest"]
        # pair work outside LIGGGHTS' Pair timer (fix creep/clock runs its mechanical cycles inside
        # the fix: Pair reads ~0 there) is moved from Other to pair by its perf share
        pair_perf = out["whole"] * sh["pair"]
        hidden_pair = max(pair_perf - out["pair"], 0.0) if out["pair"] < 0.5 * pair_perf else 0.0
        out["pair"] += hidden_pair
        out["wall"] = max(out["other"] - out["fixes"] - var_other - out["rest"] - hidden_pair, 0.0)
        out["pair_outside_timer"] = hidden_pair
        out["perf_shares"] = sh
    return out


def _steps_to_end(case: str, scale: str):
    """Steps of the deck's whole experiment (all its runs) from the log of a finished cached run
    of the deck at its defaults (no '# overrides:' line in its deck): runs/<case>/ or deeper
    (runs/<study>/.../<case>/); the newest such run counts."""
    from . import RUNS
    found = []
    for d in list(Path(RUNS).glob(f"**/{case}/{scale}-*")):
        if not (d / "done").exists() or not (d / "log.liggghts").exists():
            continue
        decks = list(d.glob("in.*"))
        if not decks or any("# overrides:" in x.read_text(errors="replace") for x in decks):
            continue
        steps = [int(m.group(1)) for m in re.finditer(r"for (\d+) steps with", (d / "log.liggghts").read_text(errors="replace"))]
        found.append(((d / "done").stat().st_mtime, sum(steps)))
    return max(found)[1] if found else None


def _contact_law_cost():
    from .bench import RESULTS
    try:
        b = json.loads((RESULTS / "bench.json").read_text())["benchmarks"]["contact_models"]
        return b.get("burgers_us_per_particle_step"), b.get("burgers_pair_us_per_particle_step")
    except (OSError, KeyError, ValueError, TypeError):
        return None, None


def prepare_case(case: str, scale: str, d: Path, steps: int, binary=None):
    """Render ``case`` at ``scale`` into ``d``/render and cut it at its loading phase: the cut
    deck's text and the files it reads (its render folder, driver inputs, the upstream restart)."""
    from . import experiment as X
    from .deck import render
    if d.exists():
        shutil.rmtree(d)
    d.mkdir(parents=True)
    if case in DRIVERS:
        if scale != "ci":
            raise ValueError("driver-built specimens are CI scale only here")
        marker, up = DRIVER_MARKERS[case], None
        ov, inputs, extra = DRIVERS[case](workdir / "_drivers")
        deck = render(case, scale, ov, outdir=d / "render")
        if inputs is not None:
            inputs(d / "render")
    else:
        marker, up, up_files = MARKERS[case]
        deck = render(case, scale, {}, outdir=d / "render")
        extra = []
    files = [p for p in (d / "render").iterdir() if p.is_file() and p != deck] + list(extra)
    if up:
        r = X.run(up, scale, {}, 1, binary=binary)
        files += [r.folder / f for f in up_files]
    return cut_deck(deck.read_text(), marker, steps), files


def bench_case(case: str, scale: str, workdir: Path, steps: int, binary=None) -> dict:
    d = workdir / f"{case}_{scale}"
    text, files = prepare_case(case, scale, d, steps, binary=binary)
    res = run_bench_deck(text, d / "run", files, binary=binary)
    row = {"case": case, "scale": scale, "atoms": res["atoms"], "bench_steps": res["steps"],
           "breakdown_s": {k: res[k] for k in ("loop_s", "pair", "neigh", "comm", "outpt", "other")},
           "us_per_particle_step": split(res), "steps_to_end": _steps_to_end(case, scale),
           "perf_top": sorted(res.get("perf", {}).items(), key=lambda kv: -kv[1])[:15]}
    u = row["us_per_particle_step"]
    if "wall" in u and u["pair"] + u["wall"] > 0:
        row["whole_over_pair_wall"] = u["whole"] / (u["pair"] + u["wall"])
    return row


def _fmt(x, f="{:.3f}"):
    return "-" if x is None else f.format(x)


def summary_rows(rows: dict, scale: str, law, law_pair) -> list:
    """bench.md rows (quantity, value) of the deck results (values joined by ' / ')."""
    summary = [("columns (µs per particle-step unless named)",
                "whole / pair / wall+mesh / other fixes / variables+output / whole:(pair+wall) / "
                "particles / steps to the end"),
               ("contact law only (contact bench: hertz+burgers+iwashita_oda, whole / pair)",
                f"{_fmt(law)} / {_fmt(law_pair)}")]
    for case, r in rows.items():
        if "error" in r:
            summary.append((f"{case} ({scale})", f"FAILED: {r['error'][:200]}"))
            continue
        u = r["us_per_particle_step"]
        summary.append((f"{case} ({scale}, {r['bench_steps']} steps of the loading phase)",
                        " / ".join([_fmt(u["whole"]), _fmt(u["pair"]), _fmt(u.get("wall")), _fmt(u.get("fixes")),
                                    _fmt(u.get("variables_output", u["output"])),
                                    _fmt(r.get("whole_over_pair_wall"), "{:.2f}"), str(r["atoms"]),
                                    _fmt(r["steps_to_end"], "{:d}")])))
    for case, why in NEEDS_DRIVER.items():
        summary.append((f"{case} ({scale})", f"not benchmarked: {why}"))
    summary += [
        ("how to read the rows",
         "1 rank; the loading phase of each deck (cut at its marker, everything before it run as in "
         "the deck); wall-clock on a 2-core machine shared with other sessions (load average in the "
         "header): the absolute µs move 2-3x between runs, the shares and whole:(pair+wall) much less"),
        ("which parts are 'wall'", "fix wall/gran mesh contacts and their mesh neighbour lists; the "
         "flexible membrane (rockfill_triaxial) is the lateral wall; periodic_triaxial has no wall "
         "(its stress servo is equal-style variables evaluated every step: variables+output)"),
        ("pair outside LIGGGHTS' Pair timer", "fix creep/clock (mudstone_shear_creep) cycles the "
         "mechanics inside the fix: its pair work is taken from perf and moved from Other to pair"),
        ("driver-built specimens (CI)", "rock_compaction, clustered_biaxial: tools.bonded / tools.clusters "
         "specimens (760 discs); aggregate_*: tools.aggregates angular aggregates (seed 7) and their "
         "stage=prep restart; as the robustness tests build them"),
    ]
    return summary


def select_cases(scale: str, only=None) -> list:
    """The templates benchmarked at ``scale`` (driver-built specimens: CI only), or ``only`` of
    them (``--case``); a name that is not one of them is an error naming it."""
    cases = list(MARKERS) + (list(DRIVERS) if scale == "ci" else [])
    if only:
        bad = [c for c in only if c not in cases]
        if bad:
            raise ValueError(f"bench --case: {bad} not benchmarked at scale {scale}; known: {cases}")
        cases = [c for c in cases if c in only]
    return cases


def _merge_previous(ctx, name: str, scale: str, rows: dict) -> dict:
    """With --case: the rows of the templates not run now come from the last run of the same
    benchmark and scale (bench.json), so one template can be re-measured without the others;
    every row keeps its own date (``measured``)."""
    if not getattr(ctx, "cases", None):
        return rows
    old = (getattr(ctx, "previous", {}) or {}).get(name, {}).get("decks", {})   # same benchmark and --scale
    order = select_cases(scale)
    merged = {**{k: v for k, v in old.items() if k not in rows}, **rows}
    return {k: merged[k] for k in order if k in merged}


def bench_decks(ctx) -> dict:
    scale = getattr(ctx, "scale", "ci") or "ci"
    steps = QUICK_STEPS if ctx.quick else STEPS[scale]
    cases = select_cases(scale, getattr(ctx, "cases", None))
    law, law_pair = _contact_law_cost()
    rows = {}
    for case in cases:
        try:
            n = steps if ctx.quick else CASE_STEPS.get(case, steps)
            rows[case] = bench_case(case, scale, ctx.workdir / "decks", n)
        except Exception as exc:                       # one deck failing does not stop the others
            rows[case] = {"error": f"{type(exc).__name__}: {exc}"[:500]}
        rows[case]["measured"] = time.strftime("%Y-%m-%d %H:%M")
    rows = _merge_previous(ctx, "decks", scale, rows)
    summary = summary_rows(rows, scale, law, law_pair)
    return {"scale": scale, "steps": steps, "contact_law_us": law, "contact_law_pair_us": law_pair,
            "decks": rows, "summary": summary}


# issue 15 item 4: 2-rank speedup goal on every paper-scale deck
SPEEDUP_GOAL = 1.7
RANKS = (1, 2)


def rank_row(case: str, runs: dict) -> dict:
    """Speedup of the loading phase (loop time on 1 rank / on n ranks) and the particle balance
    (max / mean particles per rank at the end of the leg) of each n."""
    t1 = runs[1]["loop_s"]
    row = {"case": case, "atoms": runs[1]["atoms"], "steps": runs[1]["steps"],
           "loop_s": {n: r["loop_s"] for n, r in runs.items()}, "ranks": {}}
    for n, r in runs.items():
        if n == 1:
            continue
        nl = r.get("nlocal") or {}
        row["ranks"][n] = {"speedup": t1 / r["loop_s"], "grid": r.get("grid"),
                           "imbalance": (nl["max"] / nl["ave"]) if nl.get("ave") else None,
                           "pair_share_1rank": runs[1]["pair"] / t1 if t1 else None,
                           "comm_share": r["comm"] / r["loop_s"] if r["loop_s"] else None}
    return row


def bench_ranks(ctx) -> dict:
    """Every deck's loading phase (the same cut deck as the 'decks' benchmark, no perf) on 1 and on
    2 ranks, one after the other on the same machine: the speedup and the grid/balance behind it."""
    scale = getattr(ctx, "scale", "ci") or "ci"
    steps = QUICK_STEPS if ctx.quick else STEPS[scale]
    rows = {}
    for case in select_cases(scale, getattr(ctx, "cases", None)):
        try:
            n = steps if ctx.quick else CASE_STEPS.get(case, steps)
            d = ctx.workdir / "ranks" / f"{case}_{scale}"
            text, files = prepare_case(case, scale, d, n)
            runs = {np_: run_bench_deck(text, d / f"np{np_}", files, use_perf=False, np=np_) for np_ in RANKS}
            rows[case] = rank_row(case, runs)
        except Exception as exc:
            rows[case] = {"error": f"{type(exc).__name__}: {exc}"[:500]}
        rows[case]["measured"] = time.strftime("%Y-%m-%d %H:%M")
        rows[case]["load_average_1min"] = os.getloadavg()[0]
    rows = _merge_previous(ctx, "ranks", scale, rows)
    return {"scale": scale, "steps": steps, "decks": rows, "summary": ranks_summary(rows, scale)}


def ranks_summary(rows: dict, scale: str) -> list:
    """bench.md rows (quantity, value) of the rank benchmark."""
    summary = [("columns", "particles / loading-phase steps / loop time 1 rank, 2 ranks [s] / speedup / "
                           "processor grid / particles per rank max:mean / Comm share on 2 ranks / "
                           "measured (UTC, 1-min load average at the end)")]
    for case, r in rows.items():
        if "error" in r:
            summary.append((f"{case} ({scale})", f"FAILED: {r['error'][:200]}"))
            continue
        r2 = {int(k): v for k, v in r["ranks"].items()}[2]          # int keys (str after a JSON round trip)
        loop = {int(k): v for k, v in r["loop_s"].items()}
        ok = "" if scale != "paper" else (" (goal >= %.1f %s)" % (SPEEDUP_GOAL, "met" if r2["speedup"] >= SPEEDUP_GOAL else "NOT met"))
        summary.append((f"{case} ({scale})", " / ".join([
            str(r["atoms"]), str(r["steps"]), f"{loop[1]:.2f}, {loop[2]:.2f}",
            f"{r2['speedup']:.2f}{ok}", str(r2["grid"]), _fmt(r2["imbalance"], "{:.2f}"),
            _fmt(r2["comm_share"], "{:.2f}"),
            f"{r.get('measured', '-')} ({_fmt(r.get('load_average_1min'), '{:.1f}')})"])))
    summary.append(("how to read the rows", "the 1-rank and 2-rank legs run one after the other on the "
                    "same machine (load average in the header); the speedup is of LIGGGHTS' loop time of "
                    "the loading phase, everything before it excluded"))
    return summary


try:
    from .bench import benchmark
    bench_ranks = benchmark("ranks", "Real decks: 2-rank speedup of the loading phase (issue 15)")(bench_ranks)
    bench_decks = benchmark("decks", "Real decks: µs per particle-step of the loading phase, by part (issue 15)")(bench_decks)
except ImportError:                                    # pragma: no cover
    pass
