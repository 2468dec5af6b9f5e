"""The shipped plans of games (tournaments and leagues), found with or without a checkout.

A checkout keeps them in ``tournaments/`` at the top; a wheel ships that
folder inside the package as ``beclone/tournaments``. :func:`resolve_plan_path`
lets ``beclone tournament run tournaments/scripted.toml`` and
``beclone league run tournaments/league-8x8.toml`` work from any folder: a
path that is not a file is looked up among the shipped plans, with or without
its ``tournaments/`` folder and its ``.toml`` suffix.
"""

from __future__ import annotations

import os
from functools import lru_cache
from pathlib import Path


@lru_cache(maxsize=1)
def plans_dir() -> Path:
    """The folder of the shipped plans."""
    here = Path(__file__).resolve().parent
    installed = here / "tournaments"  # a wheel ships tournaments/ inside the beclone package
    if installed.is_dir():
        return installed
    return here.parent / "tournaments"  # a checkout (or an editable install) has it at the top


def shipped_plans() -> list[str]:
    """The file names of the shipped plans (``league-8x8.toml``, ``scripted.toml``, ...)."""
    d = plans_dir()
    return sorted(p.name for p in d.glob("*.toml")) if d.is_dir() else []


def resolve_plan_path(path: str | os.PathLike) -> Path:
    """``path`` if it is a file, else the shipped plan it names, else ``path`` unchanged (for the caller's error)."""
    p = Path(path)
    if p.is_file():
        return p
    rel = str(path).replace("\\", "/")
    if rel.startswith("tournaments/"):
        rel = rel[len("tournaments/") :]
    if "/" in rel:
        return p
    for cand in (plans_dir() / rel, plans_dir() / (rel + ".toml")):
        if cand.is_file():
            return cand
    return p
