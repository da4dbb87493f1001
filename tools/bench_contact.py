"""Benchmark: cost of the seed 003 contact law (hertz + tangential burgers + rolling iwashita_oda)
against LIGGGHTS' built-in `hertz tangential history`, on the same settled packing, in one run.

Registered in :mod:`tools.bench` as ``contact_models`` when this module is imported
(``from . import bench_contact`` in tools/bench.py); callable on its own as
``bench_contact_models(ctx)``.

Packing: a simple-cubic lattice of n^3 spheres (n = 28: 21,952 spheres; quick: n = 12) with
diameters drawn uniformly in [1.000, 1.010] x the lattice spacing, inside six frictionless
primitive walls, relaxed with viscous damping until the overlaps have settled (the same deck then
times every law on this packing: the contact network is the same, ~6 contacts per sphere).
Laws timed, each for ``steps`` steps after a warm-up of 100 steps, in the order
history, burgers (Hertz-Mindlin phase), burgers creep phase (burgersCreep 1), repeated REPEATS
times - the interleaving cancels drift of a shared machine; the figure of merit is the loop time
per particle-step (pooled over the repeats), and the pair-only time per particle-step; the median
of the per-repeat ratios is reported too (less sensitive to a burst of load in one block).
"""
from __future__ import annotations

import re
import statistics

from . import scripted
from .runner import run_liggghts

try:
    from .bench import benchmark
except ImportError:                      # tools.bench not there: plain function
    def benchmark(name, title):
        return lambda fn: fn

GOAL_RATIO = 1.15
REPEATS = 4                # history / burgers / burgers creep blocks, interleaved
A = 1.0e-3                 # lattice spacing [m]
G, NU, RHO = 3.0e9, 0.2, 2650.0

LAWS = {
    "history": "pair_style gran model hertz tangential history",
    "burgers": "pair_style gran model hertz tangential burgers rolling_friction iwashita_oda",
    "burgers_creep": "pair_style gran model hertz tangential burgers rolling_friction iwashita_oda",
}


def contact_bench_deck(n: int, steps: int, settle: int = 3000, repeats: int = REPEATS) -> str:
    L = n * A
    E = 2 * G * (1 + NU)
    rmin = 0.5 * A
    tr = 3.14159265 * rmin * (RHO / G) ** 0.5 / (0.1631 * NU + 0.8766)
    dt = 0.15 * tr
    return scripted.render("bench_contact", L=L, a=A, E=E, NU=NU, RHO=RHO, dt=dt, settle=settle, steps=steps,
                           repeats=repeats, laws=LAWS)


_LOOP = re.compile(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")
_PAIR = re.compile(r"Pair\s+time \(%\) = ([0-9.eE+-]+)")
_ZC = re.compile(r"^\s*\d+\s+\d+\s+[0-9.eE+-]+\s+([0-9.eE+-]+)\s*$", re.M)


def parse_contact_bench(log: str) -> dict:
    """{law: [(loop_s, pair_s, steps, atoms), ...]} from the BENCH_BEGIN/END blocks of the log."""
    out: dict = {}
    for m in re.finditer(r"BENCH_BEGIN (\S+) (\d+)(.*?)BENCH_END \1 \2", log, re.S):
        block = m.group(3)
        lm, pm = _LOOP.search(block), _PAIR.search(block)
        out.setdefault(m.group(1), []).append(
            (float(lm.group(1)), float(pm.group(1)), int(lm.group(3)), int(lm.group(4))))
    return out


@benchmark("contact_models", "Seed 003 contact law: hertz+burgers+iwashita_oda vs hertz tangential history")
def bench_contact_models(ctx) -> dict:
    n = 12 if ctx.quick else 28
    steps = 200 if ctx.quick else 750
    d = ctx.rundir("contact_models")
    r = run_liggghts(contact_bench_deck(n, steps, settle=500 if ctx.quick else 3000), d, np=1, timeout=1800)
    log = r.log.read_text(errors="replace")
    data = parse_contact_bench(log)
    zc = [float(z) for z in _ZC.findall(log.split("BENCH_SETTLED")[0])]
    res = {"n_particles": n ** 3, "steps_per_law_and_repeat": steps, "repeats": REPEATS,
           "contacts_per_particle_settled": zc[-1] if zc else None}
    for law, rows in data.items():
        loop = sum(x[0] for x in rows)
        pair = sum(x[1] for x in rows)
        ps = sum(x[2] * x[3] for x in rows)
        res[f"{law}_us_per_particle_step"] = 1e6 * loop / ps
        res[f"{law}_pair_us_per_particle_step"] = 1e6 * pair / ps
    h = res["history_us_per_particle_step"]
    hp = res["history_pair_us_per_particle_step"]
    for law in ("burgers", "burgers_creep"):
        res[f"{law}_ratio"] = res[f"{law}_us_per_particle_step"] / h
        res[f"{law}_pair_ratio"] = res[f"{law}_pair_us_per_particle_step"] / hp
        per_rep = sorted(b[0] / a[0] for a, b in zip(data["history"], data[law]))
        res[f"{law}_ratio_per_repeat"] = per_rep
        res[f"{law}_ratio_median"] = statistics.median(per_rep)
    res["meets_goal"] = bool(res["burgers_ratio"] <= GOAL_RATIO and res["burgers_creep_ratio"] <= GOAL_RATIO)
    res["summary"] = [
        ("spheres (settled sc packing, 6 frictionless walls)", f"{n ** 3} ({res['contacts_per_particle_settled']} contacts/sphere)"),
        ("hertz tangential history: µs per particle-step (pair only)", f"{h:.3f} ({hp:.3f})"),
        ("hertz + burgers (HM phase) + iwashita_oda", f"{res['burgers_us_per_particle_step']:.3f} ({res['burgers_pair_us_per_particle_step']:.3f})"),
        ("hertz + burgers (creep phase) + iwashita_oda", f"{res['burgers_creep_us_per_particle_step']:.3f} ({res['burgers_creep_pair_us_per_particle_step']:.3f})"),
        ("ratio total / pair, HM phase", f"{res['burgers_ratio']:.3f} / {res['burgers_pair_ratio']:.3f}"),
        ("ratio total / pair, creep phase", f"{res['burgers_creep_ratio']:.3f} / {res['burgers_creep_pair_ratio']:.3f}"),
        ("median of the per-repeat total ratios, HM / creep phase",
         f"{res['burgers_ratio_median']:.3f} / {res['burgers_creep_ratio_median']:.3f}"),
        (f"goal total ratio <= {GOAL_RATIO}", "met" if res["meets_goal"] else "NOT met"),
    ]
    return res
