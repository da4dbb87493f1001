"""PNG plots of analysis results (matplotlib, Agg backend); computing stays in tools.analysis.

Each function takes results (DataFrames / :class:`tools.analysis.triaxial.TriaxialResult`),
writes one PNG to ``path`` and returns the path.  Axes are labelled in display units
(kPa, %); the data are SI (Pa, strain as a fraction), converted here only.

* :func:`plot_triaxial` -- q-eps_a and eps_v-eps_a with the characteristic states A-E (seed 001 Fig 7)
* :func:`plot_creep_rate` -- creep rate vs time, log-log, minimum rate marked (seed 003 Figs 7-8)
* :func:`plot_stress_contributions` -- q and its normal/tangential contact parts (seed 003 Fig 10)
* :func:`plot_fabric_evolution` -- deviator fabric, major direction, sliding ratio (Figs 14-16)
* :func:`plot_rose` -- rose diagram of contact normals (Figs 12-13)
"""
from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np
import pandas as pd

__all__ = ["plot_triaxial", "plot_creep_rate", "plot_stress_contributions",
           "plot_fabric_evolution", "plot_rose"]


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _save(fig, path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120, bbox_inches="tight")
    _plt().close(fig)
    return path


def _finish(fig, path, dpi: int = 120):
    """tight_layout, save to ``path`` at ``dpi``, close; returns ``path``."""
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    _plt().close(fig)
    return path


def plot_triaxial(result, path, title: str | None = None, labels=None) -> Path:
    """q (kPa) and eps_v (%) vs eps_a (%) of a :class:`TriaxialResult` (or a list of them),
    with the states found marked and labelled A-E.  eps_v is drawn contraction positive.
    ``labels``: one legend text per result (default: behaviour and friction angles)."""
    plt = _plt()
    results = result if isinstance(result, (list, tuple)) else [result]
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(6, 7), sharex=True)
    for k, r in enumerate(results):
        c = r.curve
        label = labels[k] if labels is not None else \
            f"{r.behaviour}, phi_p={r.phi_p_deg:.1f}, phi_cs={r.phi_cs_deg:.1f} deg"
        line, = ax1.plot(100 * c["eps_a"], c["q"] / 1e3, lw=1.5, label=label)
        ax2.plot(100 * c["eps_a"], 100 * c["eps_v"], lw=1.5, color=line.get_color())
        for s, row in r.states.iterrows():
            if not row["found"]:
                continue
            ax1.plot(100 * row["eps_a"], row["q"] / 1e3, "o", color=line.get_color(), ms=5)
            ax1.annotate(s, (100 * row["eps_a"], row["q"] / 1e3), textcoords="offset points",
                         xytext=(3, 5))
            ax2.plot(100 * row["eps_a"], 100 * row["eps_v"], "o", color=line.get_color(), ms=5)
            ax2.annotate(s, (100 * row["eps_a"], 100 * row["eps_v"]), textcoords="offset points",
                         xytext=(3, 5))
    ax1.set_ylabel("deviatoric stress q (kPa)")
    ax2.set_ylabel("volumetric strain eps_v (%) [+ contraction]")
    ax2.set_xlabel("axial strain eps_a (%)")
    ax2.axhline(0, color="0.6", lw=0.7)
    ax1.legend(fontsize=8)
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3)
    if title:
        ax1.set_title(title)
    return _save(fig, path)


def plot_creep_rate(t, rate, path, labels: Sequence[str] | None = None, mark_minimum: bool = True,
                    title: str | None = None) -> Path:
    """Creep rate (1/s) vs time (s), log-log.  ``t``/``rate``: arrays, or lists of arrays for
    several curves (then ``labels``).  Non-positive values are not drawn; the minimum rate of
    each curve is marked (seed 003: onset of tertiary creep)."""
    plt = _plt()
    ts = t if isinstance(t, (list, tuple)) else [t]
    rs = rate if isinstance(rate, (list, tuple)) else [rate]
    if len(ts) != len(rs):
        raise ValueError("t and rate lists differ in length")
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for k, (tt, rr) in enumerate(zip(ts, rs)):
        tt, rr = np.asarray(tt, float), np.asarray(rr, float)
        ok = (tt > 0) & (rr > 0) & np.isfinite(rr)
        lab = labels[k] if labels else None
        line, = ax.loglog(tt[ok], rr[ok], lw=1.3, label=lab)
        if mark_minimum and ok.any():
            i = np.argmin(np.where(ok, rr, np.inf))
            ax.plot(tt[i], rr[i], "v", color=line.get_color(), ms=7)
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("creep rate (1/s)")
    ax.grid(alpha=0.3, which="both")
    if labels:
        ax.legend(fontsize=8)
    if title:
        ax.set_title(title)
    return _save(fig, path)


def plot_stress_contributions(stress: pd.DataFrame, path, x: str = "time",
                              xlabel: str | None = None, title: str | None = None) -> Path:
    """q and its normal / tangential contact contributions (``q q_n q_t`` columns of
    :class:`tools.analysis.fabric.ContactStress`, Pa) vs column ``x``."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 4.5))
    xv = stress[x]
    ax.plot(xv, stress["q"] / 1e3, "-", label="q (total)")
    ax.plot(xv, stress["q_n"] / 1e3, "--", label="q, normal forces")
    ax.plot(xv, stress["q_t"] / 1e3, ":", label="q, tangential forces")
    ax.set_xlabel(xlabel or x)
    ax.set_ylabel("deviatoric stress (kPa)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    if title:
        ax.set_title(title)
    return _save(fig, path)


def plot_fabric_evolution(fabric: pd.DataFrame, path, x: str = "time", sliding: pd.DataFrame | None = None,
                          xlabel: str | None = None, title: str | None = None) -> Path:
    """Deviator fabric (Eq 18, ``dev_xz_*``) and major fabric orientation (Eq 17,
    ``theta_xz_*_deg``) of all/strong/weak contacts from :class:`tools.analysis.fabric.Fabric`
    results vs column ``x``; with ``sliding`` (:class:`SlidingRatio` results, same frames) a
    third panel of the sliding ratios."""
    plt = _plt()
    n = 3 if sliding is not None else 2
    fig, axes = plt.subplots(n, 1, figsize=(6, 2.8 * n), sharex=True)
    xv = fabric[x]
    for s, st in (("all", "-"), ("strong", "--"), ("weak", ":")):
        axes[0].plot(xv, fabric[f"dev_xz_{s}"], st, label=s)
        axes[1].plot(xv, fabric[f"theta_xz_{s}_deg"], st, label=s)
    axes[0].set_ylabel("deviator fabric phi1 - phi3")
    axes[1].set_ylabel("major fabric direction (deg from horizontal)")
    axes[1].set_ylim(0, 180)
    if sliding is not None:
        xs = sliding[x]
        for col, st, lab in (("sliding_ratio", "-", "all"), ("sliding_ratio_strong", "--", "strong"),
                             ("sliding_ratio_weak", ":", "weak")):
            axes[2].plot(xs, sliding[col], st, label=lab)
        axes[2].set_ylabel("sliding ratio")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    axes[-1].set_xlabel(xlabel or x)
    if title:
        axes[0].set_title(title)
    return _save(fig, path)


def plot_rose(rose: pd.DataFrame, path, frame: int | None = None,
              subsets: Sequence[str] = ("chain", "nonchain"), value: str = "fraction",
              title: str | None = None) -> Path:
    """Rose diagram(s) of contact normals from :class:`tools.analysis.fabric.ForceChains`
    ``results.rose`` (or a :func:`rose_histogram` table, no ``subset``/``frame`` columns):
    one polar panel per subset, bars over [0, 360) (each bin drawn at angle and angle + 180),
    angle measured from the horizontal axis, ``value`` = ``fraction``, ``count`` or ``mean_N``."""
    plt = _plt()
    r = rose
    if "frame" in r.columns:
        fr = r["frame"].max() if frame is None else frame
        r = r[r["frame"] == fr]
    if "subset" not in r.columns:
        r = r.assign(subset="all")
        subsets = ["all"]
    subsets = [s for s in subsets if s in set(r["subset"])]
    if not subsets:
        raise ValueError("none of the subsets is in the rose table")
    fig, axes = plt.subplots(1, len(subsets), subplot_kw={"projection": "polar"},
                             figsize=(4.6 * len(subsets), 4), squeeze=False)
    fig.subplots_adjust(wspace=0.35)
    for ax, s in zip(axes[0], subsets):
        d = r[r["subset"] == s].sort_values("bin")
        mid = np.radians(d["angle_mid"].to_numpy(float))
        width = np.radians((d["angle_hi"] - d["angle_lo"]).to_numpy(float))
        v = np.nan_to_num(d[value].to_numpy(float))
        ax.bar(np.concatenate([mid, mid + np.pi]), np.concatenate([v, v]),
               width=np.concatenate([width, width]), edgecolor="k", linewidth=0.4, alpha=0.8)
        ax.set_title(s, fontsize=10)
        ax.set_yticklabels([])
    if title:
        fig.suptitle(title)
    return _save(fig, path)
