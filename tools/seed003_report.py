"""Seed 003 reproduction numbers and figures from a campaign of triaxial runs.

``python -m tools.seed003_report CAMPAIGN_DIR [OUT_DIR]``: CAMPAIGN_DIR holds one folder per run
(``shear_roll``, ``shear_noroll``, ``creep_q<kPa>[...]``, ``loose_creep_q<kPa>``) with the
``triaxial.print`` / ``triaxial.summary`` the decks write; writes ``seed003_numbers.json`` and
the PNGs into OUT_DIR (default validation/results).  The prose report (seed003.md) quotes them.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from .analysis.creep import loglog_slope, minimum_creep_rate
from .triaxial_run import creep_curve, shear_result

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


def creep_numbers(run_dir) -> tuple[dict, dict]:
    cc = creep_curve(run_dir, strain="eps_q", window=9)
    f = float(cc["summary"].get("creep_time_factor", 1.0))
    t, e, rate = cc["t"], cc["strain"], cc["rate"]
    ok = rate > 0
    out = {"creep_time_factor": f, "n_samples": int(len(t)), "t_sim_end_s": float(t[-1]) if len(t) else 0.0,
           "t_phys_end_s": float(t[-1] * f) if len(t) else 0.0,
           "creep_strain_q_end": float(e[-1]) if len(e) else 0.0,
           "creep_strain_a_end": float(cc["eps_a"][-1] - cc["eps_a"][0]) if len(t) else 0.0,
           "q_mean_Pa": float(np.mean(cc["q"])), "q_rel_sd": float(np.std(cc["q"]) / np.mean(cc["q"])),
           "sig3_mean_Pa": float(np.mean(cc["sig3"]))}
    if ok.sum() >= 5:
        mr = minimum_creep_rate(t[ok], rate[ok])
        tmin = mr["t_min"]
        prim = ok & (t <= tmin) if mr["accelerates"] else ok
        try:
            m, loga, r2 = loglog_slope(t[prim], rate[prim])
        except ValueError:
            m, loga, r2 = float("nan"), float("nan"), float("nan")
        out.update({"m_sim_time": m, "m_r2": r2, "rate_min_1_s": mr["rate_min"], "t_rate_min_s": tmin,
                    "accelerates": bool(mr["accelerates"])})
    return out, cc


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    camp = Path(argv[0])
    out = Path(argv[1]) if len(argv) > 1 else Path(__file__).resolve().parent.parent / "validation" / "results"
    out.mkdir(parents=True, exist_ok=True)
    from .plots import plot_creep_rate, plot_triaxial
    nums = {"paper": PAPER, "shear": {}, "creep": {}}
    results = []
    for lab in ("shear_roll", "shear_noroll"):
        d = camp / lab
        if (d / "triaxial.summary").exists():
            n, r = shear_numbers(d)
            nums["shear"][lab] = n
            results.append(r)
    if results:
        plot_triaxial(results, out / "seed003_shear.png",
                      title="seed 003 CI: dense, with (1st) / without (2nd) rolling resistance")
    ts, rs, labs = [], [], []
    for d in sorted(camp.glob("*creep*")):
        if not (d / "triaxial.summary").exists():
            continue
        n, cc = creep_numbers(d)
        nums["creep"][d.name] = n
        ok = cc["rate"] > 0
        ts.append(cc["t"][ok]); rs.append(cc["rate"][ok]); labs.append(d.name)
    if ts:
        plot_creep_rate(ts, rs, out / "seed003_creep_rate.png", labels=labs,
                        title="seed 003 CI: deviatoric creep rate vs simulated creep time")
    (out / "seed003_numbers.json").write_text(json.dumps(nums, indent=2, default=float) + "\n")
    print(json.dumps(nums, indent=2, default=float))
    return 0


if __name__ == "__main__":
    sys.exit(main())
