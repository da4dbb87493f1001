"""The bad-input corpus (tests/bad_input/*.in): every broken deck stops with a named ERROR.

Each case is one small deck whose first line is `# expect: <substring>`; the case passes when
LIGGGHTS (1 rank, 60 s limit) stops with a non-zero exit or an ERROR line, the first ERROR line
contains the substring (the command and keyword the deck breaks), and nothing crashed: no signal,
no 'Segmentation', no MPI_ABORT without an ERROR line, no hang. The cases are written by
tests/bad_input/generate.py (one per issue-17 case and per keyword of every src_ext command);
`python -m pytest tests/test_bad_input.py -s` prints the outcome counts.
Issue 15 adds the templates' own checks: restart-writer tag cases (ERROR, as above) and
inertia-number cases whose first line is `# expect-warning: <text>`: the deck must run to its end
(exit 0, no ERROR) and print a WARNING line matching the text, words exactly and every number to a
relative 1e-9 (LIGGGHTS evaluates the formulas in its own operation order).
"""
from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest

from tools.runner import LiggghtsError, run_liggghts

CORPUS = Path(__file__).resolve().parent / "bad_input"
CASES = sorted(CORPUS.glob("*.in"))
ASSETS = [p for p in CORPUS.iterdir() if p.is_file() and p.suffix not in (".in", ".py")]
TIMEOUT_S = 60
MIN_CASES = 60


def expectation(path: Path) -> tuple[str, str]:
    """(kind, text): kind 'error' (`# expect: `) or 'warning' (`# expect-warning: `)."""
    first = path.read_text().splitlines()[0]
    for kind, head in (("error", "# expect: "), ("warning", "# expect-warning: ")):
        if first.startswith(head):
            expect = first[len(head):].strip()
            assert expect, f"{path.name}: empty expectation"
            return kind, expect
    raise AssertionError(f"{path.name}: first line must be '# expect: <substring>' or '# expect-warning: <text>'")


NUM = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def matches_numerically(expect: str, line: str, rel: float = 1e-9) -> bool:
    """`line` starts with `expect` up to the numbers: the words between numbers equal, each number
    within `rel` of the expected one."""
    want_words, got_words = NUM.split(expect), NUM.split(line)
    want_nums, got_nums = [float(x) for x in NUM.findall(expect)], [float(x) for x in NUM.findall(line)]
    n = len(want_nums)
    if len(got_nums) < n or got_words[:n] != want_words[:n]:
        return False
    if not got_words[n].startswith(want_words[n]):
        return False
    return all(abs(g - w) <= rel * max(abs(w), 1e-300) for g, w in zip(got_nums, want_nums))


def classify(res) -> str:
    """'named' (ERROR line), 'crash' (signal / abort without ERROR), 'accepted' (ran to the end)."""
    out = res.stdout
    crashed = "Segmentation" in out or "exited on signal" in out or res.returncode < 0
    if crashed or ("MPI_ABORT" in out and not res.errors):
        return "crash"
    if res.errors:
        return "named"
    return "accepted" if res.returncode == 0 else "crash"


OUTCOMES: dict[str, list[str]] = {"named": [], "crash": [], "accepted": []}


def test_corpus_size():
    assert len(CASES) >= MIN_CASES, f"only {len(CASES)} bad-input cases"
    # every case differs from the others (no copy-paste duplicates)
    texts = {p.read_text() for p in CASES}
    assert len(texts) == len(CASES)


def test_the_committed_corpus_is_what_the_generator_writes(tmp_path):
    """tests/bad_input/*.in are written by generate.py from templates/scripted/bad_input.in.j2 and
    the templates whose lines they check: a changed template or case list without a regenerated
    corpus would test stale decks."""
    import importlib.util
    spec = importlib.util.spec_from_file_location("bad_input_generate", CORPUS / "generate.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    n = gen.write_all(tmp_path)
    assert n == len(CASES)
    stale = [p.name for p in CASES if (tmp_path / p.name).read_text() != p.read_text()]
    assert not stale, f"regenerate the corpus (python tests/bad_input/generate.py): {stale[:5]}"


def test_numeric_match_can_fail():
    w = "WARNING: x: inertia number I=0.004 > 1e-3 (not quasi-static): rate <= 9.325 1/s"
    assert matches_numerically(w, w.replace("0.004", "0.00399999999999999") + " meets I <= 1e-3")
    assert not matches_numerically(w, w.replace("9.325", "9.4"))
    assert not matches_numerically(w, w.replace("rate", "erate"))


@pytest.mark.parametrize("case", CASES, ids=[p.stem for p in CASES])
def test_bad_input(case, tmp_path):
    kind_expected, expect = expectation(case)
    for a in ASSETS:
        shutil.copy(a, tmp_path / a.name)
    try:
        res = run_liggghts(case, tmp_path, np=1, timeout=TIMEOUT_S, check=False)
    except LiggghtsError as exc:           # only raised with check=False on a timeout
        OUTCOMES["crash"].append(case.stem)
        pytest.fail(f"hang: {exc}")
    kind = classify(res)
    if kind_expected == "warning":
        warnings = [ln.strip() for ln in res.stdout.splitlines() if ln.strip().startswith("WARNING")]
        ok = kind == "accepted" and any(matches_numerically(expect, w) for w in warnings)
        OUTCOMES["named" if ok else kind].append(case.stem)
        assert kind == "accepted", f"{kind}: rc={res.returncode}\n" + "\n".join(res.stdout.splitlines()[-15:])
        assert ok, f"no WARNING matches {expect!r}: {warnings}"
        return
    OUTCOMES[kind].append(case.stem)
    assert kind == "named", f"{kind}: rc={res.returncode}\n" + "\n".join(res.stdout.splitlines()[-15:])
    assert res.returncode != 0 or res.errors
    assert expect in res.errors[0], f"first ERROR line lacks {expect!r}: {res.errors[0]}"
    assert res.wall_s < TIMEOUT_S


def test_outcome_summary():
    """Runs last (file order): prints named / crash / accepted of the cases run in this session."""
    n = sum(len(v) for v in OUTCOMES.values())
    if n == 0:
        pytest.skip("no corpus case ran in this session")
    print(f"\nbad-input corpus: {n} cases run: {len(OUTCOMES['named'])} named (ERROR, or the expected WARNING of a rate case), "
          f"{len(OUTCOMES['crash'])} crash, {len(OUTCOMES['accepted'])} accepted")
    assert not OUTCOMES["crash"] and not OUTCOMES["accepted"], OUTCOMES
