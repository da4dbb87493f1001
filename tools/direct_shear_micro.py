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
        from .plots.seed000 import plot_micro
        plot_micro(run_dir, out, sp, disp, cr, eps_c, test, zb, L)
    (run_dir / "micro.json").write_text(json.dumps(out, indent=1, default=float))
    return out


