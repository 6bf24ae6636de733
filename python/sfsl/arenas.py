"""The arenas shipped with the package (the repository's ``arenas/``, as package data), so
the environments work from any directory::

    sfsl.arenas.path("training")              # the training arena of Section 5
    sfsl.arenas.path("paper-length/test-1")   # the test arenas at the paper's route lengths
    sfsl.arenas.path("paper-scale/test-1")    # the test environments of the paper's scale
    sfsl.EPuckNavigationEnv(arena="test-2")   # a shipped name, or any arena file

``NAMES`` lists them.
"""

from __future__ import annotations

from pathlib import Path

_DIR = Path(__file__).resolve().parent / "data" / "arenas"

#: The shipped arenas' names: their paths under ``arenas/`` without ``.toml``.
NAMES = tuple(sorted(p.relative_to(_DIR).with_suffix("").as_posix() for p in _DIR.rglob("*.toml")))


def path(name: str) -> Path:
    """The file of the shipped arena ``name`` (one of ``NAMES``); ValueError otherwise."""
    p = _DIR / f"{name}.toml"
    if name not in NAMES:
        raise ValueError(f"no shipped arena {name!r}; the shipped arenas are {', '.join(NAMES)}")
    return p
