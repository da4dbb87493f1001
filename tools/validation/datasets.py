"""Measured datasets: CSV + ``<name>.meta.json`` sidecar, converted to SI on load.

A dataset is a CSV file whose numeric columns carry their unit, either in the sidecar
(``columns.<name>.unit``) or as the column-name suffix (``sigma_n_kPa``, ``strain_1``), and whose
rows carry provenance: columns ``seed``, ``source``, ``kind`` (or the same keys as file-wide
defaults in the sidecar). "Long" datasets have columns ``quantity|parameter, value, unit``.
Empty cells are missing values; a ``status`` column may say ``withheld`` (blind test: never
recovered) or ``missing`` (only in a figure). See validation/README.md.

Checked on load, before any simulation, each error naming the file, the row (as a spreadsheet
shows it: the header is row 1) and the column:

* a sidecar unit that contradicts the unit of the column-name suffix (``tau_kPa`` declared
  ``"unit": "MPa"``): neither may silently win;
* a cell of a numeric column that is not a finite number (``"12,5"``, ``"~4"``, ``inf``): empty
  cells are missing values, nothing else is coerced to NaN;
* a negative stress (a column or long-format row in Pa/kPa/MPa/GPa): compression is positive in
  every dataset of the project; a column that is signed by nature says ``"signed": true`` in its
  sidecar entry;
* a curve (sidecar ``"curves": {"abscissa": <column>, "by": [<columns>]}``: one curve per
  combination of the ``by`` columns, e.g. q and eps_v vs eps_a per sigma_3) whose abscissa is not
  strictly monotonic within a curve.

For the case file: :meth:`Dataset.rows_with` selects rows by value and refuses a value that no
row has (a held-out value absent from the data must not silently leave every row in
calibration); :func:`check_noise` refuses a negative or non-finite noise.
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
STRESS_UNITS = ("Pa", "kPa", "MPa", "GPa")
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

    def rows_with(self, column: str, values, where: str = "") -> np.ndarray:
        """Bool mask of the rows whose ``column`` equals one of ``values`` (in the file's unit).

        Every value must match at least one row: a value absent from the data is an error naming
        the file, the column and the value (with the rows' values), never an empty selection."""
        pre = f"{where}: " if where else ""
        if column not in self.raw.columns:
            raise DatasetError(f"{pre}{self.path.name}: no column '{column}' "
                               f"(columns: {', '.join(self.raw.columns)})")
        vals = np.atleast_1d(np.asarray(values, dtype=object))
        if vals.size == 0:
            raise DatasetError(f"{pre}{self.path.name}: column '{column}': no values to select")
        numeric = self.units.get(column) is not None
        if numeric:
            try:
                vals = vals.astype(float)
            except (TypeError, ValueError) as exc:
                raise DatasetError(f"{pre}{self.path.name}: column '{column}' is numeric, "
                                   f"selection values {list(values)!r} are not") from exc
            colv = pd.to_numeric(self.raw[column], errors="coerce").to_numpy(dtype=float)
        else:
            vals = vals.astype(str)
            colv = self.raw[column].astype(str).str.strip().to_numpy()
        mask = np.zeros(len(self.raw), dtype=bool)
        for v in vals:
            hit = colv == v
            if not hit.any():
                present = sorted(set(colv[~pd.isna(colv)].tolist())) if numeric else sorted(set(colv))
                raise DatasetError(f"{pre}{self.path.name}: column '{column}': no row has the value "
                                   f"{v!r} (values in rows 2-{len(self.raw) + 1}: {present})")
            mask |= hit
        return mask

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
        # only an empty cell is a missing value: 'NA', 'n/a', 'nan', 'null' stay text (and are
        # then refused in a numeric column) instead of pandas' silent NaN
        raw = pd.read_csv(path, comment=None, skipinitialspace=True,
                          keep_default_na=False, na_values=[""])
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
            su = suffix_unit(col)
            if (su is not None and u in UNIT_FACTORS
                    and not np.isclose(UNIT_FACTORS[u], UNIT_FACTORS[su], rtol=1e-12, atol=0.0)):
                raise DatasetError(f"{path.name}: row 1 (header), column '{col}': the name says "
                                   f"unit {su!r}, {meta_path.name} says columns.{col}.unit = {u!r}; "
                                   "rename the column or correct the sidecar")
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
    _check_values(path, raw, units, colmeta, long)
    _check_curves(path, meta_path.name, raw, meta.get("curves"))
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


def _row(i: int) -> int:
    return int(i) + 2          # header is row 1


def _numeric_cells(path, raw, col):
    """Column as floats; empty cells NaN; any other non-number an error naming row and column."""
    ser = raw[col]
    vals = pd.to_numeric(ser, errors="coerce").to_numpy(dtype=float)
    bad = (np.isnan(vals) & ser.notna().to_numpy()) | np.isinf(vals)
    if bad.any():
        i = int(np.nonzero(bad)[0][0])
        raise DatasetError(f"{path.name}: row {_row(i)}, column '{col}': '{ser.iloc[i]}' is not a "
                           f"finite number (leave the cell empty for a missing value)")
    return vals


def _check_values(path, raw, units, colmeta, long):
    if long:
        cols = ["value"]
    else:
        cols = [c for c, u in units.items() if u is not None]
    for col in cols:
        vals = _numeric_cells(path, raw, col)
        if colmeta.get(col, {}).get("signed"):
            continue
        if long:
            stress = raw["unit"].astype(str).isin(STRESS_UNITS).to_numpy()
        else:
            stress = np.full(len(raw), units[col] in STRESS_UNITS)
        neg = stress & (vals < 0)
        if neg.any():
            i = int(np.nonzero(neg)[0][0])
            unit = raw["unit"].iloc[i] if long else units[col]
            raise DatasetError(f"{path.name}: row {_row(i)}, column '{col}': negative stress "
                               f"{raw[col].iloc[i]} {unit} (compression is positive; a signed "
                               f"column says \"signed\": true in columns.{col})")


def _check_curves(path, meta_name, raw, curves):
    """One curve per combination of the ``by`` columns: abscissa strictly monotonic in each."""
    if curves is None:
        return
    if not isinstance(curves, dict) or "abscissa" not in curves:
        raise DatasetError(f"{meta_name}: 'curves' must be a table with 'abscissa' "
                           "(and optionally 'by': the columns that tell the curves apart)")
    x = curves["abscissa"]
    by = curves.get("by", [])
    by = [by] if isinstance(by, str) else list(by)
    for c in [x, *by]:
        if c not in raw.columns:
            raise DatasetError(f"{meta_name}: curves: no column '{c}' in {path.name} "
                               f"(columns: {', '.join(raw.columns)})")
    xv = _numeric_cells(path, raw, x)
    groups = raw.groupby(by, sort=False, dropna=False).indices if by else {(): np.arange(len(raw))}
    for key, idx in groups.items():
        idx = np.sort(np.asarray(idx))
        idx = idx[~np.isnan(xv[idx])]
        if len(idx) < 2:
            continue
        d = np.diff(xv[idx])
        sign = np.sign(d[np.nonzero(d)[0][0]]) if np.any(d != 0) else 0.0
        bad = np.nonzero(d * sign <= 0)[0] if sign != 0 else np.array([0])
        if len(bad):
            j = idx[bad[0] + 1]
            label = ", ".join(f"{b} = {v}" for b, v in zip(by, np.atleast_1d(key))) if by else "the file"
            raise DatasetError(f"{path.name}: row {_row(j)}, column '{x}': abscissa {raw[x].iloc[j]} "
                               f"after {raw[x].iloc[idx[bad[0]]]} (row {_row(idx[bad[0]])}) is not "
                               f"strictly monotonic within the curve of {label}")


def check_noise(where: str, noise_rel=None, noise_abs=None):
    """A case's measurement noise: finite and >= 0 (a negative sigma would square to a valid
    variance and hide the typo). ``where`` names the case file and field."""
    for name, v in (("noise_rel", noise_rel), ("noise_abs", noise_abs)):
        if v is None:
            continue
        try:
            f = float(v)
        except (TypeError, ValueError) as exc:
            raise DatasetError(f"{where}.{name}: {v!r} is not a number") from exc
        if not np.isfinite(f) or f < 0:
            raise DatasetError(f"{where}.{name}: {v!r} must be a finite number >= 0")
