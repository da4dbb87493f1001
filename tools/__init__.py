"""geomech tools: deck rendering, LIGGGHTS runners, dump readers, analyses and the validation loop.

Units: SI everywhere inside (m, s, Pa, N, kg). kPa/MPa/hours appear only at the edges
(templates, data files, reports) and are converted by :mod:`tools.units`.
"""
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BUILD = ROOT / "build"
LIGGGHTS_BIN = BUILD / "bin" / "liggghts"
TEMPLATES = ROOT / "templates"
DECKS = ROOT / "decks"
RUNS = ROOT / "runs"
