"""Seed 003 triaxial runs: specimen restart -> triaxial deck (shear or creep) -> curves.

The triaxial decks (``templates/triaxial.in.j2`` with ``sand_triaxial.params.toml`` /
``sand_triaxial_creep.params.toml``) read ``specimen.restart`` written by the
``specimen_cylinder`` deck; :func:`prepare_specimen` renders and runs that deck once per set of
overrides, :func:`run_triaxial` runs the triaxial deck on a copy of its restart; both through
:mod:`tools.experiment` (cached by the run key; the specimen run is the triaxial run's upstream).  :func:`shear_result` and
:func:`creep_curve` read ``triaxial.print`` (columns named in the deck's ``fix print`` title)
and use :mod:`tools.analysis.triaxial` / :mod:`tools.analysis.creep`.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from . import experiment as X
from .readers import read_summary

LOOSE_SPECIMEN_CI = {"e_target": 0.815, "n_particles": 1383, "friction_prep": 0.5}
LOOSE_SPECIMEN_PAPER = {"e_target": 0.815, "n_particles": 8713, "friction_prep": 0.5}


def deck_variables(run_dir) -> dict:
    """``variable NAME index VALUE`` lines of the deck(s) ``in.*`` in ``run_dir`` (floats where
    they parse)."""
    out = {}
    for deck in sorted(Path(run_dir).glob("in.*")):
        for line in deck.read_text().splitlines():
            p = line.split()
            if len(p) >= 4 and p[0] == "variable" and p[2] == "index":
                try:
                    out[p[1]] = float(p[3])
                except ValueError:
                    out[p[1]] = p[3]
    return out


def run_summary(run_dir) -> dict:
    """``triaxial.summary`` of a finished run; for a run that stopped early (timeout, killed)
    and wrote none, the deck's index variables (creep_time_factor, q_creep, ...) with
    ``partial`` = 1."""
    f = Path(run_dir) / "triaxial.summary"
    if f.exists():
        return read_summary(f)
    out = deck_variables(run_dir)
    out["partial"] = 1
    return out


def prepare_specimen(scale="ci", overrides=None, np_=1, run_root=None, timeout=1800) -> Path:
    """Run the specimen_cylinder deck (tools.experiment: cached by its key); returns the run folder."""
    return specimen_run(scale, overrides, np_, run_root, timeout).folder


def specimen_run(scale="ci", overrides=None, np_=1, run_root=None, timeout=1800, slots=None) -> X.Run:
    """The specimen_cylinder run (:class:`tools.experiment.Run`) whose restart the triaxial decks read."""
    return X.run("specimen_cylinder", scale, overrides, np_, runs_root=run_root, timeout=timeout,
                 slots=slots)


def run_triaxial(name="sand_triaxial", scale="ci", overrides=None, specimen_dir=None,
                 run_dir=None, np_=1, variables=None, timeout=3600, run_root=None, slots=None):
    """Render ``name``, copy the specimen's restart and run it (tools.experiment: cached, the
    specimen run is the upstream, its key enters this one's). ``specimen_dir``: a specimen run
    (:class:`tools.experiment.Run` or folder; default :func:`prepare_specimen` at ``scale``).
    ``run_root`` (``run_dir`` is its old name): the cache root, default runs/. Returns
    (run folder, :class:`tools.experiment.Run`)."""
    spec = specimen_dir if isinstance(specimen_dir, X.Run) else Path(
        specimen_dir or prepare_specimen(scale, np_=np_))
    r = X.run(name, scale, overrides, np_, upstream=spec, upstream_files=("specimen.restart",),
              runs_root=run_root or run_dir, variables=variables, timeout=timeout, slots=slots)
    return r.folder, r


def read_record(run_dir):
    """``triaxial.print`` as a DataFrame.  ``eps_r`` is the radial strain R/Rref - 1 (extension
    positive), eps_a and eps_v compression positive; ``eps_q`` is recomputed here as
    2/3 (eps_a + eps_r) = 2/3 (eps_a - eps_3) with the compression-positive lateral strain
    eps_3 = -eps_r: decks rendered before 12 Dec 2026 15:10 UTC printed 2/3 (eps_a - eps_r), the
    wrong sign of the lateral part, and their records are corrected on reading."""
    from .readers import read_print
    tab = read_print(Path(run_dir) / "triaxial.print")
    if "eps_a" in tab and "eps_r" in tab:
        tab["eps_q"] = 2.0 / 3.0 * (tab["eps_a"] + tab["eps_r"])
    return tab


def shear_result(run_dir, cs_fraction=None):
    """TriaxialResult of the shearing branch (creep == 0) of a run."""
    from .analysis.triaxial import analyse_triaxial, loading_branch, CS_FRACTION
    tab = read_record(run_dir)
    br = loading_branch(tab, "creep", 0)
    br = br[br["eps_a"] > 0].reset_index(drop=True)
    return analyse_triaxial(br, cs_fraction=cs_fraction or CS_FRACTION, eps_a="eps_a", eps_v="eps_v",
                            sigma1="sig1_Pa", sigma3="sig3_Pa")


def creep_curve(run_dir, strain="eps_q", window=9, time_factor=None):
    """Creep stage of a creep-mode run: dict of arrays t (s, from the creep start; multiplied by
    ``time_factor`` if given: physical time), strain (from its value at the start), rate (1/s in
    the same time), q (Pa), eps_a, eps_v, and the summary dict."""
    from .analysis.creep import creep_rate
    tab = read_record(run_dir)
    summ = run_summary(run_dir)
    c = tab[tab["creep"] == 1].reset_index(drop=True)
    t = c["time_s"].to_numpy(float)
    t = t - t[0] + (t[1] - t[0] if len(t) > 1 else 0.0)       # first sample one interval after the switch
    f = float(time_factor) if time_factor else 1.0
    t = t * f
    e = c[strain].to_numpy(float)
    e0 = tab[tab["creep"] == 0][strain].to_numpy(float)[-1]
    e = e - e0
    rate = creep_rate(t, e, method="smooth", window=window) if len(t) >= 3 else np.array([])
    return {"t": t, "strain": e, "rate": rate, "q": c["q_Pa"].to_numpy(float),
            "eps_a": c["eps_a"].to_numpy(float), "eps_v": c["eps_v"].to_numpy(float),
            "sig3": c["sig3_Pa"].to_numpy(float), "summary": summ}
