"""Validation loop: case files + measured data -> baseline -> residual signature -> calibrated
candidate mechanisms -> held-out comparison (AIC/BIC) -> named cause and gain -> report.

Public API::

    load_case(path, simulator=None) -> Case            (schema.py; raises SchemaError)
    load_catalogue(path=None) -> {name: Candidate}
    load_dataset(path) -> Dataset                        (datasets.py; raises DatasetError)
    run_case(case, simulate, scale="ci") -> dict         (loop.py)
    write_report(results_list, outdir) -> Path           (report.py)
    main_validate(argv) -> int                           (cli.py)
    surrogate.simulate(case, switches, params, seed)     (SURROGATE, development only)
"""
from .datasets import Dataset, DatasetError, load_dataset
from .schema import Case, Candidate, SchemaError, load_case, load_catalogue
from .loop import run_case, NO_DISCREPANCY

__all__ = ["Dataset", "DatasetError", "load_dataset", "Case", "Candidate", "SchemaError",
           "load_case", "load_catalogue", "run_case", "NO_DISCREPANCY"]
