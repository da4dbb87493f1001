"""Analysis base for LIGGGHTS per-atom dumps, built on MDAnalysis' ``AnalysisBase``.

:class:`DumpAnalysis` subclasses :class:`MDAnalysis.analysis.base.AnalysisBase` directly;
its "trajectory" is a :class:`tools.readers.AtomDump`, which offers what AnalysisBase
uses of a trajectory (``check_slice_indices``, slicing/fancy indexing, frames with
``.frame`` and ``.time``).  This is deliberate: MDAnalysis' own ``Timestep`` loses the box
lower corner and stores float32 positions shifted by it, and its reader cannot follow a
changing number of particles (see :mod:`tools.readers`).  So inside ``_single_frame``
``self._ts`` is an :class:`tools.readers.AtomFrame` (``timestep``, ``box``, ``atoms``
DataFrame, SI), and ``run(start, stop, step, frames=..., verbose=...)``, ``results``,
``frames``, ``times``, ``n_frames`` behave as in MDAnalysis (serial backend only).

Subclasses implement ``_prepare``, ``_single_frame`` (append per-frame rows with
:meth:`DumpAnalysis._add_row`), and may extend ``_conclude``; the default ``_conclude``
turns every row table into a DataFrame in ``self.results.<name>``.
"""
from __future__ import annotations

from collections import defaultdict

import pandas as pd
from MDAnalysis.analysis.base import AnalysisBase

from ..readers import AtomDump, read_atom_dump


def as_atom_dump(dump, dt=None) -> AtomDump:
    """Accept an :class:`AtomDump`, a path to a ``dump custom`` file, or an MDAnalysis
    Universe/reader built on such a file (its ``filename`` is re-opened)."""
    if isinstance(dump, AtomDump):
        return dump
    traj = getattr(dump, "trajectory", dump)
    fname = getattr(traj, "filename", None)
    if fname is not None and not isinstance(dump, (str, bytes)) and not hasattr(dump, "__fspath__"):
        return read_atom_dump(fname, dt=dt)
    return read_atom_dump(dump, dt=dt)


class DumpAnalysis(AnalysisBase):
    """MDAnalysis-style analysis over the frames of a per-atom dump (see module doc).

    Parameters: ``dump`` (AtomDump, path, or Universe), ``dt`` (time step in s, used for
    ``times`` when a path is given), ``verbose``.
    """

    #: results tables created by ``_conclude`` even when empty: ``{name: [columns]}``
    _tables: dict = {}

    @classmethod
    def get_supported_backends(cls):
        return ("serial",)

    def __init__(self, dump, dt: float | None = None, verbose: bool = False, **kwargs):
        self.dump = as_atom_dump(dump, dt=dt)
        super().__init__(self.dump, verbose=verbose, **kwargs)
        self._rows = defaultdict(list)

    def run(self, start=None, stop=None, step=None, frames=None, verbose=None, **kwargs):
        """Analyse frames ``start:stop:step`` (or the indices ``frames``); returns ``self``."""
        self._rows = defaultdict(list)
        return super().run(start=start, stop=stop, step=step, frames=frames, verbose=verbose,
                           **kwargs)

    def _frame_meta(self) -> dict:
        ts = self._ts
        return {"frame": ts.frame, "timestep": ts.timestep, "time": ts.time}

    def _add_row(self, table: str, **values):
        """Append one row (frame, timestep, time + ``values``) to results table ``table``."""
        row = self._frame_meta()
        row.update(values)
        self._rows[table].append(row)

    def _conclude(self):
        names = list(self._tables) + [n for n in self._rows if n not in self._tables]
        for name in names:
            cols = self._tables.get(name)
            self.results[name] = pd.DataFrame(self._rows.get(name, []), columns=cols)
