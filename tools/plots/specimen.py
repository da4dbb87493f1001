"""Specimen preparation plots (matplotlib, Agg): wall stresses over the consolidation."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from . import _finish, _plt


def plot_consolidation(run_dir: Path, summary: dict, target: float):
    plt = _plt()
    from ..readers import read_print
    pr = read_print(run_dir / "prep.print")
    cols = [c for c in pr.columns if c.endswith("_Pa") and not c.startswith("sq")]
    fig, ax = plt.subplots(figsize=(6, 4))
    for c in cols:
        ax.plot(np.arange(len(pr)), pr[c] / 1e3, label=c[:-3])
    ax.axhline(target / 1e3, color="k", ls="--", lw=0.8, label="target")
    ax.set_xlabel("consolidation chunk")
    ax.set_ylabel("wall stress (kPa)")
    ax.legend(fontsize=7, ncol=2)
    ax.set_title(f"specimen ({summary['geometry']}): consolidation")
    _finish(fig, run_dir / "consolidation.png", 120)
