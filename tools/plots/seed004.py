"""Seed 004 aggregate creep plots (matplotlib, Agg): creep curves, end values vs load level,
crack maps, break cascades (tools.aggregates / tools.seed004 compute them)."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .. import aggregates as B
from .. import readers as R
from ..aggregates import group_runs, mean_curve
from ..readers import read_cracks, read_frames
from ..seed004 import DT_LINK, R_LINK, _labels, run_cascades
from . import _finish, _plt


def plot_creep_curves(runs, path, key, label, scale_key=1e-3, unit="kPa", ykey="creep_disp_m",
                      ylabel="creep displacement (mm)"):
    """Mean displacement-time curves per shape and load level (thin lines: single specimens)."""
    plt = _plt()
    groups = group_runs(runs, key)
    levels = sorted({k[1] for k in groups})
    cmap = plt.get_cmap("viridis")
    fig, axs = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    for ax, shape in zip(axs, ("angular", "rounded")):
        for i, lv in enumerate(levels):
            g = groups.get((shape, lv), [])
            if not g:
                continue
            c = cmap(i / max(len(levels) - 1, 1))
            for r in g:
                ax.plot(r["creep_time_s"], np.asarray(r[ykey]) * 1e3, color=c, lw=0.5, alpha=0.4)
            t, m, _ = mean_curve(g, key_d=ykey)
            ax.plot(t, m * 1e3, color=c, lw=2, label=f"{label} {lv * scale_key:g} {unit} (n={len(g)})")
        ax.set_title(shape)
        ax.set_xlabel("creep time (s)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    axs[0].set_ylabel(ylabel)
    _finish(fig, path, 120)
    return path


def plot_end_vs_level(runs, path, key, xlabel, scale_key=1e-3, ykeys=(("creep_disp_end_m", "creep displacement at 10,000 s (mm)"),)):
    plt = _plt()
    groups = group_runs(runs, key)
    fig, axs = plt.subplots(1, len(ykeys) + 1, figsize=(5 * (len(ykeys) + 1), 4))
    for shape, c in (("angular", "tab:red"), ("rounded", "tab:blue")):
        levels = sorted(k[1] for k in groups if k[0] == shape)
        for ax, (yk, yl) in zip(axs, ykeys):
            for lv in levels:
                v = [r[yk] * 1e3 for r in groups[(shape, lv)]]
                ax.plot([lv * scale_key] * len(v), v, "o", color=c, alpha=0.4, ms=4)
            ax.plot([lv * scale_key for lv in levels], [np.mean([r[yk] * 1e3 for r in groups[(shape, lv)]]) for lv in levels],
                    "-", color=c, lw=2, label=f"{shape} (mean)")
            ax.set_xlabel(xlabel)
            ax.set_ylabel(yl)
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8)
        ax = axs[-1]
        for lv in levels:
            v = [r["breaks_creep"] for r in groups[(shape, lv)]]
            ax.plot([lv * scale_key] * len(v), v, "o", color=c, alpha=0.4, ms=4)
        ax.plot([lv * scale_key for lv in levels], [np.mean([r["breaks_creep"] for r in groups[(shape, lv)]]) for lv in levels],
                "-", color=c, lw=2, label=f"{shape} (mean)")
        ax.set_xlabel(xlabel)
        ax.set_ylabel("bond breaks during creep")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    _finish(fig, path, 120)
    return path


def plot_crack_map(run_dirs, titles, path):
    """Micro-crack map: discs at the end of creep (grey), bond breaks of the loading (black x)
    and of the creep stage (coloured by creep time of the break)."""
    plt = _plt()
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Circle
    fig, axs = plt.subplots(1, len(run_dirs), figsize=(5.5 * len(run_dirs), 5))
    axs = np.atleast_1d(axs)
    sc = None
    for ax, wd, ti in zip(axs, run_dirs, titles):
        wd = Path(wd)
        fr = read_frames(wd / "dump.creep1")[-1][1]
        # columns id type x z radius
        ax.add_collection(PatchCollection([Circle((x, z), r) for x, z, r in fr[:, 2:5]],
                                          facecolor="0.85", edgecolor="0.6", lw=0.2))
        cr = read_cracks(wd)
        if len(cr):
            pre = cr[cr[:, 1] <= 0]
            cre = cr[cr[:, 1] > 0]
            ax.plot(pre[:, 2], pre[:, 4], "kx", ms=4, label=f"loading ({len(pre)})")
            if len(cre):
                sc = ax.scatter(cre[:, 2], cre[:, 4], c=cre[:, 1], cmap="plasma", s=14, vmin=0, vmax=1e4,
                                label=f"creep ({len(cre)})")
        ax.set_aspect("equal")
        ax.autoscale_view()
        ax.set_title(ti, fontsize=9)
        ax.legend(fontsize=7, loc="upper right")
    if sc is not None:
        fig.colorbar(sc, ax=list(axs), label="creep time of the break (s)")
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def plot_mean_bands(runs, key, ykey, path, ylabel, unit_scale=1e3):
    """One panel per load level: per shape the mean creep curve with a +-1 standard-error band
    (tools.aggregates.mean_curve on the 100 s grid) and the single specimens as thin lines."""
    plt = _plt()
    levels = sorted({r[key] for r in runs})
    fig, axs = plt.subplots(1, len(levels), figsize=(3.3 * len(levels), 3.4), sharey=True)
    axs = np.atleast_1d(axs)
    for ax, lv in zip(axs, levels):
        for shape, col in (("angular", "tab:red"), ("rounded", "tab:blue")):
            g = [r for r in runs if r[key] == lv and r["shape"] == shape]
            if not g:
                continue
            for r in g:
                ax.plot(r["creep_time_s"], np.asarray(r[ykey]) * unit_scale, color=col, lw=0.4, alpha=0.35)
            t, m, sd = B.mean_curve(g, key_d=ykey)
            se = sd / math.sqrt(len(g))
            ax.fill_between(t, (m - se) * unit_scale, (m + se) * unit_scale, color=col, alpha=0.2)
            ax.plot(t, m * unit_scale, color=col, lw=2, label=f"{shape} mean (n={len(g)})")
        ax.set_title(f"{'sigma_v' if key == 'sigma_v' else 'tau'} = {lv / 1e3:g} kPa", fontsize=9)
        ax.set_xlabel("creep time (s)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    axs[0].set_ylabel(ylabel)
    _finish(fig, path, 110)
    return str(path)


def plot_cascades(runs_by_kind, path, r_link=R_LINK, dt_link=DT_LINK):
    """Cascade-size distributions (complementary cumulative, per shape and test) and cascade size
    against creep time."""
    plt = _plt()
    fig, axs = plt.subplots(1, 2, figsize=(10, 4))
    for kind, runs in runs_by_kind.items():
        for shape, col in (("angular", "tab:red"), ("rounded", "tab:blue")):
            sizes, times = [], []
            for r in runs:
                if r["shape"] != shape:
                    continue
                casc, _, _ = run_cascades(r, r_link, dt_link)
                sizes += [c["size"] for c in casc]
                times += [c["creep_time_s"] for c in casc]
            if not sizes:
                continue
            s = np.sort(sizes)
            ccdf = 1.0 - np.arange(len(s)) / len(s)
            ls = "-" if kind == "1d" else "--"
            axs[0].step(s, ccdf, where="post", color=col, ls=ls, label=f"{kind} {shape} ({len(s)} cascades)")
            axs[1].plot(times, sizes, "o" if kind == "1d" else "^", color=col, alpha=0.5, ms=4,
                        label=f"{kind} {shape}")
    axs[0].set_xscale("log")
    axs[0].set_yscale("log")
    axs[0].set_xlabel("cascade size (bond breaks)")
    axs[0].set_ylabel("fraction of cascades with size >= s")
    axs[1].set_xscale("log")
    axs[1].set_xlabel("creep time of the cascade (s)")
    axs[1].set_ylabel("cascade size")
    for ax in axs:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(f"break cascades: links within {r_link * 1e3:.2f} mm in the same 100 s ageing increment", fontsize=9)
    _finish(fig, path, 110)
    return str(path)


def plot_cascade_maps(items, path, r_link=R_LINK, dt_link=DT_LINK):
    """Zoomed crack maps of single cascades (seed 004 Fig 9, key-particle chain reaction). items:
    [(run, cascade index in run_cascades order), ...]. Discs at the creep start (dump.creep0)
    shaded by aggregate, the cascade's breaks coloured by their order (step), the first break
    (the trigger) as a star, other creep breaks of the run as grey crosses."""
    plt = _plt()
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Circle
    fig, axs = plt.subplots(1, len(items), figsize=(4.6 * len(items), 4.4))
    axs = np.atleast_1d(axs)
    for ax, (run, ci) in zip(axs, items):
        wd = Path(run["dir"])
        casc, cr, prim = run_cascades(run, r_link, dt_link)
        lab = _labels(cr, r_link, dt_link)
        g = sorted(set(lab.tolist()))[ci]
        rows = cr[lab == g]
        rows = rows[np.argsort(rows[:, 0], kind="stable")]
        fr = R.read_frames(wd / "dump.creep0")[-1][1]
        asm = B.aggregate_of(run["shape"], run["seed"])
        agg = asm.cluster[fr[:, 0].astype(int) - 1]
        shade = 0.55 + 0.4 * ((agg * 0.618) % 1.0)
        ax.add_collection(PatchCollection([Circle((x, z), r) for x, z, r in fr[:, 2:5]],
                                          facecolor=plt.cm.Greys(1 - shade), edgecolor="0.5", lw=0.2))
        other = cr[lab != g]
        if len(other):
            ax.plot(other[:, 2], other[:, 4], "x", color="0.4", ms=4, label=f"other creep breaks ({len(other)})")
        sc = ax.scatter(rows[:, 2], rows[:, 4], c=np.arange(len(rows)), cmap="plasma", s=22, zorder=3,
                        label=f"cascade ({len(rows)} breaks)")
        ax.plot(rows[0, 2], rows[0, 4], "*", color="lime", mec="k", ms=14, zorder=4, label="first break")
        c = casc[ci]
        m = 2.0 * B.SEED004["d_mean"]
        ax.set_xlim(rows[:, 2].min() - m, rows[:, 2].max() + m)
        ax.set_ylim(rows[:, 4].min() - m, rows[:, 4].max() + m)
        ax.set_aspect("equal")
        key = "sigma_v" if run.get("kind") == "oedometer" else "tau"
        ax.set_title(f"{run['shape']} seed {run['seed']}, {key} {run[key] / 1e3:g} kPa, t = {c['creep_time_s']:g} s\n"
                     f"{c['primary']} primary + {c['secondary']} secondary, {c.get('aggregates', '?')} aggregates, "
                     f"{c['step_span']} steps", fontsize=8)
        ax.legend(fontsize=6, loc="lower left")
        fig.colorbar(sc, ax=ax, label="order of the break", shrink=0.7)
    _finish(fig, path, 120)
    return str(path)
