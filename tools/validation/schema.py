"""Case files and the mechanism catalogue (TOML): loading and schema validation.

Everything is checked before any simulation runs; a problem raises :class:`SchemaError`
naming the file and the field (e.g. ``cases/x.toml: observables[2].name: unknown observable``).
The schema is documented in validation/README.md.
"""
from __future__ import annotations

import contextlib
import math
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from .. import ROOT, TEMPLATES
from . import observables as OBS
from .datasets import Dataset, DatasetError, check_noise, load_dataset, to_si

TESTS = ("creep_stage", "quick_shear", "triaxial_shear", "triaxial_curve", "creep_curve")
CURVE_KEYS = {"eps_a": "1", "q": "Pa", "eps_v": "1"}     # [[datasets]].curve: column map (dimension)
CREEP_CURVE_KEYS = {"t": "s", "strain": "1"}             # creep_curve: time from the held load, strain
UNIT_DIMENSION = {"1": "1", "-": "1", "pct": "1", "%": "1", "Pa": "Pa", "kPa": "Pa", "MPa": "Pa",
                  "GPa": "Pa", "s": "s", "min": "s", "h": "s", "1/s": "1/s", "1/h": "1/s",
                  "per_h": "1/s", "per_s": "1/s", "deg": "rad", "rad": "rad"}
DEFAULT_CATALOGUE = ROOT / "validation" / "catalogue.toml"


class SchemaError(ValueError):
    def __init__(self, file, fieldname, msg):
        self.file, self.field = str(file), fieldname
        super().__init__(f"{file}: {fieldname}: {msg}")


class SchemaErrors(SchemaError):
    """Every error of one case file at once (load_case checks all entries before it raises)."""
    def __init__(self, errors):
        self.errors = list(errors)
        first = self.errors[0]
        ValueError.__init__(self, f"{len(self.errors)} errors in {first.file}:\n  "
                            + "\n  ".join(str(e) for e in self.errors))
        self.file, self.field = first.file, first.field


class _Collect:
    """Collects the SchemaErrors of independent entries: ``with col.entry():`` around one entry's
    checks skips the rest of that entry on an error and goes on with the next one."""
    def __init__(self):
        self.errors = []

    @contextlib.contextmanager
    def entry(self):
        try:
            yield
        except SchemaErrors as exc:
            self.errors.extend(exc.errors)
        except SchemaError as exc:
            self.errors.append(exc)

    def raise_any(self):
        if len(self.errors) == 1:
            raise self.errors[0]
        if self.errors:
            raise SchemaErrors(self.errors)


@dataclass
class ParamSpec:
    name: str
    default: float
    vmin: float
    vmax: float
    scale: str = "linear"        # "linear" | "log"
    unit: str = "1"
    doc: str = ""
    calibrate: bool = True

    def to_unit(self, x):        # physical -> optimizer coordinate in [0, 1]
        if self.scale == "log":
            return (math.log10(x) - math.log10(self.vmin)) / (math.log10(self.vmax) - math.log10(self.vmin))
        return (x - self.vmin) / (self.vmax - self.vmin)

    def from_unit(self, u):
        u = min(max(float(u), 0.0), 1.0)
        if self.scale == "log":
            return 10 ** (math.log10(self.vmin) + u * (math.log10(self.vmax) - math.log10(self.vmin)))
        return self.vmin + u * (self.vmax - self.vmin)


@dataclass
class Candidate:
    name: str
    title: str
    switches: dict
    params: dict                 # name -> ParamSpec
    signature: list
    source: str = ""
    description: str = ""


@dataclass
class ObservableSpec:
    name: str
    dataset: str
    column: str
    noise_rel: float
    noise_abs: float             # SI (converted from the column's unit); 0 -> observable floor


@dataclass
class DatasetSpec:
    id: str
    test: str
    data: Dataset
    conditions: dict             # simulator input -> SI array over rows
    held_out: np.ndarray         # bool per row
    curves: list = field(default_factory=list)   # triaxial_curve: the measured record per row


@dataclass
class Case:
    path: Path
    name: str
    title: str
    deck_template: str
    simulator: str
    replicas: int
    datasets: dict               # id -> DatasetSpec
    observables: list            # ObservableSpec
    baseline_switches: dict
    baseline_params: dict        # name -> ParamSpec (calibrate flag)
    fixed: dict
    candidates: list             # Candidate
    loop: dict = field(default_factory=dict)
    raw: dict = field(default_factory=dict)


def _param(file, where, name, spec, default_key="default"):
    if not isinstance(spec, dict):
        if isinstance(spec, (int, float)):
            return ParamSpec(name, float(spec), float(spec), float(spec), calibrate=False)
        raise SchemaError(file, where, "must be a table {default|value, min, max, scale, unit}")
    dv = spec.get(default_key, spec.get("value"))
    if dv is None:
        raise SchemaError(file, where, f"needs '{default_key}'")
    calibrate = bool(spec.get("calibrate", True))
    lo, hi = spec.get("min", dv), spec.get("max", dv)
    if calibrate and ("min" not in spec or "max" not in spec):
        raise SchemaError(file, where, "a calibrated parameter needs 'min' and 'max'")
    scale = spec.get("scale", "linear")
    if scale not in ("linear", "log"):
        raise SchemaError(file, where + ".scale", f"must be 'linear' or 'log', got {scale!r}")
    if not (lo <= dv <= hi):
        raise SchemaError(file, where, f"default {dv} outside [{lo}, {hi}]")
    if scale == "log" and lo <= 0:
        raise SchemaError(file, where, "log-scaled parameter needs min > 0")
    if "unit" not in spec:
        raise SchemaError(file, where + ".unit", "missing (SI unit of the parameter)")
    return ParamSpec(name, float(dv), float(lo), float(hi), scale, spec["unit"], spec.get("doc", ""),
                     calibrate and hi > lo)


def _read_toml(path: Path, missing: str) -> dict:
    """The parsed TOML file, or a SchemaError naming the file (absent) or the parse error."""
    if not path.exists():
        raise SchemaError(path, "file", missing)
    try:
        return tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise SchemaError(path, "toml", str(exc)) from exc


def load_catalogue(path=None) -> dict:
    path = Path(path or DEFAULT_CATALOGUE)
    data = _read_toml(path, "catalogue not found")
    out = {}
    for name, spec in data.get("candidates", {}).items():
        where = f"candidates.{name}"
        for key in ("switches", "params", "signature"):
            if key not in spec:
                raise SchemaError(path, f"{where}.{key}", "missing")
        params = {p: _param(path, f"{where}.params.{p}", p, s) for p, s in spec["params"].items()}
        out[name] = Candidate(name, spec.get("title", name), dict(spec["switches"]), params,
                              list(spec["signature"]), spec.get("source", ""), spec.get("description", ""))
    if not out:
        raise SchemaError(path, "candidates", "no candidates")
    return out


def deck_declarations(template: str, simulator: str):
    """(switches: name -> allowed values or None, params: set) that a deck template declares."""
    if simulator == "surrogate" or template.startswith("surrogate"):
        from . import surrogate
        return surrogate.declarations(template)
    from ..deck import ParamSet, DeckError
    p = TEMPLATES / f"{template}.params.toml"
    if not p.exists():
        raise FileNotFoundError(f"templates/{template}.params.toml not found")
    try:
        ps = ParamSet(p)
    except DeckError as exc:
        raise FileNotFoundError(str(exc)) from exc
    switches = {k: (list(v.choices) if v.choices else None) for k, v in ps.params.items()
                if v.type in ("str", "bool")}
    names = set(ps.params)
    # an adaptor's registered translation of catalogue names to this template's (adaptors/)
    from .adaptors import template_aliases
    al = template_aliases(template)
    if al:
        switches.update({k: list(v) for k, v in al["switches"].items()})
        names |= set(al["params"])
    return switches, names


def _resolve(case_path: Path, rel: str) -> Path:
    p = Path(rel)
    if p.is_absolute():
        return p
    for base in (case_path.parent, ROOT):
        if (base / p).exists():
            return (base / p).resolve()
    return (case_path.parent / p).resolve()


def _abscissa(path, where, ds, cmap, si, key, idx, what):
    """The abscissa ``key`` of one curve (rows ``idx``): at least 5 points, strictly increasing,
    else an error naming the file, row and column."""
    x = si[key][idx]
    col = cmap[key]
    if len(idx) < 5:
        raise SchemaError(path, f"{where}.curve.{key}", f"{ds.path.name} rows {idx[0] + 2}-"
                          f"{idx[-1] + 2}: a curve needs >= 5 points, this one has {len(idx)}")
    bad = np.flatnonzero(~(np.diff(x) > 0))
    if bad.size:
        r = idx[bad[0] + 1]
        raise SchemaError(path, f"{where}.curve.{key}", f"{ds.path.name}: row {r + 2}, column "
                          f"'{col}': {ds.raw[col].iloc[r]} after {ds.raw[col].iloc[idx[bad[0]]]}: "
                          f"{what} must increase strictly")
    return x


def _curve_columns(path, where, d, ds, cmap, keys) -> dict:
    """SI arrays of a curve dataset's mapped columns ({key: array}), each checked to exist and to
    carry a unit of the key's dimension (``keys``: key -> dimension), and the condition columns
    checked to be numeric with a unit."""
    si = {}
    for k, col in cmap.items():
        if k not in keys:
            raise SchemaError(path, f"{where}.curve.{k}", f"unknown curve key (known: {', '.join(keys)})")
        if col not in ds.raw.columns:
            raise SchemaError(path, f"{where}.curve.{k}", f"no column {col!r} in {ds.path.name}")
        unit = ds.units.get(col)
        if unit is None or UNIT_DIMENSION.get(unit) != keys[k]:
            raise SchemaError(path, f"{where}.curve.{k}", f"column {col!r} has unit {unit!r}, "
                              f"expected a {keys[k]!r} quantity")
        si[k] = ds.si(col)
    for k, col in d["conditions"].items():
        if col not in ds.raw.columns or ds.units.get(col) is None:
            raise SchemaError(path, f"{where}.conditions.{k}", f"no numeric column {col!r} in {ds.path.name}")
    return si


def _curve_dataset(path, where, d, ds) -> DatasetSpec:
    """A ``triaxial_curve`` dataset: curves as a lab writes them (q and eps_v against eps_a, one
    curve per condition), reduced to one row per condition by the observables' own functions
    (the same ones that reduce a simulated record), SI columns named after the observables."""
    import pandas as pd
    cmap = d.get("curve")
    if not isinstance(cmap, dict) or "eps_a" not in cmap or "q" not in cmap:
        raise SchemaError(path, f"{where}.curve", "map the curve columns: curve = { eps_a = "
                          "\"<axial strain column>\", q = \"<deviator column>\", eps_v = \"<volumetric "
                          "strain column, contraction positive>\" } (eps_v optional)")
    if "sigma3" not in d["conditions"]:
        raise SchemaError(path, f"{where}.conditions.sigma3", "a triaxial curve needs the confining "
                          "stress column (one curve per sigma3)")
    si = _curve_columns(path, where, d, ds, cmap, CURVE_KEYS)
    ccols = list(d["conditions"].values())
    groups = ds.raw.groupby(ccols, sort=False).indices
    rows, curves = [], []
    for gkey, idx in groups.items():
        idx = np.sort(np.asarray(idx))
        ea = _abscissa(path, where, ds, cmap, si, "eps_a", idx, "the axial strain of a curve")
        rec = {"strain": ea, "stress": si["q"][idx],
               "sigma3": ds.si(d["conditions"]["sigma3"])[idx]}
        if "eps_v" in si:
            rec["eps_v"] = si["eps_v"][idx]
        row = {c: ds.raw[c].iloc[idx[0]] for c in ccols}
        for k in ("seed", "source", "kind", "note"):
            if k in ds.raw.columns:
                row[k] = ds.raw[k].iloc[idx[0]]
        for name in OBS.CURVE_SCALARS:
            if name in OBS.NEEDS_EPS_V and "eps_v" not in rec:
                continue
            row[name] = OBS.compute(name, dict(rec)) * (180.0 / math.pi if OBS.REGISTRY[name].unit == "rad" else 1.0)
        rows.append(row)
        curves.append(rec)
    raw = pd.DataFrame(rows)
    units = {c: ds.units[c] for c in ccols}
    units.update({c: None for c in ("seed", "source", "kind", "note") if c in raw.columns})
    # angles derived from a curve are written in degrees, as labs give them: a case's noise_abs
    # of an angle observable is in degrees (it is in "the column's unit", and the user never
    # sees the derived column; with radians noise_abs = 0.5 meant 28.6 degrees)
    units.update({n: ("deg" if OBS.REGISTRY[n].unit == "rad" else OBS.REGISTRY[n].unit)
                  for n in OBS.CURVE_SCALARS if n in raw.columns})
    derived = Dataset(ds.path, raw, dict(ds.meta), units)
    conds = {k: derived.si(col) for k, col in d["conditions"].items()}
    return DatasetSpec(d["id"], "triaxial_shear", derived, conds, np.zeros(len(raw), dtype=bool), curves)


def _creep_curve_dataset(path, where, d, ds) -> DatasetSpec:
    """A ``creep_curve`` dataset: strain against time of creep stages as a lab writes them (one
    curve per condition, e.g. (sigma3, q); t from the moment the held load is reached, the strain
    the one the stage adds, or the total: the observables take differences from the first
    sample), reduced to one ``creep_stage`` row per curve by the observables' own functions (the
    ones that reduce a simulated stage). Each row's stage ``duration`` (s, the curve's last time)
    becomes a condition: the simulator runs the stage for as long as the test lasted."""
    import pandas as pd
    cmap = d.get("curve")
    if not isinstance(cmap, dict) or "t" not in cmap or "strain" not in cmap:
        raise SchemaError(path, f"{where}.curve", "map the curve columns: curve = { t = \"<time "
                          "column, from the held load>\", strain = \"<axial strain column>\" }")
    si = _curve_columns(path, where, d, ds, cmap, CREEP_CURVE_KEYS)
    if "duration" in d["conditions"]:
        raise SchemaError(path, f"{where}.conditions.duration", "the stage duration is the curve's "
                          "last time; do not map it")
    ccols = list(d["conditions"].values())
    rows, curves = [], []
    for gkey, idx in ds.raw.groupby(ccols, sort=False).indices.items():
        idx = np.sort(np.asarray(idx))
        t = _abscissa(path, where, ds, cmap, si, "t", idx, "the time of a creep curve")
        col = cmap["t"]
        if t[0] < 0:
            raise SchemaError(path, f"{where}.curve.t", f"{ds.path.name}: row {idx[0] + 2}, column "
                              f"'{col}': negative time {ds.raw[col].iloc[idx[0]]} (t counts from the held load)")
        rec = {"t": t - t[0], "strain": si["strain"][idx], "duration": float(t[-1] - t[0]),
               "t_failure": math.inf}
        row = {c: ds.raw[c].iloc[idx[0]] for c in ccols}
        row["duration_s"] = rec["duration"]
        for k in ("seed", "source", "kind", "note"):
            if k in ds.raw.columns:
                row[k] = ds.raw[k].iloc[idx[0]]
        for name in OBS.CREEP_CURVE_SCALARS:
            row[name] = OBS.compute(name, dict(rec))
        rows.append(row)
        curves.append(rec)
    raw = pd.DataFrame(rows)
    units = {c: ds.units[c] for c in ccols}
    units["duration_s"] = "s"
    units.update({c: None for c in ("seed", "source", "kind", "note") if c in raw.columns})
    units.update({n: OBS.REGISTRY[n].unit for n in OBS.CREEP_CURVE_SCALARS})
    derived = Dataset(ds.path, raw, dict(ds.meta), units)
    conds = {k: derived.si(col) for k, col in d["conditions"].items()}
    conds["duration"] = derived.si("duration_s")
    return DatasetSpec(d["id"], "creep_stage", derived, conds, np.zeros(len(raw), dtype=bool), curves)


#: [dem] keys a scale table (``[dem.ci]`` / ``[dem.paper]``) may set: what changes with the scale
SCALE_KEYS = ("overrides", "specimen", "response_surface", "jobs")


def _check_scale_tables(path, dem: dict):
    """[dem.ci] / [dem.paper]: tables of SCALE_KEYS only (an unknown key is an error naming it)."""
    from ..deck import SCALES
    for sc in SCALES:
        if sc not in dem:
            continue
        t = dem[sc]
        if not isinstance(t, dict):
            raise SchemaError(path, f"dem.{sc}", f"must be a table of {', '.join(SCALE_KEYS)}")
        for k in t:
            if k not in SCALE_KEYS:
                raise SchemaError(path, f"dem.{sc}.{k}", f"unknown key; a scale table sets {', '.join(SCALE_KEYS)}")


def at_scale(case: Case, scale: str | None) -> Case:
    """The case as ``validate --scale SCALE`` runs it. The top-level [dem] keys (overrides,
    specimen, response surface, ...) belong to the case's own scale ``[dem].scale``; a
    ``[dem.<scale>]`` table (keys SCALE_KEYS) replaces them at another scale, and the decks then
    run at ``scale``. No ``--scale`` (None), a surrogate case, or the case's own scale without such
    a table: the case unchanged. Another scale without a table is an error naming the case and
    ``dem.<scale>``: the CI shrinkers (e.g. 400 spheres) must not silently run as 'paper'."""
    if scale is None or case.simulator != "dem":
        return case
    dem = dict(case.raw.get("dem", {}))
    pinned, table = dem.get("scale"), dem.get(scale)
    if table is None:
        if pinned in (None, scale):
            return case
        raise SchemaError(case.path, f"dem.{scale}",
                          f"--scale {scale}: the case's decks run at [dem].scale = {pinned!r} and its [dem] "
                          f"{'/'.join(k for k in SCALE_KEYS if k in dem) or 'keys'} are for that scale; add a "
                          f"[dem.{scale}] table ({', '.join(SCALE_KEYS)}) saying what the {scale}-scale decks use")
    from ..deck import SCALES
    _check_scale_tables(case.path, dem)
    new = {k: v for k, v in dem.items() if k not in SCALE_KEYS and k not in SCALES}
    new.update(table)
    new["scale"] = scale
    return replace(case, raw={**case.raw, "dem": new})


def load_case(path, simulator: str | None = None, catalogue_path=None) -> Case:
    """Load and validate a case file; ``simulator`` overrides [case].simulator.

    Every entry (dataset, observable, held-out selector, baseline parameter, candidate, loop
    setting) is checked; all errors come at once (:class:`SchemaErrors`, one line each), a single
    one as itself. Checks that need an earlier part (the observables of a dataset that failed,
    everything after an unreadable [case] table or deck template) are skipped, not reported twice."""
    path = Path(path)
    data = _read_toml(path, "case file not found")
    col = _Collect()
    c = data.get("case")
    if not isinstance(c, dict):
        raise SchemaError(path, "case", "missing [case] table (fix: add [case] with name, deck_template, simulator)")
    for key in ("name", "deck_template", "simulator"):
        if key not in c:
            col.errors.append(SchemaError(path, f"case.{key}", "missing"))
    if "in_default_list" in c and not isinstance(c["in_default_list"], bool):
        col.errors.append(SchemaError(path, "case.in_default_list",
                                      f"must be true or false, got {c['in_default_list']!r}"))
    sim = simulator or c.get("simulator")
    if "simulator" in c or simulator:
        if sim not in ("surrogate", "dem"):
            col.errors.append(SchemaError(path, "case.simulator", f"must be 'surrogate' or 'dem', got {sim!r}"))
    # ---- datasets
    dsets, bad_ds = {}, set()
    if not data.get("datasets"):
        col.errors.append(SchemaError(path, "datasets", "at least one [[datasets]] entry is needed"))
    for i, d in enumerate(data.get("datasets", [])):
        with col.entry():
            bad_ds.add(d.get("id"))
            dsets.update(_one_dataset(path, i, d))
            bad_ds.discard(d.get("id"))
    # ---- observables
    obs = []
    if not data.get("observables"):
        col.errors.append(SchemaError(path, "observables", "at least one [[observables]] entry is needed"))
    for i, o in enumerate(data.get("observables", [])):
        if o.get("dataset") in bad_ds:
            continue                      # its dataset's error is reported already
        with col.entry():
            obs.append(_one_observable(path, i, o, dsets))
    # ---- split
    split = data.get("split", {})
    for i, sel in enumerate(split.get("held_out", [])):
        if sel.get("dataset") in bad_ds:
            continue
        with col.entry():
            _one_selector(path, i, sel, dsets)
    for ds in dsets.values():
        if "split" in ds.data.raw.columns:
            ds.held_out |= ds.data.raw["split"].astype(str).str.strip().eq("held_out").to_numpy()
    if "deck_template" not in c:
        col.raise_any()
    # ---- deck declarations, baseline, candidates
    try:
        decl_sw, decl_params = deck_declarations(c["deck_template"], sim)
    except (FileNotFoundError, KeyError) as exc:
        col.errors.append(SchemaError(path, "case.deck_template", str(exc)))
        col.raise_any()
    if not col.errors:
        with col.entry():
            _check_producible(path, data, c["deck_template"], sim, dsets, obs)
    base = data.get("baseline", {})
    bsw = dict(base.get("switches", {}))
    with col.entry():
        _check_switches(path, "baseline.switches", bsw, decl_sw)
    bparams = {}
    for p, s in base.get("params", {}).items():
        with col.entry():
            if p not in decl_params:
                raise SchemaError(path, f"baseline.params.{p}", f"deck template {c['deck_template']!r} "
                                  "does not declare this parameter")
            bparams[p] = _param(path, f"baseline.params.{p}", p, s, default_key="value")
    fixed = dict(base.get("fixed", {}))
    for p in fixed:
        if p not in decl_params:
            col.errors.append(SchemaError(path, f"baseline.fixed.{p}", f"deck template {c['deck_template']!r} "
                                          "does not declare this parameter"))
    if sim == "dem" and not col.errors:
        with col.entry():
            _check_scale_tables(path, data.get("dem", {}))
        with col.entry():
            _check_creep_schedule(path, data, c["deck_template"], dsets, bsw, fixed)
    cat_path = _resolve(path, c["catalogue"]) if "catalogue" in c else catalogue_path
    try:
        catalogue = load_catalogue(cat_path)
    except SchemaError as exc:
        col.errors.append(exc)
        col.raise_any()
    names = c.get("candidates", list(catalogue))
    cands = []
    for i, n in enumerate(names):
        with col.entry():
            cands.append(_one_candidate(path, i, n, catalogue, c["deck_template"], decl_sw, decl_params))
    # calibration budget: catalogue parameters held at their defaults in this case
    held = data.get("loop", {}).get("catalogue_fixed", [])
    known = {p for cand in cands for p in cand.params}
    for i, p in enumerate(held):
        if p not in known:
            col.errors.append(SchemaError(path, f"loop.catalogue_fixed[{i}]", f"{p!r} is not a parameter of "
                                          f"the case's candidates ({', '.join(sorted(known))})"))
    ranges = data.get("loop", {}).get("catalogue_ranges", {})
    good = {}
    for p, r in ranges.items():
        where = f"loop.catalogue_ranges.{p}"
        with col.entry():
            if p not in known:
                raise SchemaError(path, where, f"{p!r} is not a parameter of the case's candidates")
            if not (isinstance(r, list) and len(r) == 2 and float(r[0]) < float(r[1])):
                raise SchemaError(path, where, "must be [min, max] with min < max (SI)")
            s = next(cd.params[p] for cd in cands if p in cd.params)
            if s.scale == "log" and float(r[0]) <= 0:
                raise SchemaError(path, where, "log-scaled: min must be > 0")
            good[p] = r
    if good:
        def narrow(s):
            if s.name not in good:
                return s
            lo, hi = (float(x) for x in good[s.name])
            return replace(s, vmin=lo, vmax=hi, default=min(max(s.default, lo), hi))
        cands = _map_params(cands, narrow)
    # start values (held values, with catalogue_fixed) of catalogue parameters in this case
    values = data.get("loop", {}).get("catalogue_values", {})
    for p, v in values.items():
        where = f"loop.catalogue_values.{p}"
        with col.entry():
            if p not in known:
                raise SchemaError(path, where, f"{p!r} is not a parameter of the case's candidates")
            if not isinstance(v, (int, float)) or isinstance(v, bool):
                raise SchemaError(path, where, f"must be a number (SI), got {v!r}")
            spec = next(cd.params[p] for cd in cands if p in cd.params)
            if not spec.vmin <= float(v) <= spec.vmax:
                raise SchemaError(path, where, f"{v!r} outside the range [{spec.vmin:g}, {spec.vmax:g}]")
    from .loop import DEFAULT_LOOP, LOOP_EXTRA_KEYS
    for k, v in data.get("loop", {}).items():
        if k not in DEFAULT_LOOP and k not in LOOP_EXTRA_KEYS:
            col.errors.append(SchemaError(path, f"loop.{k}", "unknown key; [loop] sets "
                                          + ", ".join(sorted(set(DEFAULT_LOOP) | set(LOOP_EXTRA_KEYS)))))
        elif isinstance(DEFAULT_LOOP.get(k), bool) and not isinstance(v, bool):
            col.errors.append(SchemaError(path, f"loop.{k}", f"must be true or false, got {v!r}"))
    sp = data.get("loop", {}).get("split")
    if sp is not None and sp not in ("fixed", "by_condition"):
        col.errors.append(SchemaError(path, "loop.split", f"{sp!r}: must be \"fixed\" (the held-out rows of "
                                      "the data) or \"by_condition\" (each condition held out in turn)"))
    col.raise_any()
    cands = _map_params(cands, lambda s: replace(s, default=float(values[s.name])) if s.name in values else s)
    cands = _map_params(cands, lambda s: replace(s, calibrate=False) if s.name in held else s)
    return Case(path=path, name=c["name"], title=c.get("title", c["name"]),
                deck_template=c["deck_template"], simulator=sim, replicas=int(c.get("replicas", 3)),
                datasets=dsets, observables=obs, baseline_switches=bsw, baseline_params=bparams,
                fixed=fixed, candidates=cands, loop=dict(data.get("loop", {})), raw=data)


def _one_dataset(path, i, d) -> dict:
    where = f"datasets[{i}]"
    for key in ("id", "file", "test", "conditions"):
        if key not in d:
            raise SchemaError(path, f"{where}.{key}", "missing")
    if d["test"] not in TESTS:
        raise SchemaError(path, f"{where}.test", f"unknown test {d['test']!r} (known: {TESTS})")
    try:
        ds = load_dataset(_resolve(path, d["file"]))
    except DatasetError as exc:
        raise SchemaError(path, f"{where}.file", str(exc)) from exc
    if d["test"] == "triaxial_curve":
        return {d["id"]: _curve_dataset(path, where, d, ds)}
    if d["test"] == "creep_curve":
        return {d["id"]: _creep_curve_dataset(path, where, d, ds)}
    conds = {}
    for k, col in d["conditions"].items():
        if col not in ds.raw.columns:
            raise SchemaError(path, f"{where}.conditions.{k}", f"no column {col!r} in {ds.path.name}")
        if ds.units.get(col) is None:
            raise SchemaError(path, f"{where}.conditions.{k}", f"column {col!r} has no unit")
        conds[k] = ds.si(col)
    return {d["id"]: DatasetSpec(d["id"], d["test"], ds, conds, np.zeros(len(ds), dtype=bool))}


def _one_observable(path, i, o, dsets) -> ObservableSpec:
    where = f"observables[{i}]"
    for key in ("name", "dataset"):
        if key not in o:
            raise SchemaError(path, f"{where}.{key}", "missing")
    if o["name"] not in OBS.REGISTRY:
        raise SchemaError(path, f"{where}.name", f"unknown observable {o['name']!r} "
                          f"(known: {', '.join(sorted(OBS.REGISTRY))})")
    if o["dataset"] not in dsets:
        raise SchemaError(path, f"{where}.dataset", f"no dataset {o['dataset']!r}")
    spec = OBS.REGISTRY[o["name"]]
    ds = dsets[o["dataset"]]
    if spec.test != ds.test:
        raise SchemaError(path, f"{where}.name", f"observable {o['name']!r} reads a "
                          f"{spec.test!r} test, dataset {o['dataset']!r} is {ds.test!r}")
    if ds.curves:          # a measured curve: the scalar is derived from it (no column)
        if o.get("column") not in (None, o["name"]):
            raise SchemaError(path, f"{where}.column", f"dataset {o['dataset']!r} holds curves: "
                              "its observables are derived from them, give no column")
        if o["name"] not in ds.data.raw.columns:
            raise SchemaError(path, f"{where}.name", f"{o['name']!r} needs the volumetric strain: "
                              f"add eps_v to datasets.curve of {o['dataset']!r}")
        o = {**o, "column": o["name"]}
    elif "column" not in o:
        raise SchemaError(path, f"{where}.column", "missing")
    col = o["column"]
    if col not in ds.data.raw.columns:
        raise SchemaError(path, f"{where}.column", f"no column {col!r} in {ds.data.path.name}")
    unit = ds.data.units.get(col)
    if unit is None:
        raise SchemaError(path, f"{where}.column", f"column {col!r} has no unit")
    if col in ds.data.ambiguous:
        raise SchemaError(path, f"{where}.column", f"column {col!r} has an ambiguous unit")
    if UNIT_DIMENSION.get(unit) != UNIT_DIMENSION.get(spec.unit):
        raise SchemaError(path, f"{where}.column", f"unit {unit!r} of {col!r} does not match "
                          f"observable unit {spec.unit!r}")
    try:
        check_noise(f"{path.name}: {where}", o.get("noise_rel"), o.get("noise_abs"))
    except DatasetError as exc:
        raise SchemaError(path, f"{where}.noise", str(exc)) from exc
    nabs = o.get("noise_abs")
    nabs_si = None
    if nabs is not None:   # in the column's unit (decades for log observables)
        nabs_si = float(to_si(nabs, unit)) if spec.space == "linear" else float(nabs)
    return ObservableSpec(o["name"], o["dataset"], col, float(o.get("noise_rel", 0.05)),
                          nabs_si if nabs_si is not None else spec.floor)


def _one_selector(path, i, sel, dsets):
    where = f"split.held_out[{i}]"
    if sel.get("dataset") not in dsets:
        raise SchemaError(path, f"{where}.dataset", f"no dataset {sel.get('dataset')!r}")
    ds = dsets[sel["dataset"]]
    col = sel.get("column")
    if col not in ds.data.raw.columns:
        raise SchemaError(path, f"{where}.column", f"no column {col!r}")
    try:   # every held-out value must exist in the data (never an empty selection)
        ds.held_out |= ds.data.rows_with(col, sel.get("values", []), where=f"{path.name}: {where}")
    except DatasetError as exc:
        raise SchemaError(path, f"{where}.values", str(exc)) from exc


def _one_candidate(path, i, n, catalogue, template, decl_sw, decl_params):
    if n not in catalogue:
        raise SchemaError(path, f"case.candidates[{i}]", f"unknown candidate {n!r} "
                          f"(catalogue: {', '.join(catalogue)})")
    cand = catalogue[n]
    _check_switches(path, f"candidates.{n}.switches (catalogue)", cand.switches, decl_sw,
                    template=template)
    for p in cand.params:
        if p not in decl_params:
            raise SchemaError(path, f"candidates.{n}.params.{p} (catalogue)",
                              f"deck template {template!r} does not declare this parameter")
    return cand


#: categorical observables of observables.py (a yes/no statement of a paper): the values the
#: observable's function returns; an Observable entry with a ``categories`` field overrides this
CATEGORICAL = {"primary_creep": (0.0, 1.0), "stage_held": (0.0, 1.0)}


def categories(name: str):
    """The value set of a categorical observable, None for a continuous one."""
    cats = getattr(OBS.REGISTRY.get(name), "categories", None)
    return tuple(cats) if cats is not None else CATEGORICAL.get(name)


def _check_producible(path, data, template, sim, dsets, obs):
    """Every observable must be one the deck can produce: (dem) the deck template's adaptor family
    runs the observable's test; (categorical observables) every measured value is one of the
    categories the observable's function returns. Raised at load time, before any run."""
    family = None
    if sim == "dem":
        from .adaptors import dataset_function, family_of
        try:
            family = family_of(template)
        except ValueError:
            family = None               # no adaptor: the DEM simulator refuses the template itself
    for i, o in enumerate(obs):
        where = f"observables[{i}]"
        spec = OBS.REGISTRY[o.name]
        cats = categories(o.name)
        kind = "categorical observable" if cats is not None else "observable"
        if family is not None:
            try:
                dataset_function(family, spec.test)
            except ValueError:
                runs = [t for t in TESTS if _runs(family, t)]
                raise SchemaError(path, f"{where}.name", f"{kind} {o.name!r} reads a {spec.test!r} "
                                  f"test, which deck template {template!r} (adaptor family "
                                  f"{family!r}) cannot produce (it runs: {', '.join(runs)})") from None
        if cats is None:
            continue
        ds = dsets[o.dataset]
        for r, v in enumerate(np.asarray(ds.data.si(o.column), dtype=float)):
            if np.isfinite(v) and not any(math.isclose(v, cv, abs_tol=1e-12) for cv in cats):
                raise SchemaError(path, f"{where}.column", f"{ds.data.path.name} row {r + 2}, column "
                                  f"{o.column!r}: {ds.data.raw[o.column].iloc[r]!r} is not a value the "
                                  f"deck can produce for the categorical observable {o.name!r} "
                                  f"(its categories: {', '.join(f'{x:g}' for x in cats)})")


def _runs(family, test) -> bool:
    from .adaptors import dataset_function
    try:
        dataset_function(family, test)
        return True
    except ValueError:
        return False


def _check_creep_schedule(path, data, template, dsets, switches, fixed):
    """A creep stage schedule the deck's creep clock cannot complete is an error (DEM decks whose
    .params.toml declare [meta.creep_clock]: the parameters of the stage length, the clock's
    increment cap, its evaluation interval, the per-stage DEM step cap and the chunk length).
    fix creep/clock needs a stage length > 0, takes at least ceil(T / step) increments for a
    stage of length T (fixed step, or adaptive with dt_max = step) and at most one increment per
    ``every`` steps; the deck ends a stage after the first chunk that reaches ``step_cap`` DEM
    steps. A stage needing more steps than that would be cut short (reported 'truncated') at a
    creep time below T. The number of stages must be within the deck's declared range. Checked
    at the case's [dem].scale, or at every scale when the case gives none."""
    from ..deck import SCALES, DeckError, ParamSet, params_file
    try:
        ps = ParamSet(params_file(template))
    except DeckError:
        return
    clock = ps.meta.get("creep_clock")
    if not clock:
        return
    dem = data.get("dem", {})
    declared = set(ps.params)
    ov = {k: v for k, v in {**dem.get("overrides", {}), **switches, **fixed}.items() if k in declared}
    scales = [dem["scale"]] if dem.get("scale") else list(SCALES)
    for i, d in enumerate(data["datasets"]):
        ds = dsets[d["id"]]
        if ds.test != "creep_stage" or "duration" not in ds.conditions:
            continue
        where = f"datasets[{i}].conditions.duration"
        col = d["conditions"]["duration"]
        n = len(ds.conditions["duration"])
        stages = ps.params.get(clock.get("stages"))
        if stages is not None and stages.vmax is not None and n > stages.vmax:
            raise SchemaError(path, f"datasets[{i}]", f"{n} creep stages, deck template {template!r} "
                              f"runs at most {stages.vmax} ({clock['stages']} max)")
        for scale in scales:
            try:
                v = ps.resolve(scale, ov)
            except DeckError as exc:
                raise SchemaError(path, "dem.overrides", str(exc)) from exc
            step, every = float(v[clock["step"]]), int(v[clock["every"]])
            chunk, cap = int(v[clock["chunk"]]), int(v[clock["step_cap"]])
            most = chunk * math.ceil(cap / chunk)        # DEM steps a stage can run
            for r, T in enumerate(np.asarray(ds.conditions["duration"], dtype=float)):
                raw = ds.data.raw[col].iloc[r]
                if not (T > 0):
                    raise SchemaError(path, where, f"{ds.data.path.name} row {r + 2}, column {col!r}: "
                                      f"stage length {raw!r}: fix creep/clock needs a duration > 0")
                n_incr = math.ceil(T / step * (1.0 - 1e-12))
                least = (n_incr - 1) * every + 1
                if least > most:
                    raise SchemaError(path, where, f"{ds.data.path.name} row {r + 2}, column {col!r}: "
                                      f"a stage of {raw!r} ({T:g} s) is longer than the creep clock of "
                                      f"deck template {template!r} (scale {scale}) can run: >= {n_incr} "
                                      f"increments of at most {clock['step']} = {step:g} s, one per "
                                      f"{clock['every']} = {every} steps at most, need >= {least} DEM "
                                      f"steps, the stage stops after {most} ({clock['step_cap']} = {cap}, "
                                      f"{clock['chunk']} = {chunk}); raise {clock['step']} or "
                                      f"{clock['step_cap']} in [dem].overrides")


def _map_params(cands, fn):
    """The candidates with every parameter spec s replaced by fn(s) (case-level budget choices)."""
    return [replace(cd, params={n: fn(s) for n, s in cd.params.items()}) for cd in cands]


def _check_switches(path, where, switches, declared, template=None):
    for k, v in switches.items():
        if k not in declared:
            raise SchemaError(path, f"{where}.{k}", f"deck template {template or ''!r} does not "
                              f"declare switch {k!r} (declared: {', '.join(sorted(declared))})")
        allowed = declared[k]
        if allowed is not None and v not in allowed:
            raise SchemaError(path, f"{where}.{k}", f"value {v!r} not among the declared {allowed}")
