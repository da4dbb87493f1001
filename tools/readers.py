"""Readers for LIGGGHTS output files, returning pandas objects.

Units: LIGGGHTS decks of this project run with ``units si``, so every number read here is
SI (m, s, kg, N, Pa, m/s, N m).  The readers do not convert anything; they only name
and type the columns.

Formats
-------
* ``dump custom`` per-atom text dumps          -> :func:`read_atom_dump` / :class:`AtomDump`
* ``dump local`` of ``compute pair/gran/local`` -> :func:`read_pair_local` / :class:`LocalDump`
  (and of ``compute wall/gran/local``          -> :func:`read_wall_local`)
* thermo blocks of ``log.liggghts``            -> :func:`read_thermo`
* ``fix print ... file F`` output               -> :func:`read_print` (columns by the title line)
* ``print ... file X.summary`` key/value lines   -> :func:`read_summary`
* ``<phase> key value key value ...`` lines     -> :func:`read_kv_lines` (prep.txt of the aggregate decks)
* crack log of ``fix parallel/bond``            -> :func:`read_cracks`
* legacy VTK of ``fix membrane/flexible``       -> :func:`read_membrane_vtk`

Every reader raises :class:`ReaderError` (a ``ValueError``) naming the file and the problem
for missing files and malformed content.

Per-atom dumps and MDAnalysis
-----------------------------
The per-atom values are read by MDAnalysis' ``LAMMPS.DumpReader`` (``additional_columns``).
What MDAnalysis 2.8 does with a dump, checked in ``tests/test_readers.py``:

* ``ts.positions`` are float32 and **shifted by the box lower corner** (``x - xlo``);
  for scaled columns (``xs ys zs``) MDAnalysis 2.8 subtracts ``xlo`` once more after
  unscaling (``xs*Lx - xlo``), so ``ts.positions`` are wrong by ``xlo`` there.  The box
  lower corner itself is not kept anywhere (``ts.dimensions`` holds only lengths/angles).
* rows are sorted by atom ``id`` (positions and additional columns alike).
* every column named explicitly in ``additional_columns`` (also ``x``, ``vx`` ...) is
  returned unshifted, as float64, in ``ts.data``.

So :class:`AtomDump` asks MDAnalysis for *all* columns as ``additional_columns`` and never
uses ``ts.positions``; the box bounds (including the lower corner) come from the frame
headers, which this module scans once (byte offsets, timestep, atom count, box bounds,
column names: the header only).  Real coordinates ``x y z`` are then ``x`` as written, or
``xlo + xs*Lx (+ ys*xy + zs*xz)`` for scaled dumps, or ``xu`` for unwrapped ones.

MDAnalysis' reader cannot read three kinds of dump that DEM runs produce: a changing
number of atoms between frames (particle insertion, deletion: MDAnalysis raises or, worse,
computes wrong frame offsets because it assumes ``n_atoms + 9`` lines per frame), an
``ITEM: LABEL`` header line, and dumps without an ``id`` column (it sorts by a zero array).
For those, and only those, the numeric block of each frame is read by
``pandas.read_csv`` starting at the byte offset found by the header scan
(``engine='pandas'``); the header scan is shared, so both engines give the same frames
(a test checks that on a constant-N file).

Precision note: LIGGGHTS writes dump values with ``%g`` (6 significant digits) and box
bounds always with ``%g``; for overlaps of micrometres use ``dump_modify ID format ...``
with ``%.10g`` or better for the coordinate columns.
"""
from __future__ import annotations

import io
import re
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterator, NamedTuple, Sequence

import numpy as np
import pandas as pd

__all__ = [
    "ReaderError", "Box", "FrameHeader", "AtomFrame", "LocalFrame", "AtomDump", "LocalDump",
    "read_atom_dump", "iter_atom_dump", "universe", "pair_local_columns", "read_pair_local",
    "read_wall_local", "read_thermo", "read_print", "scan_dump_headers",
]


class ReaderError(ValueError):
    """A file is missing or its content is not what the reader expects (message names the file)."""


def _existing(path) -> Path:
    p = Path(path)
    if not p.is_file():
        raise ReaderError(f"{p}: file not found")
    return p


# ----------------------------------------------------------------------------------------
# dump headers (shared by dump custom and dump local)
# ----------------------------------------------------------------------------------------

class Box(NamedTuple):
    """Simulation box of one dump frame, SI (m).

    ``lo``/``hi``: the box corners (for triclinic boxes the corners of the parallelepiped's
    orthogonal parent, i.e. LAMMPS' xlo..zhi, not the bounding box written in the file);
    ``tilt``: (xy, xz, yz) or ``None`` for orthogonal boxes; ``boundary``: the boundary
    flags as written (e.g. ``('ff', 'ff', 'fm')``, ``('pp', 'pp', 'pp')``).
    """
    lo: np.ndarray
    hi: np.ndarray
    tilt: np.ndarray | None
    boundary: tuple

    @property
    def lengths(self) -> np.ndarray:
        """Edge lengths (m)."""
        return self.hi - self.lo

    @property
    def volume(self) -> float:
        """Box volume (m^3); tilt does not change it."""
        return float(np.prod(self.hi - self.lo))

    @property
    def triclinic(self) -> bool:
        return self.tilt is not None


@dataclass
class FrameHeader:
    """Header of one frame of a LAMMPS/LIGGGHTS text dump (``dump custom`` or ``dump local``)."""
    index: int
    timestep: int
    n: int                  # NUMBER OF ATOMS / ENTRIES
    box: Box
    columns: list           # names after 'ITEM: ATOMS' / 'ITEM: ENTRIES'
    data_offset: int        # byte offset of the first data line
    label: str | None = None   # the 'ITEM: LABEL' line of dump custom, if any
    header_lines: int = 9


def _decode(line: bytes) -> str:
    return line.decode("utf-8", errors="replace").rstrip("\r\n")


def scan_dump_headers(path, item: str | None = None) -> list[FrameHeader]:
    """Scan a text dump once and return the header of every frame (no data is parsed).

    ``item`` is the word after ``ITEM: NUMBER OF`` (``'ATOMS'`` for dump custom,
    ``'ENTRIES'`` or the ``dump_modify label`` for dump local); ``None`` accepts any.
    A truncated last frame (a run killed while writing) raises :class:`ReaderError`.
    """
    p = _existing(path)
    headers: list[FrameHeader] = []
    with open(p, "rb") as f:
        lineno = 0

        def nextline(what):
            nonlocal lineno
            raw = f.readline()
            lineno += 1
            if not raw:
                raise ReaderError(f"{p}: unexpected end of file at line {lineno} (expected {what})")
            return _decode(raw)

        while True:
            raw = f.readline()
            if not raw:
                break
            lineno += 1
            line = _decode(raw)
            if not line.strip():
                continue
            if not line.startswith("ITEM: TIMESTEP"):
                raise ReaderError(f"{p}: line {lineno}: expected 'ITEM: TIMESTEP', got {line[:60]!r}")
            try:
                timestep = int(nextline("a timestep").split()[0])
            except (ValueError, IndexError):
                raise ReaderError(f"{p}: line {lineno}: timestep is not an integer") from None
            nhead = 2
            label = None
            line = nextline("ITEM: NUMBER OF ...")
            nhead += 1
            if line.startswith("ITEM: LABEL"):
                label = nextline("a label")
                line = nextline("ITEM: NUMBER OF ...")
                nhead += 2
            if not line.startswith("ITEM: NUMBER OF"):
                raise ReaderError(f"{p}: line {lineno}: expected 'ITEM: NUMBER OF ...', got {line[:60]!r}")
            what = line[len("ITEM: NUMBER OF"):].strip()
            if item is not None and what != item:
                raise ReaderError(f"{p}: line {lineno}: 'ITEM: NUMBER OF {what}' but a dump of "
                                  f"{item} was expected (wrong reader for this file?)")
            try:
                n = int(nextline("a count").split()[0])
            except (ValueError, IndexError):
                raise ReaderError(f"{p}: line {lineno}: count is not an integer") from None
            line = nextline("ITEM: BOX BOUNDS")
            if not line.startswith("ITEM: BOX BOUNDS"):
                raise ReaderError(f"{p}: line {lineno}: expected 'ITEM: BOX BOUNDS', got {line[:60]!r}")
            btoks = line.split()[3:]
            triclinic = btoks[:3] == ["xy", "xz", "yz"]
            boundary = tuple(btoks[3:] if triclinic else btoks)
            rows = []
            for _ in range(3):
                try:
                    rows.append([float(t) for t in nextline("box bounds").split()])
                except ValueError:
                    raise ReaderError(f"{p}: line {lineno}: box bounds are not numbers") from None
            if any(len(r) != (3 if triclinic else 2) for r in rows):
                raise ReaderError(f"{p}: line {lineno}: box bounds have the wrong number of values")
            b = np.array(rows)
            if triclinic:
                xy, xz, yz = b[0, 2], b[1, 2], b[2, 2]
                lo = np.array([b[0, 0] - min(0.0, xy, xz, xy + xz), b[1, 0] - min(0.0, yz), b[2, 0]])
                hi = np.array([b[0, 1] - max(0.0, xy, xz, xy + xz), b[1, 1] - max(0.0, yz), b[2, 1]])
                box = Box(lo, hi, np.array([xy, xz, yz]), boundary)
            else:
                box = Box(b[:, 0].copy(), b[:, 1].copy(), None, boundary)
            line = nextline(f"ITEM: {what} ...")
            prefix = f"ITEM: {what}"
            if not line.startswith(prefix):
                raise ReaderError(f"{p}: line {lineno}: expected {prefix!r} column line, got {line[:60]!r}")
            columns = line[len(prefix):].split()
            nhead += 6
            offset = f.tell()
            skipped = 0
            for skipped in range(1, n + 1):
                if not f.readline():
                    raise ReaderError(f"{p}: frame at timestep {timestep} is truncated: "
                                      f"{skipped - 1} of {n} data lines present")
            lineno += n
            headers.append(FrameHeader(len(headers), timestep, n, box, columns, offset, label, nhead))
    if not headers:
        raise ReaderError(f"{p}: no dump frames found (empty file?)")
    return headers


def _read_block(path: Path, h: FrameHeader) -> pd.DataFrame:
    """The numeric block of one frame as float64 DataFrame (pandas.read_csv from the byte offset)."""
    if h.n == 0:
        return pd.DataFrame({c: np.zeros(0) for c in h.columns})
    with open(path, "rb") as f:
        f.seek(h.data_offset)
        try:
            df = pd.read_csv(f, sep=r"\s+", header=None, nrows=h.n, names=h.columns,
                             dtype=np.float64, engine="c")
        except (ValueError, pd.errors.ParserError) as exc:
            raise ReaderError(f"{path}: frame at timestep {h.timestep}: malformed data ({exc})") from None
    if len(df) != h.n or df.isna().any().any():
        raise ReaderError(f"{path}: frame at timestep {h.timestep}: expected {h.n} rows of "
                          f"{len(h.columns)} numbers")
    return df


_INT_COLUMNS = {"id", "type", "mol", "proc", "procp1", "ix", "iy", "iz",
                "id1", "id2", "periodic", "mesh_id", "tri_id", "ms_id1", "ms_id2"}


def _intify(df: pd.DataFrame, path, timestep) -> pd.DataFrame:
    for c in df.columns:
        if c in _INT_COLUMNS:
            v = df[c].to_numpy()
            if len(v) and not np.all(np.isfinite(v) & (v == np.round(v))):
                raise ReaderError(f"{path}: timestep {timestep}: column {c!r} holds non-integers")
            df[c] = v.astype(np.int64)
    return df


# ----------------------------------------------------------------------------------------
# per-atom dumps
# ----------------------------------------------------------------------------------------

class AtomFrame(NamedTuple):
    """One frame of a per-atom dump.

    ``frame``: 0-based frame index; ``timestep``: LIGGGHTS step; ``time``: ``timestep*dt``
    in s (NaN when the dump was opened without ``dt``); ``box``: :class:`Box`;
    ``atoms``: DataFrame with the dump columns (SI), sorted by ``id``, RangeIndex; integer
    columns (id, type, ix...) as int64, others float64; ``x y z`` always present (derived
    from scaled/unwrapped columns when the dump has no ``x y z``).
    """
    frame: int
    timestep: int
    time: float
    box: Box
    atoms: pd.DataFrame


_COORD_SETS = (("x", "y", "z"), ("xs", "ys", "zs"), ("xu", "yu", "zu"), ("xsu", "ysu", "zsu"))


def _add_real_coords(df: pd.DataFrame, box: Box) -> pd.DataFrame:
    cols = set(df.columns)
    if {"x", "y", "z"} <= cols:
        return df
    if {"xs", "ys", "zs"} <= cols or {"xsu", "ysu", "zsu"} <= cols:
        sx, sy, sz = ("xs", "ys", "zs") if "xs" in cols else ("xsu", "ysu", "zsu")
        L = box.lengths
        xy, xz, yz = box.tilt if box.tilt is not None else (0.0, 0.0, 0.0)
        s1, s2, s3 = df[sx].to_numpy(), df[sy].to_numpy(), df[sz].to_numpy()
        df["x"] = box.lo[0] + s1 * L[0] + s2 * xy + s3 * xz
        df["y"] = box.lo[1] + s2 * L[1] + s3 * yz
        df["z"] = box.lo[2] + s3 * L[2]
    elif {"xu", "yu", "zu"} <= cols:
        df["x"], df["y"], df["z"] = df["xu"], df["yu"], df["zu"]
    return df


class _FrameSequence:
    """Lazy sequence of frames (what AnalysisBase gets from ``trajectory[slicer]``)."""

    def __init__(self, dump, indices):
        self._dump = dump
        self._indices = [int(i) for i in indices]

    def __len__(self):
        return len(self._indices)

    def __iter__(self):
        for i in self._indices:
            yield self._dump[i]

    def __getitem__(self, k):
        return self._dump[self._indices[k]]


class _DumpBase:
    """Frame bookkeeping shared by :class:`AtomDump` and :class:`LocalDump`."""

    headers: list

    def __len__(self):
        return len(self.headers)

    @property
    def n_frames(self) -> int:
        return len(self.headers)

    @property
    def timesteps(self) -> np.ndarray:
        return np.array([h.timestep for h in self.headers], dtype=np.int64)

    @property
    def boxes(self) -> pd.DataFrame:
        """Box bounds per frame (m): index timestep, columns xlo xhi ylo yhi zlo zhi xy xz yz."""
        rows = []
        for h in self.headers:
            t = h.box.tilt if h.box.tilt is not None else (0.0, 0.0, 0.0)
            rows.append([h.box.lo[0], h.box.hi[0], h.box.lo[1], h.box.hi[1], h.box.lo[2],
                         h.box.hi[2], *t])
        return pd.DataFrame(rows, columns=["xlo", "xhi", "ylo", "yhi", "zlo", "zhi", "xy", "xz", "yz"],
                            index=pd.Index(self.timesteps, name="timestep"))

    def frame_index(self, timestep: int) -> int:
        """Index of the frame written at ``timestep`` (ReaderError when there is none)."""
        if not hasattr(self, "_by_step"):
            self._by_step = {h.timestep: h.index for h in self.headers}
        try:
            return self._by_step[int(timestep)]
        except KeyError:
            raise ReaderError(f"{self.path}: no frame at timestep {timestep}") from None

    def check_slice_indices(self, start, stop, step):
        """Same contract as MDAnalysis' ``ReaderBase.check_slice_indices``."""
        for name, v in (("start", start), ("stop", stop), ("step", step)):
            if v is not None and not isinstance(v, (int, np.integer)):
                raise TypeError(f"{name} is not an integer")
        if step == 0:
            raise ValueError("Step size is zero")
        return slice(start, stop, step).indices(len(self))

    def __getitem__(self, key):
        if isinstance(key, (int, np.integer)):
            i = int(key)
            if i < 0:
                i += len(self)
            if not 0 <= i < len(self):
                raise IndexError(f"frame {key} out of range ({len(self)} frames)")
            return self._frame(i)
        if isinstance(key, slice):
            return _FrameSequence(self, range(*key.indices(len(self))))
        arr = np.asarray(key)
        if arr.dtype == bool:
            arr = np.nonzero(arr)[0]
        return _FrameSequence(self, arr)

    def __iter__(self):
        for i in range(len(self)):
            yield self._frame(i)

    def to_dataframe(self) -> pd.DataFrame:
        """All frames in one long DataFrame, first column ``timestep``."""
        parts = []
        for fr in self:
            d = self._table(fr).copy()
            d.insert(0, "timestep", fr.timestep)
            parts.append(d)
        return pd.concat(parts, ignore_index=True)


class AtomDump(_DumpBase):
    """A LIGGGHTS ``dump custom`` text file: an iterable, indexable sequence of :class:`AtomFrame`.

    Parameters
    ----------
    path : dump file.
    columns : keep only these columns (``id`` and ``x y z`` are always kept); a name that
        is not in the dump raises :class:`ReaderError`.
    dt : time step (s), only used for ``AtomFrame.time``.
    engine : ``'auto'`` (MDAnalysis when it can read the file, see module doc),
        ``'mdanalysis'`` (error if it cannot), ``'pandas'``.

    The object also quacks like an MDAnalysis trajectory for
    :class:`tools.analysis.base.DumpAnalysis` (``check_slice_indices``, slicing,
    frames with ``.frame``/``.time``).
    """

    def __init__(self, path, columns: Sequence[str] | None = None, dt: float | None = None,
                 engine: str = "auto"):
        self.path = _existing(path)
        self.headers = scan_dump_headers(self.path, item="ATOMS")
        self.dt = dt
        cols0 = self.headers[0].columns
        if columns is not None:
            missing = [c for c in columns if c not in cols0]
            if missing:
                raise ReaderError(f"{self.path}: columns {missing} not in the dump (it has {cols0})")
        self.columns = None if columns is None else list(columns)
        self.mdanalysis_problem = self._mda_problem()
        if engine == "auto":
            engine = "pandas" if self.mdanalysis_problem else "mdanalysis"
        elif engine == "mdanalysis" and self.mdanalysis_problem:
            raise ReaderError(f"{self.path}: MDAnalysis cannot read this dump: {self.mdanalysis_problem}")
        elif engine not in ("mdanalysis", "pandas"):
            raise ValueError(f"engine must be 'auto', 'mdanalysis' or 'pandas', not {engine!r}")
        self.engine = engine
        self._reader = None

    def _mda_problem(self) -> str | None:
        h0 = self.headers[0]
        if any(h.n != h0.n for h in self.headers):
            return "the number of atoms changes between frames"
        if any(h.columns != h0.columns for h in self.headers):
            return "the columns change between frames"
        if any(h.label is not None for h in self.headers):
            return "the frames have an 'ITEM: LABEL' header line"
        if "id" not in h0.columns:
            return "there is no 'id' column"
        if not any(set(s) <= set(h0.columns) for s in _COORD_SETS):
            return "there are no coordinate columns"
        if h0.n == 0:
            return "the frames hold no atoms"
        return None

    # -- MDAnalysis engine --
    def _mda_reader(self):
        if self._reader is None:
            from MDAnalysis.coordinates.LAMMPS import DumpReader
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                # dt=1.0 only silences "no dt information"; times come from AtomDump.dt
                self._reader = DumpReader(str(self.path), dt=1.0,
                                          additional_columns=list(self.headers[0].columns))
            if self._reader.n_frames != len(self.headers):
                raise ReaderError(f"{self.path}: MDAnalysis sees {self._reader.n_frames} frames, "
                                  f"the header scan {len(self.headers)}")
        return self._reader

    def _frame(self, i: int) -> AtomFrame:
        h = self.headers[i]
        if self.engine == "mdanalysis":
            ts = self._mda_reader()[i]
            if int(ts.data["step"]) != h.timestep:
                raise ReaderError(f"{self.path}: frame {i}: MDAnalysis timestep {ts.data['step']} "
                                  f"!= header {h.timestep}")
            df = pd.DataFrame({c: np.asarray(ts.data[c], dtype=np.float64) for c in h.columns})
        else:
            df = _read_block(self.path, h)
            if "id" in df.columns:
                df = df.sort_values("id", kind="stable").reset_index(drop=True)
        df = _intify(df, self.path, h.timestep)
        df = _add_real_coords(df, h.box)
        if self.columns is not None:
            keep = list(dict.fromkeys(["id"] * ("id" in df.columns) + self.columns
                                      + [c for c in ("x", "y", "z") if c in df.columns]))
            df = df[keep]
        time = h.timestep * self.dt if self.dt is not None else float("nan")
        return AtomFrame(i, h.timestep, time, h.box, df)

    @staticmethod
    def _table(fr):
        return fr.atoms

    def universe(self, **kwargs):
        """An MDAnalysis Universe of this dump (see :func:`universe`)."""
        return universe(self.path, **kwargs)

    def close(self):
        if self._reader is not None:
            self._reader.close()
            self._reader = None


def read_atom_dump(path, columns: Sequence[str] | None = None, dt: float | None = None,
                   engine: str = "auto") -> AtomDump:
    """Open a LIGGGHTS ``dump custom`` file; see :class:`AtomDump`.

    ``for fr in read_atom_dump(p): fr.timestep, fr.box.lo, fr.atoms['radius']`` iterates the
    frames; ``read_atom_dump(p).to_dataframe()`` gives one long table (column ``timestep``
    first) and ``.boxes`` the box bounds per timestep.
    """
    return AtomDump(path, columns=columns, dt=dt, engine=engine)


def iter_atom_dump(path, columns: Sequence[str] | None = None, dt: float | None = None
                   ) -> Iterator[AtomFrame]:
    """Iterate the frames of a per-atom dump: yields :class:`AtomFrame`."""
    yield from AtomDump(path, columns=columns, dt=dt)


def universe(path, **kwargs):
    """``MDAnalysis.Universe(path, format='LAMMPSDUMP', additional_columns=<all columns>)``.

    For MDAnalysis-native analyses.  Caveats (MDAnalysis 2.8, tested): ``atoms.positions``
    are float32 and equal ``x - xlo`` (box lower corner subtracted; with scaled columns
    ``xs*Lx - xlo``); every dump column is in ``ts.data[name]`` as float64, sorted by id,
    unshifted; masses are set to 1.0 (use ``ts.data['mass']`` if dumped).  Needs ``id`` and
    ``type`` columns and a constant atom count; raises :class:`ReaderError` otherwise.
    """
    import MDAnalysis as mda
    headers = scan_dump_headers(path, item="ATOMS")
    h0 = headers[0]
    if any(h.n != h0.n for h in headers) or any(h.label is not None for h in headers):
        raise ReaderError(f"{path}: MDAnalysis cannot read a dump whose atom count changes "
                          "or that has ITEM: LABEL lines; use read_atom_dump()")
    if not {"id", "type"} <= set(h0.columns):
        raise ReaderError(f"{path}: an MDAnalysis Universe needs 'id' and 'type' columns")
    kwargs.setdefault("additional_columns", list(h0.columns))
    kwargs.setdefault("dt", 1.0)            # MDAnalysis time unit is ps; we do not use it
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")     # "Guessed all Masses to 1.0"
        return mda.Universe(str(path), format="LAMMPSDUMP", **kwargs)


# ----------------------------------------------------------------------------------------
# dump local of compute pair/gran/local and wall/gran/local
# ----------------------------------------------------------------------------------------

# (keyword, pair column names, wall column names), in the order in which
# ComputePairGranLocal::add_pair / add_wall_2 write them (LIGGGHTS 3.8.0
# src/compute_pair_gran_local.cpp).  The order is fixed by the source, not by the order of
# the keywords in the deck; heatFlux is always the last value (add_heat writes
# array[.][nvalues-1]); the manual's order (heatFlux before contactPoint) is not what the
# code does.
_CPGL_LAYOUT = (
    ("pos", ["x1", "y1", "z1", "x2", "y2", "z2"], ["xc", "yc", "zc", "x", "y", "z"]),
    ("vel", ["vx1", "vy1", "vz1", "vx2", "vy2", "vz2"], ["vwx", "vwy", "vwz", "vx", "vy", "vz"]),
    ("id", ["id1", "id2", "periodic"], ["mesh_id", "tri_id", "id"]),
    ("force", ["fx", "fy", "fz"], None),
    ("force_normal", ["fnx", "fny", "fnz"], None),
    ("force_tangential", ["ftx", "fty", "ftz"], None),
    ("torque", ["tqx", "tqy", "tqz"], None),
    ("torque_normal", ["tqnx", "tqny", "tqnz"], None),
    ("torque_tangential", ["tqtx", "tqty", "tqtz"], None),
    ("history", None, None),
    ("contactArea", ["contact_area"], None),
    ("delta", ["delta"], None),
    ("contactPoint", ["cpx", "cpy", "cpz"], None),
    ("ms_id", ["ms_id1", "ms_id2"], ["ms_id_wall", "ms_id"]),
    ("heatFlux", ["heat_flux"], None),
)
_CPGL_KEYWORDS = [k for k, _, _ in _CPGL_LAYOUT]
# what the compute writes when the deck gives no keyword
_CPGL_DEFAULT = ("pos", "vel", "id", "force", "torque", "history", "contactArea")


def pair_local_columns(keywords: Sequence[str] | None = None, n_history: int = 3,
                       wall: bool = False) -> list[str]:
    """Column names, in file order, of ``compute pair/gran/local`` (or ``wall/gran/local``).

    ``keywords``: the keywords of the compute command in the deck (any order; ``None`` or
    ``()`` = the compute's default set pos vel id force torque history contactArea);
    ``n_history``: number of history values (3 shear values for ``hertz tangential
    history``), named ``h1..hN``.

    Pair names (SI): x1 y1 z1 x2 y2 z2 (m) | vx1 .. vz2 (m/s) | id1 id2 periodic |
    fx fy fz, fnx.., ftx.. (N, force on particle 1) | tqx.., tqnx.., tqtx.. (torque, N m,
    "divided by diameter" per the manual, raw value as written) | h1..hN | contact_area (m^2)
    | delta (overlap, m) | cpx cpy cpz (m) | ms_id1 ms_id2 | heat_flux (W).
    Wall names: pos -> xc yc zc (contact point) x y z (particle); vel -> vwx vwy vwz (wall)
    vx vy vz (particle); id -> mesh_id tri_id id (particle id); ms_id -> ms_id_wall ms_id;
    delta = radius - distance to the wall (m); the rest as for pairs.
    """
    kws = list(keywords) if keywords else list(_CPGL_DEFAULT)
    return _layout(kws, n_history, wall)


def _layout(kws, n_history, wall):
    bad = [k for k in kws if k not in _CPGL_KEYWORDS]
    if bad:
        raise ValueError(f"unknown pair/gran/local keywords {bad}; known: {_CPGL_KEYWORDS}")
    names: list[str] = []
    for key, pair_names, wall_names in _CPGL_LAYOUT:
        if key not in kws:
            continue
        if key == "history":
            names += [f"h{i + 1}" for i in range(n_history)]
        else:
            names += (wall_names or pair_names) if wall else pair_names
    return names


class LocalFrame(NamedTuple):
    """One frame of a ``dump local``: ``entries`` holds one row per contact (SI)."""
    frame: int
    timestep: int
    time: float
    box: Box
    entries: pd.DataFrame


_CREF = re.compile(r"^c_([^\[\]]+)(?:\[(\d+)\])?$")


class LocalDump(_DumpBase):
    """A ``dump local`` file, typically of ``compute pair/gran/local`` (see :func:`read_pair_local`)."""

    def __init__(self, path, keywords=None, n_history=None, wall=False, compute_id=None,
                 dt=None, names=None):
        self.path = _existing(path)
        self.headers = scan_dump_headers(self.path, item=None)
        self.dt = dt
        self.wall = wall
        h0 = self.headers[0]
        if any(h.columns != h0.columns for h in self.headers):
            raise ReaderError(f"{self.path}: the ENTRIES columns change between frames")
        self.raw_columns = list(h0.columns)
        if names is not None:
            if len(names) != len(self.raw_columns):
                raise ReaderError(f"{self.path}: {len(names)} names given for "
                                  f"{len(self.raw_columns)} columns")
            self.columns = list(names)
        elif keywords is None and n_history is None and compute_id is None:
            self.columns = list(self.raw_columns)
        else:
            self.columns = self._map_columns(keywords, n_history, compute_id)
        if len(set(self.columns)) != len(self.columns):
            raise ReaderError(f"{self.path}: duplicate column names {self.columns}")

    def _map_columns(self, keywords, n_history, compute_id):
        refs = [_CREF.match(c) for c in self.raw_columns]
        ids = sorted({m.group(1) for m in refs if m})
        if compute_id is None:
            if len(ids) != 1:
                raise ReaderError(f"{self.path}: columns refer to computes {ids}; pass compute_id=")
            compute_id = ids[0]
        kws = list(keywords) if keywords else list(_CPGL_DEFAULT)
        if n_history is None:
            n_history = 3
            if "history" in kws:
                # infer the number of history values from the largest column index
                nfixed = len(_layout([k for k in kws if k != "history"], 0, self.wall))
                kmax = max((int(m.group(2) or 1) for m in refs if m and m.group(1) == compute_id), default=0)
                if kmax > nfixed:
                    n_history = kmax - nfixed
        layout = pair_local_columns(kws, n_history, self.wall)
        out = []
        for raw, m in zip(self.raw_columns, refs):
            if m and m.group(1) == compute_id:
                k = int(m.group(2) or 1)
                if k > len(layout):
                    raise ReaderError(f"{self.path}: column {raw} beyond the {len(layout)} values "
                                      f"of keywords {kws} (n_history={n_history})")
                out.append(layout[k - 1])
            else:
                out.append(raw)
        return out

    def _frame(self, i: int) -> LocalFrame:
        h = self.headers[i]
        df = _read_block(self.path, h)
        df.columns = self.columns
        df = _intify(df, self.path, h.timestep)
        time = h.timestep * self.dt if self.dt is not None else float("nan")
        return LocalFrame(i, h.timestep, time, h.box, df)

    def at(self, timestep: int) -> pd.DataFrame:
        """Entries of the frame written at ``timestep``."""
        return self._frame(self.frame_index(timestep)).entries

    @staticmethod
    def _table(fr):
        return fr.entries


def read_pair_local(path, keywords: Sequence[str] | None = None, n_history: int | None = None,
                    wall: bool = False, compute_id: str | None = None, dt: float | None = None,
                    names: Sequence[str] | None = None) -> LocalDump:
    """Open a ``dump local`` of ``compute pair/gran/local``: frames of per-contact DataFrames.

    Column names:

    * ``names`` given: used as is (one per column);
    * ``keywords`` (the compute's keyword list in the deck, ``[]`` for "no keyword" = the
      default set) or ``n_history``/``compute_id`` given: each ``c_ID[k]`` column is named
      by :func:`pair_local_columns` (index ``k`` into the layout, so dumping a subset of the
      compute's columns works; other columns such as ``c_prop[1]`` keep their header name);
      the number of history values is inferred from the largest ``k`` when not given;
    * nothing given: the names of the ``ITEM: ENTRIES`` header line (``c_cpgl[1]`` ...).

    Iterate it (:class:`LocalFrame`: ``timestep``, ``box``, ``entries``), index it, use
    ``.at(timestep)`` or ``.to_dataframe()``.  Integer columns (id1, id2, periodic, mesh_id,
    tri_id, id) are int64.  Rows are the contacts with surface intersection (plus pairs with
    a force from a non-contact model such as cohesion), each pair once.
    """
    return LocalDump(path, keywords=keywords, n_history=n_history, wall=wall,
                     compute_id=compute_id, dt=dt, names=names)


def read_wall_local(path, keywords: Sequence[str] | None = None, n_history: int | None = None,
                    compute_id: str | None = None, dt: float | None = None,
                    names: Sequence[str] | None = None) -> LocalDump:
    """``dump local`` of ``compute wall/gran/local`` (mesh walls only): same format as pairs,
    wall column names (see :func:`pair_local_columns` with ``wall=True``)."""
    return LocalDump(path, keywords=keywords, n_history=n_history, wall=True,
                     compute_id=compute_id, dt=dt, names=names)


# ----------------------------------------------------------------------------------------
# log.liggghts thermo blocks
# ----------------------------------------------------------------------------------------

def _floats(tokens):
    try:
        return [float(t) for t in tokens]
    except ValueError:
        return None


def read_thermo(logpath, concat: bool = False):
    """Thermo blocks of a ``log.liggghts`` (one-line thermo styles).

    A block starts at the line after ``Memory usage per processor = ...`` (the column
    header, e.g. ``Step Atoms KinEng c_p``) and ends at ``Loop time of ...``, at an
    ``ERROR`` line, or at the end of the file (a killed run).  Inside a block, lines with
    as many numbers as the header has columns are rows; anything else (WARNING / INFO
    lines, fix output) is skipped and kept in ``df.attrs['skipped']``.

    Returns a list of DataFrames, one per run (``attrs``: ``run`` index, ``complete``
    True when the block ended with ``Loop time``, ``loop_time`` in s or None,
    ``skipped`` lines); with ``concat=True`` one DataFrame with a ``run`` column first and
    the union of all columns (NaN where a run lacks a column).  ``Step``/``Atoms`` columns
    are int64.  Values are as printed (SI for ``units si``).
    """
    p = _existing(logpath)
    lines = p.read_text(errors="replace").splitlines()
    runs = []
    i = 0
    n = len(lines)
    while i < n:
        if not lines[i].startswith(("Memory usage per processor", "Per MPI rank memory")):
            i += 1
            continue
        i += 1
        while i < n and not lines[i].strip():
            i += 1
        if i >= n:
            break
        header = lines[i].split()
        if header and header[0].startswith("-----"):
            raise ReaderError(f"{p}: line {i + 1}: thermo_style multi is not supported")
        if not header or _floats(header) is not None:
            raise ReaderError(f"{p}: line {i + 1}: expected a thermo header line, got {lines[i][:60]!r}")
        if len(set(header)) != len(header):
            raise ReaderError(f"{p}: line {i + 1}: duplicate thermo column names {header}")
        i += 1
        rows, skipped, complete, loop_time = [], [], False, None
        while i < n:
            ln = lines[i]
            if ln.startswith("Loop time of"):
                complete = True
                m = re.match(r"Loop time of\s+(\S+)", ln)
                loop_time = float(m.group(1)) if m else None
                i += 1
                break
            if ln.startswith("ERROR") or ln.startswith("Memory usage per processor"):
                break
            toks = ln.split()
            vals = _floats(toks) if len(toks) == len(header) else None
            if vals is not None:
                rows.append(vals)
            elif ln.strip():
                skipped.append(ln)
            i += 1
        df = pd.DataFrame(rows, columns=header, dtype=np.float64)
        for c in ("Step", "Atoms", "Elapsed", "Elaplong"):
            if c in df.columns and len(df) and np.all(df[c] == np.round(df[c])):
                df[c] = df[c].astype(np.int64)
        df.attrs.update(run=len(runs), complete=complete, loop_time=loop_time, skipped=skipped)
        runs.append(df)
    if not runs:
        raise ReaderError(f"{p}: no thermo block found (no 'Memory usage per processor' line)")
    if not concat:
        return runs
    parts = []
    for df in runs:
        d = df.copy()
        d.insert(0, "run", df.attrs["run"])
        parts.append(d)
    out = pd.concat(parts, ignore_index=True, sort=False)
    out.attrs["complete"] = [df.attrs["complete"] for df in runs]
    return out


# ----------------------------------------------------------------------------------------
# fix print files
# ----------------------------------------------------------------------------------------

def read_print(path, names: Sequence[str] | None = None,
               default_names: Sequence[str] | None = None) -> pd.DataFrame:
    """Output of ``fix print N "..." file F title "# name1 name2 ..."`` as a float64 DataFrame.

    Column names: ``names`` if given, else the last header line before the data whose
    token count (after a leading ``#``) equals the number of values per line; a header
    line may also be written without ``#``.  LIGGGHTS' default title
    (``# Fix print output for fix ID``) names no columns: then pass ``names``.  Repeated
    header lines (``fix print ... append`` over several runs) are accepted when identical.
    ``default_names``: the columns when no header line names them (files of older decks
    written without a title). Values are as printed (SI).
    """
    p = _existing(path)
    header = list(names) if names is not None else None
    candidates = []
    rows = []
    for lineno, ln in enumerate(p.read_text(errors="replace").splitlines(), 1):
        s = ln.strip()
        if not s:
            continue
        toks = s.split()
        vals = _floats(toks)
        if vals is None:
            comment = s.startswith("#")
            if comment:
                toks = s.lstrip("#").split()
            if not rows:
                candidates.append((lineno, toks))
            elif not comment and toks != header:
                raise ReaderError(f"{p}: line {lineno}: non-numeric line {s[:60]!r} among the data")
            # after the data started: '#' comments and repeated headers are skipped
            continue
        if header is None:
            for _, cand in reversed(candidates):
                if len(cand) == len(vals):
                    header = cand
                    break
            else:
                if default_names is not None and len(default_names) == len(vals):
                    header = list(default_names)
                else:
                    raise ReaderError(f"{p}: line {lineno}: no header line names the {len(vals)} columns "
                                      f"(header lines: {[c for _, c in candidates]}); pass names=")
        if len(vals) != len(header):
            raise ReaderError(f"{p}: line {lineno}: {len(vals)} values, expected {len(header)} "
                              f"({header})")
        rows.append(vals)
    if header is None:
        raise ReaderError(f"{p}: no data lines")
    if len(set(header)) != len(header):
        raise ReaderError(f"{p}: duplicate column names {header}")
    return pd.DataFrame(rows, columns=header, dtype=np.float64)


# ----------------------------------------------------------------------------------------
# key/value files, crack logs, membrane VTK
# ----------------------------------------------------------------------------------------

def _number_or_text(tokens):
    try:
        nums = [float(v) for v in tokens]
        return nums[0] if len(nums) == 1 else nums
    except ValueError:
        return tokens[0] if len(tokens) == 1 else list(tokens)


def read_summary(path, missing_ok: bool = False) -> dict:
    """``key v1 v2 ...`` lines (the decks' ``*.summary`` files) -> {key: float | [floats] | str
    | [str]}: one value gives a scalar, several a list; numbers where every value parses.
    A line with a key and no value is skipped. ``missing_ok``: {} for a missing file."""
    p = Path(path)
    if missing_ok and not p.exists():
        return {}
    out = {}
    for line in _existing(p).read_text(errors="replace").splitlines():
        parts = line.split()
        if len(parts) >= 2:
            out[parts[0]] = _number_or_text(parts[1:])
    return out


def read_kv_lines(path) -> dict:
    """``<phase> key value key value ...`` lines (prep.txt of the aggregate templates) ->
    {phase: {key: float | str}}."""
    out = {}
    for ln in _existing(path).read_text(errors="replace").splitlines():
        w = ln.split()
        if not w:
            continue
        d = {}
        for k in range(1, len(w) - 1, 2):
            try:
                d[w[k]] = float(w[k + 1])
            except ValueError:
                d[w[k]] = w[k + 1]
        out[w[0]] = d
    return out


CRACK_COLUMNS = ("step", "creep_time_s", "x", "y", "z", "mode", "id1", "id2", "sigma_max", "tau_max",
                 "sigma_c", "tau_c")


def read_cracks(run_dir, name: str = "cracks.txt") -> np.ndarray:
    """Crack log of fix parallel/bond (``run_dir/name``): rows of the 12 columns CRACK_COLUMNS
    (step creep_time x y z mode id1 id2 sigma_max tau_max sigma_c tau_c); '#' lines skipped;
    an empty (0, 12) array when the run wrote none."""
    p = Path(run_dir) / name
    if not p.exists():
        return np.zeros((0, len(CRACK_COLUMNS)))
    rows = [[float(v) for v in ln.split()] for ln in p.read_text(errors="replace").splitlines()
            if ln.strip() and not ln.lstrip().startswith("#")]
    return np.array(rows, dtype=np.float64).reshape(-1, len(CRACK_COLUMNS))


def read_print_array(path) -> np.ndarray:
    """A print file's numeric rows as one float array ('#' lines skipped; no column names)."""
    rows = [[float(v) for v in ln.split()] for ln in _existing(path).read_text(errors="replace").splitlines()
            if ln.strip() and not ln.startswith("#")]
    return np.array(rows)


def read_membrane_vtk(path):
    """(step, points (n, 3)) of a fix membrane/flexible legacy VTK file (the step from the
    title line ``... step N``, -1 when it names none)."""
    lines = _existing(path).read_text(errors="replace").splitlines()
    m = re.search(r"step\s+(\d+)", lines[1]) if len(lines) > 1 else None
    step = int(m.group(1)) if m else -1
    try:
        i = next(k for k, ln in enumerate(lines) if ln.startswith("POINTS"))
    except StopIteration:
        raise ReaderError(f"{path}: no POINTS section") from None
    n = int(lines[i].split()[1])
    vals = " ".join(lines[i + 1:]).split()[:3 * n]
    if len(vals) < 3 * n:
        raise ReaderError(f"{path}: POINTS {n} but only {len(vals)} coordinates")
    return step, np.array(vals, float).reshape(n, 3)


def read_frames(path) -> list:
    """Every frame of a per-atom dump as (timestep, array of the dump's columns in file order,
    rows sorted by id, column names): the plain-array view of :func:`read_atom_dump`."""
    d = read_atom_dump(path, engine="pandas")
    out = []
    for i, h in enumerate(d.headers):
        cols = list(h.columns)
        out.append((h.timestep, d[i].atoms[cols].to_numpy(np.float64), cols))
    return out
