"""Seed 002 clustered rock plots (matplotlib, Agg): post-peak shear strain fields."""
from __future__ import annotations

import math

import numpy as np

from ..bonded import postpeak_gamma
from . import _plt


def plot_gamma_fields(run_dirs, titles, path, d_mean, ncols=4, dpi=72):
    """Maps of the post-peak equivalent shear gamma (normalised by its 95th percentile)."""
    plt = _plt()
    nrows = int(math.ceil(len(run_dirs) / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(2.9 * ncols, 4.4 * nrows), squeeze=False)
    for ax, wd, t in zip(axes.flat, run_dirs, titles):
        x, z, g = postpeak_gamma(wd, d_mean)
        sc = ax.scatter(x * 1e3, z * 1e3, c=g / max(np.percentile(g, 95), 1e-300), s=16, cmap="magma",
                        vmin=0, vmax=1.2, linewidths=0)
        ax.set_aspect("equal")
        ax.set_title(t, fontsize=7)
        ax.tick_params(labelsize=6)
    for ax in list(axes.flat)[len(run_dirs):]:
        ax.axis("off")
    fig.colorbar(sc, ax=axes, shrink=0.6, label="post-peak gamma / 95th percentile")
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    from PIL import Image       # a matplotlib dependency: 64 colours keep the map ~0.2 MB
    Image.open(path).convert("RGB").quantize(64).save(path, optimize=True)
    return path
