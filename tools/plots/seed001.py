"""Seed 001 rockfill triaxial plots (matplotlib, Agg): flexible vs rigid boundary, Dr x sigma3
grid, membrane profiles, particle-scale measures (tools.rockfill computes them)."""
from __future__ import annotations

import numpy as np
import pandas as pd

from . import _plt, _save, plot_triaxial


def plot_compare(cmp: dict, path, title=""):
    plt = _plt()
    fig = plt.figure(figsize=(13, 9))
    ax1 = fig.add_subplot(2, 3, 1)
    ax2 = fig.add_subplot(2, 3, 2)
    ax3 = fig.add_subplot(2, 3, 3)
    for tag, ls in (("flexible", "-"), ("rigid", "--")):
        c = cmp[tag]["result"].curve
        ax1.plot(100 * c["eps_a"], c["q"] / 1e3, ls, label=tag)
        ax2.plot(100 * c["eps_a"], 100 * c["eps_v"], ls, label=tag)
        ax3.plot(1e3 * cmp[tag]["bulge"], cmp[tag]["zc"], ls + "o", label=tag)
    ax1.set_xlabel("axial strain εa (%)"); ax1.set_ylabel("q (kPa)"); ax1.legend(); ax1.grid(alpha=0.3)
    ax2.set_xlabel("axial strain εa (%)"); ax2.set_ylabel("εv (%) (+ contraction)"); ax2.grid(alpha=0.3)
    ax3.set_xlabel("change of the lateral particle surface (mm), 90 % quantile per slice")
    ax3.set_ylabel("normalised height z/H"); ax3.axvline(0, color="0.6", lw=0.7); ax3.legend(); ax3.grid(alpha=0.3)
    vmax = np.nanpercentile(np.concatenate([cmp[t]["strain"] for t in ("flexible", "rigid")]), 98)
    for k, tag in enumerate(("flexible", "rigid")):
        ax = fig.add_subplot(2, 3, 4 + k)
        ref, eq = cmp[tag]["ref"], cmp[tag]["strain"]
        cur = cmp[tag]["cur"]
        sl = np.abs(cur["y"].to_numpy(float)) < 0.05
        sc = ax.scatter(cur["x"][sl], cur["z"][sl], s=(cur["radius"][sl] * 400) ** 2 / 12, c=eq[sl],
                        cmap="magma", vmin=0, vmax=vmax)
        ax.set_aspect("equal"); ax.set_title(f"{tag}: local equivalent strain, slice |y| < 5 cm", fontsize=8)
        ax.set_xlabel("x (m)"); ax.set_ylabel("z (m)")
        fig.colorbar(sc, ax=ax, shrink=0.8)
    ax = fig.add_subplot(2, 3, 6)
    for tag, ls in (("flexible", "-"), ("rigid", "--")):
        eq = cmp[tag]["strain"]
        ax.hist(eq[np.isfinite(eq)], bins=40, histtype="step", ls=ls, label=tag, density=True)
    ax.set_xlabel("local equivalent strain (first to last loading frame)"); ax.set_ylabel("density")
    ax.legend(); ax.grid(alpha=0.3)
    fig.suptitle(title, fontsize=9)
    return _save(fig, path)


def plot_grid(results: dict, path):
    """q and eps_v vs eps_a of every grid run, states marked (tools.plots.plot_triaxial)."""
    items = sorted(results.items())
    return plot_triaxial([res for _, (summ, res) in items], path,
                         labels=[f"Dr {dr}, σ3 {s3/1e3:.0f} kPa ({res.behaviour})"
                                 for (dr, s3), (summ, res) in items])


def plot_membrane(prof: pd.DataFrame, path, title="", ref_step=None):
    plt = _plt()
    fig, ax = plt.subplots(figsize=(5, 6))
    steps = sorted(prof["step"].unique())
    if ref_step is not None:                      # reference: the last frame at or before ref_step
        steps = [s for s in steps if s >= max(t for t in steps if t <= ref_step)]
    ref = prof[prof["step"] == steps[0]].set_index("ring")
    ax.set_title(f"{title} (reference: step {steps[0]})", fontsize=9)
    for s in steps[1:]:
        p = prof[prof["step"] == s].set_index("ring")
        ax.plot(1e3 * (p["r_mean"] - ref["r_mean"]), p["z"], lw=1, label=f"step {s}")
    ax.set_xlabel("radial displacement of the membrane u_r (mm), ring mean")
    ax.set_ylabel("z (m)")
    ax.axvline(0, color="0.6", lw=0.7)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=6)
    return _save(fig, path)


def plot_micro(m: dict, record: pd.DataFrame, path, title=""):
    plt = _plt()
    fig, axs = plt.subplots(2, 2, figsize=(10, 9))
    tab = record.copy()
    def epsa_at(ts):
        # loading print has no timestep: map by frame order onto eps_a of the frames
        return ts
    cn = m["cn"]
    for reg, g in cn.groupby("region"):
        axs[0, 0].plot(g["timestep"], g["Z"], "o-", label=reg)
    axs[0, 0].set_xlabel("timestep")
    axs[0, 0].set_ylabel("coordination number Z (measurement sphere)")
    axs[0, 0].legend()
    axs[0, 0].grid(alpha=0.3)
    ch = m["chains"]
    axs[0, 1].plot(ch["timestep"], ch["fn_mean"], "o-", label="mean |fn|")
    axs[0, 1].plot(ch["timestep"], ch["fn_max"], "s-", label="max |fn|")
    axs[0, 1].set_ylabel("contact normal force (N)")
    ax2 = axs[0, 1].twinx()
    ax2.plot(ch["timestep"], ch["strong_vertical"], "^-", color="k", label="strong: mean |n_z|")
    ax2.set_ylabel("mean |n_z| of strong contacts")
    axs[0, 1].legend(fontsize=7, loc="upper left")
    axs[0, 1].set_xlabel("timestep")
    at = m["final_atoms"]
    sl = at[np.abs(at["y"]) < 0.05]
    sc = axs[1, 0].scatter(sl["x"], sl["z"], s=(sl["radius"] * 400) ** 2 / 20, c=sl["rot"], cmap="viridis")
    fig.colorbar(sc, ax=axs[1, 0], label="cumulative rotation |θ| (rad)")
    axs[1, 0].set_aspect("equal")
    axs[1, 0].set_title("final frame, slice |y| < 5 cm", fontsize=8)
    e = m["final_contacts"]
    f = e[["fx", "fy", "fz"]].to_numpy(float)
    d = e[["x2", "y2", "z2"]].to_numpy(float) - e[["x1", "y1", "z1"]].to_numpy(float)
    n = d / np.linalg.norm(d, axis=1)[:, None]
    fn = np.abs(np.einsum("ij,ij->i", f, n))
    mean = fn.mean()
    for k in np.argsort(fn):
        if fn[k] < mean:
            continue
        axs[1, 1].plot([e["x1"].iloc[k], e["x2"].iloc[k]], [e["z1"].iloc[k], e["z2"].iloc[k]],
                       color="k", lw=0.3 + 2.5 * fn[k] / fn.max())
    axs[1, 1].set_aspect("equal")
    axs[1, 1].set_title("strong force chains (|fn| > mean), final frame, x-z projection", fontsize=8)
    fig.suptitle(title, fontsize=9)
    return _save(fig, path)
