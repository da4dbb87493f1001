"""Deck renderer: templates/<name>.in.j2 + templates/<name>.params.toml -> decks/<case>/in.<case>.

Parameter file format (TOML)::

    [meta]
    template    = "specimen.in.j2"        # Jinja2 template in templates/
    case        = "specimen_box"          # deck folder and file name: decks/<case>/in.<case>
    description = "..."
    assets      = ["unit_plate.stl"]      # files written next to the deck (see tools.meshgen)

    [params.<key>]
    type  = "float" | "int" | "str" | "bool"
    unit  = "Pa"                          # SI unit (documentation; converted at the edges only)
    doc   = "what it is, and its source (seed, table)"
    value = 4.0e5                         # default for every scale, or per scale:
    ci    = ...                           #   CI scale (seconds to minutes on one core)
    paper = ...                           #   the paper's scale
    min / max = ...                       # optional inclusive range check
    choices = [...]                       # optional for str
    var   = true                          # emit `variable <key> index <value>` (overridable by -var)

Named parameter set (values written by a program, e.g. a calibration)::

    [meta.param_set]
    name       = "seed000_Rprime"
    file       = "../validation/results/seed000_calibration.json"   # relative to this file
    written_by = "python -m tools.direct_shear calibration"        # the file's only writer
    exclude    = ["bond_model"]                                    # set keys this template keeps
    doc        = "..."

The set file is JSON with ``switches`` and ``params`` tables, a ``written_by`` field that must
equal the declared writer (a hand-kept file is refused) and the ``scale`` it was made at. Every
set key (minus ``exclude``) must be a declared parameter that carries NO value of its own in the
.params.toml: its default at every scale is the set's value (type- and range-checked like any
value). The data flow one way: the writer -> the set file -> every render (``render``,
``render_all``, the committed decks/, and the runs of tools.experiment), nothing is kept twice.
The deck header names the set, and each variable line from it says so.

Rendering is strict: an unknown ``--set`` key, a missing parameter, a wrong type, a value out of
range, or a template that uses an undefined name is an error naming the key and the template.
"""
from __future__ import annotations

import hashlib
import json
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

import jinja2

from . import DECKS, TEMPLATES

TYPES = {"float": float, "int": int, "str": str, "bool": bool}
SCALES = ("ci", "paper")


class DeckError(ValueError):
    """Bad template, parameter file or override; the message names the key and the template."""


@dataclass
class Param:
    key: str
    type: str
    doc: str
    unit: str | None
    values: dict
    vmin: object = None
    vmax: object = None
    choices: list | None = None
    var: bool = True


def _coerce(value, typ, key, where):
    out = _coerce_type(value, typ, key, where)
    if typ == "float" and not math.isfinite(out):
        # float('nan'), float('inf') and float('1e400') (= inf) parse; none is a deck value, and
        # NaN would pass every range check below (every comparison with NaN is False)
        raise DeckError(f"{where}: parameter '{key}' must be a finite number, got {value!r}")
    return out


def _coerce_type(value, typ, key, where):
    py = TYPES[typ]
    if typ == "bool":
        if isinstance(value, bool):
            return value
        if isinstance(value, str) and value.lower() in ("1", "true", "yes", "on", "0", "false", "no", "off"):
            return value.lower() in ("1", "true", "yes", "on")
        raise DeckError(f"{where}: parameter '{key}' must be bool, got {value!r}")
    if typ == "float" and isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    if typ == "int" and isinstance(value, int) and not isinstance(value, bool):
        return value
    if typ == "str" and isinstance(value, str):
        return value
    if isinstance(value, str):
        try:
            if typ == "int":
                f = float(value)
                if f != int(f):
                    raise ValueError
                return int(f)
            return py(value)
        except (ValueError, OverflowError):   # int('1e400') -> int(inf) overflows
            pass
    raise DeckError(f"{where}: parameter '{key}' must be {typ}, got {value!r}")


class ParamSet:
    """The typed parameters of one template, read from its .params.toml."""

    def __init__(self, path: Path):
        self.path = Path(path)
        if not self.path.exists():
            raise DeckError(f"parameter file {self.path} not found")
        try:
            data = tomllib.loads(self.path.read_text())
        except tomllib.TOMLDecodeError as exc:
            raise DeckError(f"{self.path}: invalid TOML: {exc}") from exc
        meta = data.get("meta", {})
        for field in ("template", "case"):
            if field not in meta:
                raise DeckError(f"{self.path}: [meta] lacks '{field}'")
        self.meta = meta
        self.template = meta["template"]
        self.case = meta["case"]
        self.param_set = self._read_param_set(meta.get("param_set"))
        from_set = self.param_set["values"] if self.param_set else {}
        self.params: dict[str, Param] = {}
        for key, spec in data.get("params", {}).items():
            where = f"{self.path.name} [params.{key}]"
            if not isinstance(spec, dict) or "type" not in spec:
                raise DeckError(f"{where}: needs a table with at least 'type'")
            if spec["type"] not in TYPES:
                raise DeckError(f"{where}: unknown type {spec['type']!r} (use one of {sorted(TYPES)})")
            if "doc" not in spec:
                raise DeckError(f"{where}: needs 'doc' (what it is and where it comes from)")
            values = {}
            if key in from_set:
                own = [f for f in ("value", *SCALES) if f in spec]
                if own:
                    raise DeckError(f"{where}: '{own[0]}' given, but parameter set "
                                    f"'{self.param_set['name']}' ({self.param_set['file']}) sets "
                                    f"'{key}': remove it (the set is its only source)")
                values = {scale: from_set[key] for scale in SCALES}
                where = f"{where} (parameter set '{self.param_set['name']}', {self.param_set['file']})"
            for scale in SCALES:
                if scale in values:
                    continue
                if scale in spec:
                    values[scale] = spec[scale]
                elif "value" in spec:
                    values[scale] = spec["value"]
                else:
                    raise DeckError(f"{where}: no 'value' and no '{scale}' value")
            p = Param(key, spec["type"], spec["doc"], spec.get("unit"),
                      {s: _coerce(v, spec["type"], key, where) for s, v in values.items()},
                      spec.get("min"), spec.get("max"), spec.get("choices"), spec.get("var", True))
            self.params[key] = p
        unknown = sorted(set(from_set) - set(self.params))
        if unknown:
            raise DeckError(f"{self.path.name}: parameter set '{self.param_set['name']}' "
                            f"({self.param_set['file']}) sets '{unknown[0]}', which this file does "
                            f"not declare (declare it, or list it in [meta.param_set].exclude)")

    def _read_param_set(self, spec):
        """[meta.param_set] -> {name, file, written_by, scale, values} (or None)."""
        if spec is None:
            return None
        where = f"{self.path.name} [meta.param_set]"
        if not isinstance(spec, dict):
            raise DeckError(f"{where}: must be a table (name, file, written_by, exclude, doc)")
        for field in ("name", "file", "written_by", "doc"):
            if field not in spec:
                raise DeckError(f"{where}: lacks '{field}'")
        f = (self.path.parent / spec["file"]).resolve()
        try:
            rel = str(f.relative_to(TEMPLATES.parent.resolve()))
        except ValueError:
            rel = str(f)
        if not f.exists():
            raise DeckError(f"{where}: parameter set file {rel} not found (written by "
                            f"`{spec['written_by']}`)")
        try:
            doc = json.loads(f.read_text())
        except json.JSONDecodeError as exc:
            raise DeckError(f"{where}: {rel}: invalid JSON: {exc}") from exc
        if not isinstance(doc, dict) or doc.get("written_by") != spec["written_by"]:
            raise DeckError(f"{where}: {rel} was not written by `{spec['written_by']}` (its "
                            f"'written_by' is {doc.get('written_by') if isinstance(doc, dict) else None!r}): "
                            f"run that command")
        values = {}
        for table in ("switches", "params"):
            t = doc.get(table, {})
            if not isinstance(t, dict):
                raise DeckError(f"{where}: {rel}: '{table}' must be a table")
            for k, v in t.items():
                if k in values:
                    raise DeckError(f"{where}: {rel}: '{k}' given twice (switches and params)")
                values[k] = v
        exclude = spec.get("exclude", [])
        for k in exclude:
            if k not in values:
                raise DeckError(f"{where}: exclude names '{k}', which {rel} does not set")
        return {"name": spec["name"], "file": rel, "written_by": spec["written_by"],
                "scale": doc.get("scale"), "exclude": list(exclude),
                "values": {k: v for k, v in values.items() if k not in exclude}}

    def resolve(self, scale: str = "ci", overrides: dict | None = None) -> dict:
        if scale not in SCALES:
            raise DeckError(f"{self.path.name}: scale must be one of {SCALES}, got {scale!r}")
        vals = {k: p.values[scale] for k, p in self.params.items()}
        for key, raw in (overrides or {}).items():
            if key not in self.params:
                raise DeckError(f"template '{self.template}': unknown key '{key}' "
                                f"(known: {', '.join(sorted(self.params))})")
            vals[key] = _coerce(raw, self.params[key].type, key, f"template '{self.template}'")
        for key, p in self.params.items():
            v = vals[key]
            if p.vmin is not None and v < p.vmin:
                raise DeckError(f"template '{self.template}': '{key}' = {v} below its minimum {p.vmin}")
            if p.vmax is not None and v > p.vmax:
                raise DeckError(f"template '{self.template}': '{key}' = {v} above its maximum {p.vmax}")
            if p.choices is not None and v not in p.choices:
                raise DeckError(f"template '{self.template}': '{key}' = {v!r} not one of {p.choices}")
        return vals


def _fmt(v):
    if isinstance(v, bool):
        return "1" if v else "0"
    if isinstance(v, float):
        return repr(v) if abs(v) < 1e16 else f"{v:.17g}"
    return str(v)


def _env():
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(str(TEMPLATES)),
                             undefined=jinja2.StrictUndefined, keep_trailing_newline=True,
                             trim_blocks=True, lstrip_blocks=True)
    env.filters["f"] = _fmt
    # columns('c_pc', 3) -> "c_pc[1] c_pc[2] c_pc[3]" (dump local / fix print column lists)
    env.globals["columns"] = lambda prefix, n: " ".join(f"{prefix}[{i}]" for i in range(1, n + 1))
    env.globals["fail"] = _fail          # {{ fail("template: what is wrong, and the fix") }}
    return env


def _fail(msg: str):
    """Raised from a template: an incompatible parameter combination found while rendering."""
    raise DeckError(msg)


def params_file(name: str) -> Path:
    p = TEMPLATES / f"{name}.params.toml"
    if not p.exists():
        known = sorted(q.name[: -len(".params.toml")] for q in TEMPLATES.glob("*.params.toml"))
        raise DeckError(f"no parameter file templates/{name}.params.toml (known: {', '.join(known)})")
    return p


def render(name: str, scale: str = "ci", overrides: dict | None = None,
           outdir: Path | None = None) -> Path:
    """Render templates/<name>.params.toml at a scale; returns the deck path."""
    ps = ParamSet(params_file(name))
    vals = ps.resolve(scale, overrides)
    env = _env()
    try:
        tmpl = env.get_template(ps.template)
    except jinja2.TemplateNotFound as exc:
        raise DeckError(f"{ps.path.name}: template {ps.template} not found in templates/") from exc
    header = [f"# {ps.case} -- rendered from templates/{ps.template} + {ps.path.name} (scale={scale})",
              f"# {ps.meta.get('description', '')}",
              "# Do not edit by hand: `python -m tools deck render " + name + " --scale " + scale + "`.",
              "# Every 'index' variable below can be overridden: liggghts -in <deck> -var <name> <value>"]
    pset = ps.param_set
    if pset:
        made = pset["scale"]
        header.append(f"# Defaults of {', '.join(pset['values'])} from parameter set '{pset['name']}' = "
                      f"{pset['file']} (written by `{pset['written_by']}`; made at scale {made}"
                      + ("" if made == scale else f", used unchanged at scale {scale}: untested there")
                      + ")")
    if overrides:
        header.append("# overrides: " + " ".join(f"{k}={v}" for k, v in overrides.items()))
    varlines = []
    for k, p in ps.params.items():
        if p.var:
            unit = f" [{p.unit}]" if p.unit else ""
            src = f" (parameter set {pset['name']})" if pset and k in pset["values"] else ""
            varlines.append(f"variable {k} index {_fmt(vals[k])}".ljust(48) + f"# {p.doc}{unit}{src}")
    ctx = dict(vals)
    ctx.update(scale=scale, case=ps.case, params=vals,
               variables="\n".join(varlines))
    try:
        body = tmpl.render(**ctx)
    except jinja2.UndefinedError as exc:
        raise DeckError(f"template '{ps.template}': {exc.message} (add it to {ps.path.name})") from exc
    case_dir = Path(outdir) if outdir else DECKS / (ps.case if scale == "ci" else f"{ps.case}_paper")
    case_dir.mkdir(parents=True, exist_ok=True)
    deck_name = f"in.{ps.case}"
    text = "\n".join(header) + "\n\n" + body
    deck = case_dir / deck_name
    deck.write_text(text)
    from . import meshgen
    for asset in ps.meta.get("assets", []):
        if isinstance(asset, dict):   # "$key" arguments take the parameter's value
            asset = {k: (vals[v[1:]] if isinstance(v, str) and v.startswith("$") else v)
                     for k, v in asset.items()}
        meshgen.write_asset(asset, case_dir)
    return deck


def templates_using(set_file) -> list[str]:
    """Names of the templates/*.params.toml whose [meta.param_set] file is ``set_file``."""
    target = Path(set_file).resolve()
    out = []
    for p in sorted(TEMPLATES.glob("*.params.toml")):
        spec = tomllib.loads(p.read_text()).get("meta", {}).get("param_set")
        if isinstance(spec, dict) and "file" in spec and (p.parent / spec["file"]).resolve() == target:
            out.append(p.name[: -len(".params.toml")])
    return out


def render_all(scales=SCALES):
    out = []
    for p in sorted(TEMPLATES.glob("*.params.toml")):
        name = p.name[: -len(".params.toml")]
        for s in scales:
            out.append(render(name, s))
    return out


def deck_hash(deck: Path, variables: dict | None = None) -> str:
    h = hashlib.sha1(Path(deck).read_bytes())
    for k, v in sorted((variables or {}).items()):
        h.update(f"{k}={v}".encode())
    return h.hexdigest()[:10]
