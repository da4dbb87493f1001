"""Specimen run: render the specimen deck, run it with MPI, analyse porosity and coordination.

The analysis reads what the deck wrote: ``specimen.summary`` (wall stresses, specimen size),
``dump.specimen`` (final per-atom state) and ``contacts.specimen`` (pair/gran/local contact
list), and places three measurement spheres on the specimen axis (bottom, middle, top third),
each of radius ``MEASUREMENT_SPHERE_FRACTION`` x the smallest specimen dimension.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from . import experiment as X
from .deck import params_file
from .readers import read_summary

# radius of each measurement sphere as a fraction of the smallest specimen dimension
MEASUREMENT_SPHERE_FRACTION = 0.25
CONTACT_KEYWORDS = ["pos", "id", "force", "delta"]   # as in templates/specimen.in.j2


def specimen_region(summary: dict):
    from .analysis.packing import BoxRegion, CylinderRegion
    b = np.asarray(summary["bounds_m"], dtype=float)   # wall positions xlo xhi ylo yhi zlo zhi
    lo, hi = b[0::2], b[1::2]
    if summary["geometry"] == "box":
        return BoxRegion(lo, hi), float((hi - lo).min())
    D, H = summary["size_m"]
    return CylinderRegion((0.0, 0.0), 0.5 * D, lo[2], hi[2], axis="z"), min(D, H)


def analyse(run_dir) -> dict:
    """Porosity and coordination of a finished specimen run; writes report.json/report.md/PNG."""
    from .analysis.packing import CoordinationNumber, MeasurementSphere, Porosity
    from .readers import read_atom_dump, read_pair_local, read_print
    run_dir = Path(run_dir)
    summary = read_summary(run_dir / "specimen.summary")
    region, lmin = specimen_region(summary)
    b = np.asarray(summary["bounds_m"], dtype=float)
    mid = 0.5 * (b[0::2] + b[1::2])
    quarter = 0.25 * (b[5] - b[4])
    rs = MEASUREMENT_SPHERE_FRACTION * lmin
    centers = [(mid[0], mid[1], mid[2] + dz) for dz in (-quarter, 0.0, quarter)]
    spheres = [MeasurementSphere(c, rs) for c in centers]
    dump = read_atom_dump(run_dir / "dump.specimen")
    contacts = read_pair_local(run_dir / "contacts.specimen", keywords=CONTACT_KEYWORDS)
    por = Porosity(dump, region=region, spheres=spheres).run()
    coo = CoordinationNumber(dump, contacts, spheres=spheres).run()
    sp = por.results.specimen.iloc[-1]
    cs = coo.results.specimen.iloc[-1]
    target = summary["sigma_target_Pa"]
    stresses = np.atleast_1d(summary["wall_stress_Pa"])
    names = summary["walls"]
    if summary["geometry"] == "cylinder":
        names, stresses = names[:3], stresses[:3]          # platens + the lateral mean
    wall_err = {n: float(s / target - 1.0) for n, s in zip(names, stresses)}
    result = {
        "geometry": summary["geometry"],
        "n_particles": int(summary["natoms"]),
        "sigma_target_Pa": target,
        "wall_stress_Pa": dict(zip(names, map(float, stresses))),
        "wall_rel_error": wall_err,
        "max_wall_rel_error": max(abs(v) for v in wall_err.values()),
        "porosity_walls": summary["porosity"],
        "porosity_region": float(sp["porosity"]),
        "void_ratio_region": float(sp["void_ratio"]),
        "coordination_Z": float(cs["Z"]),
        "coordination_Z_mech": float(cs["Z_mech"]),
        "rattler_fraction": float(cs["n_rattlers"] / cs["n_particles"]),
        "n_contacts": int(cs["n_contacts"]),
        "measurement_spheres": [
            {"center_m": list(c), "radius_m": rs,
             "porosity": float(p), "Z": float(z), "Z_mech": float(zm)}
            for c, p, z, zm in zip(centers, por.results.spheres["porosity"],
                                   coo.results.spheres["Z"], coo.results.spheres["Z_mech"])],
    }
    (run_dir / "report.json").write_text(json.dumps(result, indent=2))
    lines = [f"# Specimen report ({result['geometry']})", "",
             f"- particles: {result['n_particles']}, contacts: {result['n_contacts']}",
             f"- target stress: {target/1e3:.1f} kPa; wall stresses (kPa): " +
             ", ".join(f"{n} {s/1e3:.1f}" for n, s in result["wall_stress_Pa"].items()),
             f"- largest wall stress error: {100*result['max_wall_rel_error']:.2f} %",
             f"- porosity (region, exact sphere caps): {result['porosity_region']:.4f} "
             f"(void ratio {result['void_ratio_region']:.3f}); from the wall volume: {result['porosity_walls']:.4f}",
             f"- coordination Z = {result['coordination_Z']:.3f}, mechanical Z (no rattlers) = "
             f"{result['coordination_Z_mech']:.3f}, rattlers {100*result['rattler_fraction']:.1f} %",
             "", "| sphere | centre z (mm) | radius (mm) | porosity | Z | Z_mech |", "|---|---|---|---|---|---|"]
    for k, m in enumerate(result["measurement_spheres"]):
        lines.append(f"| {k} | {1e3*m['center_m'][2]:.2f} | {1e3*m['radius_m']:.2f} | {m['porosity']:.4f} | "
                     f"{m['Z']:.2f} | {m['Z_mech']:.2f} |")
    (run_dir / "report.md").write_text("\n".join(lines) + "\n")
    from .plots.specimen import plot_consolidation
    plot_consolidation(run_dir, summary, target)
    return result


def run_specimen(geometry="box", scale="ci", np_=1, overrides=None, run_root=None, timeout=3600):
    """Render + run (tools.experiment: cached by the run key) + analyse; returns (run_dir, result dict)."""
    name = f"specimen_{geometry}"
    params_file(name)
    r = X.run(name, scale, overrides, np_, runs_root=run_root, timeout=timeout, quiet=False)
    return r.folder, analyse(r.folder)
