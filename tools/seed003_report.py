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


# the first ~3 inertial times t_i = d sqrt(rho/sigma3) (~6 ms at CI scale) after the switch from
# strain to stress control are a dynamic transient (present without contact creep as well):
# the slope m is fitted from T_FIT_MIN on
T_FIT_MIN = 0.02


def creep_numbers(run_dir, t_fit_min: float = T_FIT_MIN) -> tuple[dict, dict]:
    cc = creep_curve(run_dir, strain="eps_q", window=9)
    f = float(cc["summary"].get("creep_time_factor", 1.0))
    t, e, rate = cc["t"], cc["strain"], cc["rate"]
    ok = (rate > 0) & (t >= t_fit_min)        # after the switch-on transient (see T_FIT_MIN)
    out = {"creep_time_factor": f, "n_samples": int(len(t)), "t_sim_end_s": float(t[-1]) if len(t) else 0.0,
           "t_phys_end_s": float(t[-1] * f) if len(t) else 0.0,
           "creep_strain_q_end": float(e[-1]) if len(e) else 0.0,
           "creep_strain_a_end": float(creep_curve(run_dir, strain="eps_a")["strain"][-1]) if len(t) else 0.0,
           "q_mean_Pa": float(np.mean(cc["q"])), "q_rel_sd": float(np.std(cc["q"]) / np.mean(cc["q"])),
           "sig3_mean_Pa": float(np.mean(cc["sig3"]))}
    if ok.sum() >= 5:
        mr = minimum_creep_rate(t[ok], rate[ok])
        tmin = mr["t_min"]
        prim = (ok & (t <= tmin)) if mr["accelerates"] else ok.copy()
        try:
            m, loga, r2 = loglog_slope(t[prim], rate[prim])
        except ValueError:
            m, loga, r2 = float("nan"), float("nan"), float("nan")
        out.update({"m_sim_time": m, "m_r2": r2, "rate_min_1_s": mr["rate_min"], "t_rate_min_s": tmin,
                    "accelerates": bool(mr["accelerates"]), "t_fit_min_s": t_fit_min})
    # the same on the axial strain (tertiary creep shows first there: the dilation that goes with
    # it makes the lateral strain rate grow too, so the deviatoric rate can keep decreasing)
    ca = creep_curve(run_dir, strain="eps_a", window=15)
    ta, ra = ca["t"], ca["rate"]
    oka = (ra > 0) & (ta >= t_fit_min)
    if oka.sum() >= 5:
        ma = minimum_creep_rate(ta[oka], ra[oka])
        i = int(np.searchsorted(ta, ma["t_min"]))
        out.update({"axial_rate_min_1_s": ma["rate_min"], "axial_t_rate_min_s": ma["t_min"],
                    "axial_eps_a_at_rate_min": float(ca["eps_a"][min(i, len(ta) - 1)]),
                    "axial_accelerates": bool(ma["accelerates"]),
                    "axial_rate_end_1_s": float(ra[oka][-1])})
    # creep rupture: q no longer held (servo at its velocity cap), 2 % below the target
    qc = float(cc["summary"].get("q_creep_Pa", np.nan)) if "q_creep_Pa" in cc["summary"] else np.nan
    q = ca["q"]
    qt = np.median(q)
    low = np.nonzero((q < 0.98 * qt) & (ta > t_fit_min))[0]
    out["rupture"] = bool(len(low))
    if len(low):
        out["rupture_t_s"] = float(ta[low[0]])
        out["rupture_eps_a"] = float(ca["eps_a"][low[0]])
    return out, cc


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    camp = Path(argv[0])
    out = Path(argv[1]) if len(argv) > 1 else Path(__file__).resolve().parent.parent / "validation" / "results"
    out.mkdir(parents=True, exist_ok=True)
    from .plots import plot_creep_rate, plot_triaxial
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
        ok = cc["rate"] > 0
        ts.append(cc["t"][ok]); rs.append(cc["rate"][ok]); labs.append(d.name)
    if ts:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(6, 4.2))
        for d in sorted(camp.glob("*creep*")):
            if (d / "triaxial.summary").exists():
                cc = creep_curve(d, strain="eps_a")
                ax.plot(cc["t"], 100 * cc["strain"], label=d.name)
        ax.set_xlabel("simulated creep time (s)  [physical = x creep_time_factor]")
        ax.set_ylabel("axial creep strain (%)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        ax.set_title("seed 003 CI: axial strain at constant q")
        fig.tight_layout()
        fig.savefig(out / "seed003_creep_strain.png", dpi=120)
        plt.close(fig)
        # creep paths on the complete curve (seed 003 Fig 5a): q vs eps_a of every creep run
        full = camp / "shear_roll"
        if (full / "triaxial.summary").exists():
            from .triaxial_run import read_record
            fig, ax = plt.subplots(figsize=(6, 4.2))
            fc = shear_result(full).curve
            ax.plot(100 * fc["eps_a"], fc["q"] / 1e3, color="k", lw=1.2, label="complete curve (shear_roll)")
            for d in sorted(camp.glob("creep_q*")):
                if (d / "triaxial.summary").exists() and "noburgers" not in d.name:
                    tab = read_record(d)
                    tab = tab[tab["creep"] >= 0]
                    ax.plot(100 * tab["eps_a"], tab["q_Pa"] / 1e3, lw=1.0, label=d.name)
            ax.set_xlabel("axial strain eps_a (%) [from the start of shearing]")
            ax.set_ylabel("q (kPa)")
            ax.set_xlim(0, 30)
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
            ax.set_title("seed 003 CI: creep paths and the complete curve (dense)")
            fig.tight_layout()
            fig.savefig(out / "seed003_creep_paths.png", dpi=120)
            plt.close(fig)
        plot_creep_rate(ts, rs, out / "seed003_creep_rate.png", labels=labs,
                        title="seed 003 CI: deviatoric creep rate vs simulated creep time")
    (out / "seed003_numbers.json").write_text(json.dumps(nums, indent=2, default=float) + "\n")
    print(json.dumps(nums, indent=2, default=float))
    return 0


if __name__ == "__main__":
    sys.exit(main())
