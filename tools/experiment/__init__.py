"""The run layer: the ONE way a deck is rendered, run and cached.

``run(template, scale, overrides, np, upstream)`` renders ``templates/<template>`` with
:func:`tools.deck.render` into a private folder, computes the run's key and runs LIGGGHTS in
``<runs root>/<case>/<scale>-<key>/`` unless a finished run of that key is there.

The key (:func:`run_key`) is the sha1 of

* the rendered deck text without its ``# overrides:`` header line (the variable lines carry every
  value, so two renders with the same values in any override order share one run),
* every other file the render (mesh assets) or the caller (``inputs``: data files) puts in the
  folder, by name and content,
* the number of MPI ranks (LIGGGHTS is deterministic for a fixed rank count, not across them),
* the ``-var`` command-line variables, if any,
* the upstream run's key (a restart file comes from it), and
* the binary's build id (:func:`build_id`: sha1 of ``build/bin/liggghts``), so that a rebuilt
  binary never serves the runs of the old one.

A per-key lock (``fcntl.flock`` on ``<scale>-<key>.lock`` next to the folder) makes two threads or
processes asking for the same key run it once; the second one waits and is served the cached
folder. The file ``done`` is written last, only after a run that ended without a LIGGGHTS error;
``run.json`` in the folder logs the command line, the wall time, the rank count and the key's
inputs. A failed run raises :class:`tools.runner.LiggghtsError` and leaves no ``done``.

``pmap`` maps a function over items on threads; ``slots(n)`` is the shared semaphore that caps
how many LIGGGHTS runs go at once (pass it as ``run(..., slots=...)``).
"""
from __future__ import annotations

import datetime as _dt
import fcntl
import hashlib
import json
import shutil
import tempfile
import threading
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

from .. import LIGGGHTS_BIN, RUNS
from ..runner import LiggghtsError, run_liggghts

__all__ = ["Run", "run", "run_key", "build_id", "deck_body", "pmap", "slots", "Progress",
           "LiggghtsError"]

KEY_LEN = 10
OVERRIDES_PREFIX = "# overrides:"
LOG_NAME = "run.json"
DONE_NAME = "done"


# ------------------------------------------------------------------ key
_BUILD_IDS: dict = {}
_BUILD_LOCK = threading.Lock()


def build_id(binary=None) -> str:
    """sha1 (12 hex) of the LIGGGHTS binary's bytes; cached per process by (path, mtime, size).
    ``"missing"`` when there is no binary (run_liggghts then says so)."""
    p = Path(binary or LIGGGHTS_BIN)
    try:
        st = p.stat()
    except FileNotFoundError:
        return "missing"
    sig = (str(p.resolve()), st.st_mtime_ns, st.st_size)
    with _BUILD_LOCK:
        if sig not in _BUILD_IDS:
            h = hashlib.sha1()
            with open(p, "rb") as f:
                for chunk in iter(lambda: f.read(1 << 20), b""):
                    h.update(chunk)
            _BUILD_IDS[sig] = h.hexdigest()[:12]
        return _BUILD_IDS[sig]


def deck_body(text: str) -> str:
    """Deck text without the ``# overrides:`` header line (what the key sees of the deck)."""
    return "\n".join(ln for ln in text.splitlines() if not ln.startswith(OVERRIDES_PREFIX))


def run_key(deck_text: str, np: int = 1, upstream: str | None = None, build: str | None = None,
            files: dict | None = None, variables: dict | None = None) -> str:
    """The run's key: sha1 of the deck body, the other input files (name -> bytes), the rank
    count, the ``-var`` variables, the upstream key and the build id (see the module doc)."""
    h = hashlib.sha1(deck_body(deck_text).encode())
    h.update(f"\nnp={int(np)}".encode())
    for name in sorted(files or {}):
        h.update(f"\nfile {name} ".encode())
        h.update(hashlib.sha1(files[name]).hexdigest().encode())
    for k in sorted(variables or {}):
        h.update(f"\nvar {k}={variables[k]}".encode())
    if upstream:
        h.update(f"\nupstream={upstream}".encode())
    h.update(f"\nbuild={build if build is not None else build_id()}".encode())
    return h.hexdigest()[:KEY_LEN]


# ------------------------------------------------------------------ record
@dataclass(frozen=True)
class Run:
    """A finished run: its folder, key and deck (``cached``: served from the cache)."""
    case: str
    scale: str
    key: str
    folder: Path
    deck: Path
    np: int = 1
    cached: bool = False
    wall_s: float = 0.0
    upstream: str | None = None
    log: dict = field(default_factory=dict, compare=False, repr=False)

    def __fspath__(self):
        return str(self.folder)

    def path(self, name: str) -> Path:
        return self.folder / name


# ------------------------------------------------------------------ locks, slots, pmap
@contextmanager
def _flock(path: Path):
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "a") as f:
        fcntl.flock(f.fileno(), fcntl.LOCK_EX)      # separate open() per caller: threads exclude too
        try:
            yield
        finally:
            fcntl.flock(f.fileno(), fcntl.LOCK_UN)


_SLOTS: dict = {}
_SLOTS_LOCK = threading.Lock()


def slots(n: int) -> threading.BoundedSemaphore:
    """The process-wide semaphore of ``n`` run slots (one per n: callers asking for the same
    number of concurrent runs share it)."""
    n = max(int(n or 1), 1)
    with _SLOTS_LOCK:
        return _SLOTS.setdefault(n, threading.BoundedSemaphore(n))


def pmap(fn, items, workers: int = 1):
    """[fn(x) for x in items] on up to ``workers`` threads (the order of the results is kept).
    The expensive part (a LIGGGHTS run) is capped separately by the run slots (:func:`slots`)."""
    items = list(items)
    if workers <= 1 or len(items) <= 1:
        return [fn(x) for x in items]
    with ThreadPoolExecutor(max_workers=min(int(workers), len(items))) as ex:
        return list(ex.map(fn, items))


# ------------------------------------------------------------------ run
def _upstream_key(upstream):
    if upstream is None:
        return None, None
    if isinstance(upstream, Run):
        return upstream.key, upstream.folder
    folder = Path(upstream)                          # a run folder: its logged key, else its name
    return _read_log(folder).get("key") or folder.name, folder


class Progress:
    """One line per finished LIGGGHTS run of a long command: n, the run, its wall time, elapsed,
    cache hits, and -- when ``expected`` (runs planned) is known -- about how long is left
    (mean wall time per run so far, divided by the concurrent runs ``jobs``). With
    ``bound=True`` ``expected`` is an upper bound of the runs asked for, cache hits included
    (an adaptive calibration stops early): the line says "of <=N" and the time left is that of
    the requests not yet made or served (the longest it can take)."""

    def __init__(self, prefix: str = "experiment", expected: int | None = None, jobs: int = 1,
                 stream=None, bound: bool = False):
        import sys
        import time
        self.prefix, self.expected, self.jobs = prefix, expected, max(int(jobs), 1)
        self.bound = bool(bound)
        self.stream = stream or sys.stdout
        self.t0, self.n, self.hits, self.busy_s = time.time(), 0, 0, 0.0
        self._lock = threading.Lock()

    def hit(self):
        with self._lock:
            self.hits += 1

    def finished(self, name: str, wall_s: float) -> str:
        import time
        with self._lock:
            self.n += 1
            self.busy_s += float(wall_s)
            el = time.time() - self.t0
            of = (f" of <={self.expected}" if self.bound else f" of ~{self.expected}") if self.expected else ""
            left = ""
            todo = (self.expected or 0) - self.n - (self.hits if self.bound else 0)
            if self.expected and todo > 0:
                left = (f", {'<=' if self.bound else '~'}"
                        f"{_hms(todo * self.busy_s / self.n / self.jobs)} left")
            line = (f"{self.prefix}: run {self.n}{of} {name} {wall_s:.1f} s (elapsed {_hms(el)}"
                    f"{left}; {self.hits} cached)")
            print(line, file=self.stream, flush=True)
            return line


def _hms(s: float) -> str:
    s = int(round(s))
    return f"{s // 3600} h {s % 3600 // 60:02d} min" if s >= 3600 else f"{s // 60} min {s % 60:02d} s"


def _files_of(folder: Path, skip: str) -> dict:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if p.is_file() and p.name != skip}


def run(template: str, scale: str = "ci", overrides: dict | None = None, np: int = 1,
        upstream=None, *, runs_root=None, case: str | None = None, upstream_files=(),
        inputs=None, variables: dict | None = None, timeout: float = 3600, slots=None,
        quiet: bool = True, binary=None, tag: str = "", force: bool = False,
        cached_only: bool = False, folder=None, progress: Progress | None = None,
        scripted: dict | None = None) -> Run | None:
    """Render ``template`` at ``scale`` with ``overrides`` and run it on ``np`` ranks (cached).

    ``scripted``: the context of a small deck of ``templates/scripted/<template>.in.j2`` (rendered
    by :func:`tools.scripted.render`; no parameter file, so ``overrides`` must be empty and
    ``scale`` is only a label of the folder name); the key, lock, done marker and log are the same.

    ``upstream``: the :class:`Run` (or run folder) this one restarts from; its key enters this
    key and ``upstream_files`` (e.g. ``("specimen.restart",)``) are copied from its folder.
    ``inputs``: a function ``inputs(folder)`` writing further input files (data files) into the
    render folder before the key is computed (they enter the key). ``runs_root``: the cache root
    (default runs/); ``case``: the folder name under it (default: the template name).
    ``slots``: a semaphore held while LIGGGHTS runs (:func:`slots`). ``tag``: a suffix of the
    folder name (kept for runs named after their upstream). ``force``: run again even if a
    finished run of the key is there. ``cached_only``: never run; the finished run or None.
    ``folder``: a caller-named run folder instead of ``<root>/<case>/<scale>-<key>`` (drivers that
    lay out their own sweep folders); it is reused only when its log names the same key.
    ``progress``: a :class:`Progress` told of every finished run and cache hit.
    """
    from ..deck import render
    root = Path(folder).parent if folder is not None else Path(runs_root or RUNS) / (case or template)
    root.mkdir(parents=True, exist_ok=True)
    up_key, up_dir = _upstream_key(upstream)
    # a private render folder: other threads/processes may render the same template at once
    tmp = Path(tempfile.mkdtemp(prefix="_render-", dir=root))
    try:
        if scripted is not None:
            if overrides:
                raise ValueError(f"experiment.run: scripted deck {template!r} takes its values from "
                                 f"the scripted context, not overrides ({sorted(overrides)})")
            from .. import scripted as _scripted
            deck = tmp / f"{Path(template).name}.in"
            deck.write_text(_scripted.render(template, **scripted))
        else:
            deck = render(template, scale, dict(overrides or {}), outdir=tmp)
        if inputs is not None:
            inputs(tmp)
        text = deck.read_text()
        bid = build_id(binary)
        key = run_key(text, np, up_key, bid, _files_of(tmp, deck.name), variables)
        same = True
        if folder is None:
            name = f"{scale}-{key}{tag}"
            folder = root / name
        else:
            folder = Path(folder)
            name = folder.name
        with _flock(root / f"{name}.lock"):
            if folder.name != f"{scale}-{key}{tag}":          # caller-named: its log must name this key
                same = _read_log(folder).get("key") == key
            if (folder / DONE_NAME).exists() and same and not force:
                if progress is not None:
                    progress.hit()
                return Run(template, scale, key, folder, folder / deck.name, np, True,
                           upstream=up_key, log=_read_log(folder))
            if cached_only:
                return None
            if folder.exists():
                shutil.rmtree(folder)                  # an unfinished or failed earlier try
            shutil.copytree(tmp, folder)
            for f in upstream_files:
                shutil.copy(Path(up_dir) / f, folder / f)
            log = {"template": template, "scale": scale, "np": int(np), "key": key,
                   "build_id": bid, "upstream": up_key,
                   "upstream_folder": str(up_dir) if up_dir else None,
                   "overrides": {k: _plain(v) for k, v in (overrides or {}).items()},
                   "variables": {k: _plain(v) for k, v in (variables or {}).items()},
                   "started_utc": _now()}
            _write_log(folder, log)
            if not quiet:
                print(f"experiment: running {folder} on {np} rank(s) ...", flush=True)
            try:
                if slots is not None:
                    with slots:
                        res = run_liggghts(folder / deck.name, folder, np=np, variables=variables,
                                           timeout=timeout, binary=binary)
                else:
                    res = run_liggghts(folder / deck.name, folder, np=np, variables=variables,
                                       timeout=timeout, binary=binary)
            except Exception as exc:
                log.update(finished_utc=_now(), error=str(exc).splitlines()[0] if str(exc) else repr(exc))
                _write_log(folder, log)
                raise
            log.update(command=res.command, wall_s=round(res.wall_s, 3), finished_utc=_now())
            _write_log(folder, log)
            (folder / DONE_NAME).write_text(f"{res.wall_s:.1f}\n")     # last: the run is complete
            if not quiet:
                print(f"experiment: {name} finished in {res.wall_s:.1f} s", flush=True)
            if progress is not None:
                progress.finished(f"{template} {name}", res.wall_s)
            return Run(template, scale, key, folder, folder / deck.name, np, False, res.wall_s,
                       up_key, log)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _plain(v):
    return v if isinstance(v, (str, int, float, bool)) or v is None else str(v)


def _now():
    return _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")


def _write_log(folder: Path, log: dict):
    (folder / LOG_NAME).write_text(json.dumps(log, indent=1) + "\n")


def _read_log(folder: Path) -> dict:
    p = folder / LOG_NAME
    try:
        return json.loads(p.read_text())
    except (OSError, ValueError):
        return {}
