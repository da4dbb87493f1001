"""Direct shear box decks (``templates/direct_shear.in.j2``): run, read, reduce.

Templates ``mudstone_quick_shear`` (quick shear at constant velocity) and
``mudstone_shear_creep`` (stepwise creep with a shear-stress servo and fix creep/clock). Every
run lives in ``runs/<case>/<scale>-<key>/`` (tools.experiment: key of the deck text, rank count
and binary build id); a folder with ``done`` in it is reused (same deck text = same result:
LIGGGHTS is deterministic for a fixed number of ranks).

Outputs read here: ``shear.print`` (columns by the template's title line), ``specimen.summary``,
``cracks.txt`` (crack log of fix parallel/bond), ``dump.shear`` (if dump_every > 0;
tools.direct_shear_micro). Reductions: the quick-shear record and its peak per normal stress,
the strain where a stress is first reached, the stepwise creep reduced by Chen's superposition.

The seed 000 protocol (Table 1, the creep stages, the calibrations, the calibration file and the
predictions, the command line ``python -m tools.direct_shear ...``) is
:mod:`tools.seeds.seed000_direct_shear` and :mod:`tools.seeds.seed000_calibration`; their names
are served from here too (``tools.direct_shear.calibrate_quick_stiff``, ``CALIBRATION``, ...).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .analysis import creep as C
from . import experiment as X
from . import readers as R

PRINT_COLUMNS = ["step", "stage", "phase", "creep_time_s", "tau_Pa", "shear_strain", "shear_disp_m",
                 "normal_disp_m", "sigma_n_Pa", "n_tensile", "n_shear", "n_intact", "tau_target_Pa"]


# ------------------------------------------------------------------ running
def run_case(name: str, scale: str = "ci", overrides: dict | None = None, np_: int = 1,
             run_root: Path | None = None, timeout: float = 3600, quiet: bool = False) -> Path:
    """Render templates/<name> with overrides and run it (tools.experiment: cached by the deck
    text, rank count and binary); returns the run folder."""
    return X.run(name, scale, overrides, np_, runs_root=run_root, timeout=timeout, quiet=quiet).folder


def deck_model(name: str, scale: str = "ci", overrides: dict | None = None, drop=()) -> dict:
    """The model a run of templates/<name> with ``overrides`` gets: the resolved values of the
    template's parameter-set keys (contact_law, rolling_model, G, c, mu_p, rolling_eta, PSC...)
    minus ``drop`` (a calibration's unknowns). The calibration logs record it next to their
    ``base``: a base holds only what was overridden, the rest came from the templates' defaults,
    which are the calibrated model R' since 997209c (before: Hertz, G 0.1 GPa, rolling off)."""
    from . import deck as D
    ps = D.ParamSet(D.params_file(name))
    vals = ps.resolve(scale, overrides)
    keys = list(ps.param_set["values"]) if ps.param_set else []
    return {k: vals[k] for k in keys if k not in drop}


def read_shear_print(run_dir) -> dict:
    """shear.print as {column: array}, columns by the file's title line (PRINT_COLUMNS for files
    of decks written without one)."""
    tab = R.read_print(Path(run_dir) / "shear.print", default_names=PRINT_COLUMNS)
    return {c: tab[c].to_numpy() for c in tab.columns}


# ------------------------------------------------------------------ quick shear
def quick_record(run_dir) -> dict:
    pr = read_shear_print(run_dir)
    sel = pr["phase"] == 1
    return {"strain": pr["shear_strain"][sel], "stress": pr["tau_Pa"][sel],
            "normal_disp": pr["normal_disp_m"][sel], "sigma_n": pr["sigma_n_Pa"][sel],
            "n_tensile": pr["n_tensile"][sel], "n_shear": pr["n_shear"][sel],
            "step": pr["step"][sel]}


def quick_series(sigmas, overrides=None, scale="ci", np_=1, run_root=None, jobs: int = 2):
    """Quick shear at each normal stress; returns list of (sigma_n, tau_peak, run_dir).

    The runs are independent: up to ``jobs`` of them run at the same time (each on ``np_``
    ranks), in separate run folders; the result order is that of ``sigmas``.
    """
    from concurrent.futures import ThreadPoolExecutor

    def one(s):
        ov = dict(overrides or {})
        ov["sigma_n"] = float(s)
        rd = run_case("mudstone_quick_shear", scale, ov, np_, run_root)
        rec = quick_record(rd)
        return (float(s), float(np.max(rec["stress"])), rd)

    with ThreadPoolExecutor(max_workers=max(1, int(jobs))) as ex:
        return list(ex.map(one, sigmas))


def strain_at_stress(rec: dict, tau: float) -> float:
    """Shear strain of a quick-shear record where the shear stress first reaches ``tau``
    (linear interpolation between prints; nan when it never does)."""
    t, g = np.asarray(rec["stress"]), np.asarray(rec["strain"])
    idx = np.nonzero(t >= tau)[0]
    if len(idx) == 0:
        return float("nan")
    i = int(idx[0])
    if i == 0:
        return float(g[0])
    return float(np.interp(tau, [t[i - 1], t[i]], [g[i - 1], g[i]]))


# ------------------------------------------------------------------ creep
def creep_records(run_dir, history: str = "hold"):
    """Stepwise creep -> single-level records (Chen's superposition) and per-stage metrics.

    Time axis: creep time (fix parallel/bond f_pb[4]); the loading phase of each stage (creep
    clock stopped) collapses to its last sample = the instantaneous response. A stage that fails
    (shear strain above strain_fail) gives t_failure = its creep time since the stage start.
    """
    pr = read_shear_print(run_dir)
    stage, phase = pr["stage"].astype(int), pr["phase"].astype(int)
    t, eps = pr["creep_time_s"], pr["shear_strain"]
    keep = np.zeros(len(t), bool)
    starts, levels, failed = [], [], {}
    summ = R.read_summary(Path(run_dir) / "specimen.summary", missing_ok=True)
    for k in sorted(set(stage[stage > 0])):
        load = np.nonzero((stage == k) & (phase == 1))[0]
        cr = np.nonzero((stage == k) & (phase == 2))[0]
        if len(load) == 0:
            continue
        keep[load[-1]] = True
        keep[cr] = True
        starts.append(float(t[load[-1]]))
        levels.append(float(pr["tau_target_Pa"][load[-1]]))
    t = t.copy()
    for j in range(1, len(starts)):       # creep samples of stage j at the next start time
        prev = (stage == (sorted(set(stage[stage > 0]))[j - 1])) & (phase == 2) & (t >= starts[j])
        t[prev] = starts[j] - 1e-3        # belong to stage j (end of its creep), not to j+1
    tt, ee = t[keep], eps[keep]
    # creep time is frozen while loading: make the stage-start sample unique
    order = np.argsort(tt, kind="stable")
    tt, ee = tt[order], ee[order]
    n_ok = [k for k, s in enumerate(starts) if ((tt >= s) & (tt < (starts[k + 1] if k + 1 < len(starts) else np.inf))).sum() >= 3]
    starts_ok = [starts[k] for k in n_ok]
    curves = C.chen_superposition(tt, ee, starts_ok, history=history) if starts_ok else []
    out = []
    fail_flag = bool(summ.get("failed", 0))
    for j, (k, (tau_loc, e_k)) in enumerate(zip(n_ok, curves)):
        last = (j == len(curves) - 1)
        t_fail = float(tau_loc[-1]) if (last and fail_flag) else math.inf
        m = C.stage_metrics(tau_loc, e_k)
        out.append({"tau": levels[k], "t": tau_loc, "strain": e_k, "t_failure": t_fail,
                    "metrics": m.as_dict(), "stage_start_s": starts[k]})
    # stages never reached (failure earlier) or too short
    for k in range(len(levels)):
        if k not in n_ok:
            out.append({"tau": levels[k], "t": np.array([0.0, 1.0, 2.0]), "strain": np.zeros(3),
                        "t_failure": 0.0, "metrics": None, "stage_start_s": starts[k]})
    return out, {"t": tt, "strain": ee, "stage_starts": starts, "levels": levels,
                 "failed": fail_flag, "summary": summ}


# ------------------------------------------------------------------ the seed 000 protocol's names
_PROTOCOL = ("table1", "stages_table", "instant_strain_target", "predict_stages", "final_quick",
             "calibration_file", "rerender_decks", "read_calibration", "file_sha1", "main",
             "TABLE1", "STAGES", "STAGE_HELD_FRACTION", "CALIBRATION", "CALIBRATION_COMMAND",
             "QUICK_LOG", "PSC_LOGS", "CALIBRATION_DIGITS")
_CALIBRATIONS = ("calibrate_quick", "calibrate_quick_stiff", "calibrate_psc", "calibrate_psc_joint",
                 "STRENGTH_UNKNOWNS", "MAX_LOG_STEP", "MAX_MU_STEP", "MIN_MU", "MU_FD_STEP",
                 "MAX_ETA_STEP", "MIN_ETA", "ETA_FD_STEP")


def __getattr__(name):
    """The protocol's names, served lazily (tools.seeds imports this module)."""
    import importlib
    if name == "final_quick":
        return getattr(importlib.import_module(".seeds.seed000_quick_replicas", __package__), name)
    if name in _PROTOCOL:
        return getattr(importlib.import_module(".seeds.seed000_direct_shear", __package__), name)
    if name in _CALIBRATIONS:
        return getattr(importlib.import_module(".seeds.seed000_calibration", __package__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


if __name__ == "__main__":
    from tools.seeds.seed000_direct_shear import main as _main
    _main()
