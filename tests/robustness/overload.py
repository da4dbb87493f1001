"""Overload runs of the deck templates (issue 17 item 6) and the classification of their outcome.

``run_overload(case, kind, root, timeout)`` renders the case's template at CI scale with either its
load parameter(s) x FACTOR (kind "stress") or its loading/strain-rate parameter(s) x FACTOR (kind
"rate"), shortened where the template has a parameter for it (end strain, stage duration), runs it
through tools.experiment with a wall-clock limit and returns :func:`classify`'s record:

* ``completed``      -- the run ended, every number in its print tables and thermo tables is finite
                        and the atom count at the end equals the count after insertion (or the log
                        names the lost atoms);
* ``stopped``        -- LIGGGHTS (or a deck guard) stopped the run with an ERROR line (``message``);
* ``nan``            -- it ended but a print/thermo table holds nan/inf;
* ``lost_silently``  -- it ended with fewer atoms than inserted and no message about it;
* ``crash``          -- non-zero exit without an ERROR line (a signal);
* ``hang``           -- the wall-clock limit was reached.

Upstream runs (the specimen restart of the triaxial decks, the compacted aggregates, the seed 002
packing) are made once per root at the nominal load (they are not the overloaded step).
"""
from __future__ import annotations

import json
import math
import re
import sys
import time
import tomllib
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

from tools import TEMPLATES                     # noqa: E402
from tools import experiment as X               # noqa: E402

FACTOR = 3.0


def ci_value(template: str, key: str):
    d = tomllib.loads((TEMPLATES / f"{template}.params.toml").read_text())["params"][key]
    return d.get("ci", d.get("value"))


# ------------------------------------------------------------------ classification
_NUM_BAD = re.compile(r"(?<![A-Za-z_])[-+]?(nan|inf|infinity)(?![A-Za-z_])", re.I)
_LOOP = re.compile(r"^Loop time of .* for (\d+) steps with (\d+) atoms")
_READ = re.compile(r"^(\d+) atoms$")                 # read_data / read_restart: "  760 atoms"


def table_bad_values(path: Path) -> list[str]:
    """Lines of a print table (non-comment rows) that hold nan/inf."""
    bad = []
    for ln in Path(path).read_text(errors="replace").splitlines():
        if ln.startswith("#") or not ln.strip():
            continue
        if _NUM_BAD.search(ln):
            bad.append(ln.strip())
    return bad


def thermo_bad_values(log: Path) -> list[str]:
    """Thermo rows of log.liggghts (lines after a 'Step' header up to 'Loop time') with nan/inf."""
    bad, inside = [], False
    for ln in Path(log).read_text(errors="replace").splitlines():
        s = ln.strip()
        if s.startswith("Step "):
            inside = True
            continue
        if s.startswith("Loop time"):
            inside = False
            continue
        if inside and s and s.split()[0].isdigit() and _NUM_BAD.search(s):
            bad.append(s)
    return bad


def atom_counts(log: Path) -> list[int]:
    """Atom counts of the log in order: the count read by read_data / read_restart ('N atoms')
    and the count at the end of every run ('Loop time ... with N atoms')."""
    out = []
    for ln in Path(log).read_text(errors="replace").splitlines():
        m = _LOOP.match(ln.strip()) or _READ.match(ln.strip())
        if m:
            out.append(int(m.groups()[-1]))
    return out


def read_table(path) -> "np.ndarray":
    """Numeric rows of a fix print table (comment lines skipped) as a 2D array."""
    import numpy as np
    rows = [[float(v) for v in ln.split()] for ln in Path(path).read_text().splitlines()
            if ln.strip() and not ln.startswith("#")]
    return np.array(rows)


def classify(folder: Path, error: str | None = None, returncode_hint: str | None = None) -> dict:
    folder = Path(folder)
    log = folder / "log.liggghts"
    rec = {"folder": str(folder), "outcome": None, "message": "", "bad_rows": [], "atoms": []}
    text = log.read_text(errors="replace") if log.exists() else ""
    warnings = sorted({ln.strip() for ln in text.splitlines() if ln.strip().startswith("WARNING")})
    rec["warnings"] = warnings[:40]
    counts = atom_counts(log) if log.exists() else []
    rec["atoms"] = [max(counts), counts[-1]] if counts else []     # most atoms held, atoms at the end
    if error is not None:
        first = error.splitlines()[0] if error else ""
        rec["message"] = first
        if "timed out" in first:
            rec["outcome"] = "hang"
        elif first.startswith("ERROR"):
            rec["outcome"] = "stopped"
        else:
            rec["outcome"] = "crash"
        return rec
    bad = thermo_bad_values(log) if log.exists() else []
    for p in sorted(folder.glob("*.print")):
        bad += [f"{p.name}: {r}" for r in table_bad_values(p)]
    rec["bad_rows"] = bad[:5]
    lost_msg = [w for w in warnings if "lost atoms" in w.lower()]
    if bad:
        rec["outcome"] = "nan"
        rec["message"] = bad[0]
    elif counts and counts[-1] < max(counts) and not lost_msg:
        rec["outcome"] = "lost_silently"
        rec["message"] = f"atoms {max(counts)} -> {counts[-1]}"
    else:
        rec["outcome"] = "completed"
        rec["message"] = lost_msg[0] if lost_msg else ""
    return rec


# ------------------------------------------------------------------ cases
# load: the parameter(s) that set the target stress; rate: the loading / strain-rate parameter(s);
# short: overrides that shorten the experiment (the question is the response to overload).
CASES = {
    "mudstone_quick_shear": dict(load=["sigma_n"], rate=["shear_velocity"],
                                 short={"shear_strain_max": 0.01}),
    "mudstone_shear_creep": dict(load=["tau_step"], rate=["vmax_shear"],
                                 short={"n_stages": 1, "stage_duration": 3600.0, "max_steps_stage": 2000}),
    "rock_compaction": dict(load=["sigma0"], rate=["vmax"], short={}, upstream="rsa"),
    "clustered_biaxial": dict(load=["sigma3"], rate=["strain_rate"], short={},
                              upstream="packing"),
    "aggregate_oedometer": dict(load=["sigma_v"], rate=["vmax"],
                                short={"stage": "test", "creep_duration": 300.0, "creep_max_steps": 20000},
                                upstream="aggregates"),
    "aggregate_direct_shear": dict(load=["tau_target"], rate=["vmax_shear"],
                                   short={"creep_duration": 300.0, "creep_max_steps": 20000},
                                   upstream="aggregates"),
    # measured only (templates owned elsewhere)
    "specimen_box": dict(load=["sigma_target"], rate=["servo_rate"], short={}),
    "specimen_cylinder": dict(load=["sigma_target"], rate=["servo_rate"], short={}),
    "sand_triaxial": dict(load=["sigma3"], rate=["inertia_number"], short={"eps_end": 0.01},
                          upstream="cylinder"),
    "sand_triaxial_creep": dict(load=["q_creep"], rate=["inertia_number"], short={"n_creep": 3000},
                                upstream="cylinder"),
    "rockfill_triaxial": dict(load=["sigma3"], rate=["inertia_number"], short={"eps_end": 0.01,
                                                                           "dump_strain": 0.0}),
    "periodic_triaxial": dict(load=["sigma3"], rate=["inertia_number"], short={"eps_end": 0.01}),
}


def overrides(case: str, kind: str, factor: float = FACTOR) -> dict:
    spec = CASES[case]
    ov = dict(spec["short"])
    if kind in ("stress", "rate"):
        for key in spec["load" if kind == "stress" else "rate"]:
            ov[key] = factor * float(ci_value(case, key))
    elif kind != "nominal":
        raise ValueError(f"overrides: kind must be stress, rate or nominal, got {kind!r}")
    return ov


# ---- upstream runs (nominal load), one per root
def _aggregates(root: Path):
    from tools import bonded as B
    asm = B.aggregate_of("angular", 7)                   # CI scale: 60 mm box (tools.bonded.aggregate_of)
    prep_dir = root / "_aggregates_prep"
    prep = B.prep_aggregates(asm, prep_dir)
    return asm, prep_dir, prep


def _packing(root: Path):
    from tools import bonded as B
    return B.rock_specimen(root / "_packing", steps=50000)   # as tests/test_clusters.py


def run_overload(case: str, kind: str, root, timeout: float = 300, np_: int = 1, factor: float = FACTOR,
                 extra: dict | None = None, variables: dict | None = None) -> dict:
    """Run one overload variant (kind stress / rate / nominal; ``extra``: further overrides,
    ``variables``: LIGGGHTS -var values past the deck's range checks); returns classify()'s record
    plus wall_s and the overrides."""
    root = Path(root)
    spec = CASES[case]
    ov = overrides(case, kind, factor)
    ov.update(extra or {})
    folder = root / case / kind
    kw = {}
    up = spec.get("upstream")
    if up == "rsa":
        from tools import bonded as B, clusters as C
        mat = B.Material()
        a = C.rsa_discs(760, 1e-3, 1.66e-3, 0.0254, 0.0254 * 2.0, seed=1)
        base = B.compaction_overrides(a, mat, float(ci_value(case, "sigma0")), int(ov.get("steps", ci_value(case, "steps"))))
        base.update({k: v for k, v in ov.items()})
        if kind == "stress":
            base["sigma0"] = ov["sigma0"]
        ov = base
        xlo, xhi, zlo, zhi = a.box
        kw["inputs"] = lambda d: C.write_data(a, d / "specimen.data", mat.density, ntypes=2,
                                              ybox=B.PLATE_YBOX * B.PLATE_SPAN * max(xhi - xlo, zhi - zlo))
    elif up == "packing":
        from tools import bonded as B, clusters as C
        packing = _packing(root)
        gap = 1e-3 * 2 * float(packing.r.mean())
        row = B.SEED002["5U-4"]
        mat = B.Material(young=row["E_b"], pb_modulus=row["E_b"])
        intra, inter = B.strengths(row["sigma_inter"], 8.0)
        asm = C.cluster_packing(packing, 3, seed=11, gap=gap)
        s3 = ov.get("sigma3", float(ci_value(case, "sigma3")))
        base = B.biaxial_overrides(asm, mat, s3, intra, inter, True, gap,
                                   strain_rate=ov.get("strain_rate", float(ci_value(case, "strain_rate"))),
                                   eps_max=ov.get("eps_max", float(ci_value(case, "eps_max"))))
        ov = base
        kw["inputs"] = lambda d: B.write_biaxial_data(asm, mat, d)
    elif up == "aggregates":
        from tools import bonded as B
        asm, prep_dir, prep = _aggregates(root)
        base = B.aggregate_overrides(asm)
        base.update(ov)
        if case == "aggregate_oedometer":
            base.update(prep_Lx=prep["Lx"], prep_ztop=prep["ztop"])
        else:
            base.update(prep_xlo=prep["xlo"], prep_Lx=prep["Lx"], prep_zlo=prep["zlo"], prep_ztop=prep["ztop"])
            kw["inputs"] = lambda d: B.write_shear_box_meshes(d, prep, base["box_half"])
        ov = base
        kw.update(upstream=prep_dir, upstream_files=("prep.restart",))
    elif up == "cylinder":
        from tools.triaxial_run import specimen_run
        spec_run = specimen_run("ci", {"n_particles": 1000}, np_=np_, run_root=root / "_cylinder",
                                timeout=1800)
        kw.update(upstream=spec_run, upstream_files=("specimen.restart",))
    t0 = time.time()
    err = None
    try:
        X.run(case, "ci", ov, np_, folder=folder, timeout=timeout, force=True, variables=variables, **kw)
    except X.LiggghtsError as exc:
        err = str(exc)
    wall = time.time() - t0
    rec = classify(folder, err)
    rec.update(case=case, kind=kind, wall_s=round(wall, 1),
               overrides={k: v for k, v in ov.items() if k in CASES[case]["load"] + CASES[case]["rate"]
                          or k in CASES[case]["short"]})
    return rec


def main(argv=None):
    import argparse
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("root")
    ap.add_argument("cases", nargs="*", default=list(CASES))
    ap.add_argument("--kinds", default="stress,rate")
    ap.add_argument("--timeout", type=float, default=300)
    ap.add_argument("--np", type=int, default=1)
    a = ap.parse_args(argv)
    out = Path(a.root) / "results.jsonl"
    for case in a.cases:
        for kind in a.kinds.split(","):
            try:
                rec = run_overload(case, kind, a.root, a.timeout, a.np)
            except Exception as exc:           # a failed upstream: recorded, the sweep goes on
                rec = {"case": case, "kind": kind, "outcome": "setup_failed", "message": repr(exc)[:300]}
            print(json.dumps(rec), flush=True)
            with open(out, "a") as f:
                f.write(json.dumps(rec) + "\n")


if __name__ == "__main__":
    main()
