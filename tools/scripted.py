"""Scripted decks: ``templates/scripted/<name>.in.j2`` rendered with a context that Python
computes (geometry and data-file driven decks of tools/ and tests/: the bond-count deck, the
benchmark blocks, the tests' few-particle decks), through the same Jinja2 environment as the
parameter-file decks (:func:`tools.deck._env`: strict undefined names, ``f`` filter) plus

* ``g``   -- ``"%.{digits}g"`` of a number (``{{ x|g }}`` = ``f"{x:.10g}"``, ``{{ x|g(12) }}``);
* ``seq`` -- the numbers of a list joined by spaces, each through ``g`` (a type matrix line);
* the shared opening lines ``tools.decklib.granular_preamble`` as the global ``granular_preamble``.

These decks have no .params.toml (their values are not typed user parameters but the arrays a
test or a tool builds); a missing context name is a :class:`tools.deck.DeckError` naming it.
"""
from __future__ import annotations

from pathlib import Path

import jinja2

from . import TEMPLATES
from .deck import DeckError, _env
from .decklib import granular_preamble

FOLDER = "scripted"


def _g(v, digits: int = 10) -> str:
    return f"{float(v):.{digits}g}"


def environment() -> jinja2.Environment:
    env = _env()
    env.filters["g"] = _g
    env.filters["seq"] = lambda vals, digits=10: " ".join(_g(v, digits) for v in vals)
    env.globals["granular_preamble"] = granular_preamble
    return env


def render(name: str, **context) -> str:
    """The text of templates/scripted/<name>.in.j2 with ``context``."""
    path = f"{FOLDER}/{name}.in.j2"
    if not (Path(TEMPLATES) / path).exists():
        known = sorted(p.name[: -len(".in.j2")] for p in (Path(TEMPLATES) / FOLDER).glob("*.in.j2"))
        raise DeckError(f"no scripted deck templates/{path} (known: {', '.join(known)})")
    try:
        return environment().get_template(path).render(**context)
    except jinja2.UndefinedError as exc:
        raise DeckError(f"template 'scripted/{name}.in.j2': {exc.message}") from exc


def write(name: str, folder, filename: str | None = None, **context) -> Path:
    """Render ``name`` into ``folder/filename`` (default ``in.<name>``); returns the path."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    out = folder / (filename or f"in.{name}")
    out.write_text(render(name, **context))
    return out
