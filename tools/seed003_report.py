"""Old path of :mod:`tools.seeds.seed003_triaxial` (the seed 003 protocol): its names are served
from here and ``python -m tools.seed003_report CAMPAIGN_DIR [OUT_DIR]`` / ``... threshold ...``
keep working."""
from __future__ import annotations

import sys


def __getattr__(name):
    import importlib
    return getattr(importlib.import_module(".seeds.seed003_triaxial", __package__), name)


if __name__ == "__main__":
    from tools.seeds.seed003_triaxial import main
    sys.exit(main())
