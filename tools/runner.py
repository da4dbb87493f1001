"""Run the built LIGGGHTS binary on a deck, with MPI, in a run folder."""
from __future__ import annotations

import os
import shutil
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path

from . import LIGGGHTS_BIN


class LiggghtsError(RuntimeError):
    """LIGGGHTS stopped with an ERROR line (message is that line) or a non-zero exit."""


@dataclass
class RunResult:
    workdir: Path
    log: Path
    returncode: int
    wall_s: float
    stdout: str = ""
    errors: list = field(default_factory=list)
    command: list = field(default_factory=list)     # the command line that ran (run logs)


def mpi_env():
    env = dict(os.environ)
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    # oversubscribe quietly on small CI machines; no shared-memory warnings
    env.setdefault("OMPI_MCA_rmaps_base_oversubscribe", "1")
    env.setdefault("OMPI_MCA_btl_vader_single_copy_mechanism", "none")
    # Open MPI 4.1 binds a single rank to core 0 by default: every `mpirun -np 1` of a test
    # session, a calibration or a second user then shares one core while the other idles
    # (measured: 2 s of CPU in 7 s of wall). Let the kernel place the ranks.
    env.setdefault("OMPI_MCA_hwloc_base_binding_policy", "none")
    return env


def run_liggghts(deck, workdir, np: int = 1, variables: dict | None = None,
                 timeout: float = 600, check: bool = True, binary: Path | None = None,
                 echo: bool = False) -> RunResult:
    """Run ``mpirun -np NP liggghts -in DECK -var k v ...`` (one rank: ``liggghts ...`` as an MPI
    singleton) inside ``workdir``.

    ``deck`` may be a path (copied into workdir) or the deck text itself.
    With ``check`` a LIGGGHTS ``ERROR`` or a non-zero exit raises :class:`LiggghtsError`
    carrying the first ERROR line.
    """
    binary = Path(binary or LIGGGHTS_BIN)
    if not binary.exists():
        raise FileNotFoundError(f"{binary} not found: run `make` first")
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    if isinstance(deck, str) and "\n" in deck:        # deck text
        deck_path = workdir / "in.deck"
        deck_path.write_text(deck)
    else:                                              # deck file: copied into the run folder
        src = Path(deck).resolve()
        deck_path = workdir / src.name
        if src != deck_path.resolve():
            shutil.copy(src, deck_path)
    cmd = []
    if np > 1:
        # one rank runs as an MPI singleton (the binary alone): the same process and result as
        # `mpirun -np 1`, without mpirun's start-up (measured 0.7 s vs 2.6 s for a deck that stops
        # at its first command; the test suite starts LIGGGHTS several hundred times)
        cmd = ["mpirun", "-np", str(np)]
    cmd += [str(binary.resolve()), "-in", deck_path.name, "-log", "log.liggghts", "-echo", "none"]
    if echo:
        cmd[-1] = "screen"
    for k, v in (variables or {}).items():
        cmd += ["-var", str(k), str(v)]
    t0 = time.time()
    try:
        # errors="replace": pristine 3.8.0 sometimes prints freed memory after an ERROR line
        proc = subprocess.run(cmd, cwd=workdir, env=mpi_env(), capture_output=True,
                              text=True, errors="replace", timeout=timeout)
    except subprocess.TimeoutExpired as exc:
        raise LiggghtsError(f"LIGGGHTS timed out after {timeout} s on {deck_path}") from exc
    wall = time.time() - t0
    out = proc.stdout + proc.stderr
    errors = [ln.strip() for ln in out.splitlines() if ln.strip().startswith("ERROR")]
    res = RunResult(workdir=workdir, log=workdir / "log.liggghts", returncode=proc.returncode,
                    wall_s=wall, stdout=out, errors=errors, command=list(cmd))
    if check and (proc.returncode != 0 or errors):
        first = errors[0] if errors else f"exit code {proc.returncode}"
        tail = "\n".join(out.splitlines()[-25:])
        raise LiggghtsError(f"{first}\n--- last output ---\n{tail}")
    return res
