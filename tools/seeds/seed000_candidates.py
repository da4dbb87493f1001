"""Seed 000, second turn (issue 16, item 1): discriminate the candidate causes by measurement.

Each candidate is ONE controlled change of the calibrated model R' (the mudstone decks' defaults,
``seed000_calibration.json``), run through the same five-stage creep schedule (100 ... 500 kPa,
``templates/mudstone_shear_creep.params.toml``) on the same packings (``seed``/``seed_sizes``
pairs below, >= 2), read with the seed 000 protocol's stage predictions (Chen's superposition,
``tools.seeds.seed000_direct_shear.predict_stages``). The table gives per candidate and packing
the calibration stages' creep strain after deceleration, t_d and creep share next to the lab's
(validation/data/mudstone_creep_stages.csv: 100/200 kPa only; 300/400 kPa are withheld and
never read), and the first stage whose stress is not held (the paper's text: every stage from 100
to 400 kPa held, failure in the 500 kPa stage).

    python -m tools.seeds.seed000_candidates [--study causes|sensitivity|axial_beta1|clock_sigma_a|clock_rate_law|bond_creep|paper_clock]
        [--only NAME ...] [--packings 2] [--scale ci]
        [--jobs 1] [--out validation/results/seed000_candidates]

writes ``<out>.json`` (every number, the run folders, the command line), ``<out>.md`` (the
table; the sensitivity study adds the elasticities) and ``<out>.png`` (the five-stage curves,
tools.plots.seed000.plot_candidates). The studies are defined in ``seed000_studies``. Runs go through tools.experiment (cached by deck text, ranks and binary), one progress
line per run.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

from .. import ROOT
from .. import experiment as X

from .seed000_studies import (CANDIDATES, PAPER_PARTICLE_CANDIDATES, SCALE_CANDIDATES,  # noqa: F401
                              STUDIES, TEMPLATE, TITLES, scale_overrides)
from .seed000_direct_shear import PACKINGS   # (insertion seed, size seed); the first: the decks' own

CALIBRATION_STAGES_KPA = (100.0, 200.0)


def lab_stages() -> dict:
    """The lab's calibration-stage numbers (100/200 kPa rows of mudstone_creep_stages.csv)."""
    from .seed000_direct_shear import stages_table
    t = stages_table()
    out = {}
    for _, row in t.iterrows():
        tau = float(row["tau_kPa"])
        if tau in CALIBRATION_STAGES_KPA:
            out[tau] = {k: row[k] for k in row.index if k not in ("tau_kPa",)}
    return out


def one(name: str, packing: int, scale: str, slots=None, progress=None, cached_only=False,
        study: dict | None = None) -> dict | None:
    over, why = (study or CANDIDATES)[name]
    seed, seed_sizes = PACKINGS[packing]
    ov = {}
    if name in PAPER_PARTICLE_CANDIDATES:
        # paper particle sizes, every other value at CI's -- except what the candidate itself sets
        # (e.g. the converged clock of the bond-creep candidate), which is applied on top
        scale = "paper"
        ov.update(scale_overrides())
    ov.update(over)
    ov.update(seed=seed, seed_sizes=seed_sizes)
    t0 = time.time()
    r = X.run(TEMPLATE, scale, ov, 1, slots=slots, timeout=4 * 3600, quiet=True, progress=progress,
              cached_only=cached_only)
    if r is None:
        return None
    from .seed000_direct_shear import predict_stages
    doc = predict_stages(r.folder, calibration={"candidate": name, "overrides": ov})
    rows = doc["predictions"]
    failed = [p["tau_kPa"] for p in rows if not p["stress_held"]]
    from .. import direct_shear as DS
    recs, raw = DS.creep_records(r.folder)
    reached = max((x["tau"] for x in recs if x["metrics"] is not None), default=0.0) / 1e3
    # creep failure: the deck's strain_fail reached (summary 'failed'), in the last stage reached
    failure_stage = reached if raw["failed"] else None
    return {"candidate": name, "packing": packing, "scale": scale, "overrides": ov, "why": why,
            "natoms": _natoms(r.folder), "intact_bonds": intact_bonds(r.folder), "run_wall_s": _run_wall(r.folder),
            "run": str(r.folder.relative_to(ROOT)) if r.folder.is_relative_to(ROOT) else str(r.folder),
            "wall_s": round(time.time() - t0, 1), "cached": r.cached,
            "stages": rows, "first_failed_stage_kPa": min(failed) if failed else None,
            "creep_failure_stage_kPa": failure_stage}


def intact_bonds(folder) -> dict:
    """Intact parallel bonds when the shear load starts (key "0") and at the end of each stage
    ("1" ... "5"; the deck's n_intact column of shear.print)."""
    from .. import direct_shear as DS
    pr = DS.read_shear_print(folder)
    st = pr["stage"].astype(int)
    out = {}
    for k in sorted(set(st)):
        out[str(k)] = int(pr["n_intact"][st == k][-1])
    return out


def _natoms(folder):
    from ..readers import read_summary
    try:
        return int(read_summary(Path(folder) / "specimen.summary", missing_ok=True).get("natoms", 0)) or None
    except (OSError, ValueError):
        return None


def _run_wall(folder):
    """LIGGGHTS wall time of the run (tools.experiment's run.json; 1 rank), cached or not."""
    try:
        return float(json.loads((Path(folder) / "run.json").read_text())["wall_s"])
    except (OSError, ValueError, KeyError, TypeError):
        return None


def _fmt(v, f="{:.2e}"):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "—"
    return f.format(v)


def _intact(ib) -> str:
    if not ib or not ib.get("0"):
        return "—"
    n0 = ib["0"]
    return " / ".join(f"{100 * ib[k] / n0:.0f}" for k in sorted(ib, key=int) if k != "0")


def table(results: list, lab: dict) -> str:
    head = ("| candidate | packing | ε_c 100 kPa | ε_c 200 kPa | t_d 100 / 200 (h) | share 100 / 200 | "
            "median τ / target, stages 100 … 500 kPa (%) | creep time reached per stage (h; * truncated) | "
            "first stage < 95 % | creep failure (strain_fail) | bonds intact after stages 1 … 5 (% of the initial) | "
            "run wall (s, 1 rank) |")
    lines = [head, "|" + "---|" * 12]
    l1, l2 = lab.get(100.0, {}), lab.get(200.0, {})

    def lab_v(d, k):
        try:
            return float(d[k])
        except (KeyError, TypeError, ValueError):
            return None
    lines.append(f"| **lab** (mudstone_creep_stages.csv) | — | {_fmt(lab_v(l1, 'creep_strain_after_decel_1'))} | "
                 f"{_fmt(lab_v(l2, 'creep_strain_after_decel_1'))} | "
                 f"{_fmt(lab_v(l1, 'decel_duration_h'), '{:.0f}')} / {_fmt(lab_v(l2, 'decel_duration_h'), '{:.0f}')} | "
                 f"{_fmt(lab_v(l1, 'creep_share_1'), '{:.2f}')} / {_fmt(lab_v(l2, 'creep_share_1'), '{:.2f}')} | "
                 "100 … 400 held (paper's text) | 168 each | — | 500 kPa stage (paper's text) | — | — |")
    for r in results:
        st = {round(p["tau_kPa"]): p for p in r["stages"]}
        a, b = st.get(100, {}), st.get(200, {})
        fs = r["first_failed_stage_kPa"]
        name = r["candidate"] + (f" ({r['natoms']:,} spheres)" if r.get("scale") == "paper" and r.get("natoms") else "")
        lines.append(f"| {name} | {r['packing']} | {_fmt(a.get('creep_strain_after_decel'))} | "
                     f"{_fmt(b.get('creep_strain_after_decel'))} | "
                     f"{_fmt(a.get('decel_duration_h'), '{:.0f}')} / {_fmt(b.get('decel_duration_h'), '{:.0f}')} | "
                     f"{_fmt(a.get('creep_share'), '{:.2f}')} / {_fmt(b.get('creep_share'), '{:.2f}')} | "
                     + " / ".join(_fmt(100 * p["median_creep_stress_kPa"] / p["tau_kPa"], "{:.0f}")
                                  if p.get("median_creep_stress_kPa") is not None else "—"
                                  for p in sorted(r["stages"], key=lambda p: p["tau_kPa"])) + " | "
                     + " / ".join(_fmt(p.get("stage_creep_time_h"), "{:.0f}") + ("*" if p.get("truncated") else "")
                                  for p in sorted(r["stages"], key=lambda p: p["tau_kPa"])) + " | "
                     f"{'none' if fs is None else _fmt(fs, '{:.0f}')} | "
                     f"{'none' if r.get('creep_failure_stage_kPa') is None else _fmt(r['creep_failure_stage_kPa'], '{:.0f}')} | "
                     f"{_intact(r.get('intact_bonds'))} | {_fmt(r.get('run_wall_s'), '{:.0f}')} |")
    return "\n".join(lines)


def elasticities(results: list) -> dict:
    """{(parameter, stage kPa, field): d ln y / d ln p} from the halved and doubled runs of the
    same packing: ln(y(2p) / y(p/2)) / ln 4 (None where a value is missing or not > 0)."""
    by = {(r["candidate"], r["packing"]): {round(p["tau_kPa"]): p for p in r["stages"]} for r in results}
    out = {}
    for (name, pk), st in by.items():
        if not name.endswith("_double"):
            continue
        par = name[: -len("_double")]
        lo = by.get((par + "_half", pk))
        if lo is None:
            continue
        for tau in CALIBRATION_STAGES_KPA:
            for f in ("creep_strain_after_decel", "decel_duration_h", "creep_share"):
                a, b = (lo.get(round(tau)) or {}).get(f), (st.get(round(tau)) or {}).get(f)
                ok = a is not None and b is not None and a > 0 and b > 0
                out.setdefault((par, tau, f), []).append(math.log(b / a) / math.log(4.0) if ok else None)
    return out


def elasticity_table(results: list) -> str:
    """Markdown: elasticity d ln y / d ln p per PSC parameter at the calibration stages (one value
    per packing)."""
    el = elasticities(results)
    pars = sorted({k[0] for k in el})
    lines = ["Elasticity d ln y / d ln p from the halved and doubled runs (ln(y(2p)/y(p/2)) / ln 4; "
             "one value per packing):", "",
             "| parameter | ε_c 100 kPa | ε_c 200 kPa | t_d 100 kPa | t_d 200 kPa | share 100 kPa | share 200 kPa |",
             "|---|---|---|---|---|---|---|"]
    for p in pars:
        cells = []
        for f in ("creep_strain_after_decel", "decel_duration_h", "creep_share"):
            for tau in CALIBRATION_STAGES_KPA:
                cells.append(" / ".join(_fmt(v, "{:+.2f}") for v in el.get((p, tau, f), [])) or "—")
        lines.append(f"| {p} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m tools.seeds.seed000_candidates", description=__doc__.split("\n")[0])
    ap.add_argument("--study", default="causes", choices=sorted(STUDIES),
                    help="causes: the candidate causes (item 1, default); sensitivity: each PSC "
                         "parameter halved and doubled (item 4); axial_beta1: axial-stress corrosion "
                         "with beta1 x 3, 10, 30; clock_sigma_a: sigma_a halved and doubled on the "
                         "converged clock; clock_rate_law: beta1 x 0.1, beta2 7.5 and 5 at the same "
                         "rate for a lightly loaded bond, on the converged clock; bond_creep: a Kelvin "
                         "element in the parallel bond (phi 1, 3), with R' corrosion, axial corrosion, none; "
                         "paper_clock (with --scale paper --packings 1): the paper deck's 100 kPa stage with "
                         "the CI mass scaling or the CI clock")
    ap.add_argument("--only", nargs="*", help="candidates of the study to run (default: all)")
    ap.add_argument("--packings", type=int, default=2, help="packings per candidate (1..%d, default 2)" % len(PACKINGS))
    ap.add_argument("--scale", default="ci", choices=["ci", "paper"])
    ap.add_argument("--jobs", type=int, default=1, help="runs at once (default 1)")
    ap.add_argument("--out", default=None, help="output stem (default validation/results/seed000_candidates, "
                    "or seed000_<study>); .json, .md and .png are written")
    ap.add_argument("--cached-only", action="store_true",
                    help="run nothing: report the candidates and packings whose runs are finished")
    a = ap.parse_args(argv)
    study = STUDIES[a.study]()
    bad = sorted(set(a.only or ()) - set(study))
    if bad:
        ap.error(f"--only: {', '.join(bad)} not in study {a.study!r} (its candidates: {', '.join(study)})")
    if a.out is None:
        a.out = str(ROOT / "validation" / "results" / {"causes": "seed000_candidates"}.get(a.study, f"seed000_{a.study}"))
    if not 1 <= a.packings <= len(PACKINGS):
        ap.error(f"--packings must be 1..{len(PACKINGS)}")
    names = a.only if a.only is not None else list(study)
    items = [(n, k) for k in range(a.packings) for n in names]
    prog = X.Progress("seed000 candidates", expected=len(items), jobs=a.jobs)
    sl = X.slots(a.jobs)

    def go(item):
        res = one(item[0], item[1], a.scale, slots=sl, progress=prog, cached_only=a.cached_only, study=study)
        if res is None:
            print(f"seed000 candidates: {item[0]} packing {item[1]}: not run yet (--cached-only)", flush=True)
            return None
        print(f"seed000 candidates: {item[0]} packing {item[1]}: first stage not held "
              f"{res['first_failed_stage_kPa'] or 'none'}", flush=True)
        return res
    results = [r for r in (X.pmap(go, items, workers=a.jobs) if items else []) if r is not None]
    order = list(study)
    results.sort(key=lambda r: (order.index(r["candidate"]) if r["candidate"] in order else len(order),
                                r["packing"]))
    lab = lab_stages()
    doc = {"command": "python -m tools.seeds.seed000_candidates " + " ".join(argv if argv is not None else sys.argv[1:]),
           "study": a.study, "scale": a.scale, "template": TEMPLATE,
           "candidates": {n: study[n][1] for n in names},
           "lab_calibration_stages": {str(k): {kk: (float(vv) if isinstance(vv, (int, float)) else str(vv))
                                               for kk, vv in v.items()} for k, v in lab.items()},
           "results": results}
    out = Path(a.out)
    out.with_suffix(".json").write_text(json.dumps(doc, indent=1, default=float))
    md = table(results, lab)
    if a.study == "sensitivity":
        md += "\n\n" + elasticity_table(results)
    out.with_suffix(".md").write_text(f"# {TITLES[a.study]}\n\n"
                                      f"Command: `{doc['command']}` (scale {a.scale}).\n\n" + md + "\n")
    if results:
        from ..plots.seed000 import plot_candidates
        print(f"seed000 candidates: plot {plot_candidates(doc, out.with_suffix('.png'))}")
    print(md)


if __name__ == "__main__":
    main()
