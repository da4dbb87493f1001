"""Paper-scale experiments run to the end, next to the same experiment at CI scale (issue 15 item 5).

``python -m tools.paper_scale run NAME [--np 2] [--out validation/results]`` runs experiment NAME
(:data:`EXPERIMENTS`) with the same template and parameters at CI scale and at paper scale
(tools.experiment: cached by deck, rank count and build), reduces both with the seed's own
protocol functions (the ones its results page uses) and writes ``paper_scale_<NAME>.json`` and
``paper_scale_<NAME>.md``: particle counts, steps, wall time and load of each run, and the
numbers side by side with the paper-minus-CI difference. ``python -m tools.paper_scale list``
names the experiments. Seed 000's five-stage creep test is not one of them: the paper deck's
creep clock cannot complete a 168 h stage at paper scale (validation/results/seed000.md, "Paper
scale: the creep clock"); seed 002's decks are at the paper's resolution already.

A paper-scale run takes tens of minutes on 2 cores; progress lines come from tools.experiment.
Wall times are those of the runs as they ran (the cached run's own log), with the 1-minute load
average at the start and the end of this command: a time from a shared machine says so.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import re
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from . import ROOT
from . import experiment as X

RESULTS = ROOT / "validation" / "results"


@dataclass(frozen=True)
class Experiment:
    """One seed's paper-scale experiment: ``runs(scale, np, progress)`` -> the run(s) at that
    scale, ``numbers(runs)`` -> flat {quantity: value} reduced by the seed's protocol."""
    seed: str
    what: str
    runs: Callable
    numbers: Callable
    notes: tuple = field(default_factory=tuple)


# ------------------------------------------------------------------ seed 003: one creep test
SEED003_Q = 9.0e5          # q_creep [Pa]: one of the CI campaign's creep stresses (seed003_numbers.json creep_q900)
# creep steps per scale: the paper deck's 400,000 steps reach 16.2 h (dt 4.85e-6 s x creep time factor
# 30,000); the CI time step is 61x longer, so 200,000 CI steps reach the same ~16 h (the CI default,
# 40,000, stops at 3.3 h, before the paper-scale run's tertiary onset)
SEED003_N_CREEP = {"ci": 200000, "paper": 400000}


def _seed003_runs(scale, np_, progress):
    spec = X.run("specimen_cylinder", scale, {}, 1, progress=progress, timeout=4 * 3600, quiet=False)
    ov = {"q_creep": SEED003_Q}
    if scale == "ci":
        ov["n_creep"] = SEED003_N_CREEP["ci"]       # the paper value is the template's own
    return [X.run("sand_triaxial_creep", scale, ov, np_, upstream=spec,
                  upstream_files=("specimen.restart",), progress=progress, timeout=4 * 3600, quiet=False)]


def _seed003_numbers(runs):
    import numpy as np
    from .seeds.seed003_triaxial import creep_numbers
    from .triaxial_run import creep_curve
    n, _ = creep_numbers(runs[0].folder)
    ca = creep_curve(runs[0].folder, strain="eps_a", window=15)
    f = float(ca["summary"].get("creep_time_factor", 1.0))
    t_h = np.asarray(ca["t"]) * f / 3600.0
    out = {k: n[k] for k in ("t_phys_end_h", "eps_a_creep_start", "creep_strain_a_end", "creep_strain_q_end",
                             "stage_a", "m_binned_a", "rate_min_a_1_s", "q_mean_Pa", "q_rel_sd", "sig3_mean_Pa",
                             "rupture")}
    # onset of tertiary creep and the time of the minimum rate, in physical hours (creep_numbers
    # gives them in simulated seconds)
    for k, name in (("t_tertiary_a_s", "tertiary onset (axial) [h]"), ("t_rate_min_a_s", "minimum axial rate at [h]")):
        v = float(n.get(k, float("nan")))
        out[name] = v * f / 3600.0 if np.isfinite(v) else float("nan")
    # the common clock: creep strain at fixed physical times (the two scales reach different ends)
    for th in (0.25, 0.5, 1.0, 2.0, 3.0, 8.0, 12.0, 16.0):
        out[f"creep_strain_a_at_{th:g}h"] = (float(np.interp(th, t_h, ca["strain"])) if t_h[-1] >= th
                                             else float("nan"))
    return out


# ------------------------------------------------------------------ seed 001: one grid point to 20 % with the membrane
SEED001 = ("0.60", 6.0e5)          # (relative density, sigma3 [Pa]): the template's defaults, a point of the CI grid


def _seed001_runs(scale, np_, progress):
    from .rockfill import case_run
    return [case_run(SEED001[0], SEED001[1], "flexible", scale, np_, timeout=4 * 3600)]


def _seed001_numbers(runs):
    import numpy as np
    from .rockfill import loading, read_summary, shear_result
    d = runs[0].folder
    r = shear_result(d)
    sm = r.summary()
    c = loading(d)
    sm2 = read_summary(d)
    out = {k: sm[k] for k in ("phi_p_deg", "phi_cs_deg", "q_peak", "q_cs", "behaviour", "drop") if k in sm}
    out["eps_a at q_peak"] = float(c["eps_a"].iloc[int(np.argmax(c["q_Pa"].to_numpy()))])
    out["eps_a at the end"] = float(c["eps_a"].iloc[-1])
    out["eps_v at the end"] = float(c["eps_v"].iloc[-1])
    # the membrane applies sigma3 as a follower pressure (sig3_Pa is that pressure); how much of it
    # the spheres carry is the membrane's pressure balance (contact force / pressure force)
    out["membrane pressure balance, min"] = float(c["pressure_balance"].min())
    out["membrane pressure balance, median"] = float(c["pressure_balance"].median())
    out["particles outside the membrane (max)"] = sm2.get("outside_max")
    return out


# ------------------------------------------------------------------ seed 004: one 200 mm specimen through its creep
SEED004 = {"shape": "angular", "seed": 101, "sigma_v": 8.0e5}       # one cell of the CI matrix (seed004_matrix)
SEED004_SIDE = {"ci": 0.06, "paper": 0.20}                           # specimen side [m] (seed 004: 200 mm)


def _seed004_runs(scale, np_, progress):
    from . import aggregates as A
    asm = A.aggregate_of(SEED004["shape"], SEED004["seed"], side=SEED004_SIDE[scale])
    root = X.RUNS / "paper_scale" / f"seed004_{scale}_{SEED004['shape']}{SEED004['seed']}"
    prep, test = root / "prep", root / f"oedometer_{SEED004['sigma_v'] / 1e3:g}kPa"
    A.prep_aggregates(asm, prep, np_=np_, scale=scale, timeout=4 * 3600)
    if not (test / X.DONE_NAME).exists() or not (test / "result.json").exists():
        A.run_oedometer(asm, SEED004["sigma_v"], test, prep, np_=np_, scale=scale, timeout=4 * 3600)
    return [prep, test]


def _seed004_numbers(runs):
    res = json.loads((Path(runs[1]) / "result.json").read_text())
    t, d = res["creep_time_s"], res["creep_disp_m"]
    out = {"aggregates": res["n_aggregates"], "discs": res["n_particles"],
           "equilibrium reached (prep and load)": res["equilibrium_ok"],
           "porosity after compaction": res["porosity_discs_prep"],
           "creep time reached [s]": res["creep_time_end_s"],
           "creep displacement at the end [mm]": 1e3 * res["creep_disp_end_m"],
           "breaks before creep": res["breaks_before_creep"], "breaks during creep": res["breaks_creep"],
           "aggregates cracked during creep": res["aggregates_cracked_creep"]}
    side = 2.0 * res["params"]["box_half"]
    out["creep strain at the end (displacement / side)"] = res["creep_disp_end_m"] / side
    for tt in (1000.0, 5000.0):
        import numpy as np
        out[f"creep displacement at {tt:g} s [mm]"] = (1e3 * float(np.interp(tt, t, d)) if t and t[-1] >= tt
                                                       else float("nan"))
    return out


EXPERIMENTS = {
    "seed003_creep": Experiment(
        "003", f"dense sand, triaxial creep at q = {SEED003_Q / 1e3:.0f} kPa, sigma3 400 kPa (Burgers + "
               "rolling resistance), on the specimen_cylinder packing",
        _seed003_runs, _seed003_numbers,
        ("creep strains at fixed physical times compare the scales on one clock (the creep stage is "
         "n_creep DEM steps: 200,000 at CI, 400,000 at paper, with a 61x smaller time step at paper scale: "
         "both reach ~16 h)",)),
    "seed001_triaxial": Experiment(
        "001", f"rockfill, drained triaxial with the flexible membrane to 20 % axial strain, Dr {SEED001[0]}, "
               f"sigma3 {SEED001[1] / 1e3:.0f} kPa (linear contacts of seed 001 Table 1)",
        _seed001_runs, _seed001_numbers,
        ("CI: 646 spheres in a 300 x 600 mm membrane; paper: 5,219 spheres (the template's paper scale)",)),
    "seed004_creep": Experiment(
        "004", f"{SEED004['shape']} rockfill aggregates (specimen seed {SEED004['seed']}), 1D compression creep "
               f"at sigma_v {SEED004['sigma_v'] / 1e3:.0f} kPa with bond ageing to 10,000 s; specimen side "
               f"{SEED004_SIDE['ci'] * 1e3:.0f} mm (CI) / {SEED004_SIDE['paper'] * 1e3:.0f} mm (paper, seed 004)",
        _seed004_runs, _seed004_numbers,
        ("the creep strain divides the platen's creep displacement by the specimen side (the two sizes differ 3.3x)",)),
}


# ------------------------------------------------------------------ reporting
def _steps_atoms(folder: Path) -> tuple:
    """(all steps of the run, atoms of its last run) from log.liggghts' Loop time lines."""
    runs = re.findall(r"for (\d+) steps with (\d+) atoms", (Path(folder) / "log.liggghts").read_text(errors="replace"))
    return sum(int(n) for n, _ in runs), (int(runs[-1][1]) if runs else None)


def run_info(run) -> dict:
    """Folder, ranks, particles, steps and wall time of a run (:class:`tools.experiment.Run` or a
    run folder tools.experiment made: its run log)."""
    folder = Path(getattr(run, "folder", run))
    log = getattr(run, "log", None) or json.loads((folder / X.LOG_NAME).read_text())
    steps, atoms = _steps_atoms(folder)
    return {"folder": str(folder.relative_to(ROOT)) if folder.is_relative_to(ROOT) else str(folder),
            "ranks": log.get("np"), "particles": atoms, "steps": steps,
            "wall_s": log.get("wall_s"), "started_utc": log.get("started_utc"),
            "finished_utc": log.get("finished_utc"), "cached": getattr(run, "cached", None)}


def _fmt(v):
    """A table cell: yes/no for a flag, else the validation report's number format (— for none)."""
    from .validation.report import _fmt as number
    return ("yes" if v else "no") if isinstance(v, bool) else number(v, 4)


def _diff(a, b):
    if isinstance(a, bool) or isinstance(b, bool) or not all(isinstance(x, (int, float)) for x in (a, b)):
        return "" if a == b else "differs"
    if not (math.isfinite(a) and math.isfinite(b)):
        return ""
    return f"{b - a:+.3g}" + (f" ({(b - a) / abs(a) * 100:+.0f} %)" if a else "")


def write_report(name: str, exp: Experiment, info: dict, nums: dict, load: tuple, out: Path) -> Path:
    doc = {"experiment": name, "seed": exp.seed, "what": exp.what, "runs": info, "numbers": nums,
           "load_average_1min": list(load), "notes": list(exp.notes),
           "command": f"python -m tools.paper_scale run {name} --np {info['paper'][0]['ranks']}",
           "written_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
    out.mkdir(parents=True, exist_ok=True)
    (out / f"paper_scale_{name}.json").write_text(json.dumps(doc, indent=1, default=float) + "\n")
    md = [f"# Paper scale vs CI scale: {name} (seed {exp.seed})", "",
          f"{exp.what}. Written by `{doc['command']}` ({doc['written_utc']}); 1-minute load average "
          f"{load[0]:.1f} at the start, {load[1]:.1f} at the end of this command (a cached run's wall "
          f"time is that of its own run, from its log).", "",
          "| run | particles | ranks | steps | wall time | started (UTC) |", "| --- | --- | --- | --- | --- | --- |"]
    for sc in ("ci", "paper"):
        for r in info[sc]:
            md.append(f"| {sc}: `{r['folder']}` | {_fmt(r['particles'])} | {r['ranks']} | {r['steps']:,} | "
                      f"{_fmt(r['wall_s'])} s | {r['started_utc'] or '-'} |")
    md += ["", "| quantity | CI scale | paper scale | paper − CI |", "| --- | --- | --- | --- |"]
    for k in nums["paper"]:
        a, b = nums["ci"].get(k), nums["paper"][k]
        md.append(f"| {k} | {_fmt(a)} | {_fmt(b)} | {_diff(a, b)} |")
    if exp.notes:
        md += ["", *[f"- {n}" for n in exp.notes]]
    p = out / f"paper_scale_{name}.md"
    p.write_text("\n".join(md) + "\n")
    return p


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tools.paper_scale", description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    sub.add_parser("list")
    r = sub.add_parser("run")
    r.add_argument("name", help="experiment (python -m tools.paper_scale list)")
    r.add_argument("--np", type=int, default=2, help="MPI ranks of the paper-scale run (default 2)")
    r.add_argument("--out", default=str(RESULTS))
    a = ap.parse_args(argv)
    if a.cmd == "list":
        for k, e in EXPERIMENTS.items():
            print(f"{k}: seed {e.seed}: {e.what}")
        return 0
    if a.name not in EXPERIMENTS:
        ap.error(f"run: unknown experiment {a.name!r}; known: {', '.join(EXPERIMENTS)}")
    if a.np < 1:
        ap.error(f"run: --np must be >= 1, got {a.np}")
    exp = EXPERIMENTS[a.name]
    load0 = os.getloadavg()[0]
    prog = X.Progress(f"paper_scale {a.name}", expected=None)
    runs = {"ci": exp.runs("ci", 1, prog), "paper": exp.runs("paper", a.np, prog)}
    info = {sc: [run_info(r) for r in rs] for sc, rs in runs.items()}
    nums = {sc: exp.numbers(rs) for sc, rs in runs.items()}
    p = write_report(a.name, exp, info, nums, (load0, os.getloadavg()[0]), Path(a.out))
    print(p.read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
