"""Trained agents that ship with BeClone, each registered by name (``beclone bots`` lists them).

Each agent is a folder of this package, written by ``beclone league export``:

=================  ===============================================================
 file               content
=================  ===============================================================
 ``agent.json``     name, summary, the league member it is, the maps it plays, the
                    commit that trained it, the weights' SHA-256 (:data:`MANIFEST`)
 ``model.pt``       the network: a BeClone checkpoint without optimizer state,
                    loaded with ``torch.load(weights_only=True)``
 ``plan.toml``      the league plan that trained it
 ``evaluation.txt`` its measured win rates, with the command that measured them
=================  ===============================================================

:data:`AGENTS` maps each name to ``beclone.trained:<Class>`` for the policy
registry (the ``beclone.policies`` entry point). The classes are made on first
use, so listing the names reads only the small ``agent.json`` files and
imports no torch::

    beclone play 8x8/basesWorkers8x8.xml --p0 BeClone-8x8 --p1 WorkerRush

An agent plays its most likely actions by default (as its evaluation did with
``greedy``); ``greedy=False`` samples them from the policy's seeded generator.
"""

from __future__ import annotations

import json
import re
from functools import cache, lru_cache
from pathlib import Path
from typing import Any

from beclone.errors import BecloneError

MANIFEST = "agent.json"
MODEL = "model.pt"
FORMAT = "beclone-agent"
FORMAT_VERSION = 1

#: Agent names: letters, digits, ``-`` and ``_``, starting with a letter.
NAME_RE = re.compile(r"^[A-Za-z][A-Za-z0-9_-]*$")


class AgentError(BecloneError, ValueError):
    """A packaged agent folder that is incomplete or does not match its manifest."""


def agents_dir() -> Path:
    """The folder holding the packaged agents (this package's folder)."""
    return Path(__file__).resolve().parent


def class_name(name: str) -> str:
    """The Python class name of agent ``name`` (``BeClone-8x8`` -> ``BeClone_8x8``)."""
    return name.replace("-", "_")


def read_manifest(folder: Path) -> dict[str, Any]:
    """The checked ``agent.json`` of an agent folder."""
    path = Path(folder) / MANIFEST
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise AgentError(f"{path}: no such file (an agent folder holds {MANIFEST} and {MODEL})") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise AgentError(f"{path}: not valid JSON ({e})") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise AgentError(f"{path}: field 'format' should be {FORMAT!r}")
    if data.get("format_version") != FORMAT_VERSION:
        raise AgentError(f"{path}: field 'format_version' is {data.get('format_version')!r}, expected {FORMAT_VERSION}")
    name = data.get("name")
    if not isinstance(name, str) or not NAME_RE.match(name):
        raise AgentError(f"{path}: field 'name' should be letters, digits, '-' or '_', got {name!r}")
    if name != Path(folder).name:
        raise AgentError(f"{path}: field 'name' is {name!r} but the folder is named {Path(folder).name!r}")
    return data


def find_agents(root: Path | None = None) -> dict[str, Path]:
    """Agent name -> folder, for every folder under ``root`` (default: this package) with an ``agent.json``."""
    base = Path(root) if root is not None else agents_dir()
    out: dict[str, Path] = {}
    for sub in sorted(base.iterdir()) if base.is_dir() else []:
        if (sub / MANIFEST).is_file():
            out[read_manifest(sub)["name"]] = sub
    return out


@lru_cache(maxsize=1)
def _packaged() -> dict[str, Path]:
    return find_agents()


def _catalogue() -> dict[str, str]:
    return {name: f"{__name__}:{class_name(name)}" for name in _packaged()}


#: name -> ``"beclone.trained:<Class>"`` for the policy registry.
AGENTS: dict[str, str] = _catalogue()


def agent_folder(name: str, root: str | Path | None = None) -> Path:
    """The folder of agent ``name``: a packaged one, or one under ``root``."""
    found = _packaged() if root is None else find_agents(Path(root))
    if name not in found:
        known = ", ".join(sorted(found)) or "none"
        where = "packaged agent" if root is None else f"agent under {root}"
        raise AgentError(f"no {where} named {name!r} (found: {known})")
    return found[name]


def packaged_model(name: str) -> Path | None:
    """The weights file of the packaged agent ``name``; None when no packaged agent has that name."""
    folder = _packaged().get(name)
    return folder / MODEL if folder is not None else None


@cache
def agent_class(name: str, root: str | None = None) -> type:
    """The policy class of agent ``name`` (packaged, or under ``root``); made once, imports torch."""
    from beclone.trained.policy import TrainedAgent

    folder = agent_folder(name, root)
    manifest = read_manifest(folder)
    doc = str(manifest.get("summary") or f"The trained agent {name}.")
    attrs = {"__module__": __name__, "__qualname__": class_name(name), "__doc__": doc, "agent_name": name}
    if root is not None:
        attrs["agent_root"] = str(root)
    return type(class_name(name), (TrainedAgent,), attrs)


def __getattr__(attr: str) -> Any:
    for name in _packaged():
        if class_name(name) == attr:
            return agent_class(name)
    raise AttributeError(f"module {__name__!r} has no attribute {attr!r}")
