"""Measured datasets: CSV + ``<name>.meta.json`` sidecar, converted to SI on load.

A dataset is a CSV file whose numeric columns carry their unit, either in the sidecar
(``columns.<name>.unit``) or as the column-name suffix (``sigma_n_kPa``, ``strain_1``), and whose
rows carry provenance: columns ``seed``, ``source``, ``kind`` (or the same keys as file-wide
defaults in the sidecar). "Long" datasets have columns ``quantity|parameter, value, unit``.
Empty cells are missing values; a ``status`` column may say ``withheld`` (blind test: never
recovered) or ``missing`` (only in a figure). See validation/README.md.
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from .. import units as U

KINDS = ("measured", "digitized", "published simulation", "model input", "synthetic")
PROVENANCE = ("seed", "source", "kind")
TEXT_COLUMNS = {"seed", "source", "kind", "note", "status", "split"}

# edge unit -> factor to SI (value_SI = value * factor); angles go to radians
UNIT_FACTORS = {
    "1": 1.0, "-": 1.0, "Pa": 1.0, "kPa": U.KPA, "MPa": U.MPA, "GPa": U.GPA,
    "pct": 0.01, "%": 0.01, "deg": np.pi / 180.0, "rad": 1.0,
    "s": 1.0, "min": 60.0, "h": U.HOUR, "1/s": 1.0, "1/h": 1.0 / U.HOUR, "per_h": 1.0 / U.HOUR,
    "per_s": 1.0, "m": 1.0, "cm": U.CM, "mm": U.MM, "mm/s": U.MM, "m/s": 1.0,
    "N": 1.0, "N/m": 1.0, "N s/m": 1.0, "kg/m3": 1.0, "g/cm3": 1000.0,
}
SUFFIX_UNITS = {"1": "1", "Pa": "Pa", "kPa": "kPa", "MPa": "MPa", "GPa": "GPa", "pct": "pct",
                "deg": "deg", "s": "s", "h": "h", "per_h": "1/h", "per_s": "1/s", "mm": "mm",
                "cm": "cm", "m": "m"}


class DatasetError(ValueError):
    """A dataset without units or provenance, or unreadable; names the file and the column."""


def to_si(value, unit: str):
    if unit not in UNIT_FACTORS:
        raise DatasetError(f"unknown unit {unit!r} (known: {', '.join(sorted(UNIT_FACTORS))})")
    return np.asarray(value, dtype=float) * UNIT_FACTORS[unit]


def from_si(value, unit: str):
    return np.asarray(value, dtype=float) / UNIT_FACTORS[unit]


def suffix_unit(column: str):
    """Unit from a column-name suffix: ``sigma_n_kPa`` -> kPa, ``share_1`` -> 1 (or None)."""
    for suf in sorted(SUFFIX_UNITS, key=len, reverse=True):
        if column.endswith("_" + suf):
            return SUFFIX_UNITS[suf]
    return None


def strip_unit(column: str) -> str:
    """Quantity name without its unit suffix: ``sigma_n_kPa`` -> ``sigma_n``."""
    for suf in sorted(SUFFIX_UNITS, key=len, reverse=True):
        if column.endswith("_" + suf):
            return column[: -len(suf) - 1]
    return column


@dataclass
class Dataset:
    path: Path
    raw: pd.DataFrame                 # as in the file (edge units)
    meta: dict
    units: dict                       # column -> edge unit (None for text columns)
    ambiguous: set = field(default_factory=set)

    def si(self, column: str) -> np.ndarray:
        """A numeric column converted to SI (NaN where empty)."""
        if column not in self.raw.columns:
            raise DatasetError(f"{self.path.name}: no column '{column}' "
                               f"(columns: {', '.join(self.raw.columns)})")
        unit = self.units.get(column)
        if unit is None:
            raise DatasetError(f"{self.path.name}: column '{column}' has no unit")
        vals = pd.to_numeric(self.raw[column], errors="coerce").to_numpy(dtype=float)
        return to_si(vals, unit)

    def status(self) -> np.ndarray:
        if "status" in self.raw.columns:
            return self.raw["status"].fillna("value").astype(str).to_numpy()
        return np.array(["value"] * len(self.raw))

    def provenance(self, row: int) -> dict:
        out = {}
        for k in PROVENANCE:
            if k in self.raw.columns and pd.notna(self.raw[k].iloc[row]):
                out[k] = str(self.raw[k].iloc[row])
            else:
                out[k] = self.meta.get(k)
        return out

    def __len__(self):
        return len(self.raw)


def load_dataset(path) -> Dataset:
    """Read a dataset and check units and provenance; raises :class:`DatasetError`."""
    path = Path(path)
    if not path.exists():
        raise DatasetError(f"dataset {path} not found")
    try:
        raw = pd.read_csv(path, comment=None, skipinitialspace=True)
    except Exception as exc:  # pandas raises several types
        raise DatasetError(f"{path}: unreadable CSV: {exc}") from exc
    meta_path = path.with_name(path.stem + ".meta.json")
    meta = {}
    if meta_path.exists():
        try:
            meta = json.loads(meta_path.read_text())
        except json.JSONDecodeError as exc:
            raise DatasetError(f"{meta_path}: invalid JSON: {exc}") from exc
    colmeta = meta.get("columns", {})
    units, ambiguous = {}, set()
    long = "value" in raw.columns and "unit" in raw.columns
    for col in raw.columns:
        if col in TEXT_COLUMNS:
            units[col] = None
            continue
        cm = colmeta.get(col, {})
        if "unit" in cm:
            u = cm["unit"]
        else:
            u = suffix_unit(col)
            if u is None and pd.api.types.is_numeric_dtype(raw[col]) and not long:
                raise DatasetError(f"{path.name}: column '{col}' has no unit (add a suffix like "
                                   f"'_kPa' or columns.{col}.unit in {meta_path.name})")
        if u is not None and u not in UNIT_FACTORS:
            raise DatasetError(f"{path.name}: column '{col}': unknown unit {u!r}")
        units[col] = u
        if cm.get("ambiguous"):
            ambiguous.add(col)
    if long:
        for i, u in enumerate(raw["unit"]):
            if pd.isna(u) or str(u) not in UNIT_FACTORS:
                raise DatasetError(f"{path.name}: row {i + 2}: unit {u!r} missing or unknown")
    for k in PROVENANCE:
        if k in raw.columns:
            bad = raw[k].isna()
            if bad.any() and not meta.get(k):
                raise DatasetError(f"{path.name}: provenance column '{k}' empty in row "
                                   f"{int(np.nonzero(bad.to_numpy())[0][0]) + 2}")
        elif not meta.get(k):
            raise DatasetError(f"{path.name}: no provenance '{k}' (a '{k}' column or "
                               f"\"{k}\" in {meta_path.name})")
    kinds = raw["kind"].dropna().unique() if "kind" in raw.columns else [meta.get("kind")]
    for kd in kinds:
        if kd not in KINDS:
            raise DatasetError(f"{path.name}: kind {kd!r} is not one of {KINDS}")
    return Dataset(path=path, raw=raw, meta=meta, units=units, ambiguous=ambiguous)
