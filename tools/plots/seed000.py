"""Seed 000 direct shear box plots (matplotlib, Agg): quick shear curves and Table 1, stepwise
creep (Chen's superposition), micro-analysis figures (tools.direct_shear_micro)."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .. import ROOT
from ..direct_shear import creep_records, quick_record
from ..seeds.seed000_direct_shear import table1
from ..direct_shear_micro import STRAINS
from . import _finish, _plt


def _label(ax, xlabel, ylabel, title=None, legend=False):
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    if legend:
        ax.legend(fontsize=7)


def _save_as(fig, out, default_name):
    """_finish into ``out`` or validation/results/<default_name>; returns the path."""
    o = Path(out or ROOT / "validation" / "results" / default_name)
    _finish(fig, o, 120)
    return o


def plot_quick(final_json=None, out=None):
    """tau-strain curves of the five quick shears and tau_peak vs sigma_n with Table 1."""
    plt = _plt()
    d = json.loads(Path(final_json or ROOT / "validation" / "results" / "seed000_quick_final.json").read_text())
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    for s, rd in zip(d["sigma_n_Pa"], d["runs"]):
        r = quick_record(ROOT / rd)
        a1.plot(100 * r["strain"], r["stress"] / 1e6, label=f"sigma_n {s/1e6:.1f} MPa")
    _label(a1, "shear strain (%)", "shear stress (MPa)", legend=True)
    sig, tau = table1()
    x = np.linspace(0, 1.1e6, 10)
    a2.plot(sig / 1e6, tau / 1e6, "ko", label="Table 1 (measured)")
    a2.plot(x / 1e6, (d["table1_refit"]["tan_phi"] * x + d["table1_refit"]["c"]) / 1e6, "k--", lw=0.8)
    a2.plot(np.array(d["sigma_n_Pa"]) / 1e6, np.array(d["tau_peak_Pa"]) / 1e6, "rs", label="DEM (CI)")
    a2.plot(x / 1e6, (d["fit"]["tan_phi"] * x + d["fit"]["c"]) / 1e6, "r--", lw=0.8)
    _label(a2, "normal stress (MPa)", "peak shear stress (MPa)", legend=True)
    return _save_as(fig, out, "seed000_quick_shear.png")


def plot_creep(run_dir, out=None):
    """Stepwise creep curve and the single-level curves of Chen's superposition."""
    plt = _plt()
    recs, raw = creep_records(run_dir)
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    a1.plot(raw["t"] / 3600.0, 100 * raw["strain"], "k-")
    _label(a1, "creep time (h)", "shear strain (%)", "stepwise creep (sigma_n = 200 kPa)")
    for r in recs:
        if r["metrics"] is not None:
            a2.plot(r["t"] / 3600.0, 100 * r["strain"], label=f"tau {r['tau']/1e3:.0f} kPa")
    _label(a2, "time from load application (h)", "shear strain (%)", "Chen's superposition", legend=True)
    return _save_as(fig, out, "seed000_creep.png")


def plot_candidates(doc, out):
    """Five-stage creep curves (shear strain vs creep time) of a seed000_candidates study: one
    panel per packing, one line per candidate; the stage stresses on a second axis."""
    plt = _plt()
    res = doc["results"]
    packs = sorted({r["packing"] for r in res})
    fig, axes = plt.subplots(1, len(packs), figsize=(5.5 * len(packs), 4.2), squeeze=False)
    for ax, pk in zip(axes[0], packs):
        for r in (r for r in res if r["packing"] == pk):
            _, raw = creep_records(ROOT / r["run"])
            ax.plot(raw["t"] / 3600.0, 100 * raw["strain"], lw=1.0, label=r["candidate"])
        ax.set_yscale("log")
        _label(ax, "creep time (h), 168 h stages at tau 100 ... 500 kPa", "shear strain (%)",
               f"packing {pk} ({doc.get('scale', 'ci')} scale)", legend=True)
    return _save_as(fig, out, "seed000_candidates.png")


def plot_micro(run_dir, out, sp, disp, cr, eps_c, test, zb, L):
    plt = _plt()
    if sp is not None:
        fig, ax = plt.subplots(figsize=(6.5, 4))
        ax2 = ax.twinx()
        for k, g in sp.groupby("sphere"):
            ax.plot(100 * g["shear_strain"], g["porosity"], "-", label=f"porosity x={g['cx'].iloc[0]*1e3:.0f} mm")
            ax2.plot(100 * g["shear_strain"], g["coordination"], "--", label=f"Z x={g['cx'].iloc[0]*1e3:.0f} mm")
        ax.set_xlabel("shear strain (%)")
        ax.set_ylabel("porosity (solid lines)")
        ax2.set_ylabel("coordination number (dashed)")
        ax.legend(fontsize=7, loc="upper left")
        ax2.legend(fontsize=7, loc="lower right")
        ax.set_title("measurement spheres on the shear plane")
        _finish(fig, run_dir / "micro_spheres.png", 120)
    fig, axs = plt.subplots(2, 3, figsize=(10, 6.5), sharex=True, sharey=True)
    for ax, e in zip(axs.flat, STRAINS):
        if len(cr):
            m = test & (eps_c <= e) & zb
            for mode, col, lab in ((1, "tab:green", "tensile"), (2, "tab:red", "shear")):
                mm = m & (cr[:, 5] == mode)
                ax.scatter(1e3 * cr[mm, 2], 1e3 * cr[mm, 3], s=6, c=col, label=f"{lab} {mm.sum()}")
        ax.set_xlim(-0.6e3 * L, 0.6e3 * L)
        ax.set_ylim(-0.55e3 * L, 0.55e3 * L)
        ax.set_title(f"shear strain {100*e:.1f} %", fontsize=9)
        ax.legend(fontsize=7, loc="upper right")
        ax.set_aspect("equal")
    for ax in axs[-1]:
        ax.set_xlabel("x (mm)")
    for ax in axs[:, 0]:
        ax.set_ylabel("y (mm)")
    fig.suptitle("bond breaks near the shear plane (|z| < 2 r_max), cumulative")
    _finish(fig, run_dir / "micro_cracks.png", 120)
    if disp is not None:
        fig, ax = plt.subplots(figsize=(6, 6))
        u = np.hypot(disp["ux"], disp["uz"])
        q = ax.quiver(1e3 * disp["x"], 1e3 * disp["z"], disp["ux"], disp["uz"], u * 1e3, cmap="viridis")
        fig.colorbar(q, ax=ax, label="|u| (mm)")
        ax.axhline(0.0, color="k", lw=0.6, ls="--")
        ax.set_xlabel("x (mm)")
        ax.set_ylabel("z (mm)")
        ax.set_aspect("equal")
        ax.set_title("particle displacement, slice |y| < r_max (first to last dump)")
        _finish(fig, run_dir / "micro_displacement.png", 120)
