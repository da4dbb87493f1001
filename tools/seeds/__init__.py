"""Per-seed protocols: which decks each seed runs, which observables, which report.

* :mod:`.seed002_biaxial` -- seed 002 clustered rock: biaxial sweeps (confinement, strength
  ratio, resolution, localisation) and the micro-parameter calibration;
* :mod:`.seed004_creep`   -- seed 004 rockfill aggregates: 1D compression and direct-shear
  creep sweeps and their figures/JSON.

The mechanics they share (materials, deck parameters, run drivers, analyses) stay in
:mod:`tools.bonded`; seed 000, 001 and 003 protocols are :mod:`tools.direct_shear`,
:mod:`tools.rockfill`, :mod:`tools.seed003_report` (not moved yet).
"""
