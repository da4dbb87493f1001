"""Per-seed protocols: which decks each seed runs, which observables, which report.

* :mod:`.seed000_direct_shear` -- seed 000 mudstone direct shear: Table 1 quick shears, the
  stepwise creep stages, final-quick, the calibration file and the blind predictions, the CLI
  ``python -m tools.direct_shear ...``;
* :mod:`.seed000_calibration`  -- seed 000 calibrations (calibrate-quick, -quick-stiff, -psc,
  -psc-joint) on the engine of tools.validation.calibrate;
* :mod:`.seed001_rockfill`     -- seed 001 rockfill triaxial: the Dr x sigma3 grid, the rigid
  sectors, the flexible-vs-rigid comparison, the grid table (``python -m tools.rockfill ...``);
* :mod:`.seed002_biaxial`      -- seed 002 clustered rock: biaxial sweeps (confinement, strength
  ratio, resolution, localisation) and the micro-parameter calibration;
* :mod:`.seed003_triaxial`     -- seed 003 sand triaxial: shear/creep numbers and the creep-rupture
  threshold of a campaign (``python -m tools.seed003_report ...``);
* :mod:`.seed004_creep`        -- seed 004 rockfill aggregates: 1D compression and direct-shear
  creep sweeps and their figures/JSON (the enlarged matrix and its statistics: tools.seed004).

The machinery they share stays generic: running and reading one deck in tools.direct_shear,
tools.rockfill, tools.triaxial_run, tools.specimen, tools.bonded (seed 002 and the shared
bonded-DEM pieces), tools.aggregates (seed 004 decks), all through tools.experiment and
tools.readers. The old module paths serve the moved names.
"""
