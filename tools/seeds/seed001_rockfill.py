"""Seed 001 rockfill triaxial protocol: which runs (the Dr x sigma3 grid, its corners, the rigid
sectors, the flexible-vs-rigid comparison), which observables (q_peak, phi_p, phi_cs, drop,
states A-E, softening/hardening against seed 001 Section 3.1; bulging and local strain of the
comparison) and which report (the grid table, seed001_grid.png, seed001_rigid_vs_flexible.png).
Running and post-processing one rockfill_triaxial case is :mod:`tools.rockfill`'s.

CLI (the old path ``python -m tools.rockfill ...`` serves it): ``grid [--subset corners|all]
[--np 1]``, ``rigid``, ``report [--subset all]``, ``compare`` (Dr 0.90 / 300 kPa).
"""
from __future__ import annotations

import argparse

import numpy as np

from .. import ROOT
from ..rockfill import (dump_frames, find_case, lateral_stress_stats, local_strain, particle_bulge,
                        read_summary, run_case, shear_result)

DRS = ("0.30", "0.60", "0.90")
SIGMAS = (3.0e5, 6.0e5, 9.0e5)
CORNERS = [("0.30", 3.0e5), ("0.30", 9.0e5), ("0.90", 3.0e5), ("0.90", 9.0e5), ("0.60", 6.0e5)]

# seed 001 Section 3.1 (validation/data/rockfill_triaxial_behaviour.csv) and the general statement
PAPER = {("0.60", 3.0e5): "softening", ("0.60", 9.0e5): "hardening",
         ("0.90", 6.0e5): "softening", ("0.30", 6.0e5): "hardening"}
PAPER_RULE = "softening at low sigma3 / high Dr, hardening at high sigma3 / low Dr (seed 001 §3.1, §3.3)"


def compare_boundaries(flex_dir, rigid_dir) -> dict:
    """Peak, post-peak, bulging and localisation of the same specimen with the flexible membrane
    and with rigid servo sectors (one grid point)."""
    out = {}
    for tag, d in (("flexible", flex_dir), ("rigid", rigid_dir)):
        summ = read_summary(d)
        res = shear_result(d)
        steps, frames = dump_frames(d)
        ref, cur = frames[0], frames[-1]
        zc, dr = particle_bulge(ref, cur)
        eq = local_strain(ref, cur, 2.5 * float(summ["d50_m"]))
        c = res.curve
        st = res.states
        out[tag] = dict(summary=summ, result=res, zc=zc, bulge=dr, strain=eq, ref=ref, cur=cur,
                        q_peak=res.q_peak, eps_peak=float(st.loc["C", "eps_a"]) if st.loc["C", "found"] else float("nan"),
                        q_end=float(c["q"].iloc[-1]) if "q" in c else float("nan"),
                        epsv_end=float(c["eps_v"].iloc[-1]), drop=res.drop, behaviour=res.behaviour,
                        strain_p90=float(np.nanpercentile(eq, 90)), strain_median=float(np.nanmedian(eq)),
                        e_start=float(summ["void_ratio_start"]), sig3=lateral_stress_stats(d),
                        phi_p=res.phi_p_deg, phi_cs=res.phi_cs_deg)
    return out


def grid_table(results: dict) -> str:
    """Markdown: one row per (Dr, sigma3) run: e, q_peak, phi_p, phi_cs, behaviour, paper."""
    head = ("| Dr | σ3 (kPa) | e0 paper | e after consolidation | q_peak (kPa) | εa at peak (%) | "
            "φp (°) | φcs (°) | drop (q_p−q_cs)/q_p | εv at end (%) | states found | simulated | paper |\n"
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n")
    rows = []
    for (dr, s3), (summ, res) in sorted(results.items()):
        st = res.states
        found = "".join(k for k, r in st.iterrows() if r["found"])
        c = res.curve
        epk = float(st.loc["C", "eps_a"]) if st.loc["C", "found"] else float("nan")
        paper = PAPER.get((dr, s3), "—")
        rows.append(f"| {dr} | {s3/1e3:.0f} | {summ['e0_paper']:.3f} | {summ['void_ratio_start']:.3f} | "
                    f"{res.q_peak/1e3:.0f} | {100*epk:.1f} | {res.phi_p_deg:.1f} | {res.phi_cs_deg:.1f} | "
                    f"{res.drop:.3f} | {100*float(c['eps_v'].iloc[-1]):.2f} | {found} | {res.behaviour} | {paper} |")
    return head + "\n".join(rows) + "\n"


def collect(subset, boundary="flexible", scale="ci", root=None):
    out = {}
    for dr, s3 in subset:
        d = find_case(dr, s3, boundary, scale, root)
        if d is not None and (d / "rockfill.summary").exists():
            out[(dr, s3)] = (read_summary(d), shear_result(d))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m tools.rockfill")
    ap.add_argument("what", choices=["grid", "rigid", "report", "compare"])
    ap.add_argument("--subset", choices=["corners", "all"], default="corners")
    ap.add_argument("--np", type=int, default=1)
    ap.add_argument("--scale", default="ci")
    a = ap.parse_args(argv)
    subset = CORNERS if a.subset == "corners" else [(d, s) for d in DRS for s in SIGMAS]
    if a.what == "grid":
        for dr, s3 in subset:
            d = run_case(dr, s3, "flexible", a.scale, a.np)
            print(d, read_summary(d).get("qpeak_Pa"), flush=True)
    elif a.what == "rigid":
        for dr, s3 in [("0.90", 3.0e5), ("0.30", 9.0e5)]:
            d = run_case(dr, s3, "rigid", a.scale, a.np)
            print(d, read_summary(d).get("qpeak_Pa"), flush=True)
    elif a.what == "compare":
        c = compare_boundaries(run_case("0.90", 3.0e5, "flexible", a.scale, a.np),
                               run_case("0.90", 3.0e5, "rigid", a.scale, a.np))
        from ..plots.seed001 import plot_compare
        plot_compare(c, ROOT / "validation" / "results" / "seed001_rigid_vs_flexible.png",
                     "seed 001 CI, Dr 0.90, σ3 300 kPa: flexible membrane vs 8 rigid servo sectors")
        for tag in ("flexible", "rigid"):
            print(tag, {k: c[tag][k] for k in ("q_peak", "eps_peak", "q_end", "epsv_end", "drop", "behaviour",
                                               "strain_median", "strain_p90", "e_start", "phi_p", "phi_cs")})
            print(tag, "sigma3 during loading", c[tag]["sig3"])
            print(tag, "states", c[tag]["result"].states[["found", "eps_a", "q"]].to_dict("index"))
            print(tag, "bulge (mm) per z/H", dict(zip(np.round(c[tag]["zc"], 3), np.round(1e3 * c[tag]["bulge"], 1))))
    else:
        res = collect(subset, "flexible", a.scale)
        print(grid_table(res))
        if res:
            from ..plots.seed001 import plot_grid
            plot_grid(res, ROOT / "validation" / "results" / "seed001_grid.png")
