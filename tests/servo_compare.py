"""Side-by-side: fix servo/wall/stress vs LIGGGHTS fix mesh/surface/stress/servo (force PID).

Same deck (tests/servo_decks.platen_bed_deck: 413 Hertz spheres pluviated in an 18 mm square
cell, a top mesh platen placed 1 mm above the bed), same vmax, targets 100 kPa then 200 kPa.
Run:  .venv/bin/python tests/servo_compare.py [workdir]   (prints a markdown table)
"""
from __future__ import annotations

import statistics
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import servo_decks as sd  # noqa: E402
from tools.runner import run_liggghts  # noqa: E402

VMAX = 0.4
STAGES = ((1.0e5, 14000), (2.0e5, 8000))
BAND = 0.01

CASES = [
    ("servo/wall/stress alpha 0.5 (default)", "own", dict(alpha=0.5)),
    ("servo/wall/stress alpha 1.0", "own", dict(alpha=1.0)),
    ("servo/wall/stress alpha 0.2", "own", dict(alpha=0.2)),
    ("servo/wall/stress alpha 0.5, damping off (pure Eq. 9)", "own", dict(alpha=0.5, extra="damping off")),
    ("mesh/surface/stress/servo kp 5 (doc example)", "pid", dict(kp=5.0)),
    ("mesh/surface/stress/servo kp 1", "pid", dict(kp=1.0)),
    ("mesh/surface/stress/servo kp 20", "pid", dict(kp=20.0)),
]


def stage_metrics(rows, target, t_from):
    t = [r[0] for r in rows]
    s = [r[1] for r in rows]
    ts, ov, _ = sd.settle_metrics(t, s, target, band=BAND, t_from=t_from)
    tail = s[int(0.7 * len(s)):]
    err = [x / target - 1.0 for x in tail]
    return dict(settle_ms=None if ts is None else 1e3 * (ts - t_from), overshoot=100 * ov,
                mean_err=100 * statistics.fmean(err), max_err=100 * max(abs(e) for e in err))


def run_case(work: Path, servo: str, kw: dict, stages=STAGES):
    sd.VMAX = VMAX
    sd.write_platen(work)
    deck = sd.platen_bed_deck(servo, stages[0][0], 0, stages=stages, **kw)
    res = run_liggghts(deck, work, np=1)
    rows = sd.read_series(work / "servo.txt")
    t_b = (sd.SETTLE_STEPS + stages[0][1]) * sd.DT + 0.5 * sd.DT
    r1 = [r for r in rows if r[0] <= t_b]
    r2 = [r for r in rows if r[0] > t_b]
    t_contact = next(r[0] for r in r1 if r[1] > 0.1 * stages[0][0])
    return stage_metrics(r1, stages[0][0], t_contact), stage_metrics(r2, stages[1][0], r2[0][0]), res.wall_s


def fmt(x, nd=2):
    return "never" if x is None else f"{x:.{nd}f}"


# the same two controllers, unchanged settings, at other stress levels (gain robustness)
LEVELS = (((1.0e4, 14000), (2.0e4, 8000)), ((3.0e5, 14000), (6.0e5, 8000)))
LEVEL_CASES = (CASES[0], CASES[4])


def table(base: Path, cases, stages, tag):
    s1, s2 = stages[0][0] / 1e3, stages[1][0] / 1e3
    print(f"\n| servo | {s1:g} kPa: settle (ms) | overshoot (%) | hold mean / max err (%) | "
          f"{s1:g}->{s2:g} kPa: settle (ms) | overshoot (%) | hold mean / max err (%) | wall time (s) |")
    print("|---|---|---|---|---|---|---|---|")
    for i, (name, servo, kw) in enumerate(cases):
        m1, m2, wall = run_case(base / f"{tag}_case{i}", servo, kw, stages)
        print(f"| {name} | {fmt(m1['settle_ms'])} | {m1['overshoot']:.2f} | {m1['mean_err']:+.3f} / {m1['max_err']:.3f} | "
              f"{fmt(m2['settle_ms'])} | {m2['overshoot']:.2f} | {m2['mean_err']:+.3f} / {m2['max_err']:.3f} | {wall:.1f} |")


def main():
    base = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp(prefix="servo_cmp_"))
    table(base, CASES, STAGES, "main")
    for k, st in enumerate(LEVELS):
        table(base, LEVEL_CASES, st, f"level{k}")


if __name__ == "__main__":
    main()
