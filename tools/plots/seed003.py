"""Seed 003 triaxial plots (matplotlib, Agg): creep strain and paths of a campaign, the
creep-threshold figures (tools.seeds.seed003_triaxial computes the numbers)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..triaxial_run import creep_curve, read_record, shear_result
from . import _finish, _plt


def plot_creep_strain(camp: Path, out: Path) -> Path:
    """Axial creep strain vs simulated creep time of every finished creep run of a campaign."""
    plt = _plt()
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
    _finish(fig, out / "seed003_creep_strain.png", 120)
    return out / "seed003_creep_strain.png"


def plot_creep_paths(camp: Path, out: Path):
    """Creep paths on the complete curve (seed 003 Fig 5a): q vs eps_a of every creep run."""
    plt = _plt()
    full = camp / "shear_roll"
    if (full / "triaxial.summary").exists():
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
        _finish(fig, out / "seed003_creep_paths.png", 120)


def plot_threshold(res: dict, curves: dict, comp: dict, full_name: str, out: Path):
    """Creep-threshold campaign: log-binned rates with their minima, the long creep paths on the
    complete curve, and the strains at the creep stages (cf. seed 003 Fig 9)."""
    plt = _plt()
    full = Path(full_name)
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
    _finish(fig, out / "seed003_threshold_rate.png", 120)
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
    _finish(fig, out / "seed003_threshold_paths.png", 120)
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
    _finish(fig, out / "seed003_threshold_strains.png", 120)
