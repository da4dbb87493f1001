"""Compile and run every engine-independent kernel unit test (tests/kernels/test_*.cpp).

Each C++ test includes the kernel headers from src_ext/kernels/ only (no LIGGGHTS), checks closed
forms, and exits non-zero on any failed check.
"""
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
KERNEL_TESTS = sorted((ROOT / "tests" / "kernels").glob("test_*.cpp"))
OUT = ROOT / "build" / "kernel-tests"


@pytest.mark.parametrize("src", KERNEL_TESTS, ids=[p.stem for p in KERNEL_TESTS])
def test_kernel(src):
    OUT.mkdir(parents=True, exist_ok=True)
    exe = OUT / src.stem
    cc = subprocess.run(["g++", "-std=c++11", "-O2", "-Wall", "-Werror", "-I", str(ROOT / "src_ext" / "kernels"),
                         "-I", str(ROOT / "tests" / "kernels"), str(src), "-o", str(exe)],
                        capture_output=True, text=True)
    assert cc.returncode == 0, cc.stderr
    run = subprocess.run([str(exe)], capture_output=True, text=True, timeout=120)
    print(run.stdout)
    assert run.returncode == 0, run.stdout + run.stderr


def test_kernel_tests_exist():
    assert KERNEL_TESTS, "no kernel unit tests found in tests/kernels/"
