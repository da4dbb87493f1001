"""Micro-analysis of a direct shear run (seed 000 Figs 12-13, Table 4).

Needs a run with per-atom dumps (``dump_every > 0``: dump.shear with id type x y z vx vy vz
radius c_cn), shear.print and the crack log cracks.txt. Writes into the run folder:

* ``micro_spheres.png`` / micro.json ``spheres``: porosity (exact lens volumes,
  tools.analysis.packing.Porosity) and mean coordination number (contacts per particle,
  LIGGGHTS compute contact/atom, of the particles whose centre is inside) in three measurement
  spheres centred on the shear plane z = 0 at x = -L/4, 0, +L/4 (radius 0.15 L), against the
  shear strain (seed 000 Fig 13);
* ``micro_cracks.png`` / ``cracks``: cumulative tensile and shear bond breaks at shear strains
  0.5, 1, 1.5, 2, 2.5, 3 % and their positions on the shear plane (breaks with |z| < 2 r_max),
  one panel per strain (seed 000 Table 4);
* ``micro_displacement.png``: particle displacement vectors in the slice |y| < r_max between the
  first dump of the test and the last one (seed 000 Fig 12).
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .analysis.packing import Porosity
from .direct_shear import read_shear_print
from .readers import read_cracks, read_summary
from .readers import read_atom_dump

STRAINS = (0.005, 0.01, 0.015, 0.02, 0.025, 0.03)


def _strain_of_step(pr, steps):
    sel = pr["phase"] >= 1
    return np.interp(steps, pr["step"][sel], pr["shear_strain"][sel], left=0.0)


EDGE_FRACTION = 0.25       # outer quarter of the half-width on each side = 'edge' of the shear plane


def analyse_micro(run_dir: Path, plots: bool = True) -> dict:
    run_dir = Path(run_dir)
    pr = read_shear_print(run_dir)
    summ = read_summary(Path(run_dir) / "specimen.summary", missing_ok=True)
    L = float(summ.get("L_m", 0.1))
    out = {"run": str(run_dir)}
    # ---- cracks vs shear strain
    cr = read_cracks(run_dir)
    eps_c = _strain_of_step(pr, cr[:, 0]) if len(cr) else np.zeros(0)
    test = cr[:, 0] >= pr["step"][pr["phase"] >= 1].min() if len(cr) else np.zeros(0, bool)
    rows = []
    for e in STRAINS:
        m = test & (eps_c <= e)
        # Table 4 reads the crack positions as "edges first, core later": edge = the outer
        # EDGE_FRACTION of the box on either side in x (shear direction), core = the rest
        xrel = np.abs(cr[:, 2]) / (0.5 * L) if len(cr) else np.zeros(0)
        edge = xrel >= 1.0 - EDGE_FRACTION
        rows.append({"shear_strain": e, "tensile": int(np.sum(m & (cr[:, 5] == 1))),
                     "shear": int(np.sum(m & (cr[:, 5] == 2))),
                     "edge": int(np.sum(m & edge)), "core": int(np.sum(m & ~edge)),
                     "reached": bool(pr["shear_strain"].max() >= e)})
    out["cracks"] = rows
    out["cracks_before_test"] = int(np.sum(~test)) if len(cr) else 0
    # ---- measurement spheres
    dump = run_dir / "dump.shear"
    if dump.exists():
        d = read_atom_dump(dump)
        spheres = [((x, 0.0, 0.0), 0.15 * L) for x in (-0.25 * L, 0.0, 0.25 * L)]
        por = Porosity(d, spheres=spheres).run()
        sp = por.results["spheres"]
        steps = sp["timestep"].to_numpy()
        sp = sp.assign(shear_strain=_strain_of_step(pr, steps))
        z = []
        frames = list(d)
        for fr in frames:
            a = fr.atoms
            xyz = a[["x", "y", "z"]].to_numpy(float)
            for k, (c, rad) in enumerate(spheres):
                inside = np.linalg.norm(xyz - np.asarray(c), axis=1) <= rad
                z.append(float(a["c_cn"].to_numpy(float)[inside].mean()) if inside.any() else np.nan)
        sp = sp.assign(coordination=z)
        out["spheres"] = sp[["timestep", "shear_strain", "sphere", "cx", "porosity",
                             "coordination", "n_inside"]].to_dict(orient="list")
        first, last = frames[0].atoms.set_index("id"), frames[-1].atoms.set_index("id")
        common = first.index.intersection(last.index)
        f0, f1 = first.loc[common], last.loc[common]
        rmax = float(f0["radius"].max())
        sl = np.abs(f0["y"].to_numpy()) < rmax
        disp = {"x": f0["x"].to_numpy()[sl], "z": f0["z"].to_numpy()[sl],
                "ux": (f1["x"] - f0["x"]).to_numpy()[sl], "uz": (f1["z"] - f0["z"]).to_numpy()[sl]}
        out["displacement_slice_n"] = int(sl.sum())
        zb = np.abs(cr[:, 4]) < 2 * rmax if len(cr) else np.zeros(0, bool)
    else:
        sp, disp, zb, rmax = None, None, (np.abs(cr[:, 4]) < 0.01 if len(cr) else np.zeros(0, bool)), 0.0
    if plots:
        _plots(run_dir, out, sp, disp, cr, eps_c, test, zb, L)
    (run_dir / "micro.json").write_text(json.dumps(out, indent=1, default=float))
    return out


def _plots(run_dir, out, sp, disp, cr, eps_c, test, zb, L):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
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
        fig.tight_layout()
        fig.savefig(run_dir / "micro_spheres.png", dpi=120)
        plt.close(fig)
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
    fig.tight_layout()
    fig.savefig(run_dir / "micro_cracks.png", dpi=120)
    plt.close(fig)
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
        fig.tight_layout()
        fig.savefig(run_dir / "micro_displacement.png", dpi=120)
        plt.close(fig)
