"""Shared fixtures: the built binary and a runner for tiny decks in a temporary folder."""
import os
from pathlib import Path

import pytest

from tools import LIGGGHTS_BIN
from tools.runner import run_liggghts

os.environ.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
os.environ.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")


@pytest.fixture(scope="session")
def liggghts_bin():
    # a missing binary is a failure, never a skip: the suite runs after `make`
    assert LIGGGHTS_BIN.exists(), f"{LIGGGHTS_BIN} missing: run `make` before the tests"
    return LIGGGHTS_BIN


@pytest.fixture
def run_deck(liggghts_bin, tmp_path):
    """run_deck(text_or_path, np=1, variables=None, subdir='run', check=True) -> RunResult"""
    def _run(deck, np=1, variables=None, subdir="run", check=True, timeout=600):
        return run_liggghts(deck, tmp_path / subdir, np=np, variables=variables,
                            timeout=timeout, check=check, binary=liggghts_bin)
    return _run
