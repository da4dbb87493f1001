"""Seed 003 sand triaxial protocol: reproduction numbers and figures from a campaign of triaxial runs.

Decks: ``sand_triaxial`` / ``sand_triaxial_creep`` on a ``specimen_cylinder`` restart, run by
:mod:`tools.triaxial_run` (run_triaxial, shear_result, creep_curve); this module is the protocol:
which observables (phi_p, phi_cs, dilatancy, creep stages, rupture threshold) and which report.
The old path ``python -m tools.seed003_report`` serves the same commands.

``python -m tools.seed003_report CAMPAIGN_DIR [OUT_DIR]``: CAMPAIGN_DIR holds one folder per run
(``shear_roll``, ``shear_noroll``, ``creep_q<kPa>[...]``, ``loose_creep_q<kPa>``) with the
``triaxial.print`` / ``triaxial.summary`` the decks write; writes ``seed003_numbers.json`` and
the PNGs into OUT_DIR (default validation/results).  The prose report (seed003.md) quotes them.

``python -m tools.seed003_report threshold CAMPAIGN_DIR COMPLETE_CURVE_DIR [OUT_DIR]``: the creep
rupture threshold (seed 003 Section 3.2-3.3, Figs 5a, 7a, 9) from long creep runs
(``creep_q<kPa>*`` / ``loose_creep_q<kPa>*`` folders) against the complete curve of the same
packing: per run the creep stage reached (:func:`tools.analysis.creep.creep_stages` on the
deviatoric and the axial creep strain), minimum rate and onset of tertiary creep, rupture (q no
longer held) and the "shear failure" strain where the constant-q line meets the complete curve;
writes ``seed003_threshold.json``, ``seed003_threshold_rate.png`` (Fig 7a analogue),
``seed003_threshold_paths.png`` (Fig 5a) and ``seed003_threshold_strains.png`` (Fig 9).
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from .. import ROOT
from ..analysis.creep import RUPTURE_Q_DROP, creep_rupture_strain, creep_stages, loglog_slope
from ..triaxial_run import creep_curve, shear_result

PAPER = {"phi_cs_deg": 27.7, "phi_p_deg": 38.0, "eps_a_max_dilatancy_pct": 4.1}


def shear_numbers(run_dir) -> dict:
    r = shear_result(run_dir)
    c = r.curve
    ev = c["eps_v"].to_numpy()
    return {"phi_p_deg": r.phi_p_deg, "phi_cs_deg": r.phi_cs_deg, "q_peak_Pa": r.q_peak,
            "eps_a_q_peak": float(c["eps_a"].iloc[int(np.argmax(c["q"].to_numpy()))]),
            "q_cs_Pa": r.q_cs, "eps_a_end": float(c["eps_a"].iloc[-1]),
            "eps_a_max_dilation_rate": r.eps_a_max_dilation_rate,
            "eps_v_end": float(ev[-1]), "behaviour": r.behaviour,
            "sig3_max_rel_err": float(np.max(np.abs(c["sigma3"] / 4e5 - 1.0))),
            "sig3_mean_rel_err": float(np.mean(np.abs(c["sigma3"] / 4e5 - 1.0)))}, r


# the first ~3 inertial times t_i = d sqrt(rho/sigma3) (~6 ms at CI scale) after the switch from
# strain to stress control are a dynamic transient (present without contact creep as well); its
# tail still sets the first log bin from 0.02 s (e.g. q = 1100 kPa: 0.080 then 0.10 1/s), so
# stages, minimum rates and the slope m are taken from T_FIT_MIN = 0.03 s (~5 t_i) on
T_FIT_MIN = 0.03


def stage_numbers(c: dict, q_target: float, suffix: str, t_start: float = T_FIT_MIN) -> dict:
    """Creep stage numbers of one strain measure of a :func:`creep_curve` dict ``c``
    (:func:`tools.analysis.creep.creep_stages` on log bins from ``t_start``): stage, minimum
    rate and its time and axial strain, rate at the end / minimum, tertiary onset, and the
    Singh-Mitchell slope m (Eq 13) fitted on the binned rates up to the minimum (primary
    creep; NaN with fewer than 3 bins).  Keys end in ``_<suffix>``; ``c["bins"]`` is set."""
    st = creep_stages(c["t"], c["strain"], t_start, q=c["q"], q_target=q_target)
    k = min(int(np.searchsorted(c["t"], st["t_rate_min"])), len(c["t"]) - 1)
    tb, rb = st["t_bins"], st["rate_bins"]
    j = int(np.argmin(rb)) + 1
    if j >= 3 and np.all(rb[:j] > 0):
        m, _, r2 = loglog_slope(tb[:j], rb[:j])
    else:
        m, r2 = float("nan"), float("nan")
    c["bins"] = (tb, rb)
    c["stages"] = st
    return {f"stage_{suffix}": st["stage"], f"rate_min_{suffix}_1_s": st["rate_min"],
            f"t_rate_min_{suffix}_s": st["t_rate_min"], f"eps_a_at_rate_min_{suffix}": float(c["eps_a"][k]),
            f"rate_end_over_min_{suffix}": st["rate_end_over_min"], f"t_tertiary_{suffix}_s": st["t_tertiary"],
            f"m_binned_{suffix}": m, f"m_binned_{suffix}_r2": r2, f"n_bins_primary_{suffix}": j}


def deck_q_creep(run_dir):
    """q_creep (Pa) from the ``variable q_creep index`` line of the creep deck in ``run_dir``
    (None without a deck)."""
    from ..triaxial_run import deck_variables
    v = deck_variables(run_dir).get("q_creep")
    return float(v) if v is not None else None


def creep_numbers(run_dir, t_fit_min: float = T_FIT_MIN) -> tuple[dict, dict]:
    """Held q and sigma3, creep strains, and :func:`stage_numbers` of the deviatoric (``q``)
    and axial (``a``) creep strain of one creep run; rupture: q more than RUPTURE_Q_DROP below
    its target (platens at their velocity cap)."""
    cc = creep_curve(run_dir, strain="eps_q", window=9)
    ca = creep_curve(run_dir, strain="eps_a", window=15)
    f = float(cc["summary"].get("creep_time_factor", 1.0))
    t, e = cc["t"], cc["strain"]
    qc = deck_q_creep(run_dir)
    if qc is None:                                # no deck in the folder: the q held at the start
        qc = float(np.median(ca["q"][: max(3, len(ca["q"]) // 10)]))
    held = ca["q"] >= (1.0 - RUPTURE_Q_DROP) * qc
    out = {"creep_time_factor": f, "n_samples": int(len(t)), "t_sim_end_s": float(t[-1]),
           "t_phys_end_s": float(t[-1] * f), "t_phys_end_h": float(t[-1] * f / 3600.0),
           "creep_strain_q_end": float(e[-1]), "creep_strain_a_end": float(ca["strain"][-1]),
           "q_creep_Pa": qc, "q_mean_Pa": float(np.mean(ca["q"][held])),
           "q_rel_sd": float(np.std(ca["q"][held]) / np.mean(ca["q"][held])),
           "sig3_mean_Pa": float(np.mean(cc["sig3"])), "t_fit_min_s": t_fit_min,
           "eps_a_creep_start": float(ca["eps_a"][0] - ca["strain"][0]),
           "eps_a_end": float(ca["eps_a"][-1])}
    out.update(stage_numbers(cc, qc, "q", t_fit_min))
    out.update(stage_numbers(ca, qc, "a", t_fit_min))
    ir = ca["stages"]["index_rupture"]
    out["rupture"] = ir >= 0
    out["t_rupture_s"] = ca["stages"]["t_rupture"]
    out["eps_a_rupture"] = float(ca["eps_a"][ir]) if ir >= 0 else float("nan")
    cc["axial"] = ca
    return out, cc


# bins of axial strain for the dilatancy d eps_v / d eps_a along a path (0.5 % strain: ~10
# print samples at the shearing rate, far fewer than the strain to the peak, ~5 %)
DILATANCY_BIN = 0.005


def max_dilatancy_strain(eps_a, eps_v, start=0.0, bin_width: float = DILATANCY_BIN) -> float:
    """Axial strain of the fastest dilation (most negative d eps_v / d eps_a, compression
    positive) along a path, on bins of ``bin_width`` axial strain from ``start``; NaN when the
    path spans fewer than two bins or never dilates."""
    ea, ev = np.asarray(eps_a, float), np.asarray(eps_v, float)
    order = np.argsort(ea, kind="stable")
    ea, ev = ea[order], ev[order]
    edges = np.arange(start, ea[-1] + 1e-12, bin_width)
    if len(edges) < 3:
        return float("nan")
    evb = np.interp(edges, ea, ev)
    d = np.diff(evb) / bin_width
    i = int(np.argmin(d))
    if d[i] >= 0.0:                              # contracting all along: no dilation yet
        return float("nan")
    return float(0.5 * (edges[i] + edges[i + 1]))


def threshold_numbers(run_dir, complete: dict, t_start: float = T_FIT_MIN) -> tuple[dict, dict]:
    """:func:`creep_numbers` of one creep run plus its place against the complete curve of the
    same packing (``complete``: ``{"eps_a", "q", "q_peak", "q_cs", "eps_a_max_dilation_rate"}``):
    q / q_peak, q / q_cs, the "shear failure" strain where the constant-q line meets the
    complete curve (seed 003 Fig 9), and the strain of fastest dilation along the creep path."""
    from ..triaxial_run import read_record
    out, cq = creep_numbers(run_dir, t_start)
    qc = out["q_creep_Pa"]
    out.update({"q_over_q_peak": qc / complete["q_peak"], "q_over_q_cs": qc / complete["q_cs"]})
    # the constant-q line from where the complete curve itself reaches q (the creep run's own
    # shearing branch reaches it a little earlier or later: finer control chunks near q_creep)
    sf = creep_rupture_strain(qc, complete["eps_a"], complete["q"])
    out["eps_a_shear_failure"] = float(sf) if sf is not None else float("nan")
    tab = read_record(run_dir)
    path = tab[tab["creep"] >= 0]
    out["eps_a_max_dilatancy_path"] = max_dilatancy_strain(path["eps_a"], path["eps_v"])
    out["eps_a_max_dilatancy_complete"] = complete["eps_a_max_dilation_rate"]
    return out, {"q": cq, "a": cq["axial"], "path": path}


def threshold_main(camp: Path, full: Path, out: Path) -> dict:
    def complete_curve(d):
        r = shear_result(d)
        return r, {"eps_a": r.curve["eps_a"].to_numpy(float), "q": r.curve["q"].to_numpy(float),
                   "q_peak": r.q_peak, "q_cs": r.q_cs, "eps_a_max_dilation_rate": r.eps_a_max_dilation_rate}
    rfull, comp = complete_curve(full)
    # loose runs (loose_creep_q*) against the loose complete curve: the folder loose_<name> next
    # to the dense one (the campaign's shear_roll / loose_shear_roll), if there
    loose_full = full.parent / f"loose_{full.name}"
    comp_loose = complete_curve(loose_full)[1] if (loose_full / "triaxial.print").exists() else None
    res, curves = {}, {}
    for d in sorted(camp.glob("*creep_q*")):
        if (d / "triaxial.print").exists():         # finished, or stopped early (partial)
            loose = d.name.startswith("loose")
            if loose and comp_loose is None:
                continue
            res[d.name], curves[d.name] = threshold_numbers(d, comp_loose if loose else comp)
            res[d.name]["partial"] = bool(curves[d.name]["q"]["summary"].get("partial", 0))
    nums = {"complete_curve": {"dir": full.name, "q_peak_Pa": rfull.q_peak, "q_cs_Pa": rfull.q_cs,
                               "q_min_post_peak_Pa": float(np.min(comp["q"][np.argmax(comp["q"]):])),
                               "eps_a_max_dilation_rate": rfull.eps_a_max_dilation_rate},
            "complete_curve_loose": ({"dir": loose_full.name, "q_peak_Pa": comp_loose["q_peak"],
                                      "q_cs_Pa": comp_loose["q_cs"],
                                      "q_min_post_peak_Pa": float(np.min(comp_loose["q"][np.argmax(comp_loose["q"]):]))}
                                     if comp_loose else None),
            "runs": res}
    (out / "seed003_threshold.json").write_text(json.dumps(nums, indent=2, default=float) + "\n")
    from ..plots.seed003 import plot_threshold
    plot_threshold(res, curves, comp, full.name, out)
    return nums


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] == "threshold":
        out = Path(argv[3]) if len(argv) > 3 else ROOT / "validation" / "results"
        out.mkdir(parents=True, exist_ok=True)
        nums = threshold_main(Path(argv[1]), Path(argv[2]), out)
        print(json.dumps(nums, indent=2, default=float))
        return 0
    camp = Path(argv[0])
    out = Path(argv[1]) if len(argv) > 1 else ROOT / "validation" / "results"
    out.mkdir(parents=True, exist_ok=True)
    from ..plots import plot_creep_rate, plot_triaxial
    nums = {"paper": PAPER, "shear": {}, "creep": {}}
    results = []
    for d in sorted(camp.glob("*shear*")):
        if "creep" in d.name or not (d / "triaxial.summary").exists():
            continue
        n, r = shear_numbers(d)
        nums["shear"][d.name] = n
        if d.name in ("shear_roll", "shear_noroll"):
            results.append((d.name, r))
    if results:
        results.sort(key=lambda x: x[0] != "shear_roll")
        plot_triaxial([r for _, r in results], out / "seed003_shear.png",
                      title="seed 003 CI: dense, with (1st) / without (2nd) rolling resistance")
    loose = camp / "loose_shear_roll"
    if (loose / "triaxial.summary").exists() and results:
        plot_triaxial([results[0][1], shear_result(loose)], out / "seed003_shear_dense_loose.png",
                      title="seed 003 CI: dense (1st) / loose (2nd), rolling resistance on")
    ts, rs, labs = [], [], []
    for d in sorted(camp.glob("*creep*")):
        if not (d / "triaxial.summary").exists():
            continue
        n, cc = creep_numbers(d)
        nums["creep"][d.name] = n
        tb, rb = cc["bins"]                    # log-binned deviatoric rate (stage_numbers)
        ok = rb > 0
        ts.append(tb[ok]); rs.append(rb[ok]); labs.append(d.name)
    if ts:
        from ..plots.seed003 import plot_creep_paths, plot_creep_strain
        plot_creep_strain(camp, out)
        plot_creep_paths(camp, out)
        plot_creep_rate(ts, rs, out / "seed003_creep_rate.png", labels=labs,
                        title="seed 003 CI: deviatoric creep rate (log bins) vs simulated creep time")
    (out / "seed003_numbers.json").write_text(json.dumps(nums, indent=2, default=float) + "\n")
    print(json.dumps(nums, indent=2, default=float))
    return 0


if __name__ == "__main__":
    sys.exit(main())
