"""Seed 003 reproduction numbers and figures from a campaign of triaxial runs.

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

from .analysis.creep import creep_rupture_strain, creep_stages, loglog_slope, minimum_creep_rate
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


# bins of axial strain for the dilatancy d eps_v / d eps_a along a path (0.5 % strain: ~10
# print samples at the shearing rate, far fewer than the strain to the peak, ~5 %)
DILATANCY_BIN = 0.005


def max_dilatancy_strain(eps_a, eps_v, start=0.0, bin_width: float = DILATANCY_BIN) -> float:
    """Axial strain of the fastest dilation (most negative d eps_v / d eps_a, compression
    positive) along a path, on bins of ``bin_width`` axial strain from ``start``; NaN when the
    path spans fewer than two bins."""
    ea, ev = np.asarray(eps_a, float), np.asarray(eps_v, float)
    order = np.argsort(ea, kind="stable")
    ea, ev = ea[order], ev[order]
    edges = np.arange(start, ea[-1] + 1e-12, bin_width)
    if len(edges) < 3:
        return float("nan")
    evb = np.interp(edges, ea, ev)
    d = np.diff(evb) / bin_width
    i = int(np.argmin(d))
    return float(0.5 * (edges[i] + edges[i + 1]))


def threshold_numbers(run_dir, complete: dict, t_start: float = T_FIT_MIN) -> tuple[dict, dict]:
    """Creep stage, minimum rate, tertiary onset and rupture of one creep run (see module doc);
    ``complete``: ``{"eps_a", "q", "q_peak", "q_cs", "eps_a_max_dilation_rate"}`` of the
    complete curve of the same packing."""
    from .triaxial_run import read_record
    summ = creep_curve(run_dir, strain="eps_a")["summary"]
    cq = creep_curve(run_dir, strain="eps_q")
    ca = creep_curve(run_dir, strain="eps_a")
    tab = read_record(run_dir)
    qc = float(np.median(ca["q"][: max(3, len(ca["q"]) // 10)]))     # target held at the start
    f = float(summ.get("creep_time_factor", 1.0))
    t = ca["t"]
    out = {"q_creep_Pa": qc, "q_over_q_peak": qc / complete["q_peak"], "q_over_q_cs": qc / complete["q_cs"],
           "t_sim_end_s": float(t[-1]), "t_phys_end_h": float(t[-1] * f / 3600.0),
           "creep_time_factor": f, "eps_a_creep_start": float(ca["eps_a"][0] - ca["strain"][0]),
           "eps_a_end": float(ca["eps_a"][-1]), "creep_strain_a_end": float(ca["strain"][-1]),
           "creep_strain_q_end": float(cq["strain"][-1])}
    for name, c in (("q", cq), ("a", ca)):
        st = creep_stages(c["t"], c["strain"], t_start, q=c["q"], q_target=qc)
        k = min(int(np.searchsorted(c["t"], st["t_rate_min"])), len(c["t"]) - 1)
        out[f"stage_{name}"] = st["stage"]
        out[f"rate_min_{name}_1_s"] = st["rate_min"]
        out[f"t_rate_min_{name}_s"] = st["t_rate_min"]
        out[f"eps_a_at_rate_min_{name}"] = float(c["eps_a"][k])
        out[f"rate_end_over_min_{name}"] = st["rate_end_over_min"]
        out[f"t_tertiary_{name}_s"] = st["t_tertiary"]
        if name == "a":
            out["rupture"] = st["index_rupture"] >= 0
            out["t_rupture_s"] = st["t_rupture"]
            out["eps_a_rupture"] = (float(c["eps_a"][st["index_rupture"]])
                                    if st["index_rupture"] >= 0 else float("nan"))
        c["bins"] = (st["t_bins"], st["rate_bins"])
    # the constant-q line from where the complete curve itself reaches q (the creep run's own
    # shearing branch reaches it a little earlier or later: finer control chunks near q_creep)
    sf = creep_rupture_strain(qc, complete["eps_a"], complete["q"])
    out["eps_a_shear_failure"] = float(sf) if sf is not None else float("nan")
    path = tab[tab["creep"] >= 0]
    out["eps_a_max_dilatancy_path"] = max_dilatancy_strain(path["eps_a"], path["eps_v"])
    out["eps_a_max_dilatancy_complete"] = complete["eps_a_max_dilation_rate"]
    return out, {"q": cq, "a": ca, "path": path}


def threshold_main(camp: Path, full: Path, out: Path) -> dict:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rfull = shear_result(full)
    comp = {"eps_a": rfull.curve["eps_a"].to_numpy(float), "q": rfull.curve["q"].to_numpy(float),
            "q_peak": rfull.q_peak, "q_cs": rfull.q_cs,
            "eps_a_max_dilation_rate": rfull.eps_a_max_dilation_rate}
    res, curves = {}, {}
    for d in sorted(camp.glob("*creep_q*")):
        if (d / "triaxial.summary").exists():
            res[d.name], curves[d.name] = threshold_numbers(d, comp)
    nums = {"complete_curve": {"dir": full.name, "q_peak_Pa": rfull.q_peak, "q_cs_Pa": rfull.q_cs,
                               "q_min_post_peak_Pa": float(np.min(comp["q"][np.argmax(comp["q"]):])),
                               "eps_a_max_dilation_rate": rfull.eps_a_max_dilation_rate},
            "runs": res}
    (out / "seed003_threshold.json").write_text(json.dumps(nums, indent=2, default=float) + "\n")
    dense = sorted((k for k in res if not k.startswith("loose")), key=lambda k: res[k]["q_creep_Pa"])
    fig, axs = plt.subplots(1, 2, figsize=(11, 4.3))
    for k in sorted(res, key=lambda k: (k.startswith("loose"), res[k]["q_creep_Pa"])):
        for ax, name in zip(axs, ("q", "a")):
            tb, rb = curves[k][name]["bins"]
            ok = rb > 0
            ln, = ax.loglog(tb[ok], rb[ok], "--" if k.startswith("loose") else "-", lw=1.2,
                            label=f"{k} ({res[k]['stage_' + name]})")
            i = int(np.argmin(np.where(ok, rb, np.inf)))
            ax.plot(tb[i], rb[i], "v", color=ln.get_color(), ms=6)
    for ax, lab in zip(axs, ("deviatoric creep rate (1/s)", "axial creep rate (1/s)")):
        ax.set_xlabel("simulated creep time (s)")
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3, which="both")
    axs[0].legend(fontsize=7)
    axs[0].set_title("log-binned rate (triangle: minimum = onset of tertiary creep)", fontsize=9)
    fig.tight_layout()
    fig.savefig(out / "seed003_threshold_rate.png", dpi=120)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(6, 4.2))
    ax.plot(100 * comp["eps_a"], comp["q"] / 1e3, color="k", lw=1.2, label=f"complete curve ({full.name})")
    for k in dense:
        p = curves[k]["path"]
        ax.plot(100 * p["eps_a"], p["q_Pa"] / 1e3, lw=1.0, label=k)
    ax.set_xlabel("axial strain eps_a (%)")
    ax.set_ylabel("q (kPa)")
    ax.set_xlim(0, 30)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    ax.set_title("seed 003 CI: long creep paths and the complete curve (dense)", fontsize=9)
    fig.tight_layout()
    fig.savefig(out / "seed003_threshold_paths.png", dpi=120)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(6, 4.2))
    qk = np.array([res[k]["q_creep_Pa"] / 1e3 for k in dense])
    for key, mk, lab in (("eps_a_max_dilatancy_path", "o", "max dilatancy (path)"),
                         ("eps_a_at_rate_min_q", "^", "min deviatoric creep rate"),
                         ("eps_a_at_rate_min_a", "v", "min axial creep rate"),
                         ("eps_a_rupture", "s", "creep rupture (q not held)"),
                         ("eps_a_shear_failure", "x", "constant-q line meets complete curve")):
        ax.plot(qk, [100 * res[k][key] for k in dense], mk, ms=7, mfc="none", label=lab)
    ax.axhline(100 * comp["eps_a_max_dilation_rate"], ls=":", color="k",
               label="max dilatancy, complete curve")
    ax.set_xlabel("creep stress q (kPa)")
    ax.set_ylabel("axial strain eps_a (%)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    ax.set_title("seed 003 CI: strains at the creep stages (cf. seed 003 Fig 9)", fontsize=9)
    fig.tight_layout()
    fig.savefig(out / "seed003_threshold_strains.png", dpi=120)
    plt.close(fig)
    return nums


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] == "threshold":
        out = Path(argv[3]) if len(argv) > 3 else Path(__file__).resolve().parent.parent / "validation" / "results"
        out.mkdir(parents=True, exist_ok=True)
        nums = threshold_main(Path(argv[1]), Path(argv[2]), out)
        print(json.dumps(nums, indent=2, default=float))
        return 0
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
