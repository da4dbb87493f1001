"""Rockfill triaxial decks (seed 001): run one rockfill_triaxial case and post-process it.

Decks: ``templates/rockfill_triaxial.in.j2`` + ``rockfill_triaxial.params.toml`` (switches
``boundary`` flexible|rigid and ``relative_density`` 0.30|0.60|0.90, variable ``sigma3``).
:func:`run_case` runs one case through :mod:`tools.experiment` into ``runs/rockfill/<scale>-<key>/``
(the key covers Dr, sigma3, boundary and every override; cached).  Post-processing:

* :func:`shear_result` -- q and eps_v vs eps_a of the loading stage (``stage == 0`` of
  ``rockfill.print``), states A-E, softening/hardening (:mod:`tools.analysis.triaxial`);
* :func:`membrane_profiles` -- radial displacement of the membrane vs height per VTK frame
  (``membrane_STEP.vtk`` of fix membrane/flexible), relative to the first loading frame;
* :func:`micro` -- per dump frame: coordination number in three measurement spheres (bottom,
  middle, top, :class:`tools.analysis.packing.CoordinationNumber`), cumulative particle
  rotation (sum of the interval-mean angular velocity x interval), strong contacts
  (normal force above the mean: :func:`tools.analysis.fabric.strong_mask`) and their
  verticality;
* :func:`particle_bulge` (lateral particle surface vs height), :func:`local_strain` (local
  equivalent strain, shear band), :func:`lateral_stress_stats` (the confinement held).

The seed 001 protocol -- the Dr x sigma3 grid and its table next to seed 001's statements
(``grid_table``), the flexible-vs-rigid comparison (``compare_boundaries``), the CLI
``python -m tools.rockfill grid|rigid|report|compare`` -- is :mod:`tools.seeds.seed001_rockfill`;
its names are served from here too.
"""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pandas as pd

from . import ROOT, RUNS  # noqa: F401  (ROOT: old name)
from . import experiment as X
from . import readers as R

CONTACT_KEYWORDS = ["pos", "id", "force"]


def case_run(dr="0.60", sigma3=6.0e5, boundary="flexible", scale="ci", np_=1, root=None,
             overrides=None, variables=None, force=False, timeout=3600, cached_only=False):
    """The run (:class:`tools.experiment.Run`) of one case: runs/rockfill/<scale>-<key>/, the key
    of the rendered deck (Dr, sigma3, boundary AND every override), ranks, -var variables and
    binary. ``root``: the folder holding the run folders (default runs/rockfill)."""
    root = Path(root or Path(RUNS) / "rockfill")
    ov = {"relative_density": dr, "sigma3": sigma3, "boundary": boundary}
    ov.update(overrides or {})
    return X.run("rockfill_triaxial", scale, ov, np_, runs_root=root.parent, case=root.name,
                 variables=variables, timeout=timeout, force=force, cached_only=cached_only)


def run_case(dr="0.60", sigma3=6.0e5, boundary="flexible", scale="ci", np_=1, root=None,
             overrides=None, variables=None, force=False, timeout=3600) -> Path:
    """Run one case (cached, :func:`case_run`); returns the run folder."""
    return case_run(dr, sigma3, boundary, scale, np_, root, overrides, variables, force, timeout).folder


def find_case(dr, sigma3, boundary="flexible", scale="ci", root=None, overrides=None):
    """The finished run folder of a case, or None (nothing is run)."""
    r = case_run(dr, sigma3, boundary, scale, root=root, overrides=overrides, cached_only=True)
    return r.folder if r else None


def read_summary(run_dir) -> dict:
    """rockfill.summary of a run folder (tools.readers.read_summary)."""
    return R.read_summary(Path(run_dir) / "rockfill.summary")


def read_record(run_dir) -> pd.DataFrame:
    from .readers import read_print
    return read_print(Path(run_dir) / "rockfill.print")


def loading(run_dir) -> pd.DataFrame:
    t = read_record(run_dir)
    b = t[(t["stage"] == 0) & (t["eps_a"] > 0)].reset_index(drop=True)
    return b


def shear_result(run_dir):
    from .analysis.triaxial import analyse_triaxial
    return analyse_triaxial(loading(run_dir), eps_a="eps_a", eps_v="eps_v",
                            sigma1="sig1_Pa", sigma3="sig3_Pa")


# ---------------------------------------------------------------- membrane (VTK frames)
def membrane_profiles(run_dir, nseg=None) -> pd.DataFrame:
    """Mean and max node radius per ring (height) for every membrane VTK frame; ``u_r`` relative
    to the frame at the start of loading (the first frame at or after the loading start)."""
    run_dir = Path(run_dir)
    files = sorted(run_dir.glob("membrane_*.vtk"), key=lambda p: int(re.findall(r"\d+", p.stem)[-1]))
    rows = []
    for f in files:
        step, pts = R.read_membrane_vtk(f)
        r = np.hypot(pts[:, 0], pts[:, 1])
        z = pts[:, 2]
        ns = nseg or int(np.sum(np.isclose(z, z[0], atol=1e-9)))
        nr = len(pts) // ns
        for k in range(nr):
            sl = slice(k * ns, (k + 1) * ns)
            rows.append(dict(step=step, ring=k, z=float(z[sl].mean()), r_mean=float(r[sl].mean()),
                             r_max=float(r[sl].max()), r_min=float(r[sl].min())))
    return pd.DataFrame(rows)


# ---------------------------------------------------------------- particle-scale measures
def micro(run_dir, sphere_radius=None) -> dict:
    """Coordination number in bottom/middle/top measurement spheres, cumulative rotations and
    strong force chains of every dump frame of the loading stage."""
    from .readers import read_atom_dump, read_pair_local
    from .analysis.packing import CoordinationNumber, MeasurementSphere
    from .analysis.fabric import strong_mask
    run_dir = Path(run_dir)
    summ = read_summary(run_dir)
    dump = read_atom_dump(run_dir / "dump.rockfill")
    contacts = read_pair_local(run_dir / "contacts.rockfill", keywords=CONTACT_KEYWORDS)
    H = float(summ["H0_m"])
    R = float(summ["R_start_m"])
    a = sphere_radius or 0.6 * R
    frames = [dump[i] for i in range(len(dump))]
    z0 = np.median([fr.atoms["z"].mean() for fr in frames[:1]])
    spheres = {"bottom": MeasurementSphere((0.0, 0.0, z0 - (0.5 * H - 1.05 * a)), a),
               "middle": MeasurementSphere((0.0, 0.0, z0), a),
               "top": MeasurementSphere((0.0, 0.0, z0 + (0.5 * H - 1.05 * a)), a)}
    cn = CoordinationNumber(run_dir / "dump.rockfill", contacts, spheres=list(spheres.values()))
    cn.run()
    zs = cn.results.spheres.copy()
    names = list(spheres)
    zs["region"] = [names[int(s)] for s in zs["sphere"]]
    dt = float(summ["dt_s"])
    nd = float(summ["ndump"])
    H0 = H
    rot_rows, chain_rows = [], []
    theta = None
    for fr in frames:
        at = fr.atoms.sort_values("id")
        w = at[["f_omave[1]", "f_omave[2]", "f_omave[3]"]].to_numpy(float)
        theta = w * nd * dt if theta is None else theta + w * nd * dt
        mag = np.linalg.norm(theta, axis=1)
        rot_rows.append(dict(timestep=fr.timestep, mean_rot_rad=float(mag.mean()),
                             p90_rot_rad=float(np.percentile(mag, 90)), max_rot_rad=float(mag.max())))
        e = contacts.at(fr.timestep)
        f = e[["fx", "fy", "fz"]].to_numpy(float)
        d = e[["x2", "y2", "z2"]].to_numpy(float) - e[["x1", "y1", "z1"]].to_numpy(float)
        n = d / np.linalg.norm(d, axis=1)[:, None]
        fn = np.abs(np.einsum("ij,ij->i", f, n))
        s = strong_mask(fn)
        chain_rows.append(dict(timestep=fr.timestep, n_contacts=len(fn), n_strong=int(s.sum()),
                               fn_mean=float(fn.mean()) if len(fn) else np.nan,
                               fn_max=float(fn.max()) if len(fn) else np.nan,
                               strong_vertical=float(np.mean(np.abs(n[s, 2]))) if s.any() else np.nan,
                               weak_vertical=float(np.mean(np.abs(n[~s, 2]))) if (~s).any() else np.nan))
    last = frames[-1].atoms.sort_values("id")
    return dict(cn=zs, rotation=pd.DataFrame(rot_rows), chains=pd.DataFrame(chain_rows),
                final_atoms=last.assign(rot=np.linalg.norm(theta, axis=1)),
                final_contacts=contacts.at(frames[-1].timestep), spheres=spheres, H0=H0)


# ---------------------------------------------------------------- rigid vs flexible
def dump_frames(run_dir):
    """(timesteps, list of id-sorted atom tables) of dump.rockfill (the loading stage)."""
    from .readers import read_atom_dump
    dump = read_atom_dump(Path(run_dir) / "dump.rockfill")
    frames = [dump[i] for i in range(len(dump))]
    return [fr.timestep for fr in frames], [fr.atoms.sort_values("id").reset_index(drop=True) for fr in frames]


def particle_bulge(ref, cur, nbins=12, q=0.9):
    """Lateral surface of the specimen from the particles (same measure for both boundaries):
    per height bin (bins of the normalised height z/H between the platens), the q-quantile of
    sqrt(x^2 + y^2) + r; returns the bin centres (z/H in 0..1) and the change cur - ref (m)."""
    def prof(at):
        z = at["z"].to_numpy(float)
        zl, zh = z.min(), z.max()
        zeta = (z - zl) / (zh - zl)
        ro = np.hypot(at["x"].to_numpy(float), at["y"].to_numpy(float)) + at["radius"].to_numpy(float)
        edges = np.linspace(0.0, 1.0, nbins + 1)
        k = np.clip(np.digitize(zeta, edges) - 1, 0, nbins - 1)
        return 0.5 * (edges[1:] + edges[:-1]), np.array([np.quantile(ro[k == b], q) if np.any(k == b)
                                                           else np.nan for b in range(nbins)])
    zc, r0 = prof(ref)
    _, r1 = prof(cur)
    return zc, r1 - r0


def local_strain(ref, cur, cutoff):
    """Per-particle equivalent (von Mises) Green strain of the best-fit local deformation gradient
    over the neighbours within `cutoff` (reference frame): F = argmin sum |dx - F dX|^2,
    E = (F^T F - I)/2, eps_eq = sqrt(2/3 dev(E):dev(E)). Localised values mark the shear band."""
    from scipy.spatial import cKDTree
    X = ref[["x", "y", "z"]].to_numpy(float)
    x = cur[["x", "y", "z"]].to_numpy(float)
    tree = cKDTree(X)
    out = np.full(len(X), np.nan)
    for i, nb in enumerate(tree.query_ball_point(X, cutoff)):
        nb = [j for j in nb if j != i]
        if len(nb) < 4:
            continue
        dX = X[nb] - X[i]
        dx = x[nb] - x[i]
        A = dX.T @ dX
        if np.linalg.cond(A) > 1e8:
            continue
        F = np.linalg.solve(A, dX.T @ dx).T
        E = 0.5 * (F.T @ F - np.eye(3))
        dev = E - np.trace(E) / 3.0 * np.eye(3)
        out[i] = np.sqrt(2.0 / 3.0 * np.sum(dev * dev))
    return out


def lateral_stress_stats(run_dir, eps_from=0.01) -> dict:
    """Chunk-averaged lateral stress during loading (eps_a > eps_from): mean, SD, min, max (Pa)
    and the mean relative error against sigma3 (membrane: the follower pressure; rigid: the mean
    of the sector servo stresses)."""
    b = loading(run_dir)
    s = b.loc[b["eps_a"] > eps_from, "sig3_Pa"].to_numpy(float)
    s3 = float(read_summary(run_dir)["sigma3_Pa"])
    return {"mean": float(s.mean()), "sd": float(s.std()), "min": float(s.min()), "max": float(s.max()),
            "n": int(len(s)), "mean_error": float(s.mean() / s3 - 1.0)}


# ---------------------------------------------------------------- the seed 001 protocol's names
_PROTOCOL = ("DRS", "SIGMAS", "CORNERS", "PAPER", "PAPER_RULE", "compare_boundaries", "grid_table",
             "collect", "main")


def __getattr__(name):
    """The seed 001 protocol's names (tools.seeds.seed001_rockfill), served lazily."""
    if name in _PROTOCOL:
        import importlib
        return getattr(importlib.import_module(".seeds.seed001_rockfill", __package__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


if __name__ == "__main__":
    from tools.seeds.seed001_rockfill import main as _main
    _main()
