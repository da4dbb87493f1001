"""Hidden-effect study scorer (issue 14, item 5): ``make hidden-study`` (not CI).

Runs the validation loop on every study case (validation/truth/study/cases/lammps_beads_S*.toml:
curves and creep stages of another DEM code under neutral names, some with a hidden rolling-resistance
term or a hidden creep law drawn at random, the others without), and only **after** every loop has finished imports the answers
from ``study_truth()`` of validation/truth/make_triaxial_truth.py (recomputed from its seed; never
written where the loop reads). Writes ``validation/results/hidden_study.md``: per-set verdict and
wall time, the confusion matrix (hidden vs named), the false-positive rate of the no-effect
controls and the parameter-recovery error. Only sets whose loop ran to the end are scored
("n of N sets scored"); nothing is extrapolated.

    python -m tools.validation.study [--only S01,S02] [--budget-min 60] [--out md] [--reports dir]

``--budget-min``: no new set is started once this many minutes have passed (a started set always
runs to the end). One progress line per set (n of N, elapsed, estimated remaining) besides the
loop's one line per DEM run.
"""
from __future__ import annotations

import argparse
import importlib.util
import json
import math
import sys
import time
from pathlib import Path

from .. import ROOT

STUDY_CASES = ROOT / "validation" / "truth" / "study" / "cases"
TRUTH_SCRIPT = ROOT / "validation" / "truth" / "make_triaxial_truth.py"
OUT_MD = ROOT / "validation" / "results" / "hidden_study.md"
REPORTS = ROOT / "build" / "hidden_study"
EFFECTS = {"rolling": "rolling_resistance",      # hidden term of a truth set -> its class label
           "creep": "contact_creep"}
# the catalogue candidates that name each class right: a hidden creep law (an empirical law in
# time, not a contact model) is named right by either Burgers formulation; which one the loop
# picks is reported (the confusion matrix has one column per candidate)
RIGHT = {"rolling_resistance": ("rolling_resistance",),
         "contact_creep": ("burgers_contact_creep", "burgers_rate_process_creep")}
EFFECT = EFFECTS["rolling"]
NONE = "none"


def _hms(s: float) -> str:
    s = int(round(s))
    return f"{s // 3600} h {s % 3600 // 60:02d} min" if s >= 3600 else f"{s // 60} min {s % 60:02d} s"


def applicable_candidates(template: str) -> tuple:
    """(candidates of the catalogue whose switches and parameters the deck template declares,
    the others) -- which causes a loop on this experiment could name at all."""
    from ..deck import ParamSet, params_file
    from .schema import load_catalogue
    declared = set(ParamSet(params_file(template)).params)
    yes, no = [], []
    for name, c in load_catalogue().items():
        need = set(c.switches) | set(c.params)
        (yes if need <= declared else no).append(name)
    return yes, no


def run_sets(paths, jobs=None, runs=None, reports=REPORTS, budget_s=math.inf, stream=sys.stdout,
             binary=None):
    """Run the loop on each case file; one summary dict per set that ran to the end."""
    from ..experiment import Progress
    from .adaptors import periodic
    from .adaptors.common import Context
    from .cli import get_simulator
    from .loop import run_case
    from .report import write_report
    from .schema import load_case
    t0, done = time.time(), []
    for i, path in enumerate(paths):
        el = time.time() - t0
        if el > budget_s:
            print(f"hidden-study: budget of {_hms(budget_s)} spent after {len(done)} of {len(paths)} "
                  f"sets: {len(paths) - i} not started", file=stream, flush=True)
            break
        case = load_case(Path(path))
        name = case.name.rsplit("_", 1)[-1]
        r = Path(runs) if runs else Path(case.raw.get("dem", {}).get("runs", "runs"))
        from .dem import planned_runs
        prog = Progress(f"hidden-study {name}", jobs=jobs or int(case.raw.get("dem", {}).get("jobs", 1)),
                        stream=stream, expected=planned_runs(case, str(case.raw.get("dem", {}).get("scale", "ci"))),
                        bound=True)
        ctx = Context(runs_root=r if r.is_absolute() else Path(path).resolve().parent / r, jobs=jobs,
                      out_dir=Path(reports) / case.name, binary=binary, progress=prog)
        sim, label = get_simulator(case.simulator, ctx)
        nflags = len(periodic.FLAGS)
        ts = time.time()
        res = run_case(case, sim, scale=str(case.raw.get("dem", {}).get("scale", "ci")), label=label)
        wall = time.time() - ts
        write_report([res], Path(reports) / case.name)
        v = res["verdict"]
        cand = res["candidates"].get(v.get("cause") or v.get("best_candidate") or "", {})
        done.append({"set": name, "case": str(Path(path).relative_to(ROOT)) if Path(path).is_absolute()
                     and ROOT in Path(path).parents else str(path),
                     "named": v.get("cause") or NONE, "statement": v["statement"],
                     "discrepancy": bool(v["discrepancy"]), "undecidable": bool(v.get("undecidable")),
                     "below_min_gain": bool(v.get("below_min_gain")),
                     "ambiguous_with": v.get("ambiguous_with", []),
                     "delta_bic": v.get("delta_bic", cand.get("delta_bic")),
                     "gain": v.get("gain"),
                     # cross-validated RMS z where the case splits by condition, else the compared rows'
                     "rms_z_before": res["baseline"].get("rms_z_cv", res["baseline"]["rms_z"]),
                     "rms_z_after": cand.get("rms_z_cv", cand.get("rms_z")),
                     "rms_on": res.get("gain_on", res.get("compare_on")),
                     "params": cand.get("params", {}), "signature": res["baseline"]["signature_calibration"],
                     "per_condition": v.get("per_condition", []),
                     "flags": periodic.FLAGS[nflags:], "wall_s": wall,
                     "runs_made": prog.n, "runs_cached": prog.hits, "run_busy_s": prog.busy_s})
        el = time.time() - t0
        left = (len(paths) - i - 1) * el / (i + 1)
        print(f"hidden-study: set {i + 1} of {len(paths)} {name}: named {done[-1]['named']} "
              f"({v['statement']}); {_hms(wall)} (elapsed {_hms(el)}, ~{_hms(left)} left)",
              file=stream, flush=True)
        Path(reports).mkdir(parents=True, exist_ok=True)
        (Path(reports) / "study_sets.json").write_text(json.dumps(done, indent=1, default=float))
    return done


def load_truth(script=TRUTH_SCRIPT) -> dict:
    """{set: truth dict} from the generator script (numpy only; LAMMPS is not imported)."""
    spec = importlib.util.spec_from_file_location("make_triaxial_truth", script)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.study_truth()


def hidden_label(truth: dict) -> str:
    hidden = [EFFECTS[k] for k in EFFECTS if truth.get(k)]
    return "+".join(hidden) if hidden else NONE


def eta_equivalent(mu_roll: float, d_min: float, d_max: float) -> float:
    """The project's iwashita_oda coefficient whose moment cap equals LAMMPS sds's on average.

    sds caps the rolling force at mu_roll F_n and applies it at R_eff = R1 R2/(R1 + R2): moment cap
    mu_roll F_n R_eff; iwashita_oda caps the moment at eta min(R1, R2) F_n. eta_eq = mu_roll times
    the mean of R_eff / min(R1, R2) over pairs of radii drawn uniformly in [d_min, d_max]/2 (0.5
    for equal spheres)."""
    n = 41
    rs = [0.5 * (d_min + (d_max - d_min) * (i + 0.5) / n) for i in range(n)]
    ratio = sum(a * b / (a + b) / min(a, b) for a in rs for b in rs) / n ** 2
    return mu_roll * ratio


def score(done: list, truth: dict, d_min=0.8e-3, d_max=1.2e-3) -> dict:
    """Confusion matrix (hidden vs named), rates, and the recovery of each named effect: rolling
    as eta_r against the moment-cap equivalent of the hidden sds term; creep as the creep strain of
    a stage predicted by the calibrated model (cross-validated where the case splits by
    condition) against the hidden law's noise-free strain at the end of the stage."""
    effects = list(EFFECTS.values())
    rows = effects + [NONE]
    cols = [c for e in effects for c in RIGHT[e]] + [NONE]
    conf = {h: {n: 0 for n in cols + ["other"]} for h in rows}
    rec, rec_creep = [], []

    def right(h, named):
        return named in RIGHT.get(h, (NONE,))
    for s in done:
        t = truth[s["set"]]
        h = hidden_label(t)
        n = s["named"] if s["named"] in cols else "other"
        conf.setdefault(h, {n2: 0 for n2 in cols + ["other"]})[n] += 1
        s["hidden"] = h
        s["right"] = right(h, s["named"])
        if h == EFFECTS["rolling"] and s["right"] and "eta_r" in s["params"]:
            mu = t["rolling"]["mu_roll"]
            eq = eta_equivalent(mu, d_min, d_max)
            rec.append({"set": s["set"], "mu_roll": mu, "k_roll": t["rolling"]["k_roll"],
                        "eta_eq": eq, "eta_fit": s["params"]["eta_r"],
                        "rel_error": s["params"]["eta_r"] / eq - 1.0})
        if h == EFFECTS["creep"] and s["right"]:
            eT = t["creep"]["eps_T"]
            pred = [p for p in s["per_condition"] if p["name"] == "creep_strain_end"]
            for p in pred:
                rec_creep.append({"set": s["set"], "eps_T": eT, "m": t["creep"]["m"],
                                  "sigma3": p["x"], "measured": p["measured"], "named": s["named"],
                                  "predicted": p["candidate"],
                                  "Cm": s["params"].get("Cm", s["params"].get("Cm_fn")),
                                  "rel_error": p["candidate"] / eT - 1.0})
    n_eff = sum(sum(conf[e].values()) for e in effects)
    n_ctl = sum(conf[NONE].values())
    n_right = sum(1 for s in done if s["right"])
    hits = sum(1 for s in done if s["right"] and s["hidden"] != NONE)
    return {"confusion": conf, "rows": rows, "labels": cols, "n_effect": n_eff, "n_control": n_ctl,
            "named_right": n_right / len(done) if done else math.nan,
            "hit_rate": hits / n_eff if n_eff else math.nan,
            "false_positive_rate": (n_ctl - conf[NONE][NONE]) / n_ctl if n_ctl else math.nan,
            "recovery": rec, "recovery_creep": rec_creep}


def _pct(x):
    return "—" if x is None else f"{100 * x:.0f} %"


def _f(x, nd=3):
    return "—" if x is None or (isinstance(x, float) and not math.isfinite(x)) else f"{x:.{nd}g}"


def write_md(done, sc, n_cases, applicable, not_applicable, path=OUT_MD, note=""):
    """The study's markdown table; ``note``: a paragraph placed under the header."""
    L = ["# Hidden-effect study (issue 14, item 5): scored", "",
         f"**{len(done)} of {n_cases} sets scored** (only sets whose loop ran to the end; nothing "
         "extrapolated). Written by `make hidden-study` (`python -m tools.validation.study`); the "
         "answers come from `study_truth()` of validation/truth/make_triaxial_truth.py, imported "
         "after every loop had finished.", ""]
    if note:
        L += [note, ""]
    L += ["Data: drained triaxial curves of a periodic bead cell (LAMMPS 2025.7.22 `pair granular`, "
          "1,000 beads per cell, its own packing per set and σ3 = 100/200/400 kPa) and one creep "
          "stage per σ3 (q = 0.7 σ3, 10 h, strain against time). Every set is the "
          "same experiment set. S01–S10 (drawn 18 Dec): five with a hidden `sds` rolling-resistance "
          "term in LAMMPS (k_roll log-uniform in 5e3–5e4 N/m, mu_roll uniform in 0.05–0.30), five "
          "without; S11–S15 (drawn 25 Dec): no rolling term, creep from an empirical law "
          "(Singh–Mitchell, strain eps_T (t/T)^(1−m), eps_T log-uniform in 3e-4–3e-3, m uniform in "
          "0.6–0.9) added to the stages; every other set's stages have no creep (its contact law is "
          "rate-independent), only the reading noise (sd 1e-5). Loop: deck `periodic_triaxial` "
          "(1,000 beads, own packing per σ3, solid fraction 0.64 ± 0.01), 2 replicas, observables "
          "q_peak, φp, φcs, εv at the end, ψmax, E50 of the curves and the creep strain a stage adds.", "",
          f"**Candidates offered:** every catalogue candidate a periodic triaxial deck can express: "
          f"{', '.join(applicable) or 'none'}, the same for every set. The others "
          f"({', '.join(not_applicable)}) need switches the `periodic_triaxial` template does not "
          "declare (bonds, a membrane).", ""]
    c = sc["confusion"]
    labels = sc.get("labels", [EFFECT, NONE])
    rows = sc.get("rows", labels)
    L += ["## Confusion matrix (rows: hidden, columns: named)", "",
          "A hidden rolling term is named right by `rolling_resistance`; a hidden creep law "
          "(`contact_creep`: an empirical law, no contact model) by either Burgers candidate.", "",
          "| hidden \\ named | " + " | ".join(labels) + " | other |", "|---" * (len(labels) + 2) + "|"]
    for h in rows:
        if h in c and sum(c[h].values()):
            L.append(f"| {h} ({sum(c[h].values())}) | " + " | ".join(str(c[h][n]) for n in labels)
                     + f" | {c[h]['other']} |")
    n_hit = sum(1 for s in done if s.get("right") and s.get("hidden") != NONE)
    L += ["", f"- named right: **{_f(100 * sc['named_right'], 3)} %** of {len(done)} sets "
              f"(goal ≥ 90 %); effect sets named right: {n_hit} of {sc['n_effect']}",
          f"- false-positive rate of the no-effect controls: **{_f(100 * sc['false_positive_rate'], 3)} %** "
          f"({sc['n_control'] - c[NONE][NONE]} of {sc['n_control']}; goal ≤ 10 %)", ""]
    L += ["## Parameter recovery (effect sets named right)", "",
          "**Rolling.** The hidden term is LAMMPS's `sds` rolling model, not the project's "
          "`iwashita_oda`: the comparable number is the moment cap. `eta_eq` = mu_roll × mean "
          "R_eff/min(R1,R2) over the bead sizes (0.5 for equal spheres; "
          "`tools.validation.study.eta_equivalent`); the rolling stiffness k_roll has no counterpart "
          "that the loop calibrates (Jn fixed).", ""]
    if sc["recovery"]:
        L += ["| set | mu_roll (hidden) | k_roll N/m (hidden) | eta_eq | eta_r fitted | error |",
              "|---|---|---|---|---|---|"]
        for r in sc["recovery"]:
            L.append(f"| {r['set']} | {r['mu_roll']:.4g} | {r['k_roll']:.3g} | {r['eta_eq']:.3g} | "
                     f"{r['eta_fit']:.3g} | {100 * r['rel_error']:+.0f} % |")
        errs = [abs(r["rel_error"]) for r in sc["recovery"]]
        L += ["", f"Mean |error| {100 * sum(errs) / len(errs):.0f} %, max {100 * max(errs):.0f} %."]
    else:
        L.append("No rolling set was named right: nothing to recover.")
    L += ["", "**Creep.** Burgers dashpots and a power law in time have no common parameter: the "
          "comparable number is the strain a stage adds, the hidden law's eps_T (noise-free) against "
          "the calibrated model's prediction of the stage (cross-validated: fitted without that σ3).", ""]
    rc = sc.get("recovery_creep", [])
    if rc:
        L += ["| set | eps_T (hidden) | m (hidden) | σ3 kPa | measured | predicted | named | Cm (N s/m) or Cm_fn (s/m) fitted | error |",
              "|---|---|---|---|---|---|---|---|---|"]
        for r in rc:
            L.append(f"| {r['set']} | {r['eps_T']:.3g} | {r['m']:.3g} | {r['sigma3'] / 1e3:g} | "
                     f"{r['measured']:.3g} | {r['predicted']:.3g} | {r.get('named', '')} | {_f(r['Cm'])} | "
                     f"{100 * r['rel_error']:+.0f} % |")
        errs = [abs(r["rel_error"]) for r in rc]
        L += ["", f"Mean |error| {100 * sum(errs) / len(errs):.0f} %, max {100 * max(errs):.0f} %."]
    else:
        L.append("No creep set was named right: nothing to recover.")
    L += ["", "## Per set", "",
          "RMS z before → after: the baseline's and the best candidate's, on cross-validated predictions "
          "(each σ3 predicted by a fit on the others) where the case splits by condition; gain only for a "
          "named cause. A cause needs a significant baseline discrepancy, ΔBIC < −10 and a gain ≥ 30 %.", "",
          "| set | hidden | named | verdict | ΔBIC | RMS z before → after | gain | flagged runs | DEM runs made / cached | wall |",
          "|---|---|---|---|---|---|---|---|---|---|"]
    for s in done:
        L.append(f"| {s['set']} | {s['hidden']} | {s['named']} | {s['statement']} | {_f(s['delta_bic'])} | "
                 f"{_f(s['rms_z_before'])} → {_f(s['rms_z_after'])} | "
                 f"{_pct(s['gain'])} | "
                 f"{len(s['flags'])} | {s.get('runs_made', '—')} / {s.get('runs_cached', '—')} | {_hms(s['wall_s'])} |")
    L += ["", "Gain per condition of the best candidate (data units; φ in degrees, q in kPa, creep strain in 1):", ""]
    for s in done:
        pc = [p for p in s["per_condition"] if p["name"] in ("q_peak", "phi_peak", "creep_strain_end")]
        if not pc:
            continue
        parts = []
        for p in pc:
            f = 180 / math.pi if p["name"].startswith("phi") else (1.0 if p["name"].startswith("creep") else 1e-3)
            parts.append(f"{p['name']}@{p['x'] / 1e3:g} kPa {p['error_before'] * f:.3g}→{p['error_after'] * f:.3g}")
        L.append(f"- {s['set']} ({s['hidden']}): |error| " + "; ".join(parts))
    made = sum(s.get("runs_made", 0) for s in done)
    busy = sum(s.get("run_busy_s", 0.0) for s in done)
    L += ["", f"DEM runs made by this command: {made} ({_hms(busy)} of run wall time summed over runs); "
          "the others were cache hits.", ""]
    L += ["", "Wall times: shared 2-core machine (other agents' jobs running); the DEM runs are cached "
          "by deck hash and every study case asks for the same decks (only the data differ), so the "
          "first set pays for most runs and later sets re-use them.", ""]
    Path(path).write_text("\n".join(L) + "\n")
    return path


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tools.validation.study", description=__doc__.splitlines()[0])
    ap.add_argument("--cases", default=str(STUDY_CASES), help="folder of the study case files")
    ap.add_argument("--only", default=None, help="comma-separated set names (e.g. S01,S02)")
    ap.add_argument("--jobs", type=int, default=None)
    ap.add_argument("--runs", default=None, help="run cache root (default: each case's [dem].runs)")
    ap.add_argument("--budget-min", type=float, default=math.inf,
                    help="start no new set after this many minutes")
    ap.add_argument("--out", default=str(OUT_MD))
    ap.add_argument("--binary", default=None, help="LIGGGHTS binary (default build/bin/liggghts)")
    ap.add_argument("--note", default="", help="a paragraph for the report (e.g. how the cache was made)")
    ap.add_argument("--reports", default=str(REPORTS))
    a = ap.parse_args(argv)
    paths = sorted(Path(a.cases).glob("lammps_beads_S*.toml"))
    if a.only:
        want = {s.strip() for s in a.only.split(",")}
        paths = [p for p in paths if p.stem.rsplit("_", 1)[-1] in want]
    if not paths:
        print(f"hidden-study: ERROR: no study case in {a.cases}", file=sys.stderr)
        return 2
    from .schema import load_case
    tmpl = load_case(paths[0]).deck_template
    yes, no = applicable_candidates(tmpl)
    offered = set(load_case(paths[0]).raw["case"].get("candidates", []))
    if offered != set(yes):
        print(f"hidden-study: WARNING: the cases offer {sorted(offered)}, the deck can express {yes}",
              flush=True)
    done = run_sets(paths, jobs=a.jobs, runs=a.runs, reports=a.reports, budget_s=60 * a.budget_min,
                    binary=Path(a.binary).resolve() if a.binary else None)
    truth = load_truth()                # only now: every loop above has finished
    sc = score(done, truth)
    md = write_md(done, sc, len(sorted(Path(a.cases).glob('lammps_beads_S*.toml'))), yes, no, a.out,
                  note=a.note)
    (Path(a.reports) / "study_scored.json").write_text(json.dumps({"sets": done, "score": sc}, indent=1,
                                                                  default=float))
    print(f"hidden-study: {len(done)} sets scored; named right {100 * sc['named_right']:.0f} %, "
          f"false positives {sc['false_positive_rate'] * 100 if sc['n_control'] else float('nan'):.0f} %; {md}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
