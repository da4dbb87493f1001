"""Seed 004 matrix and its statistics: moved to tools.seeds.seed004_matrix (the 8 + 6 specimen
matrix, collecting its runs, level tables, shape tests, matrix_results, markdown_tables),
tools.seeds.seed004_cascades (break cascades, Knox's test) and tools.analysis.stats (Welch,
permutation, bootstrap, compare). This module serves their names under the old path.
"""
from .analysis.stats import *  # noqa: F401,F403
from .seeds.seed004_cascades import *  # noqa: F401,F403
from .seeds.seed004_cascades import _labels, _links  # noqa: F401
from .seeds.seed004_matrix import *  # noqa: F401,F403
from .seeds.seed004_matrix import _fmt_p, _normalise  # noqa: F401
