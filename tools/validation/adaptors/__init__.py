"""Simulator adaptors of the validation loop (DEM decks), registered with the schema.

An adaptor turns one dataset of a case into run records: it maps the loop's switches and
parameters onto a deck template's parameters, runs the decks through :mod:`tools.experiment`
and reduces the outputs (contract: validation/README.md). Modules:

* :mod:`.common`        -- the :class:`Context` (scale, ranks, cache root, jobs, report folder)
  and the case's ``[dem]`` table;
* :mod:`.direct_shear`  -- seed 000 direct shear box (quick shear, stepwise creep);
* :mod:`.triaxial`      -- seed 003 triaxial decks (shear, creep) on a specimen_cylinder restart;
* :mod:`.periodic`      -- ideal-boundary triaxial element test (periodic cell, own packing per run).

The registry below is what the schema reads (:func:`template_aliases`: an adaptor's
translation of catalogue names to a template's own); it imports no adaptor, so the schema does
not depend on them (the adaptor modules register themselves when imported, and
:func:`load_all` imports them).
"""
from __future__ import annotations

ADAPTOR_MODULES = ("direct_shear", "triaxial", "periodic")     # each registers itself on import

_ALIASES: dict = {}          # template -> {"switches": {...}, "params": {...}}
_TESTS: dict = {}            # (family, test) -> dataset function
_FAMILIES: dict = {}         # case deck template -> adaptor family


def register_aliases(templates, aliases: dict):
    """Declare that ``templates`` take the catalogue's names through ``aliases``."""
    for t in templates:
        _ALIASES[t] = aliases


def register_test(family: str, test: str, fn):
    """Register ``fn(ctx, case, ds, switches, params, seed) -> records`` for datasets of ``test``
    of cases whose deck family is ``family`` ('direct_shear' or 'triaxial')."""
    _TESTS[(family, test)] = fn


def register_templates(templates, family: str):
    """Cases whose ``deck_template`` is one of ``templates`` are simulated by ``family``'s
    dataset functions (a new adaptor module registers its templates, tests and aliases)."""
    for t in templates:
        _FAMILIES[t] = family


def family_of(template: str) -> str:
    load_all()
    try:
        return _FAMILIES[template]
    except KeyError:
        raise ValueError(f"DEM adaptor: no adaptor registered for deck template {template!r} "
                         f"(registered: {sorted(_FAMILIES)}; see tools/validation/adaptors/)") from None


def load_all():
    import importlib
    for m in ADAPTOR_MODULES:
        importlib.import_module(f"{__name__}.{m}")


def template_aliases(template: str) -> dict | None:
    """The registered alias table of ``template`` (None: the template takes the names as they are)."""
    load_all()
    return _ALIASES.get(template)


def aliased_templates() -> set:
    load_all()
    return set(_ALIASES)


def dataset_function(family: str, test: str):
    load_all()
    try:
        return _TESTS[(family, test)]
    except KeyError:
        raise ValueError(f"DEM adaptor: test {test!r} not supported") from None
