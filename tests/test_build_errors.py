"""Build set-up stops with a message saying what failed and what to do (issue 2, bad input)."""
import shutil
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _run(script, env_extra, cwd):
    import os
    env = dict(os.environ, **env_extra)
    return subprocess.run(["bash", str(ROOT / "src_ext" / "build" / script)], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=120)


def test_mismatched_tarball_is_refused(tmp_path):
    build = tmp_path / "build"
    (build / "download").mkdir(parents=True)
    (build / "download" / "liggghts_3.8.0+repack1.orig.tar.xz").write_bytes(b"not the tarball")
    r = _run("fetch_liggghts.sh", {"BUILD": str(build)}, tmp_path)
    assert r.returncode != 0
    assert "sha256" in r.stderr and "expected c18721d9" in r.stderr
    assert "Delete it and rerun make" in r.stderr


def test_user_tree_without_src_is_refused(tmp_path):
    r = _run("fetch_liggghts.sh", {"BUILD": str(tmp_path / "build"), "LIGGGHTS_SRC": str(tmp_path)}, tmp_path)
    assert r.returncode != 0
    assert "has no src/ folder" in r.stderr


def test_patch_that_does_not_apply_is_reported(tmp_path):
    # a fake project: a pristine tree with one file and a patch that cannot apply to it
    proj = tmp_path / "proj"
    pristine = proj / "build" / "pristine" / "LIGGGHTS-PUBLIC-3.8.0" / "src"
    pristine.mkdir(parents=True)
    (pristine / "utils.h").write_text("int x;\n")
    (proj / "src_ext" / "patches").mkdir(parents=True)
    (proj / "src_ext" / "patches" / "0001-bad.patch").write_text(
        "Reason: test\n--- a/src/utils.h\n+++ b/src/utils.h\n@@ -1 +1 @@\n-int y;\n+int z;\n")
    r = _run("prepare_tree.sh", {"BUILD": "build"}, proj)
    assert r.returncode != 0
    assert "0001-bad.patch does not apply" in r.stderr


def test_every_patch_states_its_reason():
    patches = sorted((ROOT / "src_ext" / "patches").glob("*.patch"))
    assert patches
    for p in patches:
        assert p.read_text().splitlines()[0].startswith("Reason: "), p.name
