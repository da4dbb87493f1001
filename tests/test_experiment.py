"""The run layer (tools.experiment): cache key, per-key lock, done marker, run log.

LIGGGHTS itself is replaced by a fake ``run_liggghts`` (it records its calls and writes an
output file), so these tests check the run layer's bookkeeping, not the physics; every check
can fail: a key that ignored an input would serve a stale folder and count one call too few.
"""
from __future__ import annotations

import json
import threading
import time
from pathlib import Path

import pytest

from tools import experiment as X
from tools.runner import LiggghtsError, RunResult

T = "mudstone_quick_shear"


@pytest.fixture
def fake(monkeypatch):
    """A fake LIGGGHTS: counts calls, writes out.txt, optionally fails or sleeps."""
    state = {"calls": 0, "fail": False, "sleep": 0.0, "lock": threading.Lock(), "running": 0,
             "max_running": 0}

    def run_liggghts(deck, workdir, np=1, variables=None, timeout=600, check=True, binary=None):
        with state["lock"]:
            state["calls"] += 1
            state["running"] += 1
            state["max_running"] = max(state["max_running"], state["running"])
        try:
            time.sleep(state["sleep"])
            if state["fail"]:
                raise LiggghtsError("ERROR: Illegal fix servo/wall/stress command (fake)")
            Path(workdir, "out.txt").write_text(Path(deck).read_text()[:40])
        finally:
            with state["lock"]:
                state["running"] -= 1
        return RunResult(workdir=Path(workdir), log=Path(workdir) / "log.liggghts", returncode=0,
                         wall_s=0.01, command=["liggghts", "-in", Path(deck).name])

    monkeypatch.setattr(X, "run_liggghts", run_liggghts)
    monkeypatch.setattr(X, "build_id", lambda binary=None: "build-A")
    return state


def test_cache_hit_on_the_same_deck_and_miss_when_an_override_changes(tmp_path, fake):
    a = X.run(T, "ci", {"sigma_n": 2e5}, runs_root=tmp_path)
    assert not a.cached and fake["calls"] == 1
    assert (a.folder / "done").exists() and (a.folder / "out.txt").exists()
    assert a.folder == tmp_path / T / f"ci-{a.key}"
    b = X.run(T, "ci", {"sigma_n": 2e5}, runs_root=tmp_path)
    assert b.cached and b.folder == a.folder and fake["calls"] == 1
    # the same values in another override order: the same deck body, one run
    c = X.run(T, "ci", {"sigma_n": 2e5, "mu_p": 0.6}, runs_root=tmp_path)
    d = X.run(T, "ci", {"mu_p": 0.6, "sigma_n": 2e5}, runs_root=tmp_path)
    assert c.key == d.key and d.cached
    e = X.run(T, "ci", {"sigma_n": 4e5}, runs_root=tmp_path)
    assert not e.cached and e.key != a.key and fake["calls"] == 3
    # rank count and upstream key enter the key
    assert X.run(T, "ci", {"sigma_n": 2e5}, np=2, runs_root=tmp_path).key != a.key
    assert X.run(T, "ci", {"sigma_n": 2e5}, upstream=e, runs_root=tmp_path).key != a.key


def test_the_run_log_names_command_ranks_and_key_inputs(tmp_path, fake):
    a = X.run(T, "ci", {"sigma_n": 2e5}, np=3, runs_root=tmp_path)
    log = json.loads((a.folder / "run.json").read_text())
    assert log["np"] == 3 and log["key"] == a.key and log["build_id"] == "build-A"
    assert log["command"][:2] == ["liggghts", "-in"] and log["overrides"] == {"sigma_n": 2e5}
    assert "wall_s" in log and log["template"] == T


def test_a_rebuilt_binary_misses_the_cache(tmp_path, fake, monkeypatch):
    a = X.run(T, "ci", {"sigma_n": 2e5}, runs_root=tmp_path)
    monkeypatch.setattr(X, "build_id", lambda binary=None: "build-B")
    b = X.run(T, "ci", {"sigma_n": 2e5}, runs_root=tmp_path)
    assert b.key != a.key and not b.cached and fake["calls"] == 2


def test_build_id_follows_the_binary_bytes(tmp_path):
    f = tmp_path / "liggghts"
    f.write_bytes(b"one")
    one = X.build_id(f)
    assert X.build_id(f) == one
    f.write_bytes(b"two, longer")             # other size (and mtime): re-hashed
    assert X.build_id(f) != one
    assert X.build_id(tmp_path / "absent") == "missing"


def test_the_lock_runs_one_key_once_for_two_threads(tmp_path, fake):
    fake["sleep"] = 0.5
    out = X.pmap(lambda _: X.run(T, "ci", {"sigma_n": 3e5}, runs_root=tmp_path), [0, 1], workers=2)
    assert fake["calls"] == 1 and fake["max_running"] == 1
    assert out[0].folder == out[1].folder and sorted([out[0].cached, out[1].cached]) == [False, True]


def test_run_slots_cap_concurrent_runs_of_different_keys(tmp_path, fake):
    fake["sleep"] = 0.3
    sem = X.slots(1)
    X.pmap(lambda s: X.run(T, "ci", {"sigma_n": s}, runs_root=tmp_path, slots=sem), [1e5, 2e5, 3e5],
           workers=3)
    assert fake["calls"] == 3 and fake["max_running"] == 1


def test_a_failed_run_raises_and_leaves_no_done_marker(tmp_path, fake):
    fake["fail"] = True
    with pytest.raises(LiggghtsError, match="servo/wall/stress"):
        X.run(T, "ci", {"sigma_n": 2e5}, runs_root=tmp_path)
    folders = [p for p in (tmp_path / T).iterdir() if p.is_dir() and not p.name.startswith("_render")]
    assert len(folders) == 1 and not (folders[0] / "done").exists()
    assert "servo/wall/stress" in json.loads((folders[0] / "run.json").read_text())["error"]
    fake["fail"] = False                        # the next call re-runs it (no stale folder served)
    a = X.run(T, "ci", {"sigma_n": 2e5}, runs_root=tmp_path)
    assert not a.cached and fake["calls"] == 2 and (a.folder / "done").exists()


def test_upstream_files_are_copied_and_inputs_enter_the_key(tmp_path, fake):
    up = X.run(T, "ci", {"sigma_n": 2e5}, runs_root=tmp_path)
    (up.folder / "specimen.restart").write_text("restart")
    a = X.run(T, "ci", {"sigma_n": 2e5}, upstream=up, upstream_files=("specimen.restart",),
              runs_root=tmp_path, case="child")
    assert (a.folder / "specimen.restart").read_text() == "restart"
    b = X.run(T, "ci", {"sigma_n": 2e5}, runs_root=tmp_path, case="child",
              inputs=lambda d: (d / "specimen.data").write_text("atoms 1"))
    c = X.run(T, "ci", {"sigma_n": 2e5}, runs_root=tmp_path, case="child",
              inputs=lambda d: (d / "specimen.data").write_text("atoms 2"))
    assert b.key != c.key and (c.folder / "specimen.data").read_text() == "atoms 2"


def test_a_caller_named_folder_is_reused_only_for_its_own_key(tmp_path, fake):
    wd = tmp_path / "sweep" / "prep"
    a = X.run(T, "ci", {"sigma_n": 2e5}, folder=wd)
    assert a.folder == wd and (wd / "done").exists() and fake["calls"] == 1
    assert X.run(T, "ci", {"sigma_n": 2e5}, folder=wd).cached and fake["calls"] == 1
    b = X.run(T, "ci", {"sigma_n": 5e5}, folder=wd)           # other deck, same folder: re-run
    assert not b.cached and fake["calls"] == 2
    assert json.loads((wd / "run.json").read_text())["key"] == b.key
    # a caller-named upstream is known by its logged key
    c = X.run(T, "ci", {"sigma_n": 2e5}, upstream=wd, runs_root=tmp_path)
    assert c.upstream == b.key


def test_a_scripted_deck_is_cached_by_its_context(tmp_path, fake):
    """templates/scripted/<name>.in.j2 with a context (tools.bonded.count_bonds): the rendered
    text is the deck, a changed context misses the cache, overrides are refused."""
    ctx = dict(box=0.01, zbox=0.01, kn=1e12, ks=4e11, sc=1e7, sc_sd=0.0, tc=1.5e7, extra_props=[],
               dt=1e-7)
    from tools import scripted
    a = X.run("test_bond_header", "ci", runs_root=tmp_path, scripted=dict(ctx, ntypes=1, boundary="f f f",
              procs=""))
    assert a.deck.name == "test_bond_header.in" and fake["calls"] == 1
    assert a.deck.read_text() == scripted.render("test_bond_header", **dict(ctx, ntypes=1,
                                                 boundary="f f f", procs=""))
    b = X.run("test_bond_header", "ci", runs_root=tmp_path, scripted=dict(ctx, ntypes=1, boundary="f f f",
              procs=""))
    assert b.cached and fake["calls"] == 1
    c = X.run("test_bond_header", "ci", runs_root=tmp_path, scripted=dict(ctx, ntypes=2, boundary="f f f",
              procs=""))
    assert not c.cached and c.key != a.key and fake["calls"] == 2
    with pytest.raises(ValueError, match="overrides"):
        X.run("test_bond_header", "ci", {"sigma_n": 1.0}, runs_root=tmp_path, scripted=ctx)


def test_progress_line_counts_runs_and_estimates_what_is_left():
    import io
    from tools.experiment import Progress
    buf = io.StringIO()
    p = Progress("validate", expected=5, jobs=2, stream=buf)
    p.hit()
    p.finished("sand_triaxial ci-abc", 10.0)
    line = p.finished("sand_triaxial ci-def", 30.0)
    # 2 of ~5 done, mean 20 s per run, 3 left on 2 concurrent slots: 30 s
    assert line.startswith("validate: run 2 of ~5 sand_triaxial ci-def 30.0 s")
    assert "~0 min 30 s left" in line and "1 cached" in line
    assert buf.getvalue().count("\n") == 2
